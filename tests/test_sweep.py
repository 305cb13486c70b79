"""Tests of ``python -m train sweep`` (train/sweep.py) and the RLlib example.

Fast (the default run, no Ray needed): argument parsing and its errors, the aggregation's math on
synthetic per-seed results with known answers, the config a mid-run checkpoint carries (against
the one `train.training.train` writes, and resumed from), the install error without Ray, nothing
but train/sweep.py importing Ray.

Slow (``-m slow``; skipped where Ray is not installed, ``pip install -e '.[ray]'``): a 2 seeds ×
2 scenarios sweep of PPO and SAC with an injected failure (retried from its checkpoint); a sweep
killed midway (SIGKILL of its process group) and rerun (resumed: finished trials untouched,
killed ones continue from their checkpoint); the RLlib example for two iterations (needs
``pip install -e '.[rllib]'``).
"""

from __future__ import annotations

import doctest
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import train.sweep as sweep
from train.__main__ import main
from train.benchmark import TABLE_COLUMNS
from train.evaluation import METRIC_NAMES

ROOT = Path(__file__).resolve().parents[1]
T_975 = {1: 12.706204736174698, 2: 4.302652729911275, 3: 3.182446305284263,
         9: 2.2621571627409915}
"""Two-sided 95 % quantiles of Student's t by degrees of freedom (tables)."""


# --- arguments -----------------------------------------------------------------------------------
@pytest.mark.parametrize("text, seeds", [
    ("0-9", list(range(10))), ("0,2,5", [0, 2, 5]), ("0-3,7", [0, 1, 2, 3, 7]), ("4", [4]),
    (" 1 , 3 - 4 ", [1, 3, 4]), ("7,0-1", [7, 0, 1]), ("12-12", [12]),
])
def test_parse_seeds(text, seeds):
    assert sweep.parse_seeds(text) == seeds


@pytest.mark.parametrize("text, reason", [
    ("", "empty"), ("a", "'a' is not a seed or a range"), ("-1", "'-1' is not a seed"),
    ("3-1", "range '3-1' is empty"), ("0,0", "seed 0 is given twice"),
    ("1-3,2", "seed 2 is given twice"), ("1.5", "'1.5' is not a seed"), ("0,,1", "'' is not"),
])
def test_parse_seeds_errors_name_argument_value_and_allowed(text, reason):
    with pytest.raises(ValueError) as info:
        sweep.parse_seeds(text)
    message = str(info.value)
    assert message.startswith(f"--seeds {text!r}: ")
    assert reason in message
    assert "0-9, 0,2,5 or 0-3,7" in message  # what is allowed


def test_parse_algos_and_scenarios():
    assert sweep.parse_algos("ppo,sac") == ["ppo", "sac"]
    assert sweep.parse_algos(" SAC ") == ["sac"]
    assert sweep.parse_scenarios("nominal,randomised") == ["nominal", "randomised"]
    assert sweep.parse_scenarios("paper_sampling,booster") == ["paper_sampling", "booster"]
    for parse, text, bad, allowed in (
            (sweep.parse_algos, "ppo,a2c", "'a2c'", "['ppo', 'sac']"),
            (sweep.parse_scenarios, "nominal,paper", "'paper'",
             "['nominal', 'randomised', 'booster', 'paper_sampling']")):
        with pytest.raises(ValueError) as info:
            parse(text)
        assert repr(text) in str(info.value) and bad in str(info.value)
        assert allowed in str(info.value)
    with pytest.raises(ValueError, match=r"--algo 'ppo,ppo': 'ppo' is given twice"):
        sweep.parse_algos("ppo,ppo")
    with pytest.raises(ValueError, match=r"--scenarios '': empty"):
        sweep.parse_scenarios("")


def test_spec_validation():
    spec = sweep.SweepSpec(("ppo", "sac"), (0, 1), ("nominal", "randomised"), timesteps=3000)
    assert len(spec.trials()) == 8
    assert spec.trials()[0] == {"algo": "ppo", "scenario": "nominal", "seed": 0}
    assert sweep.SweepSpec.from_json(json.loads(json.dumps(spec.to_json()))) == spec
    with pytest.raises(ValueError, match=r"timesteps \(--timesteps\) must be an int >= 1, got 0"):
        sweep.SweepSpec(("ppo",), (0,), ("nominal",), timesteps=0)
    with pytest.raises(ValueError, match=r"vec \(--vec\) must be one of \('dummy', 'native'\)"):
        sweep.SweepSpec(("ppo",), (0,), ("nominal",), vec="subproc")
    with pytest.raises(ValueError, match=r"algos must be distinct names out of \['ppo', 'sac'\]"):
        sweep.SweepSpec(("dqn",), (0,), ("nominal",))
    with pytest.raises(ValueError, match=r"seeds must be distinct ints >= 0"):
        sweep.SweepSpec(("ppo",), (0, 0), ("nominal",))


def test_doctests_of_the_module():
    result = doctest.testmod(sweep, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 2 and result.failed == 0


def test_cli_bad_arguments_are_usage_errors(capsys):
    base = ["sweep", "--algo", "ppo", "--seeds", "0-1", "--scenarios", "nominal"]
    for flag, value, expected in (("--algo", "ppo,td3", "--algo 'ppo,td3': 'td3' is not one of"),
                                  ("--seeds", "2-0", "--seeds '2-0': range '2-0' is empty"),
                                  ("--scenarios", "storm", "--scenarios 'storm': 'storm' is not"),
                                  ("--timesteps", "-5", "timesteps (--timesteps) must be an int "
                                                        ">= 1, got -5")):
        argv = list(base)
        if flag in argv:
            argv[argv.index(flag) + 1] = value
        else:
            argv += [flag, value]
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2
        assert expected in capsys.readouterr().err


def test_cli_without_ray_gives_the_install_command(monkeypatch, capsys):
    for name in [m for m in sys.modules if m == "ray" or m.startswith("ray.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(SystemExit) as info:
        main(["sweep", "--algo", "ppo,sac", "--seeds", "0-9", "--scenarios", "nominal,randomised"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "python -m train sweep needs Ray Tune" in err
    assert "pip install 'supercav-env[ray]'" in err
    with pytest.raises(sweep.RayNotInstalled, match=r"supercav-env\[ray\]"):
        sweep.import_ray()


def test_only_the_sweep_imports_ray_and_help_works_without_it():
    code = ("import sys; sys.modules['ray'] = None\n"
            "import train, train.sweep, train.__main__, train.training, train.benchmark, "
            "train.policies, train.evaluation, train.config, supercav_env, baselines\n"
            "from train.__main__ import main\n"
            "for argv in (['--help'], ['sweep', '--help']):\n"
            "    try:\n"
            "        main(argv)\n"
            "    except SystemExit as exc:\n"
            "        assert exc.code == 0, exc.code\n"
            "print('ray' in sys.modules and sys.modules['ray'] is not None)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert "python -m train sweep" in out.stdout and "--address" in out.stdout
    assert out.stdout.strip().endswith("False")


# --- aggregation ---------------------------------------------------------------------------------
def summary(means: dict[str, float], maxes: dict[str, float] | None = None,
            episodes: int = 100) -> dict[str, float]:
    """An Evaluation-like summary: every metric's mean (default 0) and max (default the mean)."""
    out: dict[str, float] = {}
    for m in METRIC_NAMES:
        out[f"{m}_mean"] = means.get(m, 0.0)
        out[f"{m}_std"] = 0.0
        out[f"{m}_ci95"] = 0.0
        out[f"{m}_max"] = (maxes or {}).get(m, means.get(m, 0.0))
    out["episodes"] = episodes
    return out


def test_seed_interval_known_values():
    # 0.1, 0.2, 0.3: mean 0.2, s = 0.1, s/√3, t(0.975, 2) = 4.3027
    mean, half, low, high = sweep.seed_interval([0.1, 0.2, 0.3])
    assert mean == pytest.approx(0.2)
    assert half == pytest.approx(T_975[2] * 0.1 / math.sqrt(3), rel=1e-9)
    assert (low, high) == pytest.approx((0.2 - half, 0.2 + half))
    # ten seeds 0..9: mean 4.5, s = sqrt(55/6), t(0.975, 9) = 2.2622
    _, half10, _, _ = sweep.seed_interval(np.arange(10.0))
    assert half10 == pytest.approx(T_975[9] * math.sqrt(55 / 6) / math.sqrt(10), rel=1e-9)
    # two seeds: t(0.975, 1) = 12.706, s = |a − b|/√2
    _, half2, _, _ = sweep.seed_interval([1.0, 3.0])
    assert half2 == pytest.approx(T_975[1] * math.sqrt(2) / math.sqrt(2), rel=1e-9)
    assert sweep.seed_interval([0.5, 0.5, 0.5]) == (0.5, 0.0, 0.5, 0.5)
    mean1, *rest = sweep.seed_interval([0.7])
    assert mean1 == 0.7 and all(math.isnan(v) for v in rest)
    with pytest.raises(ValueError):
        sweep.seed_interval([])


def test_aggregate_on_synthetic_per_seed_results(tmp_path):
    trials = []
    rms = {0: 0.10, 1: 0.20, 2: 0.30, 3: 0.40}  # ppo nominal: seeds 0..3
    for seed, value in rms.items():
        trials.append({"algo": "ppo", "scenario": "nominal", "seed": seed, "summary": summary(
            {"rms_depth_error": value, "alpha_limit_rate": 0.01 * seed,
             "worst_alpha_ratio": 0.5 + 0.1 * seed}, {"worst_alpha_ratio": 0.9 + 0.01 * seed})})
    for seed in (1, 0):  # sac randomised: identical results, listed out of order
        trials.append({"algo": "sac", "scenario": "randomised", "seed": seed,
                       "summary": summary({"rms_depth_error": 0.25, "mean_return": -100.0})})
    trials.append({"algo": "sac", "scenario": "nominal", "seed": 5,
                   "summary": summary({"rms_depth_error": 0.5})})
    rows = sweep.aggregate(trials)
    assert [(r["controller"], r["scenario"]) for r in rows] == [
        ("ppo", "nominal"), ("sac", "randomised"), ("sac", "nominal")]

    ppo = rows[0]
    assert ppo["seeds"] == [0, 1, 2, 3] and ppo["n_seeds"] == 4 and ppo["episodes"] == 100
    s = np.std([0.1, 0.2, 0.3, 0.4], ddof=1)  # 0.1291
    assert ppo["rms_depth_error_mean"] == pytest.approx(0.25)
    assert ppo["rms_depth_error_std"] == pytest.approx(s)
    assert ppo["rms_depth_error_ci95"] == pytest.approx(T_975[3] * s / 2, rel=1e-9)
    assert ppo["rms_depth_error_low"] == pytest.approx(0.25 - T_975[3] * s / 2, rel=1e-9)
    assert ppo["alpha_limit_rate_mean"] == pytest.approx(0.015)
    assert ppo["worst_alpha_ratio_max"] == pytest.approx(0.93)  # worst episode of any seed
    assert ppo["per_seed"]["rms_depth_error"] == [0.1, 0.2, 0.3, 0.4]

    sac = rows[1]
    assert sac["seeds"] == [0, 1]
    assert sac["rms_depth_error_ci95"] == 0.0 and sac["mean_return_mean"] == -100.0
    single = rows[2]
    assert single["n_seeds"] == 1 and math.isnan(single["rms_depth_error_ci95"])

    with pytest.raises(ValueError, match="seed"):
        sweep.aggregate(trials + [trials[0]])
    with pytest.raises(ValueError, match="different numbers of episodes"):
        sweep.aggregate(trials + [{"algo": "ppo", "scenario": "nominal", "seed": 9,
                                   "summary": summary({}, episodes=50)}])

    table = sweep.aggregate_table(rows)
    lines = table.splitlines()
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    assert head == ["scenario", "controller"] + [t for _, t, _ in TABLE_COLUMNS] + ["episodes"]
    ppo_cells = [c.strip() for c in lines[2].strip("|").split("|")]
    assert ppo_cells[:3] == ["nominal", "ppo", f"0.2500 ± {T_975[3] * s / 2:.4f}"]
    assert ppo_cells[-1] == "100 × 4 seeds"
    assert "(max 0.930)" in ppo_cells[4]

    paths = sweep.write_aggregate(rows, trials, tmp_path, "demo", header="a header")
    assert paths["md"].read_text("utf-8").startswith("a header\n\n| scenario")
    assert json.loads(paths["json"].read_text("utf-8"))[0]["rms_depth_error_mean"] == 0.25
    csv_lines = paths["csv"].read_text("utf-8").splitlines()
    assert len(csv_lines) == 4 and csv_lines[1].startswith("nominal,ppo,0-3,4,100,")
    assert len(paths["trials_csv"].read_text("utf-8").splitlines()) == 1 + len(trials)


# --- what a trial trains on, and the config its checkpoints carry --------------------------------
def test_training_env_kwargs_of_the_scenarios():
    import gymnasium as gym

    from train.config import build_env_kwargs
    assert sweep.training_env_kwargs("nominal") == {"domain_randomization": False}
    assert sweep.training_env_kwargs("randomised") == {"domain_randomization": True}
    assert sweep.training_env_kwargs("randomised", "ppo") == {"domain_randomization": True}
    # sac.yml trains on a box of its own (delays of up to two steps): a trial keeps it
    assert sweep.training_env_kwargs("randomised", "sac") == {
        "domain_randomization": {"observation_delay": 2}}
    assert sweep.training_env_kwargs("nominal", "sac") == {"domain_randomization": False}
    assert sweep.training_env_kwargs("paper_sampling") == {"domain_randomization": False,
                                                           "control_period": 0.24}
    booster = sweep.training_env_kwargs("booster")
    assert booster == {"domain_randomization": False, "scenario": "booster"}
    yaml.safe_dump(booster)  # plain data: config.yml takes it
    env = gym.make("SupercavDepth-v0", **build_env_kwargs(booster))
    assert env.unwrapped.params != gym.make("SupercavDepth-v0").unwrapped.params
    assert sweep.total_timesteps("sac", None) == 1_920_000 and sweep.total_timesteps("ppo", 5) == 5


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_checkpoint_config_matches_train_and_resumes(algo, tmp_path):
    """A trial's mid-run checkpoints carry the run folder's config.yml, which train() writes
    before it trains, and train(resume=) continues from such a checkpoint (what a retried or
    resumed trial does), without Ray."""
    from stable_baselines3.common.callbacks import BaseCallback

    from train.training import finished_run, train

    class Stop(BaseCallback):  # interrupt after the first checkpoint, as a killed trial
        def _on_step(self) -> bool:
            if self.num_timesteps >= 32:
                raise KeyboardInterrupt
            return True

    env_kwargs = sweep.training_env_kwargs("randomised")
    run = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        train(algo, timesteps=64, seed=3, n_envs=1, env_kwargs=env_kwargs, out=run,
              progress_bar=False, eval_every=10_000, checkpoint_every=32, callbacks=[Stop()],
              candidates=1)
    written = yaml.safe_load((run / "config.yml").read_text("utf-8"))
    assert finished_run(run, 64) is None  # mid-run: not taken for a finished trial

    ckpt = tmp_path / "tune_checkpoint"  # the layout the trial's TuneCheckpointReport writes
    (ckpt / "checkpoints").mkdir(parents=True)
    for f in (run / "checkpoints").glob("rl_model_*32_steps*"):
        shutil.copy(f, ckpt / "checkpoints" / f.name)
    shutil.copy(run / "config.yml", ckpt / "config.yml")
    resumed = train(algo, timesteps=96, out=tmp_path / "resumed", progress_bar=False,
                    resume=ckpt / "checkpoints" / "rl_model_32_steps.zip", eval_every=10_000)
    config = yaml.safe_load((resumed / "config.yml").read_text("utf-8"))
    assert config["resumed_at_timesteps"] == 32 and config["total_timesteps"] >= 96
    assert config["env_kwargs"] == written["env_kwargs"] and config["seed"] == 3


def test_bad_sweep_options_are_named():
    spec = sweep.SweepSpec(("ppo",), (0,), ("nominal",))
    for kwargs, expected in (({"cpus_per_trial": 0}, "cpus_per_trial (--cpus-per-trial)"),
                             ({"max_failures": -2}, "max_failures (--max-failures)"),
                             ({"name": "a/b"}, "name (--name)"),
                             ({"address": "auto", "num_cpus": 2}, "num_cpus (--num-cpus) 2"),
                             ({"fail_once": ["sac_nominal_seed0"]}, "fail_once"),
                             ({"out": "s3://bucket/x"}, "out (--out)")):
        with pytest.raises(ValueError, match=expected.replace("(", r"\(").replace(")", r"\)")):
            sweep.run_sweep(spec, **kwargs)


# --- slow: real sweeps on a local Ray instance ----------------------------------------------------
def _ray_or_skip() -> None:
    try:
        sweep.import_ray()
    except sweep.RayNotInstalled as exc:
        pytest.skip(f"Ray Tune not installed: {exc}")


def _trial_dirs(exp: Path) -> dict[str, Path]:
    return {p.name: p for p in sorted(exp.iterdir()) if p.is_dir() and "_seed" in p.name}


def _tune_done(trial_dir: Path) -> bool:
    """Whether Tune has the trial's final result (the last line of its result.json)."""
    path = trial_dir / "result.json"
    lines = path.read_text("utf-8").splitlines() if path.is_file() else []
    try:
        return bool(lines) and bool(json.loads(lines[-1]).get("done"))
    except json.JSONDecodeError:  # a line being written
        return False


def _env() -> dict[str, str]:
    return {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", "PYTHONUNBUFFERED": "1"}


@pytest.mark.slow
def test_small_sweep_with_a_retried_failure(tmp_path, capsys, monkeypatch):
    """2 seeds × 2 scenarios of PPO and SAC, 3000 steps each, on a local 2-CPU Ray instance; one
    SAC trial fails once after its first checkpoint and is retried from it (with its replay
    buffer); then a rerun of the finished sweep trains nothing."""
    _ray_or_skip()
    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")
    spec = sweep.SweepSpec(("ppo", "sac"), (0, 1), ("nominal", "randomised"), timesteps=3000,
                           checkpoint_every=1000)
    out = tmp_path / "sweep"
    start = time.perf_counter()
    status = sweep.sweep(spec, out=out, episodes=10, num_cpus=2, verbose=0,
                         fail_once=["sac_randomised_seed1"])
    first = time.perf_counter() - start
    printed = capsys.readouterr().out
    assert status == 0, printed
    exp = out / "sweep"
    trials = _trial_dirs(exp)
    assert sorted(trials) == sorted(sweep.trial_name(**t) for t in spec.trials())
    for path in trials.values():
        assert (path / "run" / "model.zip").is_file() and (path / "evaluation.json").is_file()
        checkpoints = sorted(path.glob("checkpoint_*"))
        assert 1 <= len(checkpoints) <= 2  # CheckpointConfig(num_to_keep=2)
        final = json.loads((checkpoints[-1] / sweep.STATE_FILE).read_text())
        assert final["done"] and final["timesteps"] >= 3000

    failures = [json.loads(line) for line in (exp / sweep.FAILURES_FILE).read_text().splitlines()]
    assert [(f["trial"], f["retried"]) for f in failures] == [("sac_randomised_seed1", True)]
    assert "injected failure" in failures[0]["error"]
    retried = yaml.safe_load((trials["sac_randomised_seed1"] / "run" / "config.yml").read_text())
    assert retried["resumed_at_timesteps"] == 1000  # from the checkpoint before the failure
    from stable_baselines3.common.save_util import load_from_pkl
    buffer = load_from_pkl(trials["sac_randomised_seed1"] / "run" / "checkpoints"
                           / "rl_model_replay_buffer_2000_steps.pkl")
    # SB3 stores a transition after the callbacks of its step, so a checkpoint at step N holds
    # N − 1: 999 restored + 999 since; without the restore it would be 999.
    assert buffer.pos == 2 * 999
    untouched = yaml.safe_load((trials["sac_randomised_seed0"] / "run" / "config.yml").read_text())
    assert untouched["resumed_from"] is None

    rows = json.loads((out / "sweep.json").read_text("utf-8"))
    assert [(r["controller"], r["scenario"], r["n_seeds"]) for r in rows] == [
        ("ppo", "nominal", 2), ("ppo", "randomised", 2), ("sac", "nominal", 2),
        ("sac", "randomised", 2)]
    assert all(r["episodes"] == 10 and np.isfinite(r["rms_depth_error_ci95"]) for r in rows)
    table = (out / "sweep.md").read_text("utf-8")
    assert "| randomised | sac |" in table and "10 × 2 seeds" in table
    assert "| nominal | ppo |" in printed

    # a trial's final checkpoint is a run folder: the same numbers as `python -m train evaluate`
    from train.evaluation import evaluate
    from train.policies import load_policy
    cached = json.loads((trials["ppo_nominal_seed0"] / "evaluation.json").read_text())["summary"]
    again = evaluate(load_policy(f"ppo={trials['ppo_nominal_seed0'] / 'run'}"), 10, 0, {})
    assert again.summary["rms_depth_error_mean"] == pytest.approx(cached["rms_depth_error_mean"])

    # rerun: resumes the finished experiment, trains nothing, reuses the evaluations
    mtimes = {n: (p / "run" / "model.zip").stat().st_mtime_ns for n, p in trials.items()}
    results = {n: (p / "result.json").read_text() for n, p in trials.items()}
    start = time.perf_counter()
    assert sweep.sweep(spec, out=out, episodes=10, num_cpus=2, verbose=0) == 0
    rerun = time.perf_counter() - start
    assert "resuming the experiment" in capsys.readouterr().out
    assert mtimes == {n: (p / "run" / "model.zip").stat().st_mtime_ns for n, p in trials.items()}
    assert results == {n: (p / "result.json").read_text() for n, p in trials.items()}
    print(f"\nsmall sweep: 8 trials {first:.1f} s, rerun of the finished sweep {rerun:.1f} s")

    with pytest.raises(ValueError, match=r"timesteps: 3000 there, 4000 now"):
        sweep.sweep(sweep.SweepSpec(spec.algos, spec.seeds, spec.scenarios, timesteps=4000,
                                    checkpoint_every=1000), out=out, num_cpus=2)


@pytest.mark.slow
def test_killed_sweep_resumes(tmp_path):
    """Start a sweep in its own process group, SIGKILL the group once a trial has finished and
    another is midway (its checkpoint older than Tune's 10 s experiment-state period), rerun the
    same command: the finished trials are not retrained, the killed ones continue from their
    checkpoint, and every result is there."""
    _ray_or_skip()
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "train", "sweep", "--algo", "ppo", "--seeds", "0-1",
           "--scenarios", "nominal,randomised", "--timesteps", "61440", "--checkpoint-every",
           "4096", "--num-cpus", "2", "--episodes", "10", "--out", str(out), "--quiet"]
    log = open(tmp_path / "first.log", "w")
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=_env(), stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    exp = out / "sweep"
    first_checkpoint: dict[str, float] = {}
    first_done: dict[str, float] = {}
    finished: dict[str, int] = {}
    try:
        while True:
            assert proc.poll() is None, ("the sweep ended before it could be killed midway: "
                                         + (tmp_path / "first.log").read_text()[-3000:])
            assert time.perf_counter() - start < 900, "no trial finished within 900 s"
            trials = _trial_dirs(exp) if exp.is_dir() else {}
            done = {n for n, p in trials.items() if _tune_done(p)}
            for n in done:
                first_done.setdefault(n, time.perf_counter())
            # finished: Tune has had the final result for over 12 s (its experiment state,
            # saved at least every 10 s, knows it); midway: unfinished, with a checkpoint as old
            finished = {n: (trials[n] / "run" / "model.zip").stat().st_mtime_ns for n in done
                        if time.perf_counter() - first_done[n] > 12.0}
            for n, p in trials.items():
                if n not in done and any(p.glob("checkpoint_*")):
                    first_checkpoint.setdefault(n, time.perf_counter())
            midway = [n for n, t in first_checkpoint.items()
                      if n not in done and time.perf_counter() - t > 12.0]
            if finished and midway:
                break
            time.sleep(0.5)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
        log.close()
    killed_at = time.perf_counter() - start
    midway = [n for n in midway if not _tune_done(exp / n)]  # none finished in the last instant
    assert midway
    results = {n: (exp / n / "result.json").read_text() for n in finished}
    deadline = time.time() + 60  # Ray's own processes end with their driver (fate sharing)
    while time.time() < deadline and subprocess.run(
            ["pgrep", "-s", str(proc.pid)], capture_output=True).returncode == 0:
        time.sleep(1)
    leftover = subprocess.run(["pgrep", "-s", str(proc.pid)], capture_output=True, text=True)
    assert leftover.returncode != 0, f"processes of the killed sweep left: {leftover.stdout}"

    start = time.perf_counter()
    rerun = subprocess.run(cmd, cwd=ROOT, env=_env(), capture_output=True, text=True,
                           timeout=1200)
    rerun_time = time.perf_counter() - start
    (tmp_path / "rerun.log").write_text(rerun.stdout + rerun.stderr)
    assert rerun.returncode == 0, rerun.stdout[-3000:] + rerun.stderr[-3000:]
    assert "resuming the experiment" in rerun.stdout
    trials = _trial_dirs(exp)
    assert len(trials) == 4 and all((p / "evaluation.json").is_file() for p in trials.values())
    for n, mtime in finished.items():  # finished before the kill: not retrained, not rerun
        assert (trials[n] / "run" / "model.zip").stat().st_mtime_ns == mtime, n
        assert (trials[n] / "result.json").read_text() == results[n], n
    for n in midway:  # killed midway: continued from the checkpoint, not from scratch
        config = yaml.safe_load((trials[n] / "run" / "config.yml").read_text())
        assert config["resumed_at_timesteps"] and config["resumed_at_timesteps"] >= 4096, n
        assert config["total_timesteps"] >= 61440
    assert "resumed from a checkpoint: " in rerun.stdout
    rows = json.loads((out / "sweep.json").read_text("utf-8"))
    assert sorted((r["scenario"], r["n_seeds"]) for r in rows) == [("nominal", 2),
                                                                   ("randomised", 2)]
    resumed = next(ln for ln in rerun.stdout.splitlines() if "resumed from a checkpoint" in ln)
    print(f"\nkill/resume: killed at {killed_at:.1f} s (finished {sorted(finished)}, midway "
          f"{sorted(midway)}), rerun {rerun_time:.1f} s; {resumed}")


def _rllib_or_skip() -> None:
    try:
        from ray.rllib.algorithms.ppo import PPOConfig  # noqa: F401
    except ImportError as exc:
        pytest.skip(f"RLlib is not importable here ({exc}); pip install -e '.[rllib]' (ray[rllib] "
                    f"pins gymnasium, 2.61.0: ==1.2.2)")


@pytest.mark.slow
def test_rllib_example_smoke():
    """examples/rllib_ppo.py: two RLlib PPO iterations on the registered env, then the benchmark
    metrics of the trained module."""
    _rllib_or_skip()
    start = time.perf_counter()
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "rllib_ppo.py"),
                          "--iterations", "2", "--batch", "500", "--eval-episodes", "3"],
                         cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert "iteration 2: env steps 1000" in out.stdout
    assert "benchmark metrics over 3 episodes" in out.stdout
    print(f"\nRLlib smoke: {time.perf_counter() - start:.1f} s")
