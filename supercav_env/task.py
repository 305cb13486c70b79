"""The depth-holding task: observation scaling, reward and episode end, batched over N vehicles.

Shared by ``SupercavDepthEnv`` (a batch of one) and the vector environment, so both compute the
same numbers. Physics stays in SI units in ``dynamics``; scaling happens here, at the
observation/action boundary only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from . import dynamics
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
        # left, so ending an episode early never pays.
        worst = (w.depth_cap + w.alpha_weight + 4.0 * w.rudder_rate_weight) * dt_ratio
        object.__setattr__(self, "worst_step_cost", worst)
        consts = np.zeros(_C_SCALE + 14)
        consts[[_C_DT, _C_INTEGRAL_LIMIT, _C_ALPHA_LIMIT, _C_BODY_RADIUS, _C_DEPTH_BAND,
                _C_TERMINATE_ALPHA, _C_N_STEPS, _C_DEPTH_SCALE, _C_DEPTH_CAP, _C_ALPHA_MARGIN,
                _C_ALPHA_WEIGHT, _C_RATE_WEIGHT, _C_DT_RATIO, _C_WORST, _C_BOUND, _C_K0,
                _C_KAUTH, _C_INV_DEPTH_SCALE, _C_INV_ALPHA_LIMIT, _C_INV_MARGIN_SPAN]] = (
            self.control_period, INTEGRAL_LIMIT, p.alpha_limit, p.body_radius, DEPTH_BAND,
            float(self.terminate_on_alpha_limit), self.n_steps, w.depth_scale, w.depth_cap,
            w.alpha_margin, w.alpha_weight, w.rudder_rate_weight, dt_ratio, worst,
            OBSERVATION_BOUND, float(k_0), p.rudder_authority, 1.0 / w.depth_scale,
            1.0 / p.alpha_limit, 1.0 / (1.0 - w.alpha_margin))
        consts[_C_SCALE:_C_SCALE + 7] = 1.0 / scale  # the kernels multiply by the reciprocals
        consts[_C_SCALE + 7:_C_SCALE + 14] = offset
        consts.setflags(write=False)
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
        if not _observe_kernel(np.ascontiguousarray(state, dtype=float),
                               np.ascontiguousarray(np.broadcast_to(integral, (n,)), dtype=float),
                               np.ascontiguousarray(np.broadcast_to(target, (n,)), dtype=float),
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
        truncated (N,), cause (N,), info (N_INFO_ROWS, N) float64: the rows COMPUTED_INFOS then REWARD_TERMS, one fresh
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
        if not _task_kernel(state, peak, action, command, prev_action, integral, steps, target,
                            np.zeros(n, dtype=np.bool_) if hold is None else hold, self.consts,
                            obs, info,
                            terminated, truncated, cause, reward):
            raise FloatingPointError(f"the physics produced a non-finite state {state.T}")
        return obs.T, reward, terminated, truncated, cause, info


# --- compiled kernels ---------------------------------------------------------------------------
# Task.consts layout (float64): scalar constants, then the reciprocals of the 7 observation scales
# and the 7 offsets.
(_C_DT, _C_INTEGRAL_LIMIT, _C_ALPHA_LIMIT, _C_BODY_RADIUS, _C_DEPTH_BAND, _C_TERMINATE_ALPHA,
 _C_N_STEPS, _C_DEPTH_SCALE, _C_DEPTH_CAP, _C_ALPHA_MARGIN, _C_ALPHA_WEIGHT, _C_RATE_WEIGHT,
 _C_DT_RATIO, _C_WORST, _C_BOUND, _C_K0, _C_KAUTH, _C_INV_DEPTH_SCALE, _C_INV_ALPHA_LIMIT,
 _C_INV_MARGIN_SPAN, _C_SCALE) = range(21)
WORK_SIZE = 11
"""Length of the single env's work vector (``step_one_kernel``)."""


@numba.njit(cache=True, inline="always")
def _observe_row(obs: np.ndarray, i: int, y: float, th: float, al: float, om: float, k: float,
                 v: float, integral: float, target: float, c: np.ndarray) -> None:
    """Row i of the scaled observation, clipped to ±OBSERVATION_BOUND, as float32."""
    b = c[_C_BOUND]
    s, o = _C_SCALE, _C_SCALE + 7  # observation = (physical − offset) / scale
    obs[i, 0] = min(max((-y - target - c[o]) * c[s], -b), b)
    obs[i, 1] = min(max((-v * (th - al) - c[o + 1]) * c[s + 1], -b), b)  # ḣ = −vΘ, (6)-(7)
    obs[i, 2] = min(max((th - c[o + 2]) * c[s + 2], -b), b)
    obs[i, 3] = min(max((al - c[o + 3]) * c[s + 3], -b), b)
    obs[i, 4] = min(max((om - c[o + 4]) * c[s + 4], -b), b)
    obs[i, 5] = min(max((k - c[o + 5]) * c[s + 5], -b), b)
    obs[i, 6] = min(max((integral - c[o + 6]) * c[s + 6], -b), b)


@numba.njit(cache=True, inline="always")
def _finite(y: float, th: float, al: float, om: float, k: float, g: float, v: float) -> bool:
    return (math.isfinite(y) and math.isfinite(th) and math.isfinite(al) and math.isfinite(om)
            and math.isfinite(k) and math.isfinite(g) and math.isfinite(v))


@numba.njit(cache=True, inline="always")
def _end_of_step(c: np.ndarray, depth: float, error: float, peak: float, action: float,
                 prev_action: float, integral: float, n: int
                 ) -> tuple[float, int, float, float, float, float]:
    """A vehicle's step after the physics (n: its steps so far, this one included):
    (integral, cause, depth term, α term, rudder-rate term, termination term)."""
    i_limit = c[_C_INTEGRAL_LIMIT]
    integral = min(max(integral + error * c[_C_DT], -i_limit), i_limit)
    limit = c[_C_ALPHA_LIMIT]
    cause = 0
    if c[_C_TERMINATE_ALPHA] != 0.0 and peak > limit:
        cause = 1
    elif depth < c[_C_BODY_RADIUS]:
        cause = 2
    elif abs(error) > c[_C_DEPTH_BAND]:
        cause = 3
    dt_ratio, margin = c[_C_DT_RATIO], c[_C_ALPHA_MARGIN]
    e = error * c[_C_INV_DEPTH_SCALE]
    excess = min(max((peak * c[_C_INV_ALPHA_LIMIT] - margin) * c[_C_INV_MARGIN_SPAN], 0.0), 1.0)
    da = action - prev_action
    t_depth = -min(e * e, c[_C_DEPTH_CAP]) * dt_ratio
    t_alpha = -c[_C_ALPHA_WEIGHT] * (excess * excess) * dt_ratio
    t_rate = -c[_C_RATE_WEIGHT] * (da * da) * dt_ratio
    t_end = -(c[_C_N_STEPS] - n + 1) * c[_C_WORST] if cause > 0 else 0.0
    return integral, cause, t_depth, t_alpha, t_rate, t_end


@numba.njit(cache=True)
def _observe_rows(y: np.ndarray, th: np.ndarray, al: np.ndarray, om: np.ndarray, k: np.ndarray,
                  v: np.ndarray, integral: np.ndarray, target: np.ndarray, c: np.ndarray,
                  obs: np.ndarray) -> None:
    """The observation of the first N vehicles into ``obs`` (7, N) float32 (the rows may be
    longer), the expressions of ``_observe_row``; one loop per component (each vectorised)."""
    n = obs.shape[1]
    b = c[_C_BOUND]
    s, o = _C_SCALE, _C_SCALE + 7  # observation = (physical − offset) / scale
    s0, s1, s2, s3, s4, s5, s6 = c[s], c[s + 1], c[s + 2], c[s + 3], c[s + 4], c[s + 5], c[s + 6]
    o0, o1, o2, o3, o4, o5, o6 = c[o], c[o + 1], c[o + 2], c[o + 3], c[o + 4], c[o + 5], c[o + 6]
    for i in range(n):
        obs[0, i] = min(max((-y[i] - target[i] - o0) * s0, -b), b)
    for i in range(n):
        obs[1, i] = min(max((-v[i] * (th[i] - al[i]) - o1) * s1, -b), b)  # ḣ = −vΘ, (6)-(7)
    for i in range(n):
        obs[2, i] = min(max((th[i] - o2) * s2, -b), b)
    for i in range(n):
        obs[3, i] = min(max((al[i] - o3) * s3, -b), b)
    for i in range(n):
        obs[4, i] = min(max((om[i] - o4) * s4, -b), b)
    for i in range(n):
        obs[5, i] = min(max((k[i] - o5) * s5, -b), b)
    for i in range(n):
        obs[6, i] = min(max((integral[i] - o6) * s6, -b), b)


@numba.njit(cache=True)
def _all_finite(state: np.ndarray) -> bool:
    bad = 0
    for r in range(state.shape[0]):
        row = state[r]
        for i in range(row.shape[0]):
            bad += 0 if math.isfinite(row[i]) else 1
    return bad == 0


@numba.njit(cache=True)
def _observe_kernel(state: np.ndarray, integral: np.ndarray, target: np.ndarray, c: np.ndarray,
                    obs: np.ndarray) -> bool:
    """The observation (7, N) float32 of each vehicle; False if a state is not finite."""
    _observe_rows(state[0], state[1], state[2], state[3], state[4], state[6], integral, target,
                  c, obs)
    return _all_finite(state)


@numba.njit(cache=True)
def _task_kernel(state: np.ndarray, peak: np.ndarray, action: np.ndarray, command: np.ndarray,
                 prev_action: np.ndarray, integral: np.ndarray, steps: np.ndarray,
                 target: np.ndarray, hold: np.ndarray, c: np.ndarray, obs: np.ndarray,
                 info: np.ndarray, terminated: np.ndarray, truncated: np.ndarray,
                 cause: np.ndarray, reward: np.ndarray) -> bool:
    """``Task.step`` for each vehicle (the expressions of ``_end_of_step``, in its order, so the
    single env gets the same bits); ``obs`` is (7, N). Returns False if a state is not finite.

    A held vehicle (reset this step) keeps its fresh start: nothing earned, not ended, steps 0.
    The work is a series of short loops over the vehicles, each touching a few rows: the
    compiler vectorises a loop only while it can prove (or check) that its rows do not overlap,
    which it gives up on for one loop over all the twenty-odd of them."""
    n = state.shape[1]
    y, th, al, om, k, v = state[0], state[1], state[2], state[3], state[4], state[6]
    depth, error, alpha_peak, rudder_command, time = info[0], info[1], info[2], info[3], info[4]
    t_depth, t_alpha, t_rate, t_end = info[5], info[6], info[7], info[8]
    dt, n_steps, i_limit = c[_C_DT], c[_C_N_STEPS], c[_C_INTEGRAL_LIMIT]
    limit, radius, band = c[_C_ALPHA_LIMIT], c[_C_BODY_RADIUS], c[_C_DEPTH_BAND]
    alpha_ends = c[_C_TERMINATE_ALPHA] != 0.0
    dt_ratio, margin, cap = c[_C_DT_RATIO], c[_C_ALPHA_MARGIN], c[_C_DEPTH_CAP]
    inv_scale, inv_limit, inv_span = c[_C_INV_DEPTH_SCALE], c[_C_INV_ALPHA_LIMIT], c[_C_INV_MARGIN_SPAN]
    w_alpha, w_rate, worst = c[_C_ALPHA_WEIGHT], c[_C_RATE_WEIGHT], c[_C_WORST]
    for i in range(n):
        depth[i] = -y[i]
        error[i] = depth[i] - target[i]
    for i in range(n):
        integ = min(max(integral[i] + error[i] * dt, -i_limit), i_limit)
        integral[i] = integral[i] if hold[i] else integ
    for i in range(n):  # the first cause that holds (TERMINATION_CAUSES), else 0
        ci = 3 if abs(error[i]) > band else 0
        ci = 2 if depth[i] < radius else ci
        ci = 1 if (alpha_ends and peak[i] > limit) else ci
        cause[i] = 0 if hold[i] else ci
    for i in range(n):
        n_i = 0 if hold[i] else steps[i] + 1
        steps[i] = n_i
        time[i] = n_i * dt
        terminated[i] = cause[i] > 0
        truncated[i] = cause[i] == 0 and n_i > 0 and n_i >= n_steps
        t_end[i] = -(n_steps - n_i + 1) * worst if cause[i] > 0 else 0.0
    for i in range(n):
        e = error[i] * inv_scale
        t_depth[i] = 0.0 if hold[i] else -min(e * e, cap) * dt_ratio
    for i in range(n):
        excess = min(max((peak[i] * inv_limit - margin) * inv_span, 0.0), 1.0)
        t_alpha[i] = 0.0 if hold[i] else -w_alpha * (excess * excess) * dt_ratio
    for i in range(n):
        da = action[i] - prev_action[i]
        t_rate[i] = 0.0 if hold[i] else -w_rate * (da * da) * dt_ratio
        prev_action[i] = prev_action[i] if hold[i] else action[i]
    for i in range(n):
        reward[i] = t_depth[i] + t_alpha[i] + t_rate[i] + t_end[i]
    for i in range(n):
        alpha_peak[i] = abs(al[i]) if hold[i] else peak[i]
        rudder_command[i] = k[i] if hold[i] else command[i]
    _observe_rows(y, th, al, om, k, v, integral, target, c, obs)
    return _all_finite(state)


@numba.njit(cache=True)
def step_one_kernel(w: np.ndarray, PT: np.ndarray, E_s_pow: np.ndarray, E_b: np.ndarray,
                    c: np.ndarray, action: float, rate: float, obs: np.ndarray
                    ) -> tuple[float, int, bool, float, float, float, float, float, float, bool]:
    """One vehicle's whole step in the linear-capable configuration (the single env's path):
    the same physics (``dynamics._step_kernel``, mode 1) and task (``_task_kernel``) bit for bit.
    The task part repeats ``_task_kernel``'s expressions for one vehicle (``_end_of_step``,
    ``_observe_row``) rather than running it on a batch of one, which made the single env 13 %
    slower (72 500 against 83 000 steps/s); ``tests/test_vector.py::
    test_the_default_configuration_gives_the_single_envs_bits`` holds the two to the same bits.

    ``w`` (WORK_SIZE,) holds [y, θ, α, ω, k, G, v, integral, prev_action, steps, target] and is
    updated in place; ``obs`` (1, 7) float32 receives the observation. Returns (reward, cause,
    truncated, peak, command, depth term, α term, rudder-rate term, termination term, finite).
    """
    command = c[_C_K0] + action * c[_C_KAUTH]
    limit = c[_C_ALPHA_LIMIT]
    pk = dynamics._physics_one(w, command, rate, PT, E_s_pow, E_b, limit)
    n = int(w[9]) + 1
    depth = -w[0]
    target = w[10]
    error = depth - target
    integral, cause, t_depth, t_alpha, t_rate, t_end = _end_of_step(
        c, depth, error, pk, action, w[8], w[7], n)
    w[7], w[8], w[9] = integral, action, n
    truncated = cause == 0 and n >= c[_C_N_STEPS]
    finite = _finite(w[0], w[1], w[2], w[3], w[4], w[5], w[6])
    _observe_row(obs, 0, w[0], w[1], w[2], w[3], w[4], w[6], integral, target, c)
    return (t_depth + t_alpha + t_rate + t_end, cause, truncated, pk, command,
            t_depth, t_alpha, t_rate, t_end, finite)


def steps_for(episode_time: float, control_period: float) -> int:
    """Number of control periods in an episode: the first control instant at or after
    ``episode_time`` ends it (4 s at 0.24 s: 17 steps, 4.08 s)."""
    return max(1, math.ceil(episode_time / control_period - 1e-9))
