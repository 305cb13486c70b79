"""Seed sweeps on Ray Tune: ``python -m train sweep --algo ppo,sac --seeds 0-9 --scenarios
nominal,randomised`` (needs ``pip install 'supercav-env[ray]'``; see the README's "Sweeps on Ray").

Every (algorithm, seed, scenario) is one Ray Tune trial, and it calls the same function
``python -m train ppo|sac`` calls (`train.training.train`): same hyperparameters (the algorithm's
YAML), same seeds, same run folder. A trial is one run (``candidates=1``): where the YAML trains
several candidates per seed (`train.selection`), a sweep over run seeds measures the runs the
recipe chooses among, each with its Tune checkpoints. The trial's environment is its scenario's
(`train.benchmark.SCENARIOS`) over the YAML's ``env_kwargs``. ``domain_randomization`` is set
explicitly from the scenario, so PPO's YAML default (randomised) does not carry over into
"nominal"; in "randomised" a YAML's own box (sac.yml's longer delay) does.

Layout of ``--out DIR`` (default ``runs/sweep``), with ``--name NAME`` (default ``sweep``):

=====================================  ===========================================================
``DIR/NAME/``                          the Ray Tune experiment (``Tuner.restore`` reads it):
                                       ``experiment_state-*.json``, ``tuner.pkl``, ``sweep.json``
                                       (the sweep's arguments), ``failures.jsonl`` (one line per
                                       failed trial attempt)
``DIR/NAME/{algo}_{scenario}_seed{s}/``  one trial: Tune's ``result.json``, ``progress.csv``,
                                       ``checkpoint_00000k/`` (the latest two), and
``.../run/``                           the trial's run folder of `train.training.train` (model.zip,
                                       vecnormalize.pkl, config.yml, checkpoints/, eval/, tb/):
                                       ``python -m train evaluate --policy ppo=.../run`` works on it
``.../evaluation.json``                the trial's final model on its scenario (cached)
``DIR/NAME.md``, ``.csv``, ``.json``   the aggregate: per (algorithm, scenario) the mean over seeds
                                       and the 95 % Student-t interval over seeds of each metric
``DIR/NAME_trials.csv``                every trial's evaluation summary, one row each
=====================================  ===========================================================

Checkpoints: each of the CheckpointCallback's saves (``--checkpoint-every`` timesteps) is
reported to Tune as a checkpoint (the SB3 model, VecNormalize statistics, SAC's replay buffer,
and the run's config). A trial that fails is retried from its latest checkpoint up to
``--max-failures`` times (Tune's FailureConfig). A rerun of the same command on the same DIR
resumes the experiment (``Tuner.restore``): finished trials are not rerun, and unfinished or
errored ones continue from their latest checkpoint through ``train(resume=...)``. The aggregate
evaluation runs on the driver, after the trials.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from .config import ALGOS

RAY_REQUIREMENT = "ray[tune]>=2.40,<3"
INSTALL_HINT = "pip install 'supercav-env[ray]'  (in a checkout: pip install -e '.[ray]')"
DEFAULT_OUT = "runs/sweep"
DEFAULT_NAME = "sweep"
DEFAULT_MAX_FAILURES = 2
RUN_FOLDER = "run"
"""Name of a trial's run folder (of `train.training.train`) inside the trial's directory."""
SPEC_FILE = "sweep.json"
FAILURES_FILE = "failures.jsonl"
EVALUATION_FILE = "evaluation.json"
STATE_FILE = "sweep_state.json"
"""Inside every Tune checkpoint: ``{"timesteps": N, "done": bool}``."""
INJECTED_FAILURE_MARKER = "injected_failure"


class RayNotInstalled(ImportError):
    """Ray Tune is missing (or too old) for ``python -m train sweep``."""


# --- arguments -----------------------------------------------------------------------------------
SEEDS_HELP = "integers >= 0 as a list and/or ranges, e.g. 0-9, 0,2,5 or 0-3,7"


def parse_seeds(text: str, name: str = "--seeds") -> list[int]:
    """``"0-9"``, ``"0,2,5"``, ``"0-3,7"`` → the seeds in the order given (ranges inclusive).

    >>> parse_seeds("0-3,7")
    [0, 1, 2, 3, 7]
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{name} {text!r}: empty; allowed: {SEEDS_HELP}")
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        match = re.fullmatch(r"(\d+)(?:\s*-\s*(\d+))?", part)
        if not match:
            raise ValueError(f"{name} {text!r}: {part!r} is not a seed or a range a-b; "
                             f"allowed: {SEEDS_HELP}")
        start = int(match[1])
        end = int(match[2]) if match[2] is not None else start
        if end < start:
            raise ValueError(f"{name} {text!r}: range {part!r} is empty (its end is below its "
                             f"start); allowed: {SEEDS_HELP}")
        for seed in range(start, end + 1):
            if seed in seeds:
                raise ValueError(f"{name} {text!r}: seed {seed} is given twice; allowed: "
                                 f"{SEEDS_HELP}, each seed once")
            seeds.append(seed)
    return seeds


def _parse_names(text: str, allowed: Sequence[str], name: str) -> list[str]:
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{name} {text!r}: empty; allowed: a comma-separated list of "
                         f"{list(allowed)}")
    out: list[str] = []
    for part in text.split(","):
        item = part.strip().lower()
        if item not in allowed:
            raise ValueError(f"{name} {text!r}: {part.strip()!r} is not one of {list(allowed)}")
        if item in out:
            raise ValueError(f"{name} {text!r}: {item!r} is given twice; allowed: a "
                             f"comma-separated list of {list(allowed)}, each once")
        out.append(item)
    return out


def parse_algos(text: str, name: str = "--algo") -> list[str]:
    """``"ppo,sac"`` → ``["ppo", "sac"]``, each one of `train.config.ALGOS`."""
    return _parse_names(text, ALGOS, name)


def parse_scenarios(text: str, name: str = "--scenarios") -> list[str]:
    """``"nominal,randomised"`` → the names, each one of `train.benchmark.SCENARIOS`."""
    from .benchmark import SCENARIOS
    return _parse_names(text, list(SCENARIOS), name)


def _positive_int(value: Any, name: str, allow_none: bool = False) -> None:
    if value is None and allow_none:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} must be an int >= 1, got {value!r}")


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep trains: the grid (algos × seeds × scenarios) and the training settings shared
    by every trial (``timesteps=None``: each algorithm's YAML ``n_timesteps``)."""

    algos: tuple[str, ...]
    seeds: tuple[int, ...]
    scenarios: tuple[str, ...]
    timesteps: int | None = None
    n_envs: int | None = None
    vec: str = "native"
    eval_every: int | None = None
    checkpoint_every: int | None = None

    def __post_init__(self) -> None:
        from .benchmark import SCENARIOS
        from .training import VEC_KINDS
        for field, allowed in (("algos", ALGOS), ("scenarios", list(SCENARIOS))):
            values = getattr(self, field)
            if not values or any(v not in allowed for v in values) or len(set(values)) < len(values):
                raise ValueError(f"{field} must be distinct names out of {list(allowed)}, got "
                                 f"{list(values)!r}")
        if not self.seeds or len(set(self.seeds)) < len(self.seeds) or any(
                isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in self.seeds):
            raise ValueError(f"seeds must be distinct ints >= 0, got {list(self.seeds)!r}")
        _positive_int(self.timesteps, "timesteps (--timesteps)", allow_none=True)
        _positive_int(self.n_envs, "n_envs (--n-envs)", allow_none=True)
        _positive_int(self.eval_every, "eval_every (--eval-every)", allow_none=True)
        _positive_int(self.checkpoint_every, "checkpoint_every (--checkpoint-every)",
                      allow_none=True)
        if self.vec not in VEC_KINDS:
            raise ValueError(f"vec (--vec) must be one of {VEC_KINDS}, got {self.vec!r}")

    def trials(self) -> list[dict[str, Any]]:
        """One dict (algo, scenario, seed) per trial, algorithm-major."""
        return [{"algo": a, "scenario": sc, "seed": s}
                for a in self.algos for sc in self.scenarios for s in self.seeds]

    def to_json(self) -> dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SweepSpec:
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in data.items()})


def trial_name(algo: str, scenario: str, seed: int) -> str:
    """A trial's name and directory: ``ppo_nominal_seed0``."""
    return f"{algo}_{scenario}_seed{seed}"


def _trial_name_of(trial: Any) -> str:  # TuneConfig(trial_name_creator/trial_dirname_creator)
    config = trial.config
    return trial_name(config["algo"], config["scenario"], config["seed"])


def training_env_kwargs(scenario: str, algo: str | None = None) -> dict[str, Any]:
    """The plain env kwargs a trial of ``scenario`` trains on (given to ``train(env_kwargs=)``,
    over the YAML's): the scenario's, with ``domain_randomization`` explicit. Where the scenario
    randomises and ``algo``'s YAML trains on a box of its own (a ``domain_randomization``
    mapping, e.g. sac.yml's longer observation delay), the trial trains on that box, as the
    recipe does."""
    from .benchmark import scenario_kwargs
    from .config import load_hyperparams, plain_env_kwargs
    kwargs = {"domain_randomization": False, **plain_env_kwargs(scenario_kwargs(scenario))}
    if kwargs["domain_randomization"] is True and algo is not None:
        own = (load_hyperparams(algo).get("env_kwargs") or {}).get("domain_randomization")
        if isinstance(own, dict):
            kwargs["domain_randomization"] = dict(own)
    return kwargs


def total_timesteps(algo: str, timesteps: int | None) -> int:
    """``timesteps``, or the algorithm's YAML ``n_timesteps``."""
    from .config import load_hyperparams, parse_hyperparams
    if timesteps is not None:
        return int(timesteps)
    return parse_hyperparams(load_hyperparams(algo)).n_timesteps


# --- the trial (runs in a Ray worker) --------------------------------------------------------------
def _link_or_copy(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _report_callback(run_dir: Path, save_freq_timesteps: int, timesteps: int,
                     on_report: Callable[[], None]) -> Any:
    """An SB3 callback that reports every new CheckpointCallback save (below ``timesteps``) to
    Tune, with the run folder's config.yml (written by `train.training.train` before it trains),
    which ``train(resume=)`` reads."""
    from ray import tune
    from stable_baselines3.common.callbacks import BaseCallback

    from .checkpoints import checkpoint_files

    class TuneCheckpointReport(BaseCallback):
        def _init_callback(self) -> None:
            self.save_freq = max(save_freq_timesteps // self.training_env.num_envs, 1)

        def _on_step(self) -> bool:
            # CheckpointCallback (called before this one) saves at the same n_calls.
            steps = int(self.num_timesteps)
            if self.n_calls % self.save_freq != 0 or steps >= timesteps:
                return True
            files = checkpoint_files(run_dir / "checkpoints", steps)
            if not files[0].is_file():
                return True
            with tempfile.TemporaryDirectory(prefix="supercav_ckpt_") as tmp:
                tmp = Path(tmp)
                for saved in files:
                    if saved.is_file():
                        _link_or_copy(saved, tmp / "checkpoints" / saved.name)
                _link_or_copy(run_dir / "config.yml", tmp / "config.yml")
                (tmp / STATE_FILE).write_text(json.dumps({"timesteps": steps, "done": False}))
                tune.report({"timesteps": steps, "done": False},
                            checkpoint=tune.Checkpoint.from_directory(str(tmp)))
            on_report()
            return True

    return TuneCheckpointReport()


def run_trial(config: dict[str, Any]) -> None:
    """The Tune trainable: train one (algo, seed, scenario) with `train.training.train`, from the
    trial's latest Tune checkpoint if there is one, and report the final model as a checkpoint
    (a run folder: model.zip, vecnormalize.pkl, config.yml, versions.json)."""
    from ray import tune

    from .checkpoints import PREFIX
    from .training import CHECKPOINT_EVERY, EVAL_EVERY, finished_run, train

    algo, scenario, seed = config["algo"], config["scenario"], int(config["seed"])
    trial_dir = Path(config["experiment_dir"]) / trial_name(algo, scenario, seed)
    run_dir = trial_dir / RUN_FOLDER
    timesteps = total_timesteps(algo, config["timesteps"])
    env_kwargs = training_env_kwargs(scenario, algo)
    checkpoint_every = config["checkpoint_every"] or CHECKPOINT_EVERY
    start = time.perf_counter()

    def inject_failure() -> None:  # tests only: fail once, after the first reported checkpoint
        marker = trial_dir / INJECTED_FAILURE_MARKER
        if trial_name(algo, scenario, seed) in config.get("fail_once", ()) \
                and not marker.exists():
            marker.write_text("injected")
            raise RuntimeError(f"injected failure of trial {trial_name(algo, scenario, seed)} "
                               f"(fail_once, for tests)")

    finished = finished_run(run_dir, timesteps)
    if finished is None:
        checkpoint = tune.get_checkpoint()
        callback = _report_callback(run_dir, checkpoint_every, timesteps, inject_failure)
        kwargs = dict(timesteps=timesteps, seed=seed, n_envs=config["n_envs"],
                      env_kwargs=env_kwargs, out=run_dir, vec=config["vec"], progress_bar=False,
                      eval_every=config["eval_every"] or EVAL_EVERY,
                      checkpoint_every=checkpoint_every, callbacks=[callback], candidates=1)
        if checkpoint is None:
            train(algo, **kwargs)
        else:
            with checkpoint.as_directory() as ckpt:
                zips = sorted(Path(ckpt, "checkpoints").glob(f"{PREFIX}_*_steps.zip"))
                if not zips:
                    raise FileNotFoundError(f"Tune checkpoint {ckpt} of trial "
                                            f"{trial_name(algo, scenario, seed)} holds no model")
                train(algo, resume=zips[-1], **kwargs)
        finished = finished_run(run_dir, timesteps)
        if finished is None:
            raise RuntimeError(f"train() returned but {run_dir} holds no finished run")
    with tempfile.TemporaryDirectory(prefix="supercav_final_") as tmp:
        for name in ("model.zip", "vecnormalize.pkl", "config.yml", "versions.json"):
            if (run_dir / name).is_file():
                _link_or_copy(run_dir / name, Path(tmp) / name)
        done = int(finished["total_timesteps"])
        Path(tmp, STATE_FILE).write_text(json.dumps({"timesteps": done, "done": True}))
        tune.report({"timesteps": done, "done": True,
                     "train_wall_clock_s": finished.get("wall_clock_s"),
                     "resumed_at_timesteps": finished.get("resumed_at_timesteps"),
                     "trial_wall_clock_s": round(time.perf_counter() - start, 1)},
                    checkpoint=tune.Checkpoint.from_directory(tmp))


# --- the driver ----------------------------------------------------------------------------------
def import_ray() -> tuple[Any, Any]:
    """``(ray, ray.tune)``, or `RayNotInstalled` with the install command."""
    try:
        import ray
        from ray import tune
    except ImportError as exc:
        raise RayNotInstalled(f"python -m train sweep needs Ray Tune ({RAY_REQUIREMENT}), which "
                              f"is not installed ({exc}); install it with: {INSTALL_HINT}") from exc
    major, minor = (int(x) for x in re.findall(r"\d+", ray.__version__)[:2])
    if not (2, 40) <= (major, minor) < (3, 0):
        raise RayNotInstalled(f"python -m train sweep needs {RAY_REQUIREMENT}, found ray "
                              f"{ray.__version__}; install it with: {INSTALL_HINT}")
    return ray, tune


def _failure_logger(tune: Any, path: Path) -> Any:
    """A Tune callback that prints every failed trial attempt and appends it to ``path``."""

    class FailureLog(tune.Callback):
        def _log(self, trial: Any, retried: bool) -> None:
            error = getattr(trial, "error_file", None)
            message = ""
            if error and Path(error).is_file():
                lines = [ln for ln in Path(error).read_text("utf-8", "replace").splitlines()
                         if ln.strip()]
                message = lines[-1] if lines else ""
            record = {"trial": _trial_name_of(trial), "failures": int(trial.num_failures),
                      "retried": retried, "error": message, "time": time.time()}
            with open(path, "a", encoding="utf-8") as f:
                f.write(json.dumps(record) + "\n")
            print(f"sweep: trial {record['trial']} failed (failure {record['failures']}): "
                  f"{message}; " + ("retrying from its latest checkpoint" if retried
                                    else "no retries left"), flush=True)

        def on_trial_recover(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
            self._log(trial, retried=True)

        def on_trial_error(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
            self._log(trial, retried=False)

    return FailureLog()


@dataclass
class TrialRecord:
    """A trial as the driver sees it after ``Tuner.fit``."""

    algo: str
    scenario: str
    seed: int
    path: Path  # the trial's directory
    done: bool
    checkpoint: Path | None  # the final checkpoint (a run folder), when done
    error: str | None
    metrics: dict[str, Any]

    @property
    def name(self) -> str:
        return trial_name(self.algo, self.scenario, self.seed)


def run_sweep(
    spec: SweepSpec,
    out: str | Path = DEFAULT_OUT,
    name: str = DEFAULT_NAME,
    address: str | None = None,
    num_cpus: int | None = None,
    cpus_per_trial: float = 1.0,
    max_failures: int = DEFAULT_MAX_FAILURES,
    max_concurrent: int | None = None,
    verbose: int = 1,
    fail_once: Iterable[str] = (),
) -> list[TrialRecord]:
    """Run (or resume) the sweep's trials on Ray Tune; returns one `TrialRecord` per trial.

    Args:
        spec: the grid and training settings.
        out: the sweep folder (Tune's ``storage_path``); must be visible to every node.
        name: the experiment's name (its folder in ``out``).
        address: an existing Ray cluster (``"auto"``, ``"ray://host:10001"``, ``"host:6379"``);
            None starts a local Ray instance (``num_cpus`` CPUs, default all).
        cpus_per_trial: CPUs each trial requests (trials in parallel = CPUs / this).
        max_failures: retries of a failed trial, from its latest checkpoint.
        max_concurrent: at most this many trials at once (default: as many as fit).
        verbose: Tune's verbosity (0 silent, 1 default, 2 verbose).
        fail_once: trial names (`trial_name`) that raise once after their first checkpoint, to
            test the retries.
    """
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise ValueError(f"name (--name) must be a folder name of letters, digits, '_', '.', "
                         f"'-', got {name!r}")
    if not isinstance(cpus_per_trial, (int, float)) or isinstance(cpus_per_trial, bool) \
            or not cpus_per_trial > 0:
        raise ValueError(f"cpus_per_trial (--cpus-per-trial) must be a number > 0, got "
                         f"{cpus_per_trial!r}")
    if isinstance(max_failures, bool) or not isinstance(max_failures, int) or max_failures < -1:
        raise ValueError(f"max_failures (--max-failures) must be an int >= 0 (or -1: retry "
                         f"forever), got {max_failures!r}")
    _positive_int(max_concurrent, "max_concurrent (--max-concurrent)", allow_none=True)
    _positive_int(num_cpus, "num_cpus (--num-cpus)", allow_none=True)
    if address is not None and num_cpus is not None:
        raise ValueError(f"num_cpus (--num-cpus) {num_cpus} is for the local Ray instance; with "
                         f"address (--address) {address!r} the cluster's CPUs are used")
    fail_once = set(fail_once)
    names = {trial_name(**t) for t in spec.trials()}
    if fail_once - names:
        raise ValueError(f"fail_once {sorted(fail_once - names)} are not trials of this sweep; "
                         f"allowed: {sorted(names)}")
    if str(out).startswith(("s3://", "gs://", "hdfs://")) or "://" in str(out):
        raise ValueError(f"out (--out) {str(out)!r}: give a folder path (on storage every node "
                         f"sees, e.g. NFS); the trials write their run folders there")
    ray, tune = import_ray()

    out = Path(out).expanduser().resolve()
    exp_dir = out / name
    spec_path = exp_dir / SPEC_FILE
    restoring = tune.Tuner.can_restore(str(exp_dir))
    if restoring and spec_path.is_file():
        stored = SweepSpec.from_json(json.loads(spec_path.read_text("utf-8")))
        if stored != spec:
            diff = {k: (v, spec.to_json()[k]) for k, v in stored.to_json().items()
                    if spec.to_json()[k] != v}
            raise ValueError(
                f"out (--out) {str(out)!r} already holds sweep {name!r} with other arguments "
                + "; ".join(f"{k}: {old!r} there, {new!r} now" for k, (old, new) in diff.items())
                + "; rerun with that sweep's arguments to resume it, or give another --out or "
                  "--name")
    elif not restoring and exp_dir.exists() and any(exp_dir.iterdir()):
        raise ValueError(f"out (--out) {str(out)!r}: {exp_dir} exists but is not a Ray Tune "
                         f"experiment that can be resumed; give another --out or --name")

    started_ray = False
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=num_cpus, include_dashboard=False)
        else:
            ray.init(address=address)
        started_ray = True
    try:
        trainable = tune.with_resources(run_trial, {"cpu": float(cpus_per_trial)})
        if restoring:
            print(f"sweep: resuming the experiment in {exp_dir} (finished trials are kept, "
                  f"unfinished and errored ones continue from their latest checkpoint)",
                  flush=True)
            tuner = tune.Tuner.restore(str(exp_dir), trainable, resume_unfinished=True,
                                       resume_errored=True)
        else:
            exp_dir.mkdir(parents=True, exist_ok=True)
            spec_path.write_text(json.dumps(spec.to_json(), indent=1) + "\n", "utf-8")
            base = {"experiment_dir": str(exp_dir), "timesteps": spec.timesteps,
                    "n_envs": spec.n_envs, "vec": spec.vec, "eval_every": spec.eval_every,
                    "checkpoint_every": spec.checkpoint_every}
            base["fail_once"] = sorted(fail_once)
            tuner = tune.Tuner(
                trainable,
                param_space={**base, "algo": tune.grid_search(list(spec.algos)),
                             "scenario": tune.grid_search(list(spec.scenarios)),
                             "seed": tune.grid_search(list(spec.seeds))},
                tune_config=tune.TuneConfig(trial_name_creator=_trial_name_of,
                                            trial_dirname_creator=_trial_name_of,
                                            max_concurrent_trials=max_concurrent),
                run_config=tune.RunConfig(
                    name=name, storage_path=str(out), verbose=verbose,
                    failure_config=tune.FailureConfig(max_failures=max_failures),
                    checkpoint_config=tune.CheckpointConfig(num_to_keep=2),
                    callbacks=[_failure_logger(tune, exp_dir / FAILURES_FILE)]))
        grid_results = tuner.fit()
    finally:
        if started_ray:
            ray.shutdown()

    records = []
    for result in grid_results:
        trial = result.config
        metrics = dict(result.metrics or {})
        done = bool(metrics.get("done")) and result.checkpoint is not None
        error = None
        if result.error is not None:
            lines = [ln for ln in str(result.error).splitlines() if ln.strip()]
            error = lines[-1] if lines else type(result.error).__name__
        records.append(TrialRecord(
            trial["algo"], trial["scenario"], int(trial["seed"]), Path(result.path), done,
            Path(result.checkpoint.path) if done else None, error, metrics))
    order = {trial_name(**t): i for i, t in enumerate(spec.trials())}
    return sorted(records, key=lambda r: order.get(r.name, len(order)))


# --- evaluation and aggregation (driver) ------------------------------------------------------------
def evaluate_trial(record: TrialRecord, episodes: int, seed: int) -> dict[str, Any]:
    """The evaluation summary of a finished trial's final model on its scenario (benchmark
    seeds ``seed .. seed + episodes − 1``), cached in the trial's ``evaluation.json``."""
    import gymnasium as gym

    from .benchmark import scenario_kwargs
    from .evaluation import ENV_ID, evaluate
    from .policies import load_policy

    if record.checkpoint is None:
        raise ValueError(f"trial {record.name} has no final model")
    cache = record.path / EVALUATION_FILE
    key = {"episodes": int(episodes), "seed": int(seed), "scenario": record.scenario,
           "checkpoint": record.checkpoint.name}
    if cache.is_file():
        cached = json.loads(cache.read_text("utf-8"))
        if cached.get("key") == key:
            return cached["summary"]
    kwargs = scenario_kwargs(record.scenario)
    policy = load_policy(f"{record.algo}={record.checkpoint}", env=gym.make(ENV_ID, **kwargs))
    summary = evaluate(policy, episodes, seed, kwargs).summary
    cache.write_text(json.dumps({"key": key, "summary": summary}, indent=1) + "\n", "utf-8")
    return summary


def seed_interval(values: Sequence[float], confidence: float = 0.95
                  ) -> tuple[float, float, float, float]:
    """(mean, half-width, low, high) of the Student-t ``confidence`` interval of the mean of
    ``values`` (one per seed; n − 1 degrees of freedom, sample standard deviation). One value:
    half-width NaN; identical values: half-width 0.

    >>> seed_interval([1.0, 2.0, 3.0])[:2]  # t(0.975, 2) = 4.303, s/√n = 1/√3
    (2.0, 2.484...)
    """
    import numpy as np
    from scipy import stats

    x = np.asarray(values, dtype=float)
    if x.size == 0:
        raise ValueError("seed_interval needs at least one value")
    mean = float(np.mean(x))
    if x.size == 1:
        return mean, math.nan, math.nan, math.nan
    sem = float(np.std(x, ddof=1)) / math.sqrt(x.size)
    if sem == 0.0:
        return mean, 0.0, mean, mean
    low, high = stats.t.interval(confidence, x.size - 1, loc=mean, scale=sem)
    return mean, float(high - mean), float(low), float(high)


def aggregate(trials: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per (algorithm, scenario), over seeds, of each metric's per-seed mean: ``{m}_mean``,
    ``{m}_ci95`` (half-width of the 95 % t-interval), ``{m}_low``, ``{m}_high``, ``{m}_std``
    (sample, over seeds), and ``{m}_max`` (the largest episode value of any seed); plus
    ``scenario``, ``controller`` (the algorithm), ``seeds``, ``n_seeds``, ``episodes`` (per
    seed) and ``per_seed`` (``{m: [per-seed mean, ...]}``, in seed order).

    Args:
        trials: one mapping per trial: ``algo``, ``scenario``, ``seed``, ``summary`` (an
            `train.evaluation.Evaluation` summary).
    """
    import numpy as np

    from .evaluation import METRIC_NAMES

    groups: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for t in trials:
        groups.setdefault((t["algo"], t["scenario"]), []).append(t)
    rows = []
    for (algo, scenario), members in groups.items():
        members = sorted(members, key=lambda t: t["seed"])
        seeds = [int(t["seed"]) for t in members]
        if len(set(seeds)) < len(seeds):
            raise ValueError(f"aggregate: {algo}/{scenario} has seed(s) given twice: {seeds}")
        episodes = {int(t["summary"]["episodes"]) for t in members}
        if len(episodes) != 1:
            raise ValueError(f"aggregate: {algo}/{scenario} seeds were evaluated on different "
                             f"numbers of episodes {sorted(episodes)}")
        row: dict[str, Any] = {"scenario": scenario, "controller": algo, "seeds": seeds,
                               "n_seeds": len(seeds), "episodes": episodes.pop()}
        per_seed = {}
        for m in METRIC_NAMES:
            if f"{m}_mean" not in members[0]["summary"]:
                continue
            values = [float(t["summary"][f"{m}_mean"]) for t in members]
            mean, half, low, high = seed_interval(values)
            row[f"{m}_mean"] = mean
            row[f"{m}_ci95"] = half
            row[f"{m}_low"] = low
            row[f"{m}_high"] = high
            row[f"{m}_std"] = float(np.std(values, ddof=1)) if len(values) > 1 else math.nan
            row[f"{m}_max"] = max(float(t["summary"][f"{m}_max"]) for t in members)
            per_seed[m] = values
        row["per_seed"] = per_seed
        rows.append(row)
    return rows


class _Summary:
    """Stand-in for an `Evaluation` in `train.benchmark.markdown_table` (it reads ``.summary``)."""

    def __init__(self, summary: dict[str, Any]) -> None:
        self.summary = summary


def aggregate_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The aggregate as the benchmark's Markdown table (`train.benchmark.markdown_table`: the
    same columns; ± is the 95 % t-interval over seeds; the last column reads
    "episodes × seeds")."""
    from .benchmark import markdown_table
    results: dict[str, dict[str, _Summary]] = {}
    for row in rows:
        summary = {k: v for k, v in row.items() if k not in ("scenario", "controller", "per_seed")}
        summary["episodes"] = f"{row['episodes']} × {row['n_seeds']} seeds"
        results.setdefault(row["scenario"], {})[row["controller"]] = _Summary(summary)
    return markdown_table(results)


def _seeds_text(seeds: Sequence[int]) -> str:
    """[0, 1, 2, 5] → "0-2,5"."""
    parts, run = [], []
    for s in sorted(seeds):
        if run and s == run[-1] + 1:
            run.append(s)
            continue
        if run:
            parts.append(f"{run[0]}-{run[-1]}" if len(run) > 1 else str(run[0]))
        run = [s]
    if run:
        parts.append(f"{run[0]}-{run[-1]}" if len(run) > 1 else str(run[0]))
    return ",".join(parts)


def write_aggregate(rows: Sequence[Mapping[str, Any]], trials: Sequence[Mapping[str, Any]],
                    out: str | Path, name: str = DEFAULT_NAME, header: str = "") -> dict[str, Path]:
    """``{name}.md`` (header + table), ``{name}.csv`` and ``{name}.json`` (the rows; the CSV
    without ``per_seed``, seeds as "0-9") and ``{name}_trials.csv`` (one row per trial) in
    ``out``; returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"md": out / f"{name}.md", "csv": out / f"{name}.csv", "json": out / f"{name}.json",
             "trials_csv": out / f"{name}_trials.csv"}
    paths["md"].write_text((header + "\n\n" if header else "") + aggregate_table(rows) + "\n",
                           "utf-8")
    flat = [{**{k: v for k, v in r.items() if k != "per_seed"}, "seeds": _seeds_text(r["seeds"])}
            for r in rows]
    with open(paths["csv"], "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(flat[0]) if flat else ["scenario"])
        writer.writeheader()
        writer.writerows(flat)
    paths["json"].write_text(json.dumps(list(rows), indent=1) + "\n", "utf-8")
    per_trial = [{"algo": t["algo"], "scenario": t["scenario"], "seed": t["seed"],
                  **t["summary"]} for t in trials]
    with open(paths["trials_csv"], "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(per_trial[0]) if per_trial else ["algo"])
        writer.writeheader()
        writer.writerows(per_trial)
    return paths


def sweep(
    spec: SweepSpec,
    out: str | Path = DEFAULT_OUT,
    name: str = DEFAULT_NAME,
    episodes: int = 100,
    eval_seed: int = 0,
    **ray_options: Any,
) -> int:
    """`run_sweep`, then the aggregate of the finished trials (evaluated on the driver) written
    into ``out`` and printed; returns the exit status: 0 all trials finished, 1 some failed,
    130 interrupted (rerun to resume; no aggregate)."""
    _positive_int(episodes, "episodes (--episodes)")
    if isinstance(eval_seed, bool) or not isinstance(eval_seed, int) or eval_seed < 0:
        raise ValueError(f"eval_seed (--eval-seed) must be an int >= 0, got {eval_seed!r}")
    start = time.perf_counter()
    records = run_sweep(spec, out, name, **ray_options)
    sweep_wall = time.perf_counter() - start
    failed = [r for r in records if not r.done and r.error is not None]
    unfinished = [r for r in records if not r.done and r.error is None]
    missing = {trial_name(**t) for t in spec.trials()} - {r.name for r in records}
    exp_dir = Path(out).expanduser().resolve() / name
    print(f"\nsweep: {len(records)} trials in {exp_dir} ({sweep_wall:.1f} s): "
          f"{sum(r.done for r in records)} finished, {len(failed)} failed, "
          f"{len(unfinished)} unfinished", flush=True)
    resumed = [r for r in records if r.done and r.metrics.get("resumed_at_timesteps")]
    if resumed:
        print("sweep: resumed from a checkpoint: " + ", ".join(
            f"{r.name} (at {r.metrics['resumed_at_timesteps']} steps)" for r in resumed))
    for r in failed:
        print(f"sweep: FAILED {r.name}: {r.error} (files: {r.path})", file=sys.stderr)
    if unfinished or missing:
        print(f"sweep: interrupted before {len(unfinished) + len(missing)} trials finished; "
              f"rerun the same command to resume", file=sys.stderr)
        return 130

    trials = []
    eval_start = time.perf_counter()
    for r in records:
        if r.done:
            trials.append({"algo": r.algo, "scenario": r.scenario, "seed": r.seed,
                           "summary": evaluate_trial(r, episodes, eval_seed)})
    eval_wall = time.perf_counter() - eval_start
    if not trials:
        print("sweep: no finished trial to aggregate", file=sys.stderr)
        return 1
    rows = aggregate(trials)
    header = (f"SupercavDepth-v0 sweep {name!r}: each trial's final model on its scenario, "
              f"{episodes} episodes (seeds {eval_seed}..{eval_seed + episodes - 1}), "
              f"deterministic actions; mean over training seeds of the per-seed mean ± "
              f"half-width of the 95 % Student-t interval over seeds (n − 1 dof; nan for one "
              f"seed); worst α/α_S max over every episode. Trials: {exp_dir}; evaluation ran in "
              f"{eval_wall:.1f} s on the driver.")
    paths = write_aggregate(rows, trials, out, name, header)
    print("\n" + header + "\n")
    print(aggregate_table(rows))
    print(f"\nwritten to {paths['md']}, {paths['csv'].name}, {paths['json'].name}, "
          f"{paths['trials_csv'].name}")
    return 1 if failed else 0
