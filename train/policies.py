"""`load_policy`: classical controllers and trained agents behind one ``predict`` contract.

Specs:

==========================  ===================================================================
spec                        policy
==========================  ===================================================================
``sign_switching_pid``      `baselines.SignSwitchingPID` (paper's relay law (29)-(30), tuned)
``pid``                     `baselines.PID` (28), tuned gains
``pi``                      `baselines.PI` (Section 3's negative result)
``trim_hold``               `baselines.TrimHold` (rudder at k_0)
``lqi``, ``mpc``            `baselines.LQI` (discrete LQR with integral action), `baselines.LinearMPC`
                            (constrained MPC, |α| ≤ 0.9 α_S), where baselines provides them
``pid_robust``,             `baselines.RobustPID`, `baselines.RobustLQI` (tuned on the randomised
``lqi_robust``              vehicles), `baselines.RobustMPC` (tightened α bound, Kalman filter
``mpc_robust``, ``hinf``    with a disturbance estimate), `baselines.HinfController` (H∞ mixed
                            sensitivity); built for the 20 ms period only
``ppo``, ``sac``            the shipped agents in ``train/agents/{ppo,sac}/``; with ``env`` at
                            another control period, the shipped agent trained at that period
                            (``train/agents/{ppo,sac}_240ms/`` for the paper's 240 ms), as a
                            classical controller is designed for the env it is given
``ppo=PATH``, ``sac=PATH``  a run folder of ``python -m train ppo|sac`` (or its ``model.zip``,
                            or a checkpoint ``.zip`` beside its ``*_vecnormalize_*`` file), or
                            an rl-zoo3 log folder (``logs/ppo/SupercavDepth-v0_1``)
==========================  ===================================================================

Trained agents are wrapped in `SB3Policy`: ``predict`` takes RAW environment observations and
applies the run's VecNormalize observation statistics inside, frozen (never updated); an agent
trained on stacked observations (``frame_stack``) or with the previous action in its
observation (`train.previous_action`) keeps them as the recurrent ``state``; an agent trained
with a privileged critic (`train.privileged`) is given zeros for the columns its
policy never reads. A run whose hyperparameters hold an ``opening_limit`` flies inside a
`baselines.OpeningLimit`: its first commands of every episode (``flight_steps`` of them, by
default ``steps``) clipped to the bound given.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

from baselines import CONTROLLERS
from supercav_env import ENV_ID
from supercav_env.params import CONTROL_PERIOD
from supercav_env.task import OBSERVATION_NAMES

from .config import ALGOS, load_model

N_OBS = len(OBSERVATION_NAMES)
"""Components of one observation of the env."""
PREDICT_THREADS = 1
"""Torch threads of `SB3Policy.predict`'s forward pass. PyTorch's CPU matrix product blocks its
work by the thread count, so for some batch sizes (5 to 11 rows, for the shipped PPO agent)
one thread and two give actions that differ in their last bits; one thread, as in
training (`train.training`), makes an agent's episodes the same under any setting."""
AGENTS_DIR = Path(__file__).resolve().parent / "agents"
SHIPPED = ALGOS
"""The learned agents shipped in ``train/agents/``."""
POLICY_SPECS = tuple(CONTROLLERS) + SHIPPED
"""Every named spec: the registry of `baselines.CONTROLLERS`, then the shipped agents; a trained
run is ``"ppo=PATH"`` or ``"sac=PATH"``."""


def privileged_columns(model: Any) -> int:
    """How many columns an SB3 model's observation has beyond what its policy reads (the
    privileged critic's, `train.privileged`; 0 for any other model)."""
    inputs = getattr(model.policy, "actor_inputs", None)
    return 0 if inputs is None else int(np.prod(model.observation_space.shape)) - int(inputs)


def previous_action_seen(model: Any) -> bool:
    """Whether an SB3 model's observations hold the previous action after each of the env's
    (`train.previous_action`: a column bounded by ±1 where the env's are bounded by ±10; it is
    the last column's bound with or without VecFrameStack, which repeats each bound k times)."""
    from .previous_action import ACTION_BOUND

    low = np.asarray(model.observation_space.low).reshape(-1)
    size = low.size - privileged_columns(model)
    return size > N_OBS and float(low[size - 1]) == -ACTION_BOUND


def frames_seen(model: Any) -> int:
    """How many observations of the env an SB3 model's policy sees at once (``frame_stack``)."""
    size = int(np.prod(model.observation_space.shape)) - privileged_columns(model)
    previous = previous_action_seen(model)
    width = N_OBS + previous
    if size % width:
        what = f"the env's {N_OBS} observations" + (" and the previous action" if previous else "")
        raise ValueError(f"model observation size {size} is not a multiple of {width} ({what})")
    return size // width


class SB3Policy:
    """A trained SB3 model with its frozen observation normalisation, on raw observations.

    Args:
        model: a stable-baselines3 algorithm (PPO, SAC). An observation space of k · 7
            components means a policy trained on the last k observations (VecFrameStack, newest
            last, under VecNormalize); of k · 8, each with the previous action after it
            (`train.previous_action`). ``predict`` then keeps them, raw, as its ``state``, shape
            (N, k · w), followed by the action it returned if the policy sees the previous
            action (shape (N, k · 8 + 1)); zero where ``episode_start`` is true or ``state`` is
            None, as VecFrameStack and `train.previous_action.PreviousAction` do at a reset.
            Pass the returned state back at every step.
        normalizer: the run's `VecNormalize` (its ``obs_rms``, ``clip_obs`` and ``epsilon`` are
            used; ``training`` is set False), or None if the run did not normalise; for a
            stacked policy its statistics are those of the stacked observation.
        name: a label for tables and plots.
    """

    def __init__(self, model: Any, normalizer: Any | None = None, name: str = "agent") -> None:
        self.frame_stack = frames_seen(model)
        self.privileged = privileged_columns(model)
        self.previous_action = previous_action_seen(model)
        self.model = model
        self.normalizer = normalizer
        if normalizer is not None:
            normalizer.training = False
            normalizer.norm_reward = False
        self.name = name

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        """Observations as the network saw them in training: (x − μ)/√(σ² + ε), clipped."""
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalizer is None or not self.normalizer.norm_obs:
            return obs
        return self.normalizer.normalize_obs(obs).astype(np.float32)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """SB3 ``predict`` on raw observations, shape (7,) or (N, 7); returns ((1,) or (N, 1)
        actions, the recurrent state: None, or for a policy with a history the raw stack and
        the last action, see the class docstring).

        The network runs on `PREDICT_THREADS` torch thread(s), whatever torch's setting outside
        (restored on return): the actions are then the same bits under any thread count."""
        import torch

        threads = torch.get_num_threads()
        if threads != PREDICT_THREADS:
            torch.set_num_threads(PREDICT_THREADS)
        try:
            return self._predict(observation, state, episode_start, deterministic)
        finally:
            if threads != PREDICT_THREADS:
                torch.set_num_threads(threads)

    def _predict(self, observation: np.ndarray, state: Any, episode_start: Any,
                 deterministic: bool) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        if obs.shape[-1:] != (N_OBS,) or obs.ndim not in (1, 2):
            raise ValueError(f"observation must have shape ({N_OBS},) or (N, {N_OBS}), got shape "
                             f"{obs.shape}")
        if self.privileged:  # zeros where the critic saw the episode's vehicle
            obs = np.concatenate([obs, np.zeros((*obs.shape[:-1], self.privileged), obs.dtype)],
                                 axis=-1)
        if self.frame_stack == 1 and not self.previous_action:
            return self.model.predict(self.normalize(obs), state=state,
                                      episode_start=episode_start, deterministic=deterministic)
        rows = obs.reshape(-1, N_OBS).astype(np.float32)
        frame = N_OBS + self.previous_action
        width = self.frame_stack * frame
        size = width + self.previous_action  # the stack, then the action returned last
        if state is None:
            state = np.zeros((len(rows), size), np.float32)
        else:
            state = np.array(state, dtype=np.float32)
            if state.size != len(rows) * size:
                raise ValueError(f"state must be what predict returned as its state, shape "
                                 f"({len(rows)}, {size}), got shape {state.shape}")
            state = state.reshape(len(rows), size)
        if episode_start is not None:
            state[np.broadcast_to(np.asarray(episode_start, dtype=bool), len(rows))] = 0.0
        newest = np.concatenate([rows, state[:, width:]], axis=1)
        stack = np.concatenate([state[:, frame:width], newest], axis=1)
        seen = self.normalize(stack)
        action, _ = self.model.predict(seen if obs.ndim == 2 else seen[0],
                                       deterministic=deterministic)
        if self.previous_action:
            from .previous_action import sent_actions
            stack = np.concatenate([stack, sent_actions(action, len(rows))], axis=1)
        return action, stack

    def __repr__(self) -> str:
        return f"SB3Policy({self.name}, {type(self.model).__name__})"


def resolve_run(path: str | Path) -> tuple[Path, Path | None]:
    """(model .zip, VecNormalize .pkl or None) of a run folder, its model.zip, a checkpoint, or an
    rl-zoo3 log folder."""
    path = Path(path)
    if path.is_dir() and not (path / "model.zip").is_file() and (path / f"{ENV_ID}.zip").is_file():
        model = path / f"{ENV_ID}.zip"  # an rl-zoo3 log folder, e.g. logs/ppo/SupercavDepth-v0_1
        norm = path / ENV_ID / "vecnormalize.pkl"
    elif path.is_dir():
        model = path / "model.zip"
        norm = path / "vecnormalize.pkl"
    else:
        model = path if path.suffix == ".zip" else path.with_suffix(".zip")
        match = re.fullmatch(r"(.*)_(\d+)_steps", model.stem)
        if match:  # CheckpointCallback: rl_model_1000_steps.zip, rl_model_vecnormalize_1000_steps.pkl
            from .checkpoints import checkpoint_files
            norm = checkpoint_files(model.parent, int(match[2]), match[1])[1]
        else:
            norm = model.with_name("vecnormalize.pkl")
    if not model.is_file():
        raise FileNotFoundError(f"no model at {model} (from policy path {str(path)!r}); give a run "
                                f"folder holding model.zip, or a model/checkpoint .zip")
    return model, (norm if norm.is_file() else None)


def run_folder(path: Path) -> Path:
    """The run folder of a path into a run: the folder itself, its model.zip, or a checkpoint
    (``checkpoints/x.zip``)."""
    if path.is_dir():
        return path
    if path.parent.name == "checkpoints":
        return path.parent.parent
    return path.parent


def _run_config(folder: Path) -> dict[str, Any]:
    """A run folder's ``config.yml`` as a dict ({} where there is none, as beside a bare model)."""
    config = folder / "config.yml"
    return (yaml.safe_load(config.read_text("utf-8")) or {}) if config.is_file() else {}


def _training_period(folder: Path) -> float:
    """The control period (s) a run folder was trained at (its config.yml; default 0.02 s)."""
    kwargs = _run_config(folder).get("env_kwargs") or {}
    return float(kwargs.get("control_period") or CONTROL_PERIOD)


def shipped_folder(name: str, env: gym.Env | None = None) -> Path:
    """The shipped agent folder for ``name`` and ``env``'s control period: ``agents/NAME`` if it
    was trained at that period, else ``agents/NAME_<ms>ms`` where that exists (else
    ``agents/NAME``, with a warning that the agent runs outside its training period)."""
    folder = AGENTS_DIR / name
    if env is None:
        return folder
    period = float(env.unwrapped.control_period)
    if abs(_training_period(folder) - period) < 1e-12:
        return folder
    other = AGENTS_DIR / f"{name}_{round(period * 1000)}ms"
    if (other / "model.zip").is_file() and abs(_training_period(other) - period) < 1e-12:
        return other
    warnings.warn(f"shipped agent {name!r} was trained at a {_training_period(folder)} s control "
                  f"period, the env runs at {period} s", stacklevel=3)
    return folder


def run_opening_limit(model_path: Path) -> dict[str, Any] | None:
    """The ``opening_limit`` hyperparameter (`train.config.parse_opening_limit`) of the run that
    saved ``model_path`` (its folder's ``config.yml``; a checkpoint's is one folder up), or None."""
    from .config import parse_opening_limit

    hyperparams = _run_config(run_folder(model_path)).get("hyperparams") or {}
    return parse_opening_limit(hyperparams.get("opening_limit"))


def load_agent(algo: str, path: str | Path, env: gym.Env | None = None) -> Any:
    """An `SB3Policy` from a run folder or model file (see `resolve_run`), inside a
    `baselines.OpeningLimit` where the run's hyperparameters name one (``opening_limit``; its
    ``flight_steps``)."""
    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    from stable_baselines3.common.vec_env import (  # torch: only here
        DummyVecEnv,
        VecFrameStack,
        VecNormalize,
    )

    model_path, norm_path = resolve_run(path)
    model = load_model(algo, model_path, device="cpu")
    normalizer = None
    if norm_path is not None:
        venv = DummyVecEnv([lambda: env if env is not None else gym.make(ENV_ID)])
        if previous_action_seen(model):
            from .previous_action import PreviousAction
            venv = PreviousAction(venv)
        frames = frames_seen(model)
        if frames > 1:  # the statistics are those of the stacked observation
            venv = VecFrameStack(venv, frames)
        if privileged_columns(model):  # and those of the privileged critic's observation
            from .privileged import PrivilegedObservation
            venv = PrivilegedObservation(venv)
        normalizer = VecNormalize.load(str(norm_path), venv)
    policy = SB3Policy(model, normalizer, name=f"{algo}={path}")
    limit = run_opening_limit(model_path)
    if limit is None:
        return policy
    from baselines import OpeningLimit
    return OpeningLimit(policy, limit["flight_steps"], limit["bound"])


def load_policy(spec: str, env: gym.Env | None = None) -> Any:
    """The policy named by ``spec`` (see the module docstring), with the SB3 ``predict`` contract
    on raw observations.

    Args:
        spec: ``"sign_switching_pid"``, ``"pid"``, ``"pi"``, ``"trim_hold"``, ``"ppo"``, ``"sac"``,
            ``"ppo=PATH"`` or ``"sac=PATH"``.
        env: the environment a classical controller takes its nominal model from
            (``from_env``); default ``gym.make("SupercavDepth-v0")``. Give the scenario's env
            (its control period and vehicle) when evaluating a scenario.
    """
    if not isinstance(spec, str):
        raise TypeError(f"spec must be a str, got {type(spec).__name__}")
    name, sep, path = spec.partition("=")
    name = name.strip().lower()
    if sep:
        if name not in ALGOS or not path:
            raise ValueError(f"spec {spec!r}: a trained run is 'ppo=PATH' or 'sac=PATH'")
        return load_agent(name, path, env)
    if name in SHIPPED:
        folder = shipped_folder(name, env)
        if not (folder / "model.zip").is_file():
            raise FileNotFoundError(f"spec {spec!r}: no shipped agent in {folder}; train one with "
                                    f"`python -m train {name} --out {folder}`")
        policy = load_agent(name, folder, env)
        policy.name = name
        return policy
    if name in CONTROLLERS:
        return CONTROLLERS[name].from_env(env if env is not None else gym.make(ENV_ID))
    raise ValueError(f"spec must be one of {POLICY_SPECS} or 'ppo=PATH' / 'sac=PATH', got {spec!r}")
