"""The compiled core: every numba kernel of the step, behind a small public interface.

One batched implementation serves the single env (a batch of one), the vector env and
`supercav_env.dynamics.Plant.step`. All kernels live in this one module, so numba's own cache
check (the file's modification time) recompiles every kernel after any edit here.

Public interface (arrays are float64 unless said otherwise; N vehicles, M >= N in the batch):

``step_physics(state, command, rate, PT, E_s_pow, E_b, limit, mode, hold, new, peak)``
    The plant over one control period: ``state`` (N_STATE, M) → ``new``, the largest |α| at the
    step's 1 ms samples → ``peak`` (M,). ``PT``, ``E_s_pow``, ``E_b`` are a configuration's
    `StepMatrices` (``dynamics.step_matrices``), ``rate`` (M,) the weight-ramp rate k_G, ``mode``
    0 exact / 1 auto / 2 switched, ``hold`` (M,) bool vehicles kept as they are (or empty).
``step_task(state, peak, action, command, prev_action, integral, steps, target, hold, c, obs,
info, terminated, truncated, cause, reward)``
    Observation, reward terms, episode end and infos after the physics (`supercav_env.task`).
``step_batch(...)``
    One whole step of the default configuration in one call: the actions' check and clipping,
    `step_physics`, the autoresets and `step_task`. Its matrices are stacks (G, ...) of
    `StepMatrices`: G = 1, one plant for every vehicle, or G = M, a plant per vehicle (domain
    randomisation), each vehicle then stepped alone (the bits of a single env).
``step_one(work, obs, PT, E_s_pow, E_b, c)``
    `step_batch` on the single env's batch of one, held in one work column (rows ``ONE_*``);
    its matrices are stacks of one (``Plant.stacked_matrices``).
``observe(state, integral, target, c, obs)``
    The scaled observation alone (a reset).
``draw_starts(state, rows, u, start)``
    Fresh starts of vehicles ``rows`` from their U(−1, 1) draws ``u``.

``c`` is a one-element array of the record type `TASK_CONSTANTS` (`task_constants`), built by
`supercav_env.task.Task`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

STATE_NAMES = ("altitude", "theta", "alpha", "omega", "rudder", "weight", "speed")
"""Rows of a (N_STATE, N) state: y (m), θ (rad), α (rad), ω_z (rad/s), k (rad), G (N), v (m/s)."""
Y, THETA, ALPHA, OMEGA, RUDDER, WEIGHT, SPEED = range(len(STATE_NAMES))
N_STATE = len(STATE_NAMES)

EQUILIBRIUM = (6, 7)
"""Columns of the period map P that give α* and ω* (``dynamics._steady_state``)."""
FIRST_SAMPLE = 8
"""Column of P of the first α sample."""
_SAMPLE_BLOCK = 5
"""α samples per pass over the vehicles in ``_linear_map`` (5 and 10 run alike, 4 and 20 slower:
the loop over a block is unrolled)."""

class StepMatrices(NamedTuple):
    """The matrices of one period for a configuration (``dynamics.step_matrices``)."""

    PT: np.ndarray  # (8, 8 + n_sub): the period map, the steady state, the α samples
    E_s_pow: np.ndarray  # (n_sub + 1, 8, 8): j sub-steps in the linear regime
    E_b: np.ndarray  # (8, 8): one sub-step in the fins-lost regime


TASK_CONSTANTS = np.dtype([
    ("dt", np.float64),  # s, control period
    ("integral_limit", np.float64),  # m·s, clip of ∫(h − h_c) dt
    ("alpha_limit", np.float64),  # rad, α_S
    ("body_radius", np.float64),  # m, broach below this depth
    ("depth_band", np.float64),  # m, depth_limit beyond target ± this
    ("terminate_alpha", np.float64),  # 1.0: the α-limit ends an episode, 0.0: it does not
    ("n_steps", np.float64),  # steps per episode (a float: the step counters are float64)
    ("depth_scale", np.float64),  # m, e in the depth term (e / depth_scale)²
    ("depth_cap", np.float64),  # -, cap of that square
    ("depth_linear", np.float64),  # -, weight of the linear depth term |e| / depth_scale
    ("depth_root_cap", np.float64),  # -, √depth_cap, cap of |e| / depth_scale in that term
    ("alpha_margin", np.float64),  # -, fraction of α_S where the α penalty starts
    ("alpha_weight", np.float64),  # -, weight of the α penalty
    ("rate_weight", np.float64),  # -, weight of the rudder-rate penalty
    ("dt_ratio", np.float64),  # -, control_period / REFERENCE_PERIOD
    ("worst", np.float64),  # -, termination penalty per step left (worst step cost × termination_weight)
    ("bound", np.float64),  # -, clip of every scaled observation component
    ("k0", np.float64),  # rad, nominal trim rudder
    ("kauth", np.float64),  # rad, rudder authority per unit action
    ("inv_depth_scale", np.float64),  # 1/m
    ("inv_alpha_limit", np.float64),  # 1/rad
    ("inv_margin_span", np.float64),  # 1 / (1 − alpha_margin)
    ("inv_scale", np.float64, (7,)),  # 1 / observation scales
    ("offset", np.float64, (7,)),  # observation offsets
])
"""The task's constants as the kernels read them: a record type. `task_constants` makes the
one-element array the kernels take as ``c``; each kernel reads its fields as ``c[0].name``."""


def task_constants(**values: float | tuple[float, ...]) -> np.ndarray:
    """A read-only one-element array of `TASK_CONSTANTS` from every field's value."""
    missing = set(TASK_CONSTANTS.names) - set(values)
    unknown = set(values) - set(TASK_CONSTANTS.names)
    if missing or unknown:
        raise ValueError(f"task_constants needs exactly the fields {TASK_CONSTANTS.names}; "
                         f"missing {sorted(missing)}, unknown {sorted(unknown)}")
    out = np.zeros(1, dtype=TASK_CONSTANTS)
    for name, value in values.items():
        out[0][name] = value
    out.setflags(write=False)
    return out


@numba.njit(cache=True, inline="always")
def _dot6(al: float, om: float, k: float, g: float, kc: float, kg: float, p2: float, p3: float,
          p4: float, p5: float, p6: float, p7: float) -> float:
    """An output that depends on [α, ω, k, G, k_c, k_G] (α and ω), the terms in this order in
    every kernel."""
    return al * p2 + om * p3 + k * p4 + g * p5 + kc * p6 + kg * p7


@numba.njit(cache=True, inline="always")
def _dot7(th: float, al: float, om: float, k: float, g: float, kc: float, kg: float,
          p1: float, p2: float, p3: float, p4: float, p5: float, p6: float, p7: float) -> float:
    """The pitch output: all inputs but the altitude."""
    return th * p1 + al * p2 + om * p3 + k * p4 + g * p5 + kc * p6 + kg * p7


@numba.njit(cache=True, inline="always")
def _dot8(y: float, th: float, al: float, om: float, k: float, g: float, kc: float, kg: float,
          p0: float, p1: float, p2: float, p3: float, p4: float, p5: float, p6: float,
          p7: float) -> float:
    """The altitude output: all eight inputs (``_STATE_INPUTS``)."""
    return y * p0 + th * p1 + al * p2 + om * p3 + k * p4 + g * p5 + kc * p6 + kg * p7


@numba.njit(cache=True, inline="always")
def _deviations(al: float, om: float, k: float, g: float, kc: float, P: np.ndarray
                ) -> tuple[float, float, float, float]:
    """(α*, α − α*, ω − ω*, k − k_c): the steady state of the step's weight and command
    (P's columns ``EQUILIBRIUM``) and the deviations from it that the α samples take."""
    a_eq = g * P[5, EQUILIBRIUM[0]] + kc * P[6, EQUILIBRIUM[0]]
    w_eq = g * P[5, EQUILIBRIUM[1]] + kc * P[6, EQUILIBRIUM[1]]
    return a_eq, al - a_eq, om - w_eq, k - kc


@numba.njit(cache=True, inline="always")
def _alpha_sample(a_eq: float, da: float, dw: float, dk: float, kg: float, q2: float,
                  q3: float, q4: float, q7: float) -> float:
    """α at a sub-step end: α* plus the deviations' part and the ramp's (P's column of that
    sample, rows α, ω, k, k_G), the terms in this order in every kernel."""
    return a_eq + (da * q2 + dw * q3 + dk * q4 + kg * q7)


@numba.njit(cache=True, inline="always")
def _state_row(z: np.ndarray, E: np.ndarray, out: np.ndarray) -> None:
    """out[:6] = the state part of z @ E for z (8,) and a map E (8, ≥ 6) of the model's
    structure (``_impose_structure``): each output over the inputs it depends on only, by the
    helpers of the batched period map (``_linear_map``), so a vehicle gets the same bits alone
    or in a batch."""
    out[0] = _dot8(z[0], z[1], z[2], z[3], z[4], z[5], z[6], z[7], E[0, 0], E[1, 0], E[2, 0],
                   E[3, 0], E[4, 0], E[5, 0], E[6, 0], E[7, 0])
    out[1] = _dot7(z[1], z[2], z[3], z[4], z[5], z[6], z[7], E[1, 1], E[2, 1], E[3, 1], E[4, 1],
                   E[5, 1], E[6, 1], E[7, 1])
    for j in range(2, 4):
        out[j] = _dot6(z[2], z[3], z[4], z[5], z[6], z[7], E[2, j], E[3, j], E[4, j], E[5, j],
                       E[6, j], E[7, j])
    out[4] = z[4] * E[4, 4] + z[6] * E[6, 4]
    out[5] = z[5] * E[5, 5] + z[7] * E[7, 5]


@numba.njit(cache=True, inline="always")
def _row_times(z: np.ndarray, E: np.ndarray, out: np.ndarray) -> None:
    """out = z @ E for z (8,) and a sub-step map E (8, 8) of the model's structure: the state
    by ``_state_row``, the command and the ramp rate carried over."""
    _state_row(z, E, out)
    out[6] = z[6] * E[6, 6]
    out[7] = z[7] * E[7, 7]


@numba.njit(cache=True)
def _switched_substeps(z: np.ndarray, E_s: np.ndarray, E_b: np.ndarray, n_sub: int,
                       limit: float, work: np.ndarray) -> float:
    """One period of the switched path for one vehicle: z (8,) is advanced in place through
    n_sub sub-steps, each exact in the regime of eq. (12) that holds at its start; a sub-step in
    which |α| crosses α_S blends the two regimes' maps by the fraction of it spent in each (the
    crossing located by linear interpolation of |α|). Returns the largest |α| seen."""
    peak = abs(z[ALPHA])
    zs, zo = work[0], work[1]
    for _ in range(n_sub):
        a0 = abs(z[ALPHA])
        beyond = a0 > limit
        _row_times(z, E_b if beyond else E_s, zs)
        a1 = abs(zs[ALPHA])
        if beyond != (a1 > limit):
            stay = min(max((limit - a0) / (a1 - a0), 0.0), 1.0)
            _row_times(z, E_s if beyond else E_b, zo)
            for j in range(8):
                zs[j] = stay * zs[j] + (1.0 - stay) * zo[j]
        for j in range(8):
            z[j] = zs[j]
        peak = max(peak, abs(z[ALPHA]))
    return peak


@numba.njit(cache=True, inline="always")
def _first_exit(al: float, om: float, k: float, g: float, kc: float, kg: float, PT: np.ndarray,
                limit: float) -> tuple[int, float]:
    """(the first sub-step whose end leaves ±α_S, n_sub if none; the largest |α| before it,
    the step's start included). A vehicle already beyond α_S leaves at sub-step 0."""
    n_sub = PT.shape[1] - FIRST_SAMPLE
    p = abs(al)
    if p > limit:
        return 0, p
    a_eq, da, dw, dk = _deviations(al, om, k, g, kc, PT)
    for s in range(n_sub):
        j = FIRST_SAMPLE + s
        a = abs(_alpha_sample(a_eq, da, dw, dk, kg, PT[2, j], PT[3, j], PT[4, j], PT[7, j]))
        if a > limit:
            return s, p
        p = np.fmax(p, a)
    return n_sub, p


@numba.njit(cache=True)
def _linear_map(y: np.ndarray, th: np.ndarray, al: np.ndarray, om: np.ndarray, k: np.ndarray,
                g: np.ndarray, kc: np.ndarray, kg: np.ndarray, P: np.ndarray, ny: np.ndarray,
                nth: np.ndarray, nal: np.ndarray, nom: np.ndarray, nk: np.ndarray,
                ng: np.ndarray, peak: np.ndarray) -> None:
    """The exact linear map of one period for every vehicle: the new rows ny..ng (each a column
    of P, over the inputs it depends on, as ``_state_row``) and the largest |α| of the step's
    start and 1 ms samples into ``peak`` (each sample from the six inputs it depends on,
    ``_STATE_INPUTS``). One loop per output, over the vehicles: the compiler vectorises each
    (kept a function of its own, on plain rows, so that it does). Each α sample is α* plus four
    deviation terms (``_alpha_sample``)."""
    n = y.shape[0]
    for i in range(n):
        ny[i] = _dot8(y[i], th[i], al[i], om[i], k[i], g[i], kc[i], kg[i], P[0, 0], P[1, 0],
                      P[2, 0], P[3, 0], P[4, 0], P[5, 0], P[6, 0], P[7, 0])
    for i in range(n):
        nth[i] = _dot7(th[i], al[i], om[i], k[i], g[i], kc[i], kg[i], P[1, 1], P[2, 1],
                       P[3, 1], P[4, 1], P[5, 1], P[6, 1], P[7, 1])
    for j in range(2, 4):
        out = nal if j == 2 else nom
        p2, p3, p4, p5, p6, p7 = P[2, j], P[3, j], P[4, j], P[5, j], P[6, j], P[7, j]
        for i in range(n):
            out[i] = _dot6(al[i], om[i], k[i], g[i], kc[i], kg[i], p2, p3, p4, p5, p6, p7)
    for i in range(n):
        nk[i] = k[i] * P[4, 4] + kc[i] * P[6, 4]
    for i in range(n):
        ng[i] = g[i] * P[5, 5] + kg[i] * P[7, 5]
    a_eq, da, dw, dk = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        a_eq[i], da[i], dw[i], dk[i] = _deviations(al[i], om[i], k[i], g[i], kc[i], P)
        peak[i] = abs(al[i])
    # The α samples, _SAMPLE_BLOCK columns of P at a time (their coefficients in a small array,
    # every vehicle's running peak in a register): the form the compiler vectorises best over the
    # vehicles. max, not np.fmax, here: NaN never reaches it unnoticed (a NaN input makes the new
    # state NaN, which the task rejects).
    q = np.empty((_SAMPLE_BLOCK, 4))
    m = P.shape[1]
    j = FIRST_SAMPLE
    while j < m:
        b = min(_SAMPLE_BLOCK, m - j)
        for t in range(b):
            q[t, 0], q[t, 1], q[t, 2], q[t, 3] = P[2, j + t], P[3, j + t], P[4, j + t], P[7, j + t]
        if b == _SAMPLE_BLOCK:  # a constant count: the sample loop unrolled
            _block_peaks(a_eq, da, dw, dk, kg, q, _SAMPLE_BLOCK, peak)
        else:
            _block_peaks(a_eq, da, dw, dk, kg, q, b, peak)
        j += b


@numba.njit(cache=True, inline="always")
def _block_peaks(a_eq: np.ndarray, da: np.ndarray, dw: np.ndarray, dk: np.ndarray,
                 kg: np.ndarray, q: np.ndarray, b: int, peak: np.ndarray) -> None:
    """peak = max(peak, |α|) over the b samples whose coefficients are q[:b] (rows: α, ω, k,
    k_G of their columns of P), for every vehicle."""
    for i in range(peak.shape[0]):
        x0, x2, x3, x4, x7 = a_eq[i], da[i], dw[i], dk[i], kg[i]
        p = peak[i]
        for t in range(b):
            p = max(p, abs(_alpha_sample(x0, x2, x3, x4, x7, q[t, 0], q[t, 1], q[t, 2], q[t, 3])))
        peak[i] = p


@numba.njit(cache=True)
def step_physics(state: np.ndarray, command: np.ndarray, rate: np.ndarray, PT: np.ndarray,
                 E_s_pow: np.ndarray, E_b: np.ndarray, limit: float, mode: int, hold: np.ndarray,
                 new: np.ndarray, peak: np.ndarray) -> None:
    """Advance each vehicle (column of ``state``) one period into ``new``; its peak |α| into
    ``peak``. mode 0: the exact linear map only; 1: the linear map, then the switched path where
    a 1 ms α sample left ±α_S; 2: the switched path for every vehicle. ``hold`` (N,) or empty:
    vehicles left as they are (peak = |α|).

    Each element is summed in the same order whatever N is (a vehicle alone and in a batch get
    the same bits). The switched path starts at the first sub-step whose end leaves ±α_S: the
    sub-steps before it are linear, taken at once by E_s_pow."""
    n = state.shape[1]
    n_sub = PT.shape[1] - FIRST_SAMPLE
    al = state[ALPHA]
    # One vehicle in mode 1 (the single env, a randomised vehicle) takes the linear map by the
    # per-vehicle helpers of the same expressions (``_first_exit``, ``_state_row``): the same
    # bits as in a batch, without the batch loops' fixed cost.
    alone = n == 1 and mode == 1
    if mode != 2 and not alone:
        _linear_map(state[0], state[1], al, state[3], state[4], state[5], command, rate, PT,
                    new[0], new[1], new[2], new[3], new[4], new[5], peak)
    z = np.empty(8)
    work = np.empty((2, 8))
    held = hold.shape[0] > 0
    for i in range(n):
        new[6, i] = state[6, i]
        if held and hold[i]:
            for r in range(7):
                new[r, i] = state[r, i]
            peak[i] = abs(al[i])
            continue
        if not (mode == 2 or alone or (mode == 1 and peak[i] > limit)):
            continue  # the batched linear map holds
        first, p = (0, abs(al[i])) if mode == 2 else _first_exit(
            al[i], state[3, i], state[4, i], state[5, i], command[i], rate[i], PT, limit)
        for r in range(6):
            z[r] = state[r, i]
        z[6], z[7] = command[i], rate[i]
        if first == n_sub:  # alone, α within ±α_S at every sample: the linear map
            _state_row(z, PT, work[0])
            for r in range(6):
                new[r, i] = work[0, r]
            peak[i] = p
        else:
            peak[i] = max(p, _switched_from(z, E_s_pow, E_b, first, n_sub, limit, work))
            for r in range(6):
                new[r, i] = z[r]


@numba.njit(cache=True)
def _switched_from(z: np.ndarray, E_s_pow: np.ndarray, E_b: np.ndarray, first: int, n_sub: int,
                   limit: float, work: np.ndarray) -> float:
    """z (8,) through the linear sub-steps before ``first`` at once, then the switched path
    for the remaining n_sub − first; z is updated in place. Returns the peak |α| of the
    switched part (from the start of sub-step ``first``)."""
    if first > 0:
        _row_times(z, E_s_pow[first], work[0])
        for j in range(8):
            z[j] = work[0, j]
    return _switched_substeps(z, E_s_pow[1], E_b, n_sub - first, limit, work)


@numba.njit(cache=True)
def _observe_rows(y: np.ndarray, th: np.ndarray, al: np.ndarray, om: np.ndarray, k: np.ndarray,
                  v: np.ndarray, integral: np.ndarray, target: np.ndarray, c: np.ndarray,
                  obs: np.ndarray) -> None:
    """The observation of the first N vehicles into ``obs`` (7, N) float32 (the rows may be
    longer), the expressions of ``_observe_row``; one loop per component (each vectorised)."""
    n = obs.shape[1]
    r = c[0]
    b = r.bound
    # observation = (physical − offset) / scale, as products with the reciprocal scales
    s, o = r.inv_scale, r.offset
    s0, s1, s2, s3, s4, s5, s6 = s[0], s[1], s[2], s[3], s[4], s[5], s[6]
    o0, o1, o2, o3, o4, o5, o6 = o[0], o[1], o[2], o[3], o[4], o[5], o[6]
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
def observe(state: np.ndarray, integral: np.ndarray, target: np.ndarray, c: np.ndarray,
                    obs: np.ndarray) -> bool:
    """The observation (7, N) float32 of each vehicle; False if a state is not finite."""
    _observe_rows(state[0], state[1], state[2], state[3], state[4], state[6], integral, target,
                  c, obs)
    return _all_finite(state)


@numba.njit(cache=True)
def step_task(state: np.ndarray, peak: np.ndarray, action: np.ndarray, command: np.ndarray,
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
    r = c[0]
    dt, n_steps, i_limit = r.dt, r.n_steps, r.integral_limit
    limit, radius, band = r.alpha_limit, r.body_radius, r.depth_band
    alpha_ends = r.terminate_alpha != 0.0
    dt_ratio, margin, cap = r.dt_ratio, r.alpha_margin, r.depth_cap
    w_linear, root_cap = r.depth_linear, r.depth_root_cap
    inv_scale, inv_limit, inv_span = r.inv_depth_scale, r.inv_alpha_limit, r.inv_margin_span
    w_alpha, w_rate, worst = r.alpha_weight, r.rate_weight, r.worst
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
        square_and_line = min(e * e, cap) + w_linear * min(abs(e), root_cap)
        t_depth[i] = 0.0 if hold[i] else -square_and_line * dt_ratio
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


@numba.njit(cache=True, inline="always")
def _drawn_start(state: np.ndarray, i: int, u: np.ndarray, start: np.ndarray) -> None:
    """Vehicle i's fresh start into ``state`` from its three U(−1, 1) draws ``u`` (depth, α, ω),
    as the single env's ``start_state``; ``start`` is the env's ``_start_consts``."""
    alpha = start[2] + u[1] * start[3]
    state[Y, i] = -(start[0] + u[0] * start[1])
    state[THETA, i], state[ALPHA, i] = alpha, alpha
    state[OMEGA, i] = u[2] * start[4]
    state[RUDDER, i], state[WEIGHT, i], state[SPEED, i] = start[5], start[6], start[7]


@numba.njit(cache=True)
def draw_starts(state: np.ndarray, rows: np.ndarray, u: np.ndarray, start: np.ndarray) -> None:
    """``_drawn_start`` for vehicles ``rows``, ``u`` (len(rows), 3) their draws."""
    for j in range(rows.shape[0]):
        _drawn_start(state, rows[j], u[j], start)


@numba.njit(cache=True)
def step_batch(state: np.ndarray, action: np.ndarray, hold: np.ndarray, draws: np.ndarray,
               cursor: np.ndarray, start: np.ndarray, PT: np.ndarray, E_s_pow: np.ndarray,
               E_b: np.ndarray, limit: float, rate: np.ndarray, target: np.ndarray,
               c: np.ndarray, integral: np.ndarray, prev_action: np.ndarray, steps: np.ndarray,
               new: np.ndarray, peak: np.ndarray, obs: np.ndarray, info: np.ndarray,
               terminated: np.ndarray, truncated: np.ndarray, cause: np.ndarray,
               reward: np.ndarray, clipped: np.ndarray, exhausted: np.ndarray) -> int:
    """One step of the whole batch in the default configuration (``_fast``), in one call: the
    physics (`step_physics`), the autoresets (``hold``: fresh starts from the
    drawn-ahead ``draws``, as ``_reset_rows``, written into ``new``; ``state`` is not written)
    and the task (`step_task`): the very kernels of the general path. With ``draws`` of no
    column the held vehicles' fresh starts are already in ``state`` (with their integral,
    previous action and step count), drawn by the caller.

    ``PT``, ``E_s_pow``, ``E_b``: stacks (G, ...) of `StepMatrices`, G = 1 (every vehicle) or
    G = M (vehicle i steps alone on its own, the same bits as a batch of one).

    ``action`` (N,) is raw (N = obs.shape[1] <= M vehicles: the rest are the idle padding,
    always held); ``hold`` becomes the episodes that ended. Returns the number of vehicles whose
    draws ran out, listed first in ``exhausted`` (``_refill`` them), −1 if an action is not
    finite (nothing done), −2 if the state is not finite."""
    n, m = obs.shape[1], state.shape[1]
    command = np.empty(m)
    k_0, k_auth = c[0].k0, c[0].kauth
    bad = 0
    for i in range(n):
        a = float(action[i])
        bad += 0 if math.isfinite(a) else 1
        a = min(max(a, -1.0), 1.0)
        clipped[i] = a
        command[i] = k_0 + a * k_auth
    if bad:
        return -1
    for i in range(n, m):  # the padding holds its trim rudder
        clipped[i], command[i] = 0.0, k_0 + 0.0 * k_auth
    if PT.shape[0] == 1:  # one plant for the batch
        step_physics(state, command, rate, PT[0], E_s_pow[0], E_b[0], limit, 1, hold, new, peak)
    else:  # a plant per vehicle: each alone, as a batch of one, in contiguous columns (so that
        # step_physics has the argument types of the branch above, and compiles once)
        one, one_new = np.empty((N_STATE, 1)), np.empty((N_STATE, 1))
        for i in range(m):
            for r in range(N_STATE):
                one[r, 0] = state[r, i]
            step_physics(one, command[i:i + 1], rate[i:i + 1], PT[i], E_s_pow[i], E_b[i], limit,
                         1, hold[i:i + 1], one_new, peak[i:i + 1])
            for r in range(N_STATE):
                new[r, i] = one_new[r, 0]
    n_out = 0
    for i in range(n):
        if hold[i] and draws.shape[1] > 0:  # next-step autoreset from the drawn-ahead starts
            j = cursor[i]
            cursor[i] = j + 1
            if cursor[i] == draws.shape[1]:
                exhausted[n_out] = i
                n_out += 1
            _drawn_start(new, i, draws[i, j], start)
            integral[i], prev_action[i], steps[i] = 0.0, 0.0, 0.0
    if not step_task(new, peak, clipped, command, prev_action, integral, steps, target, hold,
                        c, obs, info, terminated, truncated, cause, reward):
        return -2
    for i in range(n):
        hold[i] = terminated[i] or truncated[i]
    return n_out  # (the padding stays held)




# --- the single env: a batch of one held in one work column ------------------------------------
(ONE_INTEGRAL, ONE_PREV_ACTION, ONE_STEPS, ONE_TARGET, ONE_RATE, ONE_ACTION, ONE_CLIPPED,
 ONE_PEAK, ONE_REWARD, ONE_CAUSE, ONE_TRUNCATED) = range(2 * N_STATE, 2 * N_STATE + 11)
"""Rows of the single env's work column after the state (rows 0-6) and its next state (7-13):
the vehicle's arrays of `step_batch`, then the step's termination code and truncation (1.0 or
0.0) as floats; then the step's info rows (``ONE_INFO``, the rows of `step_task`'s info array).
``ONE_ACTION`` holds the raw action (`step_one` checks and clips it)."""
ONE_INFO = 2 * N_STATE + 11
"""First row of the info rows in the work column."""


def one_work_rows(info_rows: int) -> int:
    """Rows of the single env's work column for ``info_rows`` info rows."""
    return ONE_INFO + info_rows


@numba.njit(cache=True)
def step_one(work: np.ndarray, obs: np.ndarray, PT: np.ndarray, E_s_pow: np.ndarray,
             E_b: np.ndarray, c: np.ndarray) -> int:
    """`step_batch` on a batch of one, without an autoreset: the single env's step in one call
    of few arguments (a call's cost grows with its arguments, and at N = 1 it is much of the
    step). ``work`` (`one_work_rows`, 1) float64 holds the vehicle's arrays (rows ``ONE_*``);
    the new state is copied into rows 0-6. Returns `step_batch`'s code (0, −1 for a non-finite
    action, −2 for a non-finite state)."""
    hold = np.zeros(1, dtype=np.bool_)
    ends = np.empty((2, 1), dtype=np.bool_)  # terminated, truncated
    codes = np.zeros((3, 1), dtype=np.int64)  # cause, cursor, exhausted
    out = step_batch(work[:N_STATE], work[ONE_ACTION], hold, np.empty((1, 0, 3)), codes[1],
                     np.empty(0), PT, E_s_pow, E_b, c[0].alpha_limit, work[ONE_RATE],
                     work[ONE_TARGET], c, work[ONE_INTEGRAL], work[ONE_PREV_ACTION],
                     work[ONE_STEPS], work[N_STATE:2 * N_STATE], work[ONE_PEAK], obs,
                     work[ONE_INFO:], ends[0], ends[1], codes[0], work[ONE_REWARD],
                     work[ONE_CLIPPED], codes[2])
    if out == -1:  # nothing done
        return out
    for r in range(N_STATE):
        work[r, 0] = work[N_STATE + r, 0]
    work[ONE_CAUSE, 0] = codes[0, 0]
    work[ONE_TRUNCATED, 0] = 1.0 if ends[1, 0] else 0.0
    return out
