"""``candidates: K``: K ordinary runs per training seed, the best on the selection episodes kept."""

from __future__ import annotations

import filecmp
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import train
from train.config import parse_hyperparams
from train.selection import SELECTION_EPISODES, SELECTION_SEED, candidate_seeds, choose


def scores(*rows, margin=-0.002):
    """Selection metrics from (nominal rms, nominal near misses, randomised near misses, randomised
    endings) rows; every candidate ``margin`` m (paired upper bound) ahead of the PID."""
    return [{"nominal_rms": r, "nominal_alpha_endings": 0, "nominal_near_misses": n,
             "nominal_pid_margin": margin, "randomised_rms": 0.05, "randomised_alpha_endings": e,
             "randomised_near_misses": m, "randomised_pid_margin": margin}
            for r, n, m, e in rows]


def test_choose_puts_near_misses_before_precision():
    assert choose(scores((0.030, 0, 1, 0), (0.034, 0, 0, 0))) == 1  # a near miss outweighs 4 mm
    assert choose(scores((0.030, 1, 0, 0), (0.034, 0, 0, 0))) == 1  # on either scenario
    assert choose(scores((0.031, 0, 0, 0), (0.029, 0, 0, 0), (0.030, 0, 0, 0))) == 1
    assert choose(scores((0.030, 0, 2, 1), (0.033, 0, 3, 0))) == 0  # fewer, even with an ending
    assert choose(scores((0.030, 0, 0, 0), (0.030, 0, 0, 0))) == 0  # the first of exact ties


def test_choose_keeps_a_candidate_that_beats_the_pid():
    rows = scores((0.028, 0, 6, 0), (0.032, 0, 2, 0), (0.030, 0, 9, 1))
    rows[1]["nominal_pid_margin"] = 0.0002  # level with the PID on the nominal vehicle
    assert choose(rows) == 0  # the fewest near misses of the two that beat it
    rows[2]["randomised_pid_margin"] = 0.001
    assert choose(rows) == 0
    rows[0]["nominal_pid_margin"] = 0.0
    assert choose(rows) == 1  # none beats it: the fewest near misses of all


def test_candidate_seeds_of_different_training_seeds_are_disjoint():
    assert candidate_seeds(0, 2) == [0, 1] and candidate_seeds(3, 2) == [6, 7]
    seen = [s for seed in range(50) for s in candidate_seeds(seed, 3)]
    assert sorted(seen) == list(range(150))
    # the selection episodes are apart from every other seed range of the project
    assert SELECTION_SEED >= 10_000
    from train.training import EVAL_SEED_BASE
    assert SELECTION_SEED + max(SELECTION_EPISODES.values()) <= EVAL_SEED_BASE


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_candidates_must_be_a_positive_int(bad):
    with pytest.raises(ValueError, match=f"candidates must be an int >= 1, got {bad!r}"):
        parse_hyperparams({"n_timesteps": 10, "candidates": bad})
    assert parse_hyperparams({"n_timesteps": 10}).candidates == 1


@pytest.fixture(scope="module")
def two_candidates(tmp_path_factory):
    """A run of 2 tiny PPO candidates (training seed 2: run seeds 4 and 5), side by side."""
    folder = tmp_path_factory.mktemp("selection")
    hyperparams = train.config.load_hyperparams("ppo")
    hyperparams.update(candidates=2, n_timesteps=512, n_envs=2)
    conf = folder / "ppo.yml"
    conf.write_text(yaml.safe_dump({"SupercavDepth-v0": hyperparams}))
    run = train.train("ppo", seed=2, out=folder / "run", progress_bar=False, eval_every=256,
                      checkpoint_every=256, hyperparams_file=conf)
    return folder, run


def test_the_run_keeps_the_chosen_candidate(two_candidates):
    _, run = two_candidates
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["seed"] == 2 and config["seeds"]["candidates"] == [4, 5]
    assert config["hyperparams"]["candidates"] == 2
    assert config["selection"]["first_seed"] == SELECTION_SEED
    listed = config["candidates"]
    assert [c["seed"] for c in listed] == [4, 5]
    assert [c["folder"] for c in listed] == ["candidates/c0", "candidates/c1"]
    assert config["chosen"] == choose(listed)
    kept = run / listed[config["chosen"]]["folder"]
    for name in ("model.zip", "vecnormalize.pkl"):
        assert filecmp.cmp(run / name, kept / name, shallow=False), name
    for c in listed:  # each candidate is an ordinary, finished run of its own seed
        own = yaml.safe_load((run / c["folder"] / "config.yml").read_text())
        assert own["seed"] == c["seed"] and own["total_timesteps"] == 512
        assert "candidates" not in own["hyperparams"]
        assert np.isfinite(c["nominal_rms"]) and c["randomised_alpha_endings"] >= 0
        assert c["randomised_near_misses"] >= c["randomised_alpha_endings"]
        assert np.isfinite(c["nominal_pid_margin"]) and np.isfinite(c["randomised_pid_margin"])
    train.load_policy(f"ppo={run}").predict(np.zeros(7, np.float32))


def assert_candidate_is_its_run(algo, run, seed, out, every):
    """Candidate 1 of ``run``, trained in its own process, is bit for bit the run
    ``train(seed=seed)`` of the same configuration makes here."""
    from train.config import load_model

    alone = train.train(algo, seed=seed, out=out, progress_bar=False, eval_every=every,
                        checkpoint_every=every,
                        hyperparams_file=run / "candidates" / "c1" / "hyperparams.yml")
    a = load_model(algo, alone / "model.zip", device="cpu").policy.state_dict()
    b = load_model(algo, run / "candidates" / "c1" / "model.zip", device="cpu").policy.state_dict()
    for name in a:
        assert np.array_equal(a[name].numpy(), b[name].numpy()), name


def test_a_candidate_is_the_run_of_its_seed(two_candidates, tmp_path):
    """Candidate 1 of training seed 2 is run seed 5."""
    _, run = two_candidates
    assert_candidate_is_its_run("ppo", run, 5, tmp_path / "alone", 256)


def test_a_sac_candidate_is_the_run_of_its_seed(tmp_path):
    """SAC's candidates too: candidate 1 of training seed 1 (run seed 3) is bit for bit
    ``train(seed=3)`` of the same configuration."""
    hyperparams = train.config.load_hyperparams("sac")
    assert hyperparams["candidates"] == 2
    hyperparams.update(n_timesteps=256, n_envs=2, learning_starts=64, batch_size=64,
                       buffer_size=2000)
    conf = tmp_path / "sac.yml"
    conf.write_text(yaml.safe_dump({"SupercavDepth-v0": hyperparams}))
    run = train.train("sac", seed=1, out=tmp_path / "run", progress_bar=False, eval_every=10_000,
                      checkpoint_every=10_000, hyperparams_file=conf)
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["seeds"]["candidates"] == [2, 3]
    assert_candidate_is_its_run("sac", run, 3, tmp_path / "alone", 10_000)


def test_a_rerun_trains_no_finished_candidate_again(two_candidates):
    folder, run = two_candidates
    model = run / "candidates" / "c0" / "model.zip"
    before = model.stat().st_mtime_ns
    train.train("ppo", seed=2, out=run, progress_bar=False, eval_every=256, checkpoint_every=256,
                hyperparams_file=folder / "ppo.yml")
    assert model.stat().st_mtime_ns == before
    with pytest.raises(ValueError, match="resume one candidate's own folder"):
        train.train("ppo", resume=run, progress_bar=False)


ROOT = Path(__file__).resolve().parents[1]
WORKER_OF_A_RUN = """
import multiprocessing, os, time
from concurrent.futures import ProcessPoolExecutor
from train.selection import _exit_with_parent
with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"),
                         initializer=_exit_with_parent, initargs=(os.getpid(),)) as pool:
    print(pool.submit(os.getpid).result(), flush=True)
    pool.submit(time.sleep, 120)
    time.sleep(120)
"""


def _running(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the parent-death signal is Linux's")
def test_a_candidate_process_ends_with_its_run():
    """A run killed with a plain kill (SIGTERM to it alone) takes its candidates' processes with
    it."""
    run = subprocess.Popen([sys.executable, "-c", WORKER_OF_A_RUN], cwd=ROOT, text=True,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    try:
        ready, _, _ = select.select([run.stdout], [], [], 120)
        assert ready, "the run printed no worker in 120 s"
        line = run.stdout.readline()
        assert line.strip().isdigit(), run.stderr.read()[-3000:]
        worker = int(line)
        assert _running(worker)
        run.terminate()
        run.wait(timeout=60)
        deadline = time.monotonic() + 20
        while _running(worker) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _running(worker)
    finally:  # the run's session: the worker too, if it outlived the run
        try:
            os.killpg(run.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        run.wait(timeout=60)
