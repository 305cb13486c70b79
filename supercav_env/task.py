"""The depth-holding task: observation scaling, reward and episode end, batched over N vehicles.

Shared by ``SupercavDepthEnv`` (a batch of one) and the vector environment, so both compute the
same numbers. Physics stays in SI units in ``dynamics``; scaling happens here, at the
observation/action boundary only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import dynamics
from .dynamics import ALPHA, OMEGA, RUDDER, THETA, Y
from .params import DEPTH_BAND, INTEGRAL_LIMIT, OBSERVATION_BOUND, RewardWeights, VehicleParams

OBSERVATION_NAMES = (
    "depth_error", "depth_rate", "theta", "alpha", "omega", "rudder", "depth_error_integral",
)
"""Order of the observation components (see ``Task.observation_table``)."""

TERMINATION_CAUSES = ("alpha_limit", "broach", "depth_limit")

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
        object.__setattr__(self, "_scale_list", scale.tolist())
        object.__setattr__(self, "_scale_col", scale[:, None])
        object.__setattr__(self, "_offset_col", offset[:, None])
        object.__setattr__(self, "_alpha_limit", p.alpha_limit)
        object.__setattr__(self, "_body_radius", p.body_radius)
        object.__setattr__(self, "obs_offset", offset)
        w = self.reward_weights
        dt_ratio = self.control_period / REFERENCE_PERIOD
        object.__setattr__(self, "dt_ratio", dt_ratio)
        # The largest cost one step can have; the termination penalty charges it for every step
        # left, so ending an episode early never pays.
        worst = (w.depth_cap + w.alpha_weight + 4.0 * w.rudder_rate_weight) * dt_ratio
        object.__setattr__(self, "worst_step_cost", worst)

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
        """(N, 7) float64 scaled observation of a (N_STATE, N) state and (N,) error integral,
        clipped to ±OBSERVATION_BOUND (a transposed view of a (7, N) array)."""
        target = self.target_depth if target is None else target
        depth = -state[Y]
        v = state[dynamics.SPEED]
        physical = np.stack((  # (7, N): elementwise work runs fastest along the batch axis
            depth - target,
            -v * (state[THETA] - state[ALPHA]),  # ḣ = −ẏ = −v Θ, eqs. (6)-(7)
            state[THETA],
            state[ALPHA],
            state[OMEGA],
            state[RUDDER],
            integral,
        ))
        physical -= self._offset_col
        physical /= self._scale_col
        np.clip(physical, -OBSERVATION_BOUND, OBSERVATION_BOUND, out=physical)
        return physical.T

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

    def integrate_error(self, integral: np.ndarray, state: np.ndarray,
                        target: np.ndarray | float | None = None) -> np.ndarray:
        """Running integral of depth error (rectangle rule at the step's end), clipped."""
        error = -state[Y] - (self.target_depth if target is None else target)
        return np.clip(integral + error * self.control_period, -INTEGRAL_LIMIT, INTEGRAL_LIMIT)

    # --- reward --------------------------------------------------------------------------------
    def reward_terms(
        self, state: np.ndarray, alpha_peak: np.ndarray, action: np.ndarray,
        prev_action: np.ndarray, terminated: np.ndarray, steps_left: np.ndarray,
        target: np.ndarray | float | None = None,
    ) -> dict[str, np.ndarray]:
        """Named reward terms (each (N,)); the reward is their sum. See the env docstring."""
        w = self.reward_weights
        error = (-state[Y] - (self.target_depth if target is None else target)) / w.depth_scale
        excess = (alpha_peak / self.params.alpha_limit - w.alpha_margin) / (1.0 - w.alpha_margin)
        return {
            "depth": -np.minimum(error * error, w.depth_cap) * self.dt_ratio,
            "alpha": -w.alpha_weight * np.clip(excess, 0.0, 1.0) ** 2 * self.dt_ratio,
            "rudder_rate": -w.rudder_rate_weight * (action - prev_action) ** 2 * self.dt_ratio,
            "termination": np.where(terminated, -(steps_left + 1) * self.worst_step_cost, 0.0),
        }

    # --- the same for one vehicle, on Python floats (the single environment's fast path) ----------
    def observe_one(self, state: list[float], integral: float, target: float) -> np.ndarray:
        """``observe`` for one state (N_STATE floats): a (7,) float32 observation."""
        y, theta, alpha, omega, rudder, _, v = state
        s0, s1, s2, s3, s4, s5, s6 = self._scale_list
        bound = OBSERVATION_BOUND
        raw = ((-y - target) / s0, -v * (theta - alpha) / s1, theta / s2, alpha / s3,
               omega / s4, (rudder - self.k_0) / s5, integral / s6)
        if max(raw) > bound or min(raw) < -bound:
            raw = [min(max(x, -bound), bound) for x in raw]
        return np.array(raw, np.float32)

    def reward_terms_one(self, depth: float, alpha_peak: float, action: float,
                         prev_action: float, terminated: bool, steps_left: int, target: float
                         ) -> dict[str, float]:
        """``reward_terms`` for one vehicle, as Python floats."""
        w = self.reward_weights
        error = (depth - target) / w.depth_scale
        excess = (alpha_peak / self._alpha_limit - w.alpha_margin) / (1.0 - w.alpha_margin)
        excess = min(max(excess, 0.0), 1.0)
        return {
            "depth": -min(error * error, w.depth_cap) * self.dt_ratio,
            "alpha": -w.alpha_weight * excess ** 2 * self.dt_ratio,
            "rudder_rate": -w.rudder_rate_weight * (action - prev_action) ** 2 * self.dt_ratio,
            "termination": -(steps_left + 1) * self.worst_step_cost if terminated else 0.0,
        }

    def termination_one(self, depth: float, alpha_peak: float, target: float) -> int:
        """``termination`` for one vehicle: index into TERMINATION_CAUSES, or −1."""
        if self.terminate_on_alpha_limit and alpha_peak > self._alpha_limit:
            return 0
        if depth < self._body_radius:
            return 1
        if abs(depth - target) > DEPTH_BAND:
            return 2
        return -1

    def integrate_error_one(self, integral: float, depth: float, target: float) -> float:
        """``integrate_error`` for one vehicle."""
        value = integral + (depth - target) * self.control_period
        return min(max(value, -INTEGRAL_LIMIT), INTEGRAL_LIMIT)

    # --- episode end ---------------------------------------------------------------------------
    def termination(self, state: np.ndarray, alpha_peak: np.ndarray,
                    target: np.ndarray | float | None = None) -> np.ndarray:
        """(N,) index into TERMINATION_CAUSES of the first cause that holds, or −1 if none.

        alpha_limit: |α| > α_S at any 1 ms sample of the step (if terminate_on_alpha_limit);
        broach: the depth of the centre of gravity is less than the body radius (the hull breaks
        the surface); depth_limit: the depth leaves target ± DEPTH_BAND.
        """
        depth = -state[Y]
        target = self.target_depth if target is None else target
        cause = np.full(depth.shape, -1)
        cause = np.where(np.abs(depth - target) > DEPTH_BAND, 2, cause)
        cause = np.where(depth < self.params.body_radius, 1, cause)
        if self.terminate_on_alpha_limit:
            cause = np.where(alpha_peak > self.params.alpha_limit, 0, cause)
        return cause


def steps_for(episode_time: float, control_period: float) -> int:
    """Number of control periods in an episode: the first control instant at or after
    ``episode_time`` ends it (4 s at 0.24 s: 17 steps, 4.08 s)."""
    return max(1, math.ceil(episode_time / control_period - 1e-9))
