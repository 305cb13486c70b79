"""Train PPO or SAC on SupercavDepth-v0 with stable-baselines3 (``python -m train ppo|sac``).

A run folder (``--out``, default ``runs/{algo}``) holds:

=======================  ======================================================================
``model.zip``            the final model
``vecnormalize.pkl``     the VecNormalize statistics (observation mean/variance; frozen for
                         evaluation by `train.load_policy`)
``config.yml``           the exact configuration: algorithm, hyperparameters (rl-zoo3 format,
                         after command-line overrides), env kwargs, seed, number of envs (and of
                         nominal-vehicle envs), vector env kind, seed ranges, command line,
                         wall-clock
``versions.json``        Python and package versions
``checkpoints/``         CheckpointCallback: ``rl_model_{steps}_steps.zip`` with its
                         ``rl_model_vecnormalize_{steps}_steps.pkl``; SAC also keeps the replay
                         buffer of the newest checkpoint (``rl_model_replay_buffer_...pkl``,
                         72 MB for `sac.yml`'s), for ``--resume``
``eval/``                EvalCallback: ``evaluations.npz``, ``best_model.zip``
``tb/``                  TensorBoard logs (``tensorboard --logdir runs``)
=======================  ======================================================================

Seeds (disjoint from the benchmark's episode seeds 0..9999, `train.benchmark`): the training envs
are reset first with seeds ``TRAIN_SEED_BASE + 1000·seed + i`` (env i) and then run on their own
random streams; the EvalCallback's env with ``EVAL_SEED_BASE + seed``; the model (torch, numpy
sampling) with ``seed``.

With ``candidates: K`` in the hyperparameters, the run folder holds the candidate that
`train.selection` kept (its ``model.zip``, ``vecnormalize.pkl``), every candidate's own run folder
under ``candidates/``, and in ``config.yml`` every candidate's scores and which was kept; the
candidates are runs of seeds K·seed … K·seed + K − 1.
"""

from __future__ import annotations

import contextlib
import json
import platform
import shlex
import sys
import time
import warnings
from collections.abc import Iterator
from importlib import metadata
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml

from supercav_env import ENV_ID

from .config import (
    ALGOS,
    algo_class,
    build_env_kwargs,
    load_hyperparams,
    load_model,
    parse_hyperparams,
    plain_env_kwargs,
)

TRAIN_SEED_BASE = 1_000_000
"""First reset seed of the training envs (env i of run seed s: TRAIN_SEED_BASE + 1000 s + i)."""
EVAL_SEED_BASE = 900_000
"""Reset seed of the EvalCallback's env (run seed s: EVAL_SEED_BASE + s)."""
EVAL_EPISODES = 20
"""Episodes per EvalCallback evaluation."""
EVAL_EVERY = 500_000
"""Timesteps between EvalCallback evaluations (summed over envs): 6 over the 3M-step PPO run;
each is EVAL_EPISODES deterministic episodes (about 2 s), and evaluations do not influence
learning."""
CHECKPOINT_EVERY = 100_000
"""Timesteps between checkpoints (summed over envs)."""
VEC_KINDS = ("dummy", "native")
VERSIONED_PACKAGES = ("supercav-env", "stable-baselines3", "gymnasium", "torch", "numpy", "scipy")


def versions() -> dict[str, str]:
    """Python and package versions, for the run folder."""
    out = {"python": platform.python_version()}
    for name in VERSIONED_PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def concat_vec_env(parts: list[Any]) -> Any:
    """One SB3 VecEnv of ``parts`` (same spaces) side by side, env i of part j at index
    offset_j + i, for a training batch of unlike envs (the nominal vehicle beside randomised
    ones); ``seed(s)`` seeds env k with s + k, as a single VecEnv of that size would."""
    import numpy as np
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv

    class ConcatVecEnv(VecEnv):
        def __init__(self, parts: list[Any]) -> None:
            self.parts = parts
            self.offsets = np.cumsum([0] + [p.num_envs for p in parts])
            super().__init__(int(self.offsets[-1]), parts[0].observation_space,
                             parts[0].action_space)

        def seed(self, seed: int | None = None) -> list[int | None]:
            return [s for p, o in zip(self.parts, self.offsets)
                    for s in p.seed(None if seed is None else seed + int(o))]

        def reset(self) -> Any:
            return np.concatenate([p.reset() for p in self.parts])

        def step_async(self, actions: Any) -> None:
            for p, a, b in zip(self.parts, self.offsets[:-1], self.offsets[1:]):
                p.step_async(actions[a:b])

        def step_wait(self) -> Any:
            out = [p.step_wait() for p in self.parts]
            return (np.concatenate([o[0] for o in out]), np.concatenate([o[1] for o in out]),
                    np.concatenate([o[2] for o in out]), [i for o in out for i in o[3]])

        def close(self) -> None:
            for p in self.parts:
                p.close()

        def _split(self, indices: Any) -> list[tuple[Any, list[int]]]:
            wanted = self._get_indices(indices)
            return [(p, [k - int(a) for k in wanted if a <= k < b])
                    for p, a, b in zip(self.parts, self.offsets[:-1], self.offsets[1:])]

        def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
            return [v for p, ks in self._split(indices) if ks for v in p.get_attr(attr_name, ks)]

        def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
            for p, ks in self._split(indices):
                if ks:
                    p.set_attr(attr_name, value, ks)

        def env_method(self, method_name: str, *args: Any, indices: Any = None,
                       **kwargs: Any) -> list[Any]:
            return [v for p, ks in self._split(indices) if ks
                    for v in p.env_method(method_name, *args, indices=ks, **kwargs)]

        def env_is_wrapped(self, wrapper_class: Any, indices: Any = None) -> list[bool]:
            return [v for p, ks in self._split(indices) if ks
                    for v in p.env_is_wrapped(wrapper_class, ks)]

    return ConcatVecEnv(parts)


def make_vec_env(n_envs: int, env_kwargs: dict[str, Any], seed: int, vec: str = "native",
                 nominal_envs: int = 0) -> Any:
    """A VecEnv of ``n_envs`` monitored envs (the training env, and the EvalCallback's with one),
    reset first with seeds seed .. seed+n−1 (both kinds give env i the random stream of a single
    env reset with seed + i).

    ``nominal_envs`` > 0: the first ``nominal_envs`` envs run ``env_kwargs`` without
    ``domain_randomization`` (the nominal vehicle, the env's one-call batch step), the others
    with it, both on the native vector env (whatever ``vec``), side by side in one VecEnv.

    ``vec="dummy"``: SB3's DummyVecEnv (`train.dummyvec.FreshInfoDummyVecEnv`, without the
    per-step deep copy of the infos) of ``gym.make`` envs, each in a Monitor.
    ``vec="native"``: the environment's numpy vector env (``gym.make_vec``) behind
    ``train.vecenv.GymnasiumVecEnvAdapter``, in a VecMonitor.
    """
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import VecMonitor

    from .dummyvec import FreshInfoDummyVecEnv

    kwargs = build_env_kwargs(env_kwargs)
    if nominal_envs:
        from .vecenv import GymnasiumVecEnvAdapter
        nominal = {k: v for k, v in kwargs.items() if k != "domain_randomization"}
        parts = [GymnasiumVecEnvAdapter(gym.make_vec(ENV_ID, num_envs=nominal_envs, **nominal))]
        if n_envs > nominal_envs:
            parts.append(GymnasiumVecEnvAdapter(
                gym.make_vec(ENV_ID, num_envs=n_envs - nominal_envs, **kwargs)))
        venv = VecMonitor(concat_vec_env(parts))
    elif vec == "native":
        try:
            from .vecenv import GymnasiumVecEnvAdapter  # type: ignore[import-not-found]
        except ImportError as exc:
            raise ValueError(f"vec='native' needs train/vecenv.py (GymnasiumVecEnvAdapter), which "
                             f"is not available: {exc}; use vec='dummy'") from exc
        venv = VecMonitor(GymnasiumVecEnvAdapter(gym.make_vec(ENV_ID, num_envs=n_envs, **kwargs)))
    elif vec == "dummy":
        venv = FreshInfoDummyVecEnv([lambda: Monitor(gym.make(ENV_ID, **kwargs))] * n_envs)
    else:
        raise ValueError(f"vec must be one of {VEC_KINDS}, got {vec!r}")
    venv.seed(seed)
    return venv


@contextlib.contextmanager
def _same_numbers_less_time(model: Any) -> Iterator[None]:
    """Settings for ``model.learn`` that change its time, not its numbers (checked bitwise on the
    PPO recipe: parameters, Adam state and VecNormalize statistics of a 100k-step run):

    * One BLAS thread (threadpoolctl). scipy's OpenBLAS runs the 8×8 solves of
      ``expm`` (``dgetrs``) in every domain-randomised reset (`supercav_env.dynamics`) on two
      threads, and its worker then busy-waits: 21 s of CPU per 100k steps of the recipe, taken
      from the training thread when the 2-core machine is shared. ``dgetrs`` splits the
      right-hand sides across the threads, so one thread gives the same bits.
    * No argument validation in torch.distributions (SB3's Normal at every forward pass): the
      checks only raise; a non-finite action still raises in the env.
    * PPO's Adam with ``foreach=True``: on CPU the same per-tensor kernels in the same order as
      the default loop, with less Python overhead (about 40 % of the optimizer step).
    * No walk through the modules to set their train/eval flag where no module reads it
      (`_mode_blind`): SB3's off-policy loop sets it three times per gradient step, about 5 %
      of a SAC run.
    """
    import torch
    from stable_baselines3 import PPO
    from threadpoolctl import threadpool_limits

    if isinstance(model, PPO) and isinstance(model.policy.optimizer, torch.optim.Adam):
        for group in model.policy.optimizer.param_groups:
            group["foreach"] = True
    blind = _mode_blind(model.policy)
    if blind:
        model.policy.set_training_mode = lambda mode: None  # an instance attribute, removed below
    validate = torch.distributions.Distribution._validate_args
    torch.distributions.Distribution.set_default_validate_args(False)
    try:
        with threadpool_limits(limits=1, user_api="blas"):
            yield
    finally:
        torch.distributions.Distribution.set_default_validate_args(validate)
        if blind:
            del model.policy.set_training_mode


def _mode_blind(policy: Any) -> bool:
    """Whether no module of ``policy`` computes differently in train and eval mode: every leaf
    module is a Linear or one of torch's activations, and every other module is one of torch's
    plain containers or a stable-baselines3 module (none of whose forward passes reads the
    flag)."""
    import torch.nn as nn

    leaves = (nn.Linear, nn.Identity, nn.Flatten, nn.Tanh, nn.ReLU, nn.ELU, nn.LeakyReLU,
              nn.SiLU, nn.GELU, nn.Softplus)
    containers = (nn.Sequential, nn.ModuleList, nn.ModuleDict)
    for module in policy.modules():
        if next(module.children(), None) is None:
            if not isinstance(module, leaves):
                return False
        elif not (isinstance(module, containers)
                  or type(module).__module__.startswith("stable_baselines3.")):
            return False
    return True


def command_line() -> str | None:
    """``python -m train ...`` as this process was started, or None if it was not."""
    if Path(sys.argv[0]).parent.name != "train":
        return None
    return shlex.join([Path(sys.executable).name, "-m", "train", *sys.argv[1:]])


def finished_run(run_dir: Path, timesteps: int = 0) -> dict[str, Any] | None:
    """The config.yml of a run folder that `train` completed (to ``timesteps`` at least), or
    None: `train` fills in ``wall_clock_s`` only when the run ends."""
    path = run_dir / "config.yml"
    if not (path.is_file() and (run_dir / "model.zip").is_file()):
        return None
    config = yaml.safe_load(path.read_text("utf-8")) or {}
    done = config.get("wall_clock_s") is not None
    return config if done and int(config.get("total_timesteps") or 0) >= timesteps else None


def train(
    algo: str,
    timesteps: int | None = None,
    seed: int = 0,
    n_envs: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    out: str | Path | None = None,
    resume: str | Path | None = None,
    vec: str = "native",
    hyperparams_file: str | Path | None = None,
    progress_bar: bool = True,
    eval_every: int = EVAL_EVERY,
    checkpoint_every: int = CHECKPOINT_EVERY,
    verbose: int = 0,
    callbacks: list[Any] | None = None,
    candidates: int | None = None,
) -> Path:
    """Train ``algo`` and write a run folder (see the module docstring); returns its path.

    Args:
        algo: "ppo" or "sac".
        timesteps: total environment steps (summed over envs); default the YAML's
            ``n_timesteps``. When resuming, training continues up to this total.
        seed: run seed (model, training and evaluation env seeds, see the module docstring).
        n_envs: number of training envs; default the YAML's ``n_envs``.
        env_kwargs: plain env kwargs (see `train.config`), merged over the YAML's ``env_kwargs``.
        out: run folder; default ``runs/{algo}`` (when resuming: the resumed run's folder).
        resume: a run folder, its model.zip or a checkpoint .zip to continue from; the
            hyperparameters, env kwargs, seed and n_envs are then those of the resumed run's
            config (``seed`` and ``n_envs`` given here are ignored). The envs restart from fresh
            episodes, so a resumed run is not bit-identical to an uninterrupted one. SAC's replay
            buffer is restored from the checkpoint's buffer file, which only the newest
            checkpoint keeps (a SAC resumed from an older one, or from model.zip, starts with an
            empty buffer, with a warning).
        vec: "native" (the env's numpy vector env, via `train.vecenv.GymnasiumVecEnvAdapter`,
            the default) or "dummy" (DummyVecEnv); "dummy" is used for a single env.
        hyperparams_file: an rl-zoo3 YAML file; default ``train/hyperparams/{algo}.yml``.
        progress_bar: SB3's progress bar (tqdm + rich).
        eval_every: timesteps between EvalCallback evaluations.
        checkpoint_every: timesteps between checkpoints.
        verbose: SB3 verbosity.
        callbacks: extra SB3 callbacks, called after the EvalCallback and the CheckpointCallback
            at every step (`train.sweep` reports each new checkpoint to Ray Tune this way).
        candidates: runs to train and choose from (`train.selection`); default the YAML's
            ``candidates`` (1 if it has none). 1 trains one run of the same configuration.
    """
    import torch
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

    from .checkpoints import PREFIX, NewestBufferCheckpoint, checkpoint_files

    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    if vec not in VEC_KINDS:
        raise ValueError(f"vec must be one of {VEC_KINDS}, got {vec!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an int >= 0, got {seed!r}")
    torch.set_num_threads(1)  # small MLPs: one thread is fastest, and the CPU is shared

    from .policies import run_folder

    resume_path = Path(resume) if resume is not None else None
    if resume_path is not None:
        run_config = yaml.safe_load((run_folder(resume_path) / "config.yml").read_text("utf-8"))
        if run_config["algo"] != algo:
            raise ValueError(f"resume {str(resume)!r} is a {run_config['algo']} run, not {algo}")
        hyperparams = run_config["hyperparams"]
        env_spec = run_config["env_kwargs"]
        n_envs = run_config["n_envs"]
        seed = run_config["seed"]
    else:
        hyperparams = load_hyperparams(algo, hyperparams_file)
        env_spec = {**(hyperparams.get("env_kwargs") or {}), **(env_kwargs or {})}
        if env_spec:
            hyperparams["env_kwargs"] = env_spec
    if timesteps is not None:
        if isinstance(timesteps, bool) or not isinstance(timesteps, int) or timesteps < 1:
            raise ValueError(f"timesteps must be an int >= 1, got {timesteps!r}")
        hyperparams["n_timesteps"] = int(timesteps)
    if n_envs is not None:
        if isinstance(n_envs, bool) or not isinstance(n_envs, int) or n_envs < 1:
            raise ValueError(f"n_envs must be an int >= 1, got {n_envs!r}")
        hyperparams["n_envs"] = int(n_envs)
    if candidates is not None:
        hyperparams["candidates"] = candidates  # checked by parse_hyperparams
    cfg = parse_hyperparams(hyperparams)
    n_envs = cfg.n_envs
    vec_used = vec if n_envs > 1 else "dummy"
    env_spec = plain_env_kwargs(build_env_kwargs(env_spec))  # validated, canonical

    if out is not None:
        run_dir = Path(out)
    elif resume_path is not None:
        run_dir = run_folder(resume_path)
    else:
        run_dir = Path("runs") / algo
    run_dir.mkdir(parents=True, exist_ok=True)
    if cfg.candidates > 1:
        if resume_path is not None:
            raise ValueError(f"resume {str(resume)!r} is a run of {cfg.candidates} candidates; "
                             f"resume one candidate's own folder (candidates/c<j>/), then run "
                             f"the same command again to choose")
        from .selection import train_candidates
        return train_candidates(algo, seed, hyperparams, run_dir, dict(
            vec=vec, progress_bar=progress_bar and bool(callbacks), eval_every=eval_every,
            checkpoint_every=checkpoint_every, verbose=verbose), callbacks)

    train_seed = TRAIN_SEED_BASE + 1000 * seed
    if cfg.nominal_envs:
        vec_used = "native"
    venv = make_vec_env(n_envs, env_spec, train_seed, vec_used, cfg.nominal_envs)
    # The same kind of VecEnv as the training env's: the EvalCallback syncs the VecNormalize
    # statistics through the wrappers of both envs, layer by layer.
    eval_env = make_vec_env(1, env_spec, EVAL_SEED_BASE + seed, vec_used)
    if cfg.opening_limit is not None:  # innermost: the envs take the clipped commands
        from .opening import OpeningLimitVecEnv
        limit = cfg.opening_limit
        venv, eval_env = (OpeningLimitVecEnv(v, limit["steps"], limit["bound"])
                          for v in (venv, eval_env))
    policy = cfg.policy
    if cfg.privileged_critic:
        from .privileged import PrivilegedObservation, policy_class
        venv, eval_env = PrivilegedObservation(venv), PrivilegedObservation(eval_env)
        policy = policy_class(algo)
    if cfg.previous_action:
        from .previous_action import PreviousAction
        venv, eval_env = PreviousAction(venv), PreviousAction(eval_env)
    if cfg.frame_stack > 1:
        # Stacked under VecNormalize, so that the observation statistics and the replay buffer
        # (which stores VecNormalize's original observations) see the stacked observation.
        venv = VecFrameStack(venv, cfg.frame_stack)
        eval_env = VecFrameStack(eval_env, cfg.frame_stack)
    if cfg.normalize is not None:
        if resume_path is not None:
            from .policies import resolve_run
            _, norm_path = resolve_run(resume_path)
            if norm_path is None:
                raise FileNotFoundError(f"resume {str(resume)!r}: no VecNormalize statistics "
                                        f"beside the model")
            venv = VecNormalize.load(str(norm_path), venv)
            venv.training = True
        else:
            venv = VecNormalize(venv, **cfg.normalize)
        eval_env = VecNormalize(eval_env, training=False, norm_reward=False,
                                **{k: v for k, v in cfg.normalize.items()
                                   if k not in ("norm_reward", "training")})

    cls = algo_class(algo)
    tb_dir = str(run_dir / "tb")
    if resume_path is not None:
        from .policies import resolve_run
        model_path, _ = resolve_run(resume_path)
        model = load_model(algo, model_path, env=venv, device="cpu", tensorboard_log=tb_dir,
                           verbose=verbose)
        checkpoint, _, buffer = checkpoint_files(model_path.parent, model.num_timesteps)
        if algo == "sac" and model_path == checkpoint and buffer.is_file():
            model.load_replay_buffer(buffer)
        elif algo == "sac":
            warnings.warn(f"no replay buffer beside {model_path} (only the newest checkpoint "
                          f"keeps one): the resumed SAC starts with an empty buffer",
                          stacklevel=2)
    else:
        model = cls(policy, venv, seed=seed, device="cpu", tensorboard_log=tb_dir,
                    verbose=verbose, **cfg.algo_kwargs)
    done = int(model.num_timesteps)
    remaining = cfg.n_timesteps - done
    if remaining <= 0:
        raise ValueError(f"timesteps ({cfg.n_timesteps}) must exceed the {done} steps the resumed "
                         f"model has already run")

    callbacks = [
        EvalCallback(eval_env, n_eval_episodes=EVAL_EPISODES,
                     eval_freq=max(eval_every // n_envs, 1), log_path=str(run_dir / "eval"),
                     best_model_save_path=str(run_dir / "eval"), deterministic=True,
                     verbose=verbose),
        NewestBufferCheckpoint(save_freq=max(checkpoint_every // n_envs, 1),
                               save_path=str(run_dir / "checkpoints"), name_prefix=PREFIX,
                               save_vecnormalize=True, save_replay_buffer=(algo == "sac")),
        *(callbacks or []),
    ]
    config = {
        "algo": algo,
        "env_id": ENV_ID,
        "seed": seed,
        "n_envs": n_envs,
        "nominal_envs": cfg.nominal_envs,
        "vec": vec_used,
        "total_timesteps": done,  # so far; the final count when the run ends
        "env_kwargs": env_spec,
        "hyperparams": {k: v for k, v in hyperparams.items()},
        "seeds": {
            "model": seed,
            "train_envs_first_reset": f"{train_seed}..{train_seed + n_envs - 1}",
            "eval_callback_env": EVAL_SEED_BASE + seed,
        },
        "resumed_from": str(resume) if resume is not None else None,
        "resumed_at_timesteps": done if resume is not None else None,
        "command": command_line(),
        "wall_clock_s": None,  # filled in when the run ends
    }
    # Written before training too, so that an interrupted run's checkpoints can be resumed.
    (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False), "utf-8")
    (run_dir / "versions.json").write_text(json.dumps(versions(), indent=2) + "\n", "utf-8")
    start = time.perf_counter()
    with _same_numbers_less_time(model):
        model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=progress_bar,
                    tb_log_name=algo, reset_num_timesteps=(resume_path is None))
    wall = time.perf_counter() - start

    model.save(run_dir / "model.zip")
    if cfg.normalize is not None:
        venv.save(str(run_dir / "vecnormalize.pkl"))
    config["total_timesteps"] = int(model.num_timesteps)
    config["wall_clock_s"] = round(wall, 1)
    (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False), "utf-8")
    (run_dir / "versions.json").write_text(json.dumps(versions(), indent=2) + "\n", "utf-8")
    venv.close()
    eval_env.close()
    return run_dir
