"""Hyperparameters (rl-zoo3 YAML format) and environment keyword arguments.

Hyperparameter files ``train/hyperparams/{algo}.yml`` are keyed by env id, in the format of
rl-baselines3-zoo, so ``python -m rl_zoo3.train --algo ppo --env SupercavDepth-v0 --gym-packages
supercav_env --conf-file train/hyperparams/ppo.yml`` reads them too. Recognised special keys (as
in rl-zoo3): ``n_envs``, ``n_timesteps``, ``policy``, ``normalize`` (bool, dict, or a string
such as ``"dict(norm_obs=True, norm_reward=True)"``; VecNormalize's ``gamma`` follows the
algorithm's ``gamma``), ``frame_stack`` (the policy sees the last N observations: VecFrameStack,
under VecNormalize so that SAC's replay buffer holds stacked observations; rl-zoo3 stacks over
VecNormalize), ``policy_kwargs`` (dict or a Python string evaluated with ``nn`` =
``torch.nn`` and ``dict`` only), ``env_kwargs``, and this package's own ``nominal_fraction``,
``privileged_critic``, ``previous_action``, ``candidates`` and ``opening_limit`` (see
`SPECIAL_KEYS`);
``learning_rate``/``clip_range`` may be ``"lin_<value>"`` (linear decay to 0). Every other key
goes to the algorithm's constructor.

Environment keyword arguments are plain data (YAML/JSON-able) in configs and on the command line;
`build_env_kwargs` turns the dataclass-valued ones (``params``, ``start``, ``reward_weights``)
into their dataclasses: ``{"reward_weights": {"alpha_margin": 0.7}}`` becomes
``reward_weights=RewardWeights(alpha_margin=0.7)``. On the command line: ``--env-kwargs
scenario=paper control_period=0.24 reward_weights.alpha_margin=0.7 params.mass=110``.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from supercav_env import ENV_ID
from supercav_env.params import RewardWeights, StartDistribution, VehicleParams

ALGOS = ("ppo", "sac")


def algo_class(algo: str) -> Any:
    """The stable-baselines3 class of an algorithm name of `ALGOS`."""
    from stable_baselines3 import PPO, SAC

    classes = {"ppo": PPO, "sac": SAC}
    if algo not in classes:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    return classes[algo]


def load_model(algo: str, path: str | Path, **kwargs: Any) -> Any:
    """``algo_class(algo).load(path, **kwargs)``, with the replay buffer class rebuilt rather than
    read: a SAC saved with n-step returns records the ``NStepReplayBuffer`` SB3 chose for it, and
    SB3 warns on load that ``n_steps`` is ignored beside a given buffer class; rebuilt from
    ``n_steps``, it is the same buffer with the same arguments."""
    return algo_class(algo).load(path, custom_objects={"replay_buffer_class": None}, **kwargs)


HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams"

DATACLASS_KWARGS: dict[str, type] = {
    "params": VehicleParams, "start": StartDistribution, "reward_weights": RewardWeights,
}
"""Env keyword arguments whose value is a dataclass, given as a dict of its fields."""

SPECIAL_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "frame_stack", "env_kwargs",
                "nominal_fraction", "privileged_critic", "previous_action", "candidates",
                "opening_limit")
"""Keys that are not constructor arguments of the algorithm: rl-zoo3's, and `train.training`'s
own five (rl-zoo3 does not know them: delete them for rl-zoo3, which then trains one run of
the rest). ``candidates`` (int, default 1): a run trains that many candidates side by side and
keeps the best on the selection episodes (`train.selection`). ``opening_limit`` (``{steps: K,
bound: b}``, default none): the trained agent flies with its first K commands of every episode
clipped to ±b of the rudder's authority (`baselines.OpeningLimit`, applied by
`train.load_policy` to a run whose ``config.yml`` names it, and so in the choice among
candidates), and its training envs and the EvalCallback's take the same clip (`train.opening`);
with ``flight_steps: F`` (F ≥ K) the agent flies with its first F commands clipped, the training
envs still clip K.
``nominal_fraction``: the fraction of the ``n_envs`` training envs (rounded down) that run without
``domain_randomization``, on the nominal vehicle (default 0). ``privileged_critic`` (bool,
default false): the value function also sees what each episode drew, the policy does not
(`train.privileged`). ``previous_action`` (bool, default false): each observation also holds
the action sent at the previous step (`train.previous_action`), before any ``frame_stack``."""


def hyperparams_path(algo: str) -> Path:
    """``train/hyperparams/{algo}.yml``."""
    _check_algo(algo)
    return HYPERPARAMS_DIR / f"{algo}.yml"


def _check_algo(algo: str) -> None:
    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")


def load_hyperparams(algo: str, path: str | Path | None = None, env_id: str = ENV_ID
                     ) -> dict[str, Any]:
    """The hyperparameters of ``env_id`` in an rl-zoo3 YAML file (default: the shipped one)."""
    path = Path(path) if path is not None else hyperparams_path(algo)
    with open(path, encoding="utf-8") as f:
        table = yaml.safe_load(f)
    if not isinstance(table, dict) or env_id not in table:
        raise ValueError(f"hyperparameter file {path} has no entry for env id {env_id!r}")
    return copy.deepcopy(table[env_id])


def eval_python(text: str, what: str) -> Any:
    """Evaluate an rl-zoo3 Python string (``policy_kwargs``, ``normalize``) with only ``dict``
    and ``nn`` (torch.nn) in scope."""
    from torch import nn
    try:
        return eval(text, {"__builtins__": {}}, {"dict": dict, "nn": nn})  # noqa: S307
    except Exception as exc:  # noqa: BLE001
        raise ValueError(f"{what} {text!r} is not a valid rl-zoo3 Python expression: {exc}") from exc


def linear_schedule(initial: float) -> Callable[[float], float]:
    """Linear decay from ``initial`` to 0 over training (SB3 passes the remaining progress)."""
    def schedule(progress_remaining: float) -> float:
        return progress_remaining * initial
    return schedule


@dataclasses.dataclass
class AlgoConfig:
    """Hyperparameters split the way SB3 needs them."""

    n_envs: int
    n_timesteps: int
    policy: str
    nominal_envs: int  # training envs on the nominal vehicle (no domain randomisation)
    normalize: dict[str, Any] | None  # VecNormalize kwargs, None: no normalisation
    frame_stack: int  # observations the policy sees, newest last (1: the current one only)
    privileged_critic: bool  # the critic also sees each episode's vehicle (train.privileged)
    previous_action: bool  # the observation also holds the last action (train.previous_action)
    candidates: int  # runs trained per seed, the best kept (train.selection)
    opening_limit: dict[str, Any] | None  # {"steps": K, "bound": b, "flight_steps": F}: the
    # training envs' first K commands clipped to ±b, the agent's first F in flight
    # (baselines.OpeningLimit), or None
    algo_kwargs: dict[str, Any]  # constructor arguments, schedules and policy_kwargs built
    env_kwargs: dict[str, Any]  # plain data (see build_env_kwargs)


def parse_hyperparams(hyperparams: dict[str, Any]) -> AlgoConfig:
    """Split rl-zoo3 hyperparameters into an `AlgoConfig` (schedules, policy_kwargs evaluated)."""
    hp = copy.deepcopy(hyperparams)
    n_envs = int(hp.pop("n_envs", 1))
    n_timesteps = int(float(hp.pop("n_timesteps")))
    policy = hp.pop("policy", "MlpPolicy")
    normalize = hp.pop("normalize", False)
    frame_stack = hp.pop("frame_stack", 1)
    if isinstance(frame_stack, bool) or not isinstance(frame_stack, int) or frame_stack < 1:
        raise ValueError(f"frame_stack must be an int >= 1, got {frame_stack!r}")
    env_kwargs = hp.pop("env_kwargs", {}) or {}
    fraction = hp.pop("nominal_fraction", 0.0)
    if isinstance(fraction, bool) or not isinstance(fraction, (int, float)) \
            or not 0.0 <= fraction <= 1.0:
        raise ValueError(f"nominal_fraction must be a number in [0, 1], got {fraction!r}")
    if fraction and not env_kwargs.get("domain_randomization"):
        raise ValueError("nominal_fraction needs env_kwargs with domain_randomization (the "
                         "setting of the other envs)")
    nominal_envs = int(fraction * n_envs + 1e-9)
    candidates = hp.pop("candidates", 1)
    if isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < 1:
        raise ValueError(f"candidates must be an int >= 1, got {candidates!r}")
    opening_limit = parse_opening_limit(hp.pop("opening_limit", None))
    privileged = hp.pop("privileged_critic", False)
    if not isinstance(privileged, bool):
        raise ValueError(f"privileged_critic must be true or false, got {privileged!r}")
    if privileged and frame_stack > 1:
        raise ValueError(f"privileged_critic needs frame_stack 1 (the privileged columns follow "
                         f"one observation), got frame_stack {frame_stack}")
    previous = hp.pop("previous_action", False)
    if not isinstance(previous, bool):
        raise ValueError(f"previous_action must be true or false, got {previous!r}")
    if privileged and previous:
        raise ValueError("privileged_critic and previous_action cannot be combined (the "
                         "privileged columns follow the env's observation)")
    if privileged and policy != "MlpPolicy":
        raise ValueError(f"privileged_critic brings its own policy class; policy must be "
                         f"'MlpPolicy', got {policy!r}")
    if isinstance(normalize, str):
        normalize = eval_python(normalize, "normalize")
    if normalize is True:
        normalize = {}
    if normalize is False:
        normalize = None
    elif not isinstance(normalize, dict):
        raise ValueError(f"normalize must be a bool, a dict or a dict string, got {normalize!r}")
    else:
        normalize = dict(normalize)
        if "gamma" in hp:  # as rl-zoo3: VecNormalize's return discount = the algorithm's gamma
            normalize["gamma"] = hp["gamma"]
    if isinstance(hp.get("policy_kwargs"), str):
        hp["policy_kwargs"] = eval_python(hp["policy_kwargs"], "policy_kwargs")
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        value = hp.get(key)
        if isinstance(value, str):
            kind, _, initial = value.partition("_")
            if kind != "lin":
                raise ValueError(f"{key} must be a number or 'lin_<value>', got {value!r}")
            hp[key] = linear_schedule(float(initial))
    if "train_freq" in hp and isinstance(hp["train_freq"], list):
        hp["train_freq"] = tuple(hp["train_freq"])
    return AlgoConfig(n_envs, n_timesteps, policy, nominal_envs, normalize, frame_stack,
                      privileged, previous, candidates, opening_limit, hp, dict(env_kwargs))


def parse_opening_limit(value: Any) -> dict[str, Any] | None:
    """An ``opening_limit`` hyperparameter, checked: None, or ``{"steps": K, "bound": b}`` with
    K an int ≥ 0 and b in (0, 1] (`baselines.OpeningLimit`'s arguments), optionally with
    ``"flight_steps": F`` (an int ≥ K, default K): the training envs clip the first K commands of
    every episode, the trained agent flies with its first F clipped. Returned with all three."""
    if value is None:
        return None
    if not isinstance(value, dict) or not {"steps", "bound"} <= set(value) \
            or not set(value) <= {"steps", "bound", "flight_steps"}:
        raise ValueError(f"opening_limit must be a mapping with the keys steps and bound (and "
                         f"optionally flight_steps), e.g. {{steps: 3, bound: 0.4}}, got {value!r}")
    from baselines import OpeningLimit

    try:
        steps, bound = OpeningLimit.check(value["steps"], value["bound"])
    except ValueError as error:
        raise ValueError(f"opening_limit: {error}") from None
    flight = value.get("flight_steps", steps)
    if isinstance(flight, bool) or not isinstance(flight, int) or flight < steps:
        raise ValueError(f"opening_limit: flight_steps must be an int >= steps ({steps}), "
                         f"got {flight!r}")
    return {"steps": steps, "bound": bound, "flight_steps": flight}


# --- environment keyword arguments ----------------------------------------------------------------
def parse_env_kwargs(items: list[str] | None) -> dict[str, Any]:
    """``["k=v", "reward_weights.alpha_margin=0.7", ...]`` → nested plain dict (values read as
    YAML scalars: numbers, booleans, strings, ``.inf``)."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--env-kwargs items must look like key=value, got {item!r}")
        value = yaml.safe_load(text) if text else None
        head, dot, field = key.partition(".")
        if dot:
            if head not in DATACLASS_KWARGS:
                raise ValueError(f"--env-kwargs {item!r}: only {sorted(DATACLASS_KWARGS)} take "
                                 f"dotted fields, got {head!r}")
            out.setdefault(head, {})[field] = value
        else:
            out[key] = value
    return out


def _tuples(value: Any) -> Any:
    return tuple(_tuples(v) for v in value) if isinstance(value, (list, tuple)) else value


def build_env_kwargs(spec: dict[str, Any] | None) -> dict[str, Any]:
    """Plain env kwargs → ``gym.make`` kwargs (dict-valued dataclass kwargs built; dataclass
    instances passed through)."""
    out: dict[str, Any] = {}
    for key, value in (spec or {}).items():
        cls = DATACLASS_KWARGS.get(key)
        if cls is not None and isinstance(value, dict):
            names = {f.name for f in dataclasses.fields(cls)}
            bad = set(value) - names
            if bad:
                raise ValueError(f"env kwarg {key!r}: unknown {cls.__name__} field(s) "
                                 f"{sorted(bad)}; allowed: {sorted(names)}")
            value = cls(**{k: _tuples(v) for k, v in value.items()})
        out[key] = value
    return out


def plain_env_kwargs(kwargs: dict[str, Any] | None) -> dict[str, Any]:
    """The inverse of `build_env_kwargs`: dataclass values as dicts of their non-default fields
    (so a config file stays short and YAML-able)."""
    out: dict[str, Any] = {}
    for key, value in (kwargs or {}).items():
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            default = type(value)()
            value = {f.name: _lists(getattr(value, f.name)) for f in dataclasses.fields(value)
                     if getattr(value, f.name) != getattr(default, f.name)}
        out[key] = value
    return out


def _lists(value: Any) -> Any:
    return [_lists(v) for v in value] if isinstance(value, tuple) else value
