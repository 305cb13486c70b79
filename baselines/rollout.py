"""Closed-loop episodes of a controller and their metrics, batched over episodes.

Two runners, one result type:

* `run_episodes`: N gymnasium environments (``gym.make`` or any factory) stepped in lockstep, one
  batched ``predict`` per control instant. The reference: it is the environment itself.
* `simulate`: the same loop on the environment's own batched core (``env.unwrapped.plant`` and
  ``env.unwrapped.task``, the code ``SupercavDepthEnv.step`` calls), one (7, N) state for all
  episodes, so that many gain sets times many seeds run at once (the tuner's use). Start states
  come from ``env.reset(seed=...)`` itself. It repeats the environment's step (clip, command,
  plant step, error integral, termination) but not the reward; tests check that both runners
  agree.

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

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import gymnasium as gym
import numpy as np

from supercav_env.dynamics import ALPHA, Y
from supercav_env.task import TERMINATION_CAUSES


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


def run_episodes(
    controller: Any,
    seeds: Sequence[int] | int,
    make_env: Callable[[], gym.Env] | None = None,
    options: dict[str, Any] | None = None,
) -> Rollout:
    """Run one episode per seed of ``make_env()`` (default ``gym.make("SupercavDepth-v0")``) in
    lockstep, with one batched ``controller.predict`` per control instant (state passed back,
    ``episode_start`` true at the first instant).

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
    n_steps = base.task.n_steps
    rec = _Recorder(n_steps, len(envs))
    obs = []
    for i, (env, seed) in enumerate(zip(envs, seeds)):
        o, info = env.reset(seed=seed, options=options)
        obs.append(o)
        rec.depth_error[0, i], rec.alpha[0, i] = info["depth_error"], info["alpha"]
    obs_batch = np.stack(obs)
    active = np.ones(len(envs), dtype=bool)
    state, start = None, np.ones(len(envs), dtype=bool)
    for k in range(n_steps):
        actions, state = controller.predict(obs_batch, state=state, episode_start=start,
                                            deterministic=True)
        start = np.zeros(len(envs), dtype=bool)
        for i in np.flatnonzero(active):
            o, _, terminated, truncated, info = envs[i].step(actions[i])
            obs_batch[i] = o
            rec.action[k, i] = float(actions[i, 0])
            rec.depth_error[k + 1, i], rec.alpha[k + 1, i] = info["depth_error"], info["alpha"]
            rec.alpha_peak[k, i] = info["alpha_peak"]
            if terminated or truncated:
                active[i] = False
                rec.length[i] = k + 1
                rec.termination[i] = info["termination"]
        if not active.any():
            break
    for env in envs:
        env.close()
    return rec.done(base.params, base.control_period)


def simulate(
    controller: Any,
    env: gym.Env,
    seeds: Sequence[int] | int,
    options: dict[str, Any] | None = None,
    repeat: int = 1,
) -> Rollout:
    """The episodes of `run_episodes` on the environment's batched core, all at once.

    Column j of the batch is seed ``seeds[j % len(seeds)]``; ``repeat`` tiles the seeds so that a
    controller with (repeat · len(seeds),) array gains runs every gain set on every seed (gain set
    j // len(seeds)). ``env`` is reset once per seed to draw the start states (and left in the
    last one). Observation noise is not supported (it is drawn inside ``env.step``).
    """
    base = env.unwrapped
    if base.observation_noise:
        raise ValueError("simulate does not support observation_noise > 0; use run_episodes")
    seeds = _seeds(seeds)
    task, plant = base.task, base.plant
    columns = []
    for seed in seeds:
        base.reset(seed=seed, options=options)
        columns.append(base.state)
    state = np.tile(np.stack(columns, axis=1), (1, repeat))
    n = state.shape[1]
    rec = _Recorder(task.n_steps, n)
    rec.depth_error[0] = -state[Y] - task.target_depth
    rec.alpha[0] = state[ALPHA]
    integral = np.zeros(n)
    active = np.ones(n, dtype=bool)
    ctrl_state, start = None, np.ones(n, dtype=bool)
    for k in range(task.n_steps):
        obs = task.observe(state, integral).astype(np.float32)
        actions, ctrl_state = controller.predict(obs, state=ctrl_state, episode_start=start,
                                                 deterministic=True)
        start = np.zeros(n, dtype=bool)
        a = np.clip(np.asarray(actions, dtype=np.float64)[:, 0], -1.0, 1.0)
        new, peak = plant.step(state, task.command(a), np.full(n, k * task.control_period))
        new_integral = task.integrate_error(integral, new)
        cause = task.termination(new, peak)
        idx = np.flatnonzero(active)
        state[:, idx], integral[idx] = new[:, idx], new_integral[idx]
        rec.action[k, idx] = a[idx]
        rec.alpha_peak[k, idx] = peak[idx]
        rec.depth_error[k + 1, idx] = -new[Y, idx] - task.target_depth
        rec.alpha[k + 1, idx] = new[ALPHA, idx]
        ended = active & ((cause >= 0) | (k + 1 >= task.n_steps))
        for i in np.flatnonzero(ended):
            rec.length[i] = k + 1
            rec.termination[i] = TERMINATION_CAUSES[cause[i]] if cause[i] >= 0 else None
        active &= ~ended
        if not active.any():
            break
    return rec.done(base.params, base.control_period)
