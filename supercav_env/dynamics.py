"""The physics core: pitch-plane dynamics of the paper, eqs. (3)-(16) and (22)-(24).

One core serves the single environment, the vector environment and the analysis. Signs follow
docs/model.md §1: altitude y up positive (users see depth h = −y), k (rudder)
positive nose-up, G the weight not carried by buoyancy, downward.

Equations (3)-(7), altitude convention, constant speed v::

    m v Θ̇  = A^d k + A^α α + A^ω ω_z − G          (3)
    J_z ω̇_z = M^d k + M^α(α) α + M^ω ω_z           (4)
    θ̇ = ω_z                                        (5)
    ẏ = v Θ                                         (6)
    α = θ − Θ                                       (7)

The state of a batch of N vehicles is an array of shape (N_STATE, N) whose rows are
``STATE_NAMES``: altitude y (m), pitch θ (rad), angle of attack α (rad), pitch rate ω_z (rad/s),
head-rudder deflection k (rad), weight G (N) and speed v (m/s).

A step holds the rudder command over one control period (zero-order hold). While the whole
step stays in the linear regime (|α| ≤ α_S at every 1 ms sample, first-order servo, constant
speed, one weight-ramp segment) it is advanced exactly: matrix exponential of the system
augmented with the command and the ramp rate as constant inputs, computed once per
configuration. Where α leaves ±α_S the plant is still linear in each regime of eq. (12), so the
step is taken in 1 ms sub-steps, each exact in the regime that holds at its start ("switched").
A rate-limited servo, a ramp segment ending inside the step or a varying speed take classical
RK4 with sub-steps of at most 1 ms, the servo and the weight from their exact solutions.

The linear and switched paths run as compiled loops (`supercav_env.kernels.step_physics`), the
one implementation for a batch of any size, so a vehicle gets the same bits alone or in a batch.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from .kernels import (  # noqa: F401  (the state layout is this module's public vocabulary too)
    ALPHA,
    EQUILIBRIUM,
    FIRST_SAMPLE,
    N_STATE,
    OMEGA,
    RUDDER,
    SPEED,
    STATE_NAMES,
    THETA,
    WEIGHT,
    StepMatrices,
    Y,
    step_physics,
)

if TYPE_CHECKING:  # the functions here read a VehicleParams' fields; params imports this module
    from .params import VehicleParams

ArrayLike = float | np.ndarray


MAX_SUBSTEP = 1e-3
"""s: longest RK4 sub-step, and the spacing of the α samples that decide the regime."""


@dataclass(frozen=True)
class Coefficients:
    """Dimensional combined coefficients of eqs. (8)-(13), SI units.

    Attributes are floats, or arrays when ``speed`` is an array.
    """

    A_d: ArrayLike  # A^d, N/rad, eq. (8)
    A_alpha: ArrayLike  # A^α, N/rad, eq. (9)
    A_omega: ArrayLike  # A^ω, N·s/rad, eq. (10) corrected (docs/model.md §3.2)
    M_d: ArrayLike  # M^d, N·m/rad, eq. (11)
    M_alpha_s: ArrayLike  # M^α for |α| ≤ α_S, N·m/rad, eq. (12)
    M_alpha_b: ArrayLike  # M^α for |α| > α_S, N·m/rad, eq. (12)
    M_omega: ArrayLike  # M^ω, N·m·s/rad, eq. (13)


def coefficients(params: VehicleParams, speed: ArrayLike | None = None) -> Coefficients:
    """The combined coefficients at ``speed`` (m/s; default ``params.speed``), eqs. (8)-(13)."""
    v = params.speed if speed is None else speed
    rho, L, A_d, A_b = params.water_density, params.length, params.cavitator_area, params.body_area
    q = 0.5 * rho * v * v  # dynamic pressure, Pa
    return Coefficients(
        A_d=q * A_d * params.lift_rudder,  # (8)
        A_alpha=q * A_b * params.lift_alpha,  # (9)
        A_omega=0.5 * rho * v * L * A_b * params.lift_omega,  # (10), corrected: v, not v²
        M_d=q * A_d * L * params.moment_rudder,  # (11)
        M_alpha_s=q * A_b * L * params.moment_alpha_stable,  # (12), |α| ≤ α_S
        M_alpha_b=q * A_b * L * params.moment_alpha_beyond,  # (12), |α| > α_S
        M_omega=0.5 * rho * v * L * L * A_b * params.moment_omega,  # (13)
    )


def trim(
    params: VehicleParams, weight: ArrayLike | None = None, speed: ArrayLike | None = None
) -> tuple[ArrayLike, ArrayLike]:
    """Balanced angle of attack α_0 and rudder k_0 (rad), eqs. (14)-(15), linear regime.

    ``weight`` is G in N (default G_0 = m g), ``speed`` v in m/s (default ``params.speed``).
    """
    c = coefficients(params, speed)
    G = params.initial_weight if weight is None else weight
    den = c.A_alpha * c.M_d - c.A_d * c.M_alpha_s
    return G * c.M_d / den, -G * c.M_alpha_s / den  # (14), (15)


def d_min(params: VehicleParams, alpha: ArrayLike, speed: ArrayLike | None = None) -> ArrayLike:
    """The least rudder that stops α from growing once |α| > α_S, eq. (16), rad."""
    c = coefficients(params, speed)
    return -c.M_alpha_b / c.M_d * alpha


class WeightRamp:
    """The weight ramp of eqs. (22)-(24) as piecewise-linear segments (``params.weight_ramp``).

    G(t) = G_0 − drop(t): during segment i the weight falls at k_G,i N/s; after the last it stays.
    """

    def __init__(self, segments: tuple[tuple[float, float], ...]) -> None:
        durations = np.array([d for d, _ in segments], dtype=float)
        self.rates = np.array([r for _, r in segments], dtype=float)
        self.starts = np.concatenate(([0.0], np.cumsum(durations)[:-1]))
        self.ends = self.starts + durations
        self.drops = np.concatenate(([0.0], np.cumsum(durations[:-1] * self.rates[:-1])))
        self.finite_ends = self.ends[np.isfinite(self.ends)]
        self.single = len(segments) == 1 and not self.finite_ends.size
        self.starts_list, self.ends_list = self.starts.tolist(), self.ends.tolist()
        self.rates_list, self.finite_ends_list = self.rates.tolist(), self.finite_ends.tolist()
        self._rate0 = float(self.rates[0])

    def _segment(self, t: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.starts) - 1)

    def drop(self, time: ArrayLike) -> ArrayLike:
        """G_0 − G(t), N: the weight burnt off by time t (s)."""
        t = np.asarray(time, dtype=float)
        if self.single:
            out = self.rates[0] * t
        else:
            i = self._segment(t)
            out = self.drops[i] + self.rates[i] * (np.minimum(t, self.ends[i]) - self.starts[i])
        return out if out.ndim else float(out)

    def rate_one(self, time: float) -> float:
        """``rate`` for one time, as a Python float (the single environment's fast path)."""
        if self.single:
            return self._rate0
        for start, end, rate in zip(self.starts_list, self.ends_list, self.rates_list):
            if start <= time < end:
                return rate
        return 0.0

    def rate(self, time: ArrayLike) -> ArrayLike:
        """k_G (N/s) in force at time t (s); 0 after the last segment ends."""
        t = np.asarray(time, dtype=float)
        if self.single:
            out = np.full(t.shape, self.rates[0])
        else:
            i = self._segment(t)
            out = np.where(t < self.ends[i], self.rates[i], 0.0)
        return out if out.ndim else float(out)


@functools.lru_cache(maxsize=64)
def weight_ramp(params: VehicleParams) -> WeightRamp:
    """The ``WeightRamp`` of ``params`` (cached per configuration)."""
    return WeightRamp(params.weight_ramp)


def weight(params: VehicleParams, time: ArrayLike) -> ArrayLike:
    """G(t) = G_0 − k_G t while each ramp segment lasts, N, eqs. (22)-(24)."""
    return params.initial_weight - weight_ramp(params).drop(time)


def state_matrices(
    params: VehicleParams, speed: float | None = None, servo: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time linear model of eqs. (3)-(7) with M^α = M^α_s, as (A, B).

    States: altitude y, θ, α, ω_z, and with ``servo`` the rudder deflection k (first-order lag,
    time constant t_conv/3). Inputs: the rudder (the command when ``servo``, else the deflection
    itself), rad, and the weight G, N. Θ = θ − α is eliminated through eq. (7).
    """
    v = params.speed if speed is None else float(speed)
    c = coefficients(params, v)
    m, J = params.mass, params.inertia
    mv = m * v
    n = 5 if servo else 4
    A = np.zeros((n, n))
    B = np.zeros((n, 2))
    A[Y, THETA], A[Y, ALPHA] = v, -v  # (6), (7): ẏ = v (θ − α)
    A[THETA, OMEGA] = 1.0  # (5)
    # α̇ = θ̇ − Θ̇, with Θ̇ from (3)
    A[ALPHA, ALPHA] = -c.A_alpha / mv
    A[ALPHA, OMEGA] = 1.0 - c.A_omega / mv
    B[ALPHA, 1] = 1.0 / mv
    A[OMEGA, ALPHA] = c.M_alpha_s / J  # (4)
    A[OMEGA, OMEGA] = c.M_omega / J
    rudder_alpha, rudder_omega = -c.A_d / mv, c.M_d / J
    if servo:
        A[ALPHA, RUDDER], A[OMEGA, RUDDER] = rudder_alpha, rudder_omega
        tau = params.servo_time_constant
        A[RUDDER, RUDDER], B[RUDDER, 0] = -1.0 / tau, 1.0 / tau
    else:
        B[ALPHA, 0], B[OMEGA, 0] = rudder_alpha, rudder_omega
    return A, B


def _augmented_generator(params: VehicleParams, beyond: bool = False) -> np.ndarray:
    """Generator of z = [y, θ, α, ω, k, G, k_c, k_G] with the servo, the weight as a state and
    the command and ramp rate as constants (Ġ = −k_G, k̇_c = 0, k̇_G = 0). ``beyond``: the
    fins-lost moment M^α_b of eq. (12) in place of M^α_s."""
    A, B = state_matrices(params, servo=True)
    if beyond:
        c = coefficients(params)
        A[OMEGA, ALPHA] = c.M_alpha_b / params.inertia
    M = np.zeros((8, 8))
    M[:5, :5] = A
    M[:5, 5] = B[:, 1]  # weight enters as a state
    M[:5, 6] = B[:, 0]  # command
    M[5, 7] = -1.0
    return M


_STATE_INPUTS = ((0, 1, 2, 3, 4, 5, 6, 7), (1, 2, 3, 4, 5, 6, 7), (2, 3, 4, 5, 6, 7),
                 (2, 3, 4, 5, 6, 7), (4, 6), (5, 7))
"""The inputs z_k each state output depends on over a sub-step, by the model: nothing depends
on y and only y on θ (eqs. 5-7); the servo lag gives k from k and k_c alone, the ramp G from G
and k_G alone. So every α sample depends on α, ω, k, G, k_c, k_G only (the kernels take it
about the steady state of G and k_c: ``_alpha_sample``)."""


def _substep_structure() -> np.ndarray:
    """(8, 8) bool: where a sub-step map (acting on rows z from the right) may be nonzero by the
    model: outputs 0-5 by ``_STATE_INPUTS``, k_c and k_G carried over."""
    mask = np.zeros((8, 8), dtype=bool)
    for j, inputs in enumerate((*_STATE_INPUTS, (6,), (7,))):
        mask[list(inputs), j] = True
    return mask


_SUBSTEP_STRUCTURE = _substep_structure()


def _impose_structure(E: np.ndarray) -> None:
    """Check that the sub-step maps E (..., 8, 8) hold exact zeros outside the model's structure
    (``_SUBSTEP_STRUCTURE``), which the switched path and the α samples skip; round-off of at
    most 1e-12 of a column's largest entry is set to zero, more raises."""
    outside = ~_SUBSTEP_STRUCTURE
    scale = np.abs(E).max(axis=-2, keepdims=True)
    if (np.abs(E) * outside > 1e-12 * scale).any():
        raise AssertionError(f"a sub-step map is not of the model's structure: {E}")
    E[..., outside] = 0.0




def _steady_state(M: np.ndarray, params: VehicleParams) -> np.ndarray:
    """(8, 2): z ↦ [α*, ω*], the steady angle of attack and pitch rate for z's weight G and
    command k_c with the ramp held (k_G = 0): α̇ = ω̇ = k̇ = 0 in eqs. (3)-(5) and the servo, so
    k* = k_c and Θ̇ = ω* (a steady turn). Solves M[2:5, 2:5] x = −M[2:5, 5:7] [G, k_c]."""
    try:
        x = -np.linalg.solve(M[2:5, 2:5], M[2:5, 5:7])  # rows α*, ω*, k*; per G, per k_c
    except np.linalg.LinAlgError:
        x = np.full((3, 2), np.nan)
    if not (np.isfinite(x).all() and np.allclose(x[2], [0.0, 1.0], rtol=0.0, atol=1e-12)):
        raise ValueError(
            "params: the linear regime of eqs. (3)-(4) has no steady state (its α, ω block is "
            "singular), got moment_alpha_stable="
            f"{params.moment_alpha_stable!r}, moment_omega={params.moment_omega!r}, "
            f"lift_alpha={params.lift_alpha!r}, lift_omega={params.lift_omega!r}; allowed: "
            "coefficients with a nonzero short-period determinant")
    out = np.zeros((8, 2))
    out[5:7] = x[:2].T
    return out


@functools.lru_cache(maxsize=64)
def step_matrices(params: VehicleParams, control_period: float) -> StepMatrices:
    """Matrices of one period for a configuration, all acting on rows z (N, 8) from the right.

    P (8, 8 + n_sub): z ↦ the state [y, θ, α, ω, k, G] one period later (columns 0-5), the
    steady α* and ω* of the step's weight and command (columns 6-7, ``EQUILIBRIUM``) and α at
    each of the n_sub sub-step ends (the rest, from ``FIRST_SAMPLE``), in the linear regime;
    E_s_pow (n_sub + 1, 8, 8): j sub-steps in the linear regime (E_s_pow[1] is one);
    E_b (8, 8): one sub-step in the fins-lost regime.
    All hold exact zeros where the model's structure has them (``_impose_structure``; expm
    leaves round-off of about 1e-16 there), and the kernels skip those terms.

    The kernels take an α sample from the deviations of α, ω and k from the steady state
    (``_alpha_sample``): α_j = α* + q_α (α − α*) + q_ω (ω − ω*) + q_k (k − k_c) + q_kG k_G, where
    q are the sample's column of P (rows α, ω, k, k_G). That is the same linear map in exact
    arithmetic (the steady state, with the ramp held, stays put: α_j = α* there), in four
    products instead of six.
    """
    n_sub = max(1, math.ceil(control_period / MAX_SUBSTEP - 1e-9))
    h = control_period / n_sub
    M = _augmented_generator(params)
    E_s = scipy.linalg.expm(M * h)
    E_b = scipy.linalg.expm(_augmented_generator(params, beyond=True) * h)
    powers = [np.eye(8)]  # (E_s^j)^T: j sub-steps on rows z
    for _ in range(n_sub):
        powers.append(powers[-1] @ E_s.T)
    powers = np.array(powers)
    E_bT = np.ascontiguousarray(E_b.T)
    _impose_structure(powers)
    _impose_structure(E_bT)
    E_fullT = np.array(scipy.linalg.expm(M * control_period).T)  # exact at the period
    _impose_structure(E_fullT)
    alpha_samples = np.array([E[:, ALPHA] for E in powers[1:]]).T  # α at each sub-step end
    P = np.ascontiguousarray(np.hstack([E_fullT[:, :6], _steady_state(M, params), alpha_samples]))
    out = StepMatrices(P, powers, E_bT)
    for m in out:
        m.setflags(write=False)
    return out


_NO_HOLD = np.zeros(0, dtype=np.bool_)
_KERNEL_MODES = {"exact": 0, "auto": 1, "switched": 2}  # Plant.step method → step_physics mode


class Plant:
    """Discrete-time plant for one configuration: ``params`` and the control period (s).

    ``step`` advances a batch over one control period with the rudder command held (ZOH).
    """

    def __init__(self, params: VehicleParams, control_period: float) -> None:
        if not (isinstance(control_period, (int, float)) and math.isfinite(control_period)
                and control_period > 0):
            raise ValueError(f"control_period must be a finite number > 0 s, got {control_period!r}")
        self.params = params
        self.control_period = float(control_period)
        self.coefficients = coefficients(params)
        self.exact = params.servo == "lag" and params.speed_model == "constant"
        """Whether the exact and switched paths apply (first-order servo, constant speed)."""
        # The exact and switched paths' matrices; a rate-limited servo or a varying speed takes
        # RK4 only and needs none (nor a steady state of the linear regime, ``_steady_state``).
        self.matrices: StepMatrices | None = (
            step_matrices(params, self.control_period) if self.exact else None)
        self.stacked_matrices: StepMatrices | None = (
            StepMatrices(*(m[np.newaxis] for m in self.matrices)) if self.exact else None)
        """``matrices`` as stacks of one plant (leading axis 1), as ``kernels.step_batch``
        takes them."""
        self.ramp = weight_ramp(params)
        self.thrust = WeightRamp(params.thrust)  # piecewise-constant T(t): its ``rate`` is T
        self._n_rk4 = max(1, math.ceil(self.control_period / MAX_SUBSTEP - 1e-9))
        A4, B4 = state_matrices(params, servo=False)
        c = self.coefficients
        self._rk4_model = (A4, B4[:, 0].copy(), B4[:, 1].copy(),
                           (c.M_alpha_b - c.M_alpha_s) / params.inertia)

    def initial_state(
        self,
        altitude: ArrayLike,
        theta: ArrayLike,
        alpha: ArrayLike,
        omega: ArrayLike,
        rudder: ArrayLike,
        time: ArrayLike = 0.0,
    ) -> np.ndarray:
        """A (N_STATE, N) state from physical values (broadcast to a common N)."""
        cols = np.broadcast_arrays(
            *(np.atleast_1d(np.asarray(x, dtype=float)) for x in
              (altitude, theta, alpha, omega, rudder, time))
        )
        n = cols[0].shape[0]
        state = np.empty((N_STATE, n))
        for row, value in zip((Y, THETA, ALPHA, OMEGA, RUDDER), cols[:5]):
            state[row] = value
        state[WEIGHT] = weight(self.params, cols[5])
        state[SPEED] = self.params.speed
        return state

    def step(
        self, state: np.ndarray, command: np.ndarray, time: np.ndarray, *, method: str = "auto",
        hold: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Advance one control period.

        Args:
            state: (N_STATE, N) state at the start of the step (not modified).
            command: (N,) rudder command k_c, rad, held over the step.
            time: (N,) time since launch at the start of the step, s (drives the weight ramp).
            method: "auto" chooses per vehicle: "exact" (the linear map) while |α| ≤ α_S at
                every 1 ms sample of the step; "switched" where α leaves that range (1 ms
                sub-steps, each exact in the regime of eq. (12) that holds at its start); "rk4"
                for a rate-limited servo or a weight-ramp segment ending inside the step.
                Naming a method forces it (tests compare them).
            hold: optional (N,) bool: vehicles left as they are (a vector env's autoreset).

        Returns:
            (new_state, alpha_peak): the (N_STATE, N) state one period later and the largest
            |α| (rad) seen at the step's 1 ms samples and its start.
        """
        if method not in ("auto", "exact", "switched", "rk4"):
            raise ValueError(f"method must be 'auto', 'exact', 'switched' or 'rk4', got {method!r}")
        time = np.broadcast_to(time, command.shape)
        if method == "rk4" or not self.exact:
            new, peak = self._rk4(state, command, time)
            if hold is not None and hold.any():
                new[:, hold], peak[hold] = state[:, hold], np.abs(state[ALPHA, hold])
            return new, peak
        rate = self.ramp.rate(time)
        rk = None
        if method == "auto" and self.ramp.finite_ends.size:
            rk = np.zeros(command.shape, dtype=bool)
            for end in self.ramp.finite_ends:
                rk |= (time < end) & (end < time + self.control_period)
            if hold is not None:
                rk &= ~hold
        new = np.empty_like(state)
        peak = np.empty(command.shape)
        mode = _KERNEL_MODES[method]
        step_physics(state, np.ascontiguousarray(command, dtype=float), rate, *self.matrices,
                     self.params.alpha_limit, mode, _NO_HOLD if hold is None else hold, new, peak)
        if rk is not None and rk.any():
            idx = np.flatnonzero(rk)
            new[:, idx], peak[idx] = self._rk4(state[:, idx], command[idx], time[idx])
        return new, peak

    def _servo(self, k0: np.ndarray, kc: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Exact rudder deflection at times ``s`` (shape (S, 1)) into the step: (S, M)."""
        p = self.params
        if p.servo == "lag":
            return kc + (k0 - kc) * np.exp(-s / p.servo_time_constant)
        reach = p.servo_rate_limit * s
        return k0 + np.clip(kc - k0, -reach, reach)

    def _rk4(self, state: np.ndarray, command: np.ndarray, time: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
        """Classical RK4 over one period, n sub-steps of at most 1 ms, for M vehicles.

        Between the rudder and the weight, which are exogenous here (their exact solutions at
        every stage time), eqs. (3)-(7) are linear in [y, θ, α, ω] but for the switch of M^α in
        (12): d/dt x = A x + b_k k(t) + b_G G(t) + e_ω (M^α_b − M^α_s)/J_z · α · [|α| > α_S],
        with (A, b_k, b_G) the linear model of ``state_matrices`` (constant speed).
        """
        p = self.params
        if p.speed_model == "varying":
            return self._rk4_varying(state, command, time)
        n = self._n_rk4
        h = self.control_period / n
        A, b_k, b_G, jump = self._rk4_model
        stage_times = (0.5 * h) * np.arange(2 * n + 1)[:, None]  # (2n+1, 1)
        rudder = self._servo(state[RUDDER], command, stage_times)  # (2n+1, M)
        G0 = state[WEIGHT] + self.ramp.drop(time)  # the weight at launch along this ramp
        weight = G0 - self.ramp.drop(time + stage_times)
        forcing = b_k[None, :, None] * rudder[:, None, :] + b_G[None, :, None] * weight[:, None, :]
        limit = p.alpha_limit

        def f(x: np.ndarray, j: int) -> np.ndarray:
            d = A @ x + forcing[j]
            alpha = x[ALPHA]
            d[OMEGA] += jump * np.where(np.abs(alpha) > limit, alpha, 0.0)  # (12) beyond α_S
            return d

        x, peak = _rk4_substeps(f, state[:4].copy(), n, h)
        new = np.empty_like(state)
        new[:4] = x
        new[RUDDER], new[WEIGHT] = rudder[-1], weight[-1]
        new[SPEED] = state[SPEED]
        return new, peak

    def _rk4_varying(self, state: np.ndarray, command: np.ndarray, time: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
        """RK4 of eqs. (3)-(7) with the speed as a state (``speed_model="varying"``):
        v̇ = (T(t) − D(v))/m − g sin Θ, D = ½ ρ A_b C_D v² (eq. 1), and the coefficients
        (8)-(13) recomputed from v at every stage."""
        p = self.params
        n = self._n_rk4
        h = self.control_period / n
        stage_times = (0.5 * h) * np.arange(2 * n + 1)[:, None]
        rudder = self._servo(state[RUDDER], command, stage_times)
        G0 = state[WEIGHT] + self.ramp.drop(time)
        weight = G0 - self.ramp.drop(time + stage_times)
        thrust = np.broadcast_to(self.thrust.rate(time + stage_times), rudder.shape)
        drag_factor = 0.5 * p.water_density * p.body_area * p.drag_coefficient

        def f(x: np.ndarray, j: int) -> np.ndarray:
            _, theta, alpha, omega, v = x
            c = coefficients(p, v)
            k, G = rudder[j], weight[j]
            M_alpha = np.where(np.abs(alpha) <= p.alpha_limit, c.M_alpha_s, c.M_alpha_b)  # (12)
            path = theta - alpha  # Θ, (7)
            path_rate = (c.A_d * k + c.A_alpha * alpha + c.A_omega * omega - G) / (p.mass * v)
            omega_dot = (c.M_d * k + M_alpha * alpha + c.M_omega * omega) / p.inertia  # (4)
            v_dot = (thrust[j] - drag_factor * v * v) / p.mass - p.gravity * np.sin(path)
            return np.stack((v * path, omega, omega - path_rate, omega_dot, v_dot))

        x, peak = _rk4_substeps(f, np.vstack((state[:4], state[SPEED][None, :])), n, h)
        new = np.empty_like(state)
        new[:4] = x[:4]
        new[RUDDER], new[WEIGHT], new[SPEED] = rudder[-1], weight[-1], x[4]
        return new, peak


def _rk4_substeps(f, x: np.ndarray, n: int, h: float) -> tuple[np.ndarray, np.ndarray]:
    """n classical RK4 sub-steps of length h of ẋ = f(x, j), where j indexes the stage times
    0, h/2, h, 3h/2, ... (inputs precomputed there). Returns x and the largest |α| seen."""
    peak = np.abs(x[ALPHA])
    for i in range(n):
        j = 2 * i
        d1 = f(x, j)
        d2 = f(x + (0.5 * h) * d1, j + 1)
        d3 = f(x + (0.5 * h) * d2, j + 1)
        d4 = f(x + h * d3, j + 2)
        x = x + (h / 6.0) * (d1 + 2.0 * (d2 + d3) + d4)
        np.maximum(peak, np.abs(x[ALPHA]), out=peak)
    return x, peak
