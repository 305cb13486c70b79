"""The depth-holding task: observation scaling, reward and episode end, batched over N vehicles.

Shared by ``SupercavDepthEnv`` (a batch of one) and the vector environment, so both compute the
same numbers. Physics stays in SI units in ``dynamics``; scaling happens here, at the
observation/action boundary only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import dynamics, kernels
from .params import DEPTH_BAND, INTEGRAL_LIMIT, OBSERVATION_BOUND, RewardWeights, VehicleParams

OBSERVATION_NAMES = (
    "depth_error", "depth_rate", "theta", "alpha", "omega", "rudder", "depth_error_integral",
)
"""Order of the observation components (see ``Task.observation_table``)."""

TERMINATION_CAUSES = ("none", "alpha_limit", "broach", "depth_limit")
"""Names of the termination codes: ``info["termination"]`` is an integer index into this tuple
(0: the episode has not terminated, which includes truncation)."""


def termination_name(code: int | np.ndarray) -> str | np.ndarray:
    """The name of a termination code (``info["termination"]``), or an array of names for an
    array of codes (a vector env's infos): ``termination_name(1) == "alpha_limit"``."""
    codes = np.asarray(code)
    if codes.dtype.kind not in "iu" or codes.size and (codes.min() < 0
                                                       or codes.max() >= len(TERMINATION_CAUSES)):
        raise ValueError(f"code must be integers in 0..{len(TERMINATION_CAUSES) - 1} "
                         f"(TERMINATION_CAUSES), got {code!r}")
    names = np.array(TERMINATION_CAUSES)[codes]
    return str(names) if names.ndim == 0 else names

INFO_ROWS = ("depth", "depth_error", "alpha", "alpha_peak", "theta", "omega", "rudder",
             "rudder_command", "weight", "speed", "time")
"""The float infos of a step, in the order of the info dict."""
STATE_INFOS = {"alpha": dynamics.ALPHA, "theta": dynamics.THETA, "omega": dynamics.OMEGA,
               "rudder": dynamics.RUDDER, "weight": dynamics.WEIGHT, "speed": dynamics.SPEED}
"""The infos that are rows of the state after the step (the vector env shows them as read-only
views of its state array rather than copies)."""
COMPUTED_INFOS = tuple(key for key in INFO_ROWS if key not in STATE_INFOS)
"""The other float infos: rows 0.. of the step kernel's info array, in this order."""
REWARD_TERMS = ("depth", "alpha", "rudder_rate", "termination")
"""``info["reward_terms"]`` keys; rows len(COMPUTED_INFOS) + i of the info array."""
N_INFO_ROWS = len(COMPUTED_INFOS) + len(REWARD_TERMS)

REFERENCE_PERIOD = 0.02
"""s: the per-step reward terms are scaled by control_period / REFERENCE_PERIOD, so a return is
comparable between control periods (the sum approximates an integral over time / 20 ms)."""


@dataclass(frozen=True)
class Task:
    """Nominal quantities of one task configuration and the batched maps built on them."""

    params: VehicleParams
    control_period: float
    target_depth: float
    n_steps: int
    reward_weights: RewardWeights
    terminate_on_alpha_limit: bool = True
    target_schedule: tuple[tuple[float, float], ...] | None = None
    """((time s, depth m), ...): the target steps to each depth at its time (the first at 0 s,
    equal to ``target_depth``); None: ``target_depth`` throughout."""

    def __post_init__(self) -> None:
        alpha_0, k_0 = dynamics.trim(self.params)
        object.__setattr__(self, "alpha_0", float(alpha_0))
        object.__setattr__(self, "k_0", float(k_0))
        object.__setattr__(self, "k_auth", self.params.rudder_authority)
        p = self.params
        # physical value = scale * observation (+ offset)
        scale = np.array([0.5, 1.0, p.alpha_limit, p.alpha_limit, 0.5, p.rudder_authority, 1.0])
        offset = np.array([0.0, 0.0, 0.0, 0.0, 0.0, float(k_0), 0.0])
        object.__setattr__(self, "obs_scale", scale)
        object.__setattr__(self, "obs_offset", offset)
        w = self.reward_weights
        dt_ratio = self.control_period / REFERENCE_PERIOD
        object.__setattr__(self, "dt_ratio", dt_ratio)
        # The largest cost one step can have; the termination penalty charges it for every step
        # left (times termination_weight, 1 by default), so ending an episode early never pays.
        root_cap = math.sqrt(w.depth_cap)
        worst = (w.depth_cap + w.depth_linear * root_cap + w.alpha_weight
                 + 4.0 * w.rudder_rate_weight) * dt_ratio
        object.__setattr__(self, "worst_step_cost", worst)
        worst = worst * w.termination_weight  # exact at the default 1.0
        consts = kernels.task_constants(
            dt=self.control_period, integral_limit=INTEGRAL_LIMIT, alpha_limit=p.alpha_limit,
            body_radius=p.body_radius, depth_band=DEPTH_BAND,
            terminate_alpha=float(self.terminate_on_alpha_limit), n_steps=float(self.n_steps),
            depth_scale=w.depth_scale, depth_cap=w.depth_cap, depth_linear=w.depth_linear,
            depth_root_cap=root_cap, alpha_margin=w.alpha_margin,
            alpha_weight=w.alpha_weight, rate_weight=w.rudder_rate_weight, dt_ratio=dt_ratio,
            worst=worst, bound=OBSERVATION_BOUND, k0=float(k_0), kauth=p.rudder_authority,
            inv_depth_scale=1.0 / w.depth_scale, inv_alpha_limit=1.0 / p.alpha_limit,
            inv_margin_span=1.0 / (1.0 - w.alpha_margin),
            inv_scale=tuple(float(x) for x in 1.0 / scale),  # the kernels multiply by these
            offset=tuple(float(x) for x in offset))
        object.__setattr__(self, "consts", consts)

    # --- target -------------------------------------------------------------------------------
    def target_at(self, time: np.ndarray) -> np.ndarray | float:
        """Target depth (m) at times ``time`` (s): the last schedule entry at or before each."""
        if self.target_schedule is None:
            return self.target_depth
        times = np.array([t for t, _ in self.target_schedule])
        depths = np.array([d for _, d in self.target_schedule])
        return depths[np.searchsorted(times, time, side="right") - 1]

    def target_at_one(self, time: float) -> float:
        """``target_at`` for one time, as a float."""
        if self.target_schedule is None:
            return self.target_depth
        target = self.target_depth
        for t, depth in self.target_schedule:
            if t <= time:
                target = depth
        return target

    # --- action --------------------------------------------------------------------------------
    def command(self, action: np.ndarray) -> np.ndarray:
        """Rudder command k_c = k_0 + a k_auth, rad, for actions a already clipped to [−1, 1]."""
        return self.k_0 + action * self.params.rudder_authority

    # --- observation ---------------------------------------------------------------------------
    def observe(self, state: np.ndarray, integral: np.ndarray,
                target: np.ndarray | float | None = None) -> np.ndarray:
        """(N, 7) float32 scaled observation of a (N_STATE, N) state and (N,) error integral
        ∫(h − h_c) dt, clipped to ±OBSERVATION_BOUND (the step kernel's own observation; the
        transposed view of a (7, N) array, as Gymnasium's CartPoleVectorEnv returns its own).
        A non-finite state raises FloatingPointError (never clipped away)."""
        n = state.shape[1]
        target = self.target_depth if target is None else target
        obs = np.empty((len(OBSERVATION_NAMES), n), dtype=np.float32)
        # Writeable C arrays (copies only where needed), so that the kernel compiles once.
        if not kernels.observe(np.require(state, float, "CW"),
                               np.require(np.broadcast_to(integral, (n,)), float, "CW"),
                               np.require(np.broadcast_to(target, (n,)), float, "CW"),
                               self.consts, obs):
            raise FloatingPointError(f"the physics produced a non-finite state {state.T}")
        return obs.T

    def decode(self, observation: np.ndarray) -> dict[str, np.ndarray]:
        """Physical quantities (SI) by name from scaled observations of shape (..., 7)."""
        obs = np.asarray(observation, dtype=float)
        if obs.shape[-1:] != (len(OBSERVATION_NAMES),):
            raise ValueError(
                f"observation must have a last axis of length {len(OBSERVATION_NAMES)}, "
                f"got shape {obs.shape}"
            )
        physical = obs * self.obs_scale + self.obs_offset
        return {name: physical[..., i] for i, name in enumerate(OBSERVATION_NAMES)}

    def observation_table(self) -> list[tuple[str, str, str, float, float]]:
        """Rows (name, definition, unit, scale, offset): physical = scale * obs + offset."""
        meaning = (
            ("h − h_c, depth below target", "m"), ("ḣ = −vΘ, depth rate", "m/s"),
            ("θ, pitch", "rad"), ("α, angle of attack", "rad"), ("ω_z, pitch rate", "rad/s"),
            ("k, head-rudder deflection", "rad"), ("∫(h − h_c) dt, clipped", "m·s"),
        )
        return [(n, d, u, float(s), float(o)) for n, (d, u), s, o in
                zip(OBSERVATION_NAMES, meaning, self.obs_scale, self.obs_offset)]

    # --- reward and episode end ------------------------------------------------------------------
    def step(self, state: np.ndarray, peak: np.ndarray, action: np.ndarray, command: np.ndarray,
             prev_action: np.ndarray, integral: np.ndarray, steps: np.ndarray,
             target: np.ndarray, hold: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Everything of a step after the physics, for N vehicles (see the env docstring).

        ``state`` (N_STATE, N) is the state after the step and ``peak`` its largest |α|;
        ``action`` (N,) the clipped actions, ``command`` their rudder commands k_c; ``target``
        (N,) the target depth now. Updated in place: ``prev_action`` (to ``action``),
        ``integral`` (∫(h − h_c) dt, rectangle rule at the step's end, clipped to
        ±INTEGRAL_LIMIT) and ``steps`` (+1). ``hold`` (N,) bool: vehicles that were reset
        instead (their steps set to 0, zero reward, not ended).

        Termination codes (index into TERMINATION_CAUSES: the first cause that holds, else 0):
        alpha_limit: |α| > α_S at any 1 ms sample of the step (if terminate_on_alpha_limit);
        broach: the depth of the centre of gravity is less than the body radius (the hull breaks
        the surface); depth_limit: the depth leaves target ± DEPTH_BAND.

        Returns (obs (N, 7) float32 (a transposed (7, N) array), reward (N,), terminated (N,),
        truncated (N,), cause (N,), info (N_INFO_ROWS, N) float64: the rows COMPUTED_INFOS then
        REWARD_TERMS, one fresh
        array; the STATE_INFOS are the rows of ``state``).
        A non-finite state raises FloatingPointError.
        """
        n = state.shape[1]
        obs = np.empty((len(OBSERVATION_NAMES), n), dtype=np.float32)
        info = np.empty((N_INFO_ROWS, n))
        reward = np.empty(n)
        terminated = np.empty(n, dtype=np.bool_)
        truncated = np.empty(n, dtype=np.bool_)
        cause = np.empty(n, dtype=np.int64)
        if not kernels.step_task(state, peak, action, command, prev_action, integral, steps, target,
                            np.zeros(n, dtype=np.bool_) if hold is None else hold, self.consts,
                            obs, info,
                            terminated, truncated, cause, reward):
            raise FloatingPointError(f"the physics produced a non-finite state {state.T}")
        return obs.T, reward, terminated, truncated, cause, info


def steps_for(episode_time: float, control_period: float) -> int:
    """Number of control periods in an episode: the first control instant at or after
    ``episode_time`` ends it (4 s at 0.24 s: 17 steps, 4.08 s)."""
    return max(1, math.ceil(episode_time / control_period - 1e-9))
