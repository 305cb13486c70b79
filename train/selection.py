"""Several candidates per training seed, the best kept: ``candidates: K`` in a hyperparameter file.

``python -m train ppo --seed S`` with ``candidates: K`` trains K ordinary runs of the same
configuration, with run seeds K·S … K·S + K − 1 (`candidate_seeds`), all at once in one process
each (each on one thread: with more candidates than CPUs they share them, which keeps every CPU
busy to the end), each into ``RUN/candidates/c{j}/``. Each candidate is then flown on the
selection episodes (`SELECTION_EPISODES` from seed `SELECTION_SEED`: disjoint from the
benchmark's, the validation's and the tuners' seeds below 10 000, the EvalCallback's 900 000 +
seed and the training envs' from 1 000 000) and the run keeps the one `choose` picks. Of the
candidates that beat the tuned PID there on every scenario (the paired 95 % upper bound of the
difference of RMS depth error below zero; of all of them if none does), that is the one with
the fewest near misses (episodes whose |α| passes `NEAR_MISS` α_S, the α-limit endings among
them), and among equals the lowest RMS depth error on the nominal vehicle. Near misses, not
endings: on 1000 randomised episodes they are several times as many, so they tell apart the
runs that will end more often where the endings alone are one or two either way. ``RUN/`` then
holds the kept candidate's ``model.zip`` and ``vecnormalize.pkl``, and its ``config.yml``
records every candidate's selection metrics (``candidates``) and which was kept (``chosen``).

Selection is part of the recipe: a run costs K trainings, the choice sees none of the episodes
an agent is judged on, and the same seed gives the same choice.
"""

from __future__ import annotations

import multiprocessing
import os
import shutil
import signal
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from supercav_env import ENV_ID

SELECTION_SEED = 800_000
"""Reset seed of the first selection episode (every scenario starts here)."""
SELECTION_EPISODES = {"nominal": 100, "randomised": 1000}
"""Selection episodes per benchmark scenario (`train.benchmark.SCENARIOS`)."""
NEAR_MISS = 0.95
"""-: an episode whose |α| passes this fraction of α_S (or that ends at the α-limit) is a near miss."""
REFERENCE = "pid"
"""The controller a candidate must beat on the selection episodes (`choose`)."""
RULE = ("among the candidates that beat the tuned PID on every scenario's selection episodes "
        "(paired 95 % upper bound of the RMS difference below zero; all, if none does): fewest "
        "near misses (|alpha| above 0.95 alpha_S, endings included), then lowest nominal RMS "
        "depth error")


def candidate_seeds(seed: int, candidates: int) -> list[int]:
    """Run seeds of the candidates of training seed ``seed``: K·seed … K·seed + K − 1."""
    return [candidates * seed + j for j in range(candidates)]


def selection_episodes(policy: str) -> dict[str, dict[str, np.ndarray]]:
    """Per-episode metrics (`train.evaluation.evaluate`'s) of ``policy`` (a `train.load_policy`
    spec) on each scenario's selection episodes."""
    from .benchmark import scenario_kwargs
    from .evaluation import evaluate

    return {scenario: evaluate(policy, episodes, SELECTION_SEED, scenario_kwargs(scenario)).metrics
            for scenario, episodes in SELECTION_EPISODES.items()}


def selection_rms(policy: str) -> dict[str, np.ndarray]:
    """Per-episode RMS depth error (m) of ``policy`` on each scenario's selection episodes."""
    return {scenario: metrics["rms_depth_error"]
            for scenario, metrics in selection_episodes(policy).items()}


def selection_metrics(algo: str, run_dir: str | Path
                      ) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """A run's mean RMS depth error (m), α-limit endings and near misses (`NEAR_MISS`) on each
    scenario's selection episodes (``{"nominal_rms": ..., "nominal_alpha_endings": ...,
    "nominal_near_misses": ..., "randomised_rms": ...}``), and its per-episode RMS depth error
    there (as `selection_rms`, for `with_margins`)."""
    out: dict[str, float] = {}
    rms: dict[str, np.ndarray] = {}
    for scenario, metrics in selection_episodes(f"{algo}={run_dir}").items():
        rms[scenario] = metrics["rms_depth_error"]
        out[f"{scenario}_rms"] = float(rms[scenario].mean())
        out[f"{scenario}_alpha_endings"] = int(metrics["alpha_limit_rate"].sum())
        out[f"{scenario}_near_misses"] = int(np.sum(
            (metrics["worst_alpha_ratio"] > NEAR_MISS) | (metrics["alpha_limit_rate"] > 0)))
    return out, rms


def with_margins(score: dict[str, Any], rms: dict[str, np.ndarray],
                 reference: dict[str, np.ndarray]) -> dict[str, Any]:
    """``score`` with ``{scenario}_pid_margin`` added per scenario: mean + 95 % half-width of the
    per-episode RMS difference run − `REFERENCE` (m; ``reference`` is `selection_rms` of it)."""
    from .benchmark import paired_difference

    out = dict(score)
    for scenario in SELECTION_EPISODES:
        mean, half = paired_difference(rms[scenario], reference[scenario])
        out[f"{scenario}_{REFERENCE}_margin"] = mean + half
    return out


def choose(metrics: list[dict[str, float]]) -> int:
    """Index of the candidate `RULE` keeps (the first among exact ties)."""
    def beats(j: int) -> bool:
        return all(metrics[j][f"{s}_{REFERENCE}_margin"] < 0 for s in SELECTION_EPISODES)

    def key(j: int) -> tuple[int, float]:
        m = metrics[j]
        near = sum(int(m[f"{s}_near_misses"]) for s in SELECTION_EPISODES)
        return near, float(m["nominal_rms"])
    eligible = [j for j in range(len(metrics)) if beats(j)] or list(range(len(metrics)))
    return min(eligible, key=key)


def _exit_with_parent(run_pid: int) -> None:
    """Worker initializer: on Linux, the candidate's process is sent SIGTERM when the run that
    started it (process ``run_pid``) ends, however it ends. A plain ``kill`` of the run reaches
    the run alone; its candidates would otherwise train on for minutes, unseen, beside whatever
    runs next (a rerun into the same folders among them)."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    pr_set_pdeathsig = 1  # <linux/prctl.h>
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(pr_set_pdeathsig, ctypes.c_ulong(signal.SIGTERM), 0, 0, 0) != 0:
        warnings.warn(f"prctl(PR_SET_PDEATHSIG) failed ({os.strerror(ctypes.get_errno())}): "
                      f"this candidate outlives its run if the run is killed", stacklevel=1)
    if os.getppid() != run_pid:  # the run ended before the call
        os._exit(1)


def _train_and_score(algo: str, seed: int, run_dir: Path, train_kwargs: dict[str, Any]
                     ) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One candidate: trained (unless its folder holds a finished run), then scored
    (`selection_metrics`)."""
    from .training import finished_run, train

    config = finished_run(run_dir)
    if config is None:
        train(algo, seed=seed, out=run_dir, **train_kwargs)
        config = finished_run(run_dir)
    metrics, rms = selection_metrics(algo, run_dir)
    return {"seed": seed, "wall_clock_s": config["wall_clock_s"], **metrics}, rms


def train_candidates(algo: str, seed: int, hyperparams: dict[str, Any], run_dir: Path,
                     train_kwargs: dict[str, Any], callbacks: list[Any] | None = None) -> Path:
    """Train and choose (see the module docstring); returns ``run_dir``.

    ``hyperparams``: the run's rl-zoo3 hyperparameters (``candidates`` among them, env kwargs
    merged); ``train_kwargs``: the other `train.training.train` arguments of every candidate.
    With ``callbacks`` (SB3 callbacks cannot cross processes) the candidates train one after the
    other in this process, each with them. A candidate whose folder already holds a finished run
    is not trained again, so an interrupted run continues where it stopped.
    """
    k = int(hyperparams["candidates"])
    start = time.perf_counter()
    folders = [run_dir / "candidates" / f"c{j}" for j in range(k)]
    single = {key: value for key, value in hyperparams.items() if key != "candidates"}
    jobs = []
    for folder, s in zip(folders, candidate_seeds(seed, k)):
        folder.mkdir(parents=True, exist_ok=True)
        conf = folder / "hyperparams.yml"
        conf.write_text(yaml.safe_dump({ENV_ID: single}, sort_keys=False), "utf-8")
        jobs.append((algo, s, folder, {**train_kwargs, "hyperparams_file": conf}))
    if callbacks:
        results = [_train_and_score(a, s, f, {**kw, "callbacks": callbacks})
                   for a, s, f, kw in jobs]
        reference = selection_rms(REFERENCE)
    else:
        with ProcessPoolExecutor(k, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_exit_with_parent,
                                 initargs=(os.getpid(),)) as pool:
            futures = [pool.submit(_train_and_score, *job) for job in jobs]
            reference = selection_rms(REFERENCE)  # once, here, while the candidates train
            results = [future.result() for future in futures]
    scores = [with_margins(score, rms, reference) for score, rms in results]
    chosen = choose(scores)
    for name in ("model.zip", "vecnormalize.pkl", "versions.json"):
        if (folders[chosen] / name).is_file():
            shutil.copyfile(folders[chosen] / name, run_dir / name)
    config = yaml.safe_load((folders[chosen] / "config.yml").read_text("utf-8"))
    from .training import command_line
    config.update(
        seed=seed, hyperparams=hyperparams,
        seeds={"candidates": candidate_seeds(seed, k), "kept": config["seeds"]},
        command=command_line(),
        candidates=[{"folder": str(f.relative_to(run_dir)), **score}
                    for f, score in zip(folders, scores)],
        chosen=chosen,
        selection={"first_seed": SELECTION_SEED, "episodes": dict(SELECTION_EPISODES),
                   "rule": RULE},
        wall_clock_s=round(time.perf_counter() - start, 1))
    (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False), "utf-8")
    return run_dir
