"""Closed-loop episodes of a controller and their metrics, batched over episodes.

Two runners, one result type:

* `run_episodes`: N gymnasium environments (``gym.make`` or any factory) stepped in lockstep, one
  batched ``predict`` per control instant. The reference: it is the environment itself.
* `simulate`: the same episodes in one native vector env (``SupercavDepthVectorEnv``, the same
  physics core batched over a (7, N) state; `vector_lockstep`), so that many gain sets times many
  seeds run at once (the tuner's use); tests check that both runners give the same bits.

Metrics (per episode, `Rollout.metrics`):

* ``rms_depth_error`` (m): RMS of h − h_c over the control instants after each step (not the
  start).
* ``final_abs_depth_error`` (m): |h − h_c| at the last control instant.
* ``worst_alpha_ratio`` (-): the largest |α| within any step (``info["alpha_peak"]``, 1 ms
  samples) over α_S.
* ``switches_per_second`` (1/s): reversals of the rudder command's side of the nominal trim
  (sign of the action, zeros skipped) per second of episode time.
* ``alpha_limit`` (bool): the episode ended by the α-limit termination; ``termination`` the cause.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from supercav_env import termination_name


def ended_by(code: int) -> str | None:
    """The name of a step's termination code (``info["termination"]``), None for 0 (running or
    truncated): what the records here keep per episode."""
    return termination_name(int(code)) if code else None


@dataclass(frozen=True)
class Rollout:
    """Trajectories of N episodes sampled at the control instants; NaN after an episode ends.

    Arrays are (T + 1, N) for instants 0..T (``depth_error`` m, ``alpha`` rad) or (T, N) for steps
    (``alpha_peak`` rad, ``action`` -); ``length`` (N,) steps; ``termination`` (N,) cause or None.
    """

    depth_error: np.ndarray
    alpha: np.ndarray
    alpha_peak: np.ndarray
    action: np.ndarray
    length: np.ndarray
    termination: tuple[str | None, ...]
    control_period: float
    alpha_limit: float

    def metrics(self) -> dict[str, np.ndarray]:
        """Per-episode metrics, each (N,) (see the module docstring)."""
        n_steps = self.action.shape[0]
        cols = np.arange(self.length.size)
        err = self.depth_error[1:]
        valid = np.arange(n_steps)[:, None] < self.length[None, :]
        rms = np.sqrt(np.sum(np.where(valid, err * err, 0.0), axis=0) / self.length)
        final = np.abs(self.depth_error[self.length, cols])
        worst = np.nanmax(np.where(valid, self.alpha_peak, np.nan), axis=0) / self.alpha_limit
        return {
            "rms_depth_error": rms,
            "final_abs_depth_error": final,
            "worst_alpha_ratio": worst,
            "switches_per_second": switches(self.action, self.length) / (
                self.length * self.control_period),
            "alpha_limit": np.array([t == "alpha_limit" for t in self.termination]),
        }

    def summary(self) -> dict[str, float]:
        """Batch summary: mean/std of the RMS depth error, worst α ratio, mean switches/s,
        α-limit count and the mean final |depth error|."""
        m = self.metrics()
        return {
            "rms_depth_error_mean": float(np.mean(m["rms_depth_error"])),
            "rms_depth_error_std": float(np.std(m["rms_depth_error"])),
            "rms_depth_error_max": float(np.max(m["rms_depth_error"])),
            "final_abs_depth_error_max": float(np.max(m["final_abs_depth_error"])),
            "worst_alpha_ratio": float(np.max(m["worst_alpha_ratio"])),
            "switches_per_second_mean": float(np.mean(m["switches_per_second"])),
            "alpha_limit_count": int(np.sum(m["alpha_limit"])),
            "episodes": int(self.length.size),
        }


def switches(action: np.ndarray, length: np.ndarray) -> np.ndarray:
    """(N,) count of sign reversals of the (T, N) actions within each episode's length; steps with
    action exactly 0 keep the previous side."""
    n_steps, n = action.shape
    valid = np.arange(n_steps)[:, None] < length[None, :]
    side = np.where(valid, np.sign(np.nan_to_num(action)), 0.0)
    # carry the last nonzero side forward over zeros
    idx = np.where(side != 0, np.arange(n_steps)[:, None], 0)
    idx = np.maximum.accumulate(idx, axis=0)
    filled = side[idx, np.arange(n)[None, :]]
    return np.sum(filled[1:] * filled[:-1] < 0, axis=0)


class _Recorder:
    def __init__(self, n_steps: int, n: int) -> None:
        self.depth_error = np.full((n_steps + 1, n), np.nan)
        self.alpha = np.full((n_steps + 1, n), np.nan)
        self.alpha_peak = np.full((n_steps, n), np.nan)
        self.action = np.full((n_steps, n), np.nan)
        self.length = np.zeros(n, dtype=int)
        self.termination: list[str | None] = [None] * n

    def done(self, params: Any, control_period: float) -> Rollout:
        return Rollout(self.depth_error, self.alpha, self.alpha_peak, self.action, self.length,
                       tuple(self.termination), control_period, params.alpha_limit)


def _seeds(seeds: Sequence[int] | int) -> list[int]:
    if isinstance(seeds, (int, np.integer)):
        return list(range(int(seeds)))
    return [int(s) for s in seeds]


def lockstep(
    policy: Any,
    envs: Sequence[gym.Env],
    seeds: Sequence[int],
    options: dict[str, Any] | None = None,
    deterministic: bool = True,
) -> Iterator[tuple[int, int, float, float, dict[str, Any]]]:
    """Step one episode per env in lockstep, one batched ``policy.predict`` per control instant
    (its state passed back, ``episode_start`` true at the first instant), until every episode
    ended. Yields ``(k, i, action, reward, info)``: k = −1 with the reset info (action and reward
    NaN), then k = 0, 1, ... for each step of episode i while it runs. The single-env episode
    loop (`run_episodes` consumes it): the reference `vector_lockstep` is tested against."""
    n = len(envs)
    obs = []
    for i, (env, seed) in enumerate(zip(envs, seeds)):
        o, info = env.reset(seed=seed, options=options)
        obs.append(o)
        yield -1, i, math.nan, math.nan, info
    obs_batch = np.stack(obs)
    active = np.ones(n, dtype=bool)
    state, start = None, np.ones(n, dtype=bool)
    k = 0
    while active.any():
        actions, state = policy.predict(obs_batch, state=state, episode_start=start,
                                        deterministic=deterministic)
        actions = np.asarray(actions, dtype=np.float32).reshape(n, 1)
        start = np.zeros(n, dtype=bool)
        for i in np.flatnonzero(active):
            o, reward, terminated, truncated, info = envs[i].step(actions[i])
            obs_batch[i] = o
            active[i] = not (terminated or truncated)
            yield k, i, float(actions[i, 0]), float(reward), info
        k += 1


def run_episodes(
    controller: Any,
    seeds: Sequence[int] | int,
    make_env: Callable[[], gym.Env] | None = None,
    options: dict[str, Any] | None = None,
) -> Rollout:
    """Run one episode per seed of ``make_env()`` (default ``gym.make("SupercavDepth-v0")``) in
    lockstep (`lockstep`), deterministic actions.

    Args:
        controller: anything with the stable-baselines3 ``predict`` contract.
        seeds: the reset seeds, or an int n for seeds 0..n−1.
        make_env: a factory of fresh environments, one per episode.
        options: ``reset`` options, for every episode.
    """
    seeds = _seeds(seeds)
    if make_env is None:
        make_env = lambda: gym.make("SupercavDepth-v0")  # noqa: E731
    envs = [make_env() for _ in seeds]
    base = envs[0].unwrapped
    rec = _Recorder(base.task.n_steps, len(envs))
    try:
        for k, i, action, _, info in lockstep(controller, envs, seeds, options):
            rec.depth_error[k + 1, i], rec.alpha[k + 1, i] = info["depth_error"], info["alpha"]
            if k < 0:
                continue
            rec.action[k, i] = action
            rec.alpha_peak[k, i] = info["alpha_peak"]
            if info["termination"] or k + 1 >= base.task.n_steps:
                rec.length[i] = k + 1
                rec.termination[i] = ended_by(info["termination"])
    finally:
        for env in envs:
            env.close()
    return rec.done(base.params, base.control_period)


def vector_lockstep(
    policy: Any,
    venv: gym.vector.VectorEnv,
    seeds: Sequence[int],
    options: dict[str, Any] | None = None,
    deterministic: bool = True,
) -> Iterator[tuple[int, np.ndarray, Any, Any, Any, dict[str, Any]]]:
    """The episodes of `lockstep` in one native vector env ``venv`` (its column i reset with
    ``seeds[i]``: the same physics core, batched, with the single envs' bits), one batched
    ``predict`` per control instant, until every column's first episode ended. Yields
    ``(k, rows, actions, reward, done, info)``: k = −1 with the reset info (the others None),
    then k = 0, 1, ... with the columns ``rows`` whose episode ran in step k, the (N, 1) float32
    actions sent, and the step's (N,) rewards, ends (terminated or truncated) and infos. A column
    whose episode ended is stepped on (the vector env autoresets it) and no longer listed. The
    one vector-env episode loop: `simulate` and ``train.evaluation.run_trajectories`` consume it."""
    n = venv.num_envs
    if len(seeds) != n:
        raise ValueError(f"seeds must have one seed per env ({n}), got {len(seeds)}")
    obs, info = venv.reset(seed=[int(s) for s in seeds], options=options)
    yield -1, np.arange(n), None, None, None, info
    active = np.ones(n, dtype=bool)
    state, start = None, np.ones(n, dtype=bool)
    k = 0
    while active.any():
        actions, state = policy.predict(obs, state=state, episode_start=start,
                                        deterministic=deterministic)
        actions = np.asarray(actions, dtype=np.float32).reshape(n, 1)
        start = np.zeros(n, dtype=bool)
        obs, reward, terminated, truncated, info = venv.step(actions)
        done = terminated | truncated
        yield k, np.flatnonzero(active), actions, reward, done, info
        active &= ~done
        k += 1


def simulate(
    controller: Any,
    env: gym.Env,
    seeds: Sequence[int] | int,
    options: dict[str, Any] | None = None,
    repeat: int = 1,
) -> Rollout:
    """The episodes of `run_episodes`, all at once in the native vector env built like ``env``
    (``gym.make_vec`` of its id and kwargs: the same physics core, batched; `vector_lockstep`).

    Column j of the batch is seed ``seeds[j % len(seeds)]``; ``repeat`` tiles the seeds so that a
    controller with (repeat · len(seeds),) array gains runs every gain set on every seed (gain set
    j // len(seeds)). Each column is recorded until its first episode ends.
    """
    if env.spec is None:
        raise ValueError("simulate needs an env made by gym.make (it rebuilds it as a vector env)")
    seeds = _seeds(seeds) * repeat
    n = len(seeds)
    venv = gym.make_vec(env.spec.id, num_envs=n, vectorization_mode="vector_entry_point",
                        **env.spec.kwargs)
    base = venv.unwrapped
    rec = _Recorder(base.task.n_steps, n)
    try:
        for k, rows, actions, _, done, info in vector_lockstep(controller, venv, seeds, options):
            rec.depth_error[k + 1, rows] = info["depth_error"][rows]
            rec.alpha[k + 1, rows] = info["alpha"][rows]
            if k < 0:
                continue
            rec.action[k, rows] = actions[rows, 0]
            rec.alpha_peak[k, rows] = info["alpha_peak"][rows]
            for i in rows[done[rows]]:
                rec.length[i] = k + 1
                rec.termination[i] = ended_by(info["termination"][i])
    finally:
        venv.close()
    return rec.done(base.params, base.control_period)
