"""Seeded closed-loop episodes of any controller and the benchmark metrics computed on them.

`run_trajectories` steps the episodes in one native vector env
(``gym.make_vec("SupercavDepth-v0", vectorization_mode="vector_entry_point", **env_kwargs)``,
`baselines.rollout.vector_lockstep`), with one batched ``predict`` per control instant (the
controller's ``state`` passed back, ``episode_start`` true at the first instant), and records
everything the metrics and the figures need. Episode i is the episode of
``gym.make("SupercavDepth-v0", **env_kwargs).reset(seed=seed + i)``, bit for bit (the vector
env's column i, reset with that seed; tests check both): one seed per episode, so any two
controllers see exactly the same starts (and the same randomised parameters, where the scenario
randomises them). SB3's `evaluate_policy` cannot do this (it seeds a vectorised env once and lets
the streams run on); the classical baselines' tests check that this loop and `evaluate_policy`
give the same returns.

Metrics (per episode, `episode_metrics`; SI units):

=====================  ======  ========================================================================
name                   unit    meaning
=====================  ======  ========================================================================
rms_depth_error        m       RMS of h − h_c over the control instants after each step (not the start)
final_abs_depth_error  m       |h − h_c| at the episode's last control instant
worst_alpha_ratio      -       max over the episode of ``info["alpha_peak"]`` (largest |α| inside a step,
                               1 ms samples) / α_S; ≥ 1 means the limit was crossed
alpha_limit_rate       -       1 if the episode ended by "alpha_limit", else 0 (mean: the rate)
broach_rate            -       1 if it ended by "broach", else 0
depth_limit_rate       -       1 if it ended by "depth_limit", else 0
rudder_tv_per_s        rad/s   total variation Σ|k_c(t_k) − k_c(t_{k−1})| of the rudder command per second
                               of episode, starting from the rudder at reset
switches_per_s         1/s     reversals of the command's side of the nominal trim (sign of the action,
                               zeros keep the previous side) per second of episode
mean_return            -       the episode's undiscounted return (sum of rewards)
episode_time           s       length of the episode
=====================  ======  ========================================================================

`summarize` gives, for each metric, the mean, the standard deviation (ddof 0), the half-width
of a 95 % confidence interval of the mean (1.96 σ / √n, normal approximation) and the maximum
over episodes, plus ``episodes``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.rollout import ended_by, switches, vector_lockstep
from supercav_env import ENV_ID

METRIC_NAMES = (
    "rms_depth_error", "final_abs_depth_error", "worst_alpha_ratio", "alpha_limit_rate",
    "broach_rate", "depth_limit_rate", "rudder_tv_per_s", "switches_per_s", "mean_return",
    "episode_time",
)
"""Per-episode metrics, in table order (see the module docstring)."""

_INSTANT_INFOS = ("depth_error", "alpha", "theta", "rudder", "rudder_command")
"""The infos recorded at every control instant (`Trajectories`' (T + 1, N) arrays)."""
_STEP_RECORDS = ("alpha_peak", "action", "reward")
"""What is recorded at every step (`Trajectories`' (T, N) arrays)."""

CI95_Z = 1.959964
"""-: two-sided 95 % quantile of the standard normal, for the confidence half-width."""


@dataclass(frozen=True)
class Trajectories:
    """N episodes sampled at the control instants; NaN after an episode has ended.

    Arrays of shape (T + 1, N), instants 0..T: ``depth_error`` (m, h − h_c), ``alpha`` (rad),
    ``theta`` (rad), ``rudder`` (rad, actual deflection k), ``rudder_command`` (rad, k_c; at
    instant 0 the rudder at reset). Shape (T, N), steps 1..T: ``alpha_peak`` (rad, largest |α|
    within the step), ``action`` (-, clipped to [−1, 1]), ``reward`` (-). ``length`` (N,) steps
    run; ``termination`` (N,) cause or None; ``seeds`` (N,) reset seeds.
    """

    depth_error: np.ndarray
    alpha: np.ndarray
    theta: np.ndarray
    rudder: np.ndarray
    rudder_command: np.ndarray
    alpha_peak: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    length: np.ndarray
    termination: tuple[str | None, ...]
    seeds: tuple[int, ...]
    control_period: float  # s
    alpha_limit: float  # α_S, rad
    target_depth: float  # m
    k_0: float = field(default=0.0)  # rad, nominal trim rudder

    @property
    def episodes(self) -> int:
        return int(self.length.size)

    def time(self) -> np.ndarray:
        """(T + 1,) control instants, s."""
        return np.arange(self.depth_error.shape[0]) * self.control_period

    def episode(self, i: int) -> dict[str, np.ndarray]:
        """Episode ``i`` cut to its length: instants arrays (L + 1,), step arrays (L,)."""
        n = int(self.length[i])
        out = {"time": self.time()[: n + 1]}
        for name in _INSTANT_INFOS:
            out[name] = getattr(self, name)[: n + 1, i]
        for name in _STEP_RECORDS:
            out[name] = getattr(self, name)[:n, i]
        return out


def run_trajectories(
    policy: Any,
    episodes: int = 100,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    deterministic: bool = True,
) -> Trajectories:
    """Run ``episodes`` seeded episodes (seeds ``seed .. seed + episodes − 1``) of ``policy``.

    Args:
        policy: anything with the stable-baselines3 ``predict`` contract on raw environment
            observations (a classical controller, or `train.policies.SB3Policy`).
        episodes: number of episodes, ≥ 1.
        seed: reset seed of the first episode.
        env_kwargs: keyword arguments of ``gym.make("SupercavDepth-v0", ...)``.
        deterministic: passed to ``predict``.
    """
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"episodes must be an int >= 1, got {episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an int >= 0, got {seed!r}")
    env_kwargs = dict(env_kwargs or {})
    seeds = tuple(range(int(seed), int(seed) + int(episodes)))
    venv = gym.make_vec(ENV_ID, num_envs=len(seeds), vectorization_mode="vector_entry_point",
                        **env_kwargs)
    base = venv.unwrapped
    n_steps, n = base.task.n_steps, len(seeds)
    shape_i, shape_s = (n_steps + 1, n), (n_steps, n)
    rec = {name: np.full(shape_i, np.nan) for name in _INSTANT_INFOS}
    rec.update({name: np.full(shape_s, np.nan) for name in _STEP_RECORDS})
    length = np.zeros(n, dtype=int)
    termination: list[str | None] = [None] * n

    try:
        for k, rows, actions, reward, done, info in vector_lockstep(
                policy, venv, seeds, deterministic=deterministic):
            for name in _INSTANT_INFOS:
                rec[name][k + 1, rows] = info[name][rows]
            if k < 0:
                continue
            rec["action"][k, rows] = np.clip(actions[rows, 0], -1.0, 1.0)
            rec["alpha_peak"][k, rows] = info["alpha_peak"][rows]
            rec["reward"][k, rows] = reward[rows]
            for i in rows[done[rows]]:
                length[i] = k + 1
                termination[i] = ended_by(info["termination"][i])
    finally:
        venv.close()
    return Trajectories(
        **rec, length=length, termination=tuple(termination), seeds=seeds,
        control_period=float(base.control_period), alpha_limit=float(base.params.alpha_limit),
        target_depth=float(base.target_depth), k_0=float(base.task.k_0))


def episode_metrics(traj: Trajectories) -> dict[str, np.ndarray]:
    """Per-episode metrics (see the module docstring), each an (N,) float array."""
    n_steps = traj.action.shape[0]
    length = traj.length
    if np.any(length < 1):
        raise ValueError(f"every episode must have run at least one step, got lengths {length}")
    cols = np.arange(length.size)
    valid = np.arange(n_steps)[:, None] < length[None, :]  # (T, N) steps inside each episode
    err = np.where(valid, traj.depth_error[1:], 0.0)
    duration = length * traj.control_period
    command = traj.rudder_command
    tv = np.sum(np.where(valid, np.abs(np.diff(command, axis=0)), 0.0), axis=0)
    cause = np.array(traj.termination, dtype=object)
    return {
        "rms_depth_error": np.sqrt(np.sum(err * err, axis=0) / length),
        "final_abs_depth_error": np.abs(traj.depth_error[length, cols]),
        "worst_alpha_ratio": np.max(np.where(valid, traj.alpha_peak, -np.inf), axis=0)
        / traj.alpha_limit,
        "alpha_limit_rate": (cause == "alpha_limit").astype(float),
        "broach_rate": (cause == "broach").astype(float),
        "depth_limit_rate": (cause == "depth_limit").astype(float),
        "rudder_tv_per_s": tv / duration,
        "switches_per_s": switches(np.where(valid, traj.action, np.nan), length) / duration,
        "mean_return": np.sum(np.where(valid, traj.reward, 0.0), axis=0),
        "episode_time": duration.astype(float),
    }


def summarize(metrics: dict[str, np.ndarray]) -> dict[str, float | int]:
    """``{name}_mean``, ``{name}_std``, ``{name}_ci95`` (half-width of the 95 % confidence
    interval of the mean, 1.96 σ/√n) and ``{name}_max`` for each per-episode metric, and
    ``episodes``."""
    out: dict[str, float | int] = {}
    n = None
    for name, values in metrics.items():
        values = np.asarray(values, dtype=float)
        n = values.size
        std = float(np.std(values))
        out[f"{name}_mean"] = float(np.mean(values))
        out[f"{name}_std"] = std
        out[f"{name}_ci95"] = CI95_Z * std / math.sqrt(n)
        out[f"{name}_max"] = float(np.max(values))
    out["episodes"] = int(n or 0)
    return out


@dataclass(frozen=True)
class Evaluation:
    """What `train.evaluate` returns: the summary, the per-episode metrics and the trajectories."""

    summary: dict[str, float | int]
    metrics: dict[str, np.ndarray]
    trajectories: Trajectories

    def __getitem__(self, key: str) -> float | int:
        return self.summary[key]


def evaluate(
    policy: Any,
    episodes: int = 100,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
) -> Evaluation:
    """Benchmark metrics of ``policy`` over seeded episodes (seeds ``seed .. seed+episodes−1``).

    Args:
        policy: a `train.load_policy` spec string (built on the env of ``env_kwargs``, so a
            classical controller knows that scenario's nominal model), or any object with the
            stable-baselines3 ``predict`` contract on raw observations.
        episodes: number of episodes.
        seed: seed of the first episode; the benchmark's default range 0..99 is disjoint from the
            training streams (see `train.training`).
        env_kwargs: ``gym.make`` keyword arguments (a scenario, see `train.benchmark.SCENARIOS`).

    Returns:
        An `Evaluation`; ``result["rms_depth_error_mean"]`` etc. index its summary.
    """
    if isinstance(policy, str):
        from .policies import load_policy
        policy = load_policy(policy, env=gym.make(ENV_ID, **dict(env_kwargs or {})))
    traj = run_trajectories(policy, episodes, seed, env_kwargs)
    metrics = episode_metrics(traj)
    return Evaluation(summarize(metrics), metrics, traj)
