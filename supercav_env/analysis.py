"""Linear analysis of the pitch-plane model on python-control: eqs. (14)-(21), (25)-(30).

Everything here is built from the environment's own physics core: the state-space model comes
from :func:`supercav_env.dynamics.state_matrices` and the combined coefficients from
:func:`supercav_env.dynamics.coefficients`, so the analysis and the environment cannot drift
apart. Signs follow docs/model.md §1 (altitude y up positive, depth h = −y, rudder k
positive nose-up); the controller acts on the altitude error, d = G_c (y_c − y) (docs/model.md §3.4).

Main entry points:

- :func:`linear_model` — ``control.StateSpace`` of eqs. (3)-(7), optionally with the servo.
- :func:`transfer_functions` — the minimal SISO transfer functions of eqs. (17)-(21).
- :func:`relay_bound`, :func:`ramp_offset`, :func:`d_min`, :func:`pid_loop` — the design
  quantities of eqs. (30), (27), (16) and (28).
- :func:`summary` / :func:`summary_markdown` — docs/model.md §5, row by row, recomputed here.

``python -m supercav_env.analysis --out DIR`` writes the paper's Figs. 3-9 as PNGs and the
summary table as ``summary.md``.
"""

from __future__ import annotations

import argparse
import functools
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import control
import numpy as np

from . import dynamics
from .params import BOOSTER_WEIGHT_RATE, DEG, VehicleParams

STATES = ("altitude", "theta", "alpha", "omega")
"""State names of :func:`linear_model` (order of ``dynamics.state_matrices``); + "rudder"."""
INPUTS = ("rudder", "weight")
"""Input names: head-rudder deflection k (or its command with the servo), rad; weight G, N."""
OUTPUTS = ("alpha", "omega", "theta", "altitude", "depth")
"""Output names: α (rad), ω_z (rad/s), θ (rad), altitude y (m), depth h = −y (m)."""

TF_KEYS = tuple(f"{u}->{y}" for u in INPUTS for y in ("alpha", "omega", "theta", "altitude"))
"""Keys of :func:`transfer_functions`."""

PID_KP = 7.2955e-3
"""k_P, rad/m: proportional gain of the example PID (28), docs/model.md §5."""
PID_TD = 9.1194e-3
"""T_D, rad·s/m: derivative gain of the example PID (28), a gain, not a time (docs/model.md §3.6)."""
PID_KI = 1.4591e-3
"""1/T_I, rad/(m·s): integral gain of the example PID (28), docs/model.md §5."""

STEP_TIME = 2.0
"""s: horizon of the rudder→α step response (≈ 3 settling times)."""
STEP_SAMPLES = 20001
"""-: samples of that horizon (0.1 ms spacing, so the 78 ms peak time is resolved to 0.1 %)."""
OPEN_LOOP_TIME = 4.0
"""s: the paper's sailing time, for the open-loop weight-ramp drift (Section 4 item 3)."""
_TEST_POINT = 10.0j
"""rad/s: point of the s-plane where a transfer function's gain is matched to its state space."""


# --- the linear model ---------------------------------------------------------------------------
def _params(params: VehicleParams | None) -> VehicleParams:
    if params is None:
        return VehicleParams()
    if not isinstance(params, VehicleParams):
        raise TypeError(f"params must be a VehicleParams or None, got {type(params).__name__}")
    return params


def linear_model(params: VehicleParams | None = None, servo: bool = False) -> control.StateSpace:
    """The linearised pitch plane of eqs. (3)-(7) (M^α = M^α_s, |α| ≤ α_S), continuous time.

    States: altitude y (m), θ (rad), α (rad), ω_z (rad/s), and with ``servo`` the rudder
    deflection k (rad, first-order lag of time constant t_conv/3, docs/model.md §6). Inputs:
    ``rudder`` (rad: the deflection, or its command when ``servo``) and ``weight`` G (N, the
    deviation from G_0 in a linear reading). Outputs: ``alpha``, ``omega``, ``theta``,
    ``altitude`` and ``depth`` = −altitude (m). The matrices are those of the environment,
    ``dynamics.state_matrices``.
    """
    p = _params(params)
    A, B = dynamics.state_matrices(p, servo=servo)
    n = A.shape[0]
    states = STATES + (("rudder",) if servo else ())
    C = np.zeros((len(OUTPUTS), n))
    for row, name in enumerate(("alpha", "omega", "theta", "altitude")):
        C[row, states.index(name)] = 1.0
    C[OUTPUTS.index("depth"), states.index("altitude")] = -1.0  # h = −y (docs/model.md §1)
    return control.ss(A, B, C, np.zeros((len(OUTPUTS), len(INPUTS))),
                      states=list(states), inputs=list(INPUTS), outputs=list(OUTPUTS),
                      name="supercav_servo" if servo else "supercav")


def _minimal_tf(sub: control.StateSpace, name: str) -> control.TransferFunction:
    """A SISO state space as a minimal transfer function with clean zeros and poles.

    ``ss2tf`` leaves round-off leading numerator coefficients (spurious zeros near 1e15 rad/s);
    instead take the invariant zeros and the poles of ``sub``, match the gain at one point of the
    s-plane, and let ``control.minreal`` cancel the decoupling zeros against the uncontrollable
    or unobservable modes.
    """
    zeros, poles = sub.zeros(), sub.poles()
    s0 = _TEST_POINT
    gain = complex(sub(s0)) * np.prod(s0 - poles) / np.prod(s0 - zeros)
    full = control.tf(gain.real * np.poly(zeros).real, np.poly(poles).real)
    tf = control.minreal(full, verbose=False)
    return control.tf(tf.num[0][0], tf.den[0][0], inputs=sub.input_labels,
                      outputs=sub.output_labels, name=name)


def transfer_functions(params: VehicleParams | None = None) -> dict[str, control.TransferFunction]:
    """The transfer functions of eqs. (17)-(21), altitude convention (docs/model.md §3.1), minimal.

    Keys ``"rudder->alpha"`` … ``"weight->altitude"`` (see ``TF_KEYS``); units rad/rad,
    (rad/s)/rad, rad/rad, m/rad for the rudder and rad/N, (rad/s)/N, rad/N, m/N for the weight.
    They share the denominator X̄(s)/(m v J_z) of (21), times s for θ (19) and s² for y (20).
    """
    sys = linear_model(params, servo=False)
    out = {}
    for key in TF_KEYS:
        u, y = key.split("->")
        out[key] = _minimal_tf(sys[y, u], key)
    return out


def characteristic_polynomial(params: VehicleParams | None = None) -> np.ndarray:
    """Coefficients of X̄(s) = m v J_z s² + (A^α J_z − m v M^ω) s + … of eq. (21), highest first.

    The denominator of the rudder→α transfer function is X̄(s) / (m v J_z) (monic); this scales it
    back to the paper's normalisation, leading coefficient m v J_z (kg²·m³/s).
    """
    p = _params(params)
    den = transfer_functions(p)["rudder->alpha"].den[0][0]
    return p.mass * p.speed * p.inertia * np.asarray(den) / den[0]


# --- design quantities --------------------------------------------------------------------------
def alpha_step_info(params: VehicleParams | None = None) -> dict[str, float]:
    """``control.step_info`` of the rudder→α unit step (Fig. 3): overshoot %, peak time s, …

    Adds ``"StaticGain"``, k_kα of eq. (30), rad/rad (the transfer function's DC gain).
    """
    g = transfer_functions(params)["rudder->alpha"]
    t = np.linspace(0.0, STEP_TIME, STEP_SAMPLES)
    info = dict(control.step_info(g, timepts=t))
    info["StaticGain"] = float(np.real(control.dcgain(g)))
    return info


@functools.lru_cache(maxsize=16)
def relay_bound(params: VehicleParams | None = None) -> float:
    """The largest relay amplitude Δk of eq. (30), rad: (α_S − α_0) / (k_kα (1 + 2φ)).

    k_kα: rudder→α static gain; φ: fractional overshoot of the rudder→α unit step
    (``control.step_info``); α_0: the trim (14). Necessary, not sufficient (docs/model.md §3.8):
    a relay step of 2Δk from α_0 − k_kα Δk peaks at α_0 + k_kα Δk (1 + 2φ). Cached per vehicle
    (a frozen, hashable dataclass), since every `SignSwitchingPID` checks its amplitude here.
    """
    p = _params(params)
    info = alpha_step_info(p)
    alpha_0, _ = dynamics.trim(p)
    phi = info["Overshoot"] / 100.0
    return (p.alpha_limit - alpha_0) / (info["StaticGain"] * (1.0 + 2.0 * phi))  # (30)


def weight_rate(params: VehicleParams | None = None) -> float:
    """k_G, N/s, of the ramp segment that lasts (the last of ``params.weight_ramp``), (22)-(24)."""
    return float(_params(params).weight_ramp[-1][1])


def ramp_offset(params: VehicleParams | None = None, integral_gain: float = PID_KI,
                rate: float | None = None) -> float:
    """Steady altitude offset under the weight ramp G(s) = −k_G/s², eq. (27) corrected, m.

    y_ss = −M^α k_G / (K_I (A^α M^d − A^d M^α)) with K_I = 1/T_I (rad/(m·s)) the integral gain
    of the depth controller (docs/model.md §3.5); positive means the vehicle settles above its
    commanded altitude. ``rate`` is k_G in N/s (default: :func:`weight_rate`).
    Infinite without integral action (``integral_gain`` = 0).
    """
    p = _params(params)
    c = dynamics.coefficients(p)
    k_G = weight_rate(p) if rate is None else rate
    if integral_gain == 0:
        return math.inf
    return -c.M_alpha_s * k_G / (integral_gain * (c.A_alpha * c.M_d - c.A_d * c.M_alpha_s))  # (27)


def d_min(params: VehicleParams | None = None, alpha: float = 0.0) -> float:
    """Least rudder that stops α from growing once |α| > α_S, eq. (16), rad (``alpha`` in rad)."""
    return dynamics.d_min(_params(params), alpha)


@dataclass(frozen=True)
class LoopProperties:
    """A unity negative-feedback loop u = e = r − y around L(s), as ``control`` reports it.

    Frequencies in rad/s; gain margins as factors (a factor < 1 means the loop goes unstable if
    the gain *falls* by it: conditional stability); phase margin in degrees.
    """

    loop: control.TransferFunction
    """Open loop L(s) (controller × plant)."""
    closed_loop: control.TransferFunction
    """L / (1 + L): command → output."""
    poles: np.ndarray
    """Closed-loop poles, rad/s, sorted by imaginary part then real part."""
    gain_margin: float
    """``control.stability_margins``' gain margin (the one nearest 0 dB), factor."""
    phase_margin: float
    """Phase margin at the gain crossover, deg."""
    phase_crossover: float
    """Frequency of ``gain_margin``, rad/s (nan if none)."""
    gain_crossover: float
    """Gain-crossover frequency |L(jω)| = 1, rad/s."""
    crossover_slope: float
    """Local slope of |L| at the gain crossover, dB/decade (see :func:`magnitude_slope`)."""
    upper_gain_margin: float
    """Smallest factor > 1 by which the gain may rise before instability (inf if none)."""
    upper_phase_crossover: float
    """Frequency of ``upper_gain_margin``, rad/s (nan if none)."""
    lower_gain_margin: float
    """Largest factor < 1 to which the gain may fall before instability (0 if none)."""
    lower_phase_crossover: float
    """Frequency of ``lower_gain_margin``, rad/s (nan if none)."""

    @property
    def stable(self) -> bool:
        """True when every closed-loop pole has a negative real part."""
        return bool(np.all(self.poles.real < 0))


def magnitude_slope(loop: control.TransferFunction, omega: float) -> float:
    """Local slope d(20 log10 |L(jω)|)/d(log10 ω) at ``omega`` (rad/s), dB/decade.

    A central difference over ±1e-4 decade of ``control.frequency_response``.
    """
    d = 1e-4  # decades
    response = control.frequency_response(loop, omega * 10.0 ** np.array([-d, d]))
    mag = 20.0 * np.log10(np.asarray(response.magnitude).ravel())
    return float((mag[1] - mag[0]) / (2 * d))


def loop_properties(loop: control.TransferFunction) -> LoopProperties:
    """Closed-loop poles, margins (``control.stability_margins``) and crossover slope of L(s)."""
    gm, pm, _, w_pc, w_gc, _ = control.stability_margins(loop)
    closed = control.feedback(loop, 1)
    poles = np.asarray(closed.poles())
    poles = poles[np.lexsort((poles.real, poles.imag))]
    slope = magnitude_slope(loop, w_gc) if np.isfinite(w_gc) and w_gc > 0 else math.nan
    gms, _, _, w_pcs, _, _ = control.stability_margins(loop, returnall=True)
    gms, w_pcs = np.asarray(gms, dtype=float), np.asarray(w_pcs, dtype=float)
    up, low = gms > 1, gms < 1
    upper = (float(gms[up].min()), float(w_pcs[up][np.argmin(gms[up])])) if up.any() \
        else (math.inf, math.nan)
    lower = (float(gms[low].max()), float(w_pcs[low][np.argmax(gms[low])])) if low.any() \
        else (0.0, math.nan)
    return LoopProperties(loop, closed, poles, float(gm), float(pm), float(w_pc), float(w_gc),
                          slope, *upper, *lower)


def pid_controller(kp: float = PID_KP, td: float = PID_TD, ki: float = PID_KI
                   ) -> control.TransferFunction:
    """G_c(s) = k_P + T_D s + (1/T_I)/s of eq. (28); gains in rad/m, rad·s/m, rad/(m·s)."""
    s = control.tf("s")
    return kp + td * s + ki / s  # (28)


def pid_loop(params: VehicleParams | None = None, kp: float = PID_KP, td: float = PID_TD,
             ki: float = PID_KI) -> LoopProperties:
    """Depth loop under the PID of eq. (28): d = G_c (y_c − y) on the rudder→altitude plant.

    Defaults: the example gains of docs/model.md §5. Returns closed-loop poles and margins
    (:class:`LoopProperties`).
    """
    plant = transfer_functions(params)["rudder->altitude"]
    loop = control.minreal(pid_controller(kp, td, ki) * plant, verbose=False)
    return loop_properties(control.tf(loop.num, loop.den, name="G_c·P_y"))


def _max_real_closed_loop_pole(loop: control.StateSpace) -> float:
    return float(np.max(control.feedback(loop, 1).poles().real))


def p_only_max_real_poles(params: VehicleParams | None = None,
                          gains: Sequence[float] | np.ndarray = ()) -> np.ndarray:
    """Largest closed-loop real part (1/s) under d = K (y_c − y) for each gain K (rad/m).

    Default gains: ±1e-6 … ±1e3, 10 per decade. P-only depth control (Fig. 7) is stable for a
    gain only where the value is negative.
    """
    if len(gains) == 0:
        mags = np.logspace(-6, 3, 91)
        gains = np.concatenate((-mags[::-1], mags))
    plant = control.ss(transfer_functions(params)["rudder->altitude"])
    return np.array([_max_real_closed_loop_pole(k * plant) for k in gains])


def pi_max_real_poles(params: VehicleParams | None = None,
                      kp: Sequence[float] | np.ndarray = (), ki: Sequence[float] | np.ndarray = ()
                      ) -> np.ndarray:
    """Largest closed-loop real part (1/s) under PI depth control G_c = k_P + k_I/s, per pair.

    Returns an array of shape (len(kp), len(ki)). Default grids: ±1e-6 … ±1e2 in both gains,
    2 per decade (rad/m and rad/(m·s)).
    """
    mags = np.logspace(-6, 2, 17)
    both = np.concatenate((-mags[::-1], mags))
    kp = both if len(kp) == 0 else np.asarray(kp, dtype=float)
    ki = both if len(ki) == 0 else np.asarray(ki, dtype=float)
    plant = control.ss(transfer_functions(params)["rudder->altitude"])
    out = np.empty((len(kp), len(ki)))
    for i, a in enumerate(kp):
        for j, b in enumerate(ki):
            out[i, j] = _max_real_closed_loop_pole(control.ss(control.tf([a, b], [1, 0])) * plant)
    return out


def open_loop_rise(params: VehicleParams | None = None, rate: float | None = None,
                   duration: float = OPEN_LOOP_TIME) -> float:
    """Altitude gained (m) in ``duration`` s with the rudder frozen at d_0 and G = G_0 − k_G t.

    The linear weight→altitude channel driven by ΔG(t) = −k_G t (22) (``control.forced_response``);
    exact for the environment while |α| stays below α_S.
    """
    p = _params(params)
    k_G = weight_rate(p) if rate is None else rate
    t = np.linspace(0.0, duration, 4001)
    g = transfer_functions(p)["weight->altitude"]
    return float(control.forced_response(g, t, -k_G * t).outputs[-1])


# --- docs/model.md §5, row by row --------------------------------------------------------------------
class SummaryRow(NamedTuple):
    """One row of docs/model.md §5 recomputed: ``holds`` is True when the paper's claim is borne out
    and every number agrees with docs/model.md §5 within its tolerance (about 1 %)."""

    quantity: str
    claim: str
    value: str
    holds: bool


_MINUS = re.compile(r"(?<![\w.])-(?=\d)")
"""A hyphen used as the minus sign of a number (not in 1e-6 or P-only)."""


def _close(value: float, expected: float, rtol: float = 0.01) -> bool:
    return bool(abs(value - expected) <= rtol * abs(expected))


def summary(params: VehicleParams | None = None) -> list[SummaryRow]:
    """Every row of docs/model.md §5 that is a property of the linear model, recomputed.

    The relay-law rows (a sampled, switching, nonlinear closed loop) are not: they belong to the
    environment's simulations. "value here" shows this model's number, with docs/model.md §5's
    expected value in brackets.
    """
    p = _params(params)
    tfs = transfer_functions(p)
    rows: list[SummaryRow] = []

    a0, d0 = dynamics.trim(p)
    rows.append(SummaryRow("α_0 (14), d_0 (15)", "trim exists, |α_0| < α_S",
                           f"{a0 / DEG:.4f}°, {d0 / DEG:.4f}° [0.5371°, 3.6328°]",
                           abs(a0) < p.alpha_limit and _close(a0 / DEG, 0.5371)
                           and _close(d0 / DEG, 3.6328)))

    X = characteristic_polynomial(p)
    rows.append(SummaryRow("X̄(s) (21)", "",
                           f"{X[0]:.4e} s² + {X[1]:.4e} s + {X[2]:.4e} "
                           "[5.0000e5 s² + 6.1089e6 s + 8.4796e8]",
                           all(_close(x, e) for x, e in zip(X, (5.0e5, 6.1089e6, 8.4796e8)))))

    sp = tfs["rudder->alpha"].poles()
    sp = sp[np.argmax(sp.imag)]
    wn, zeta = abs(sp), -sp.real / abs(sp)
    rows.append(SummaryRow("short-period poles", "negative real part pair",
                           f"{sp.real:.3f} ± {sp.imag:.3f}j (ω_n {wn:.2f} rad/s, ζ {zeta:.3f}) "
                           "[−6.109 ± 40.726j, 41.18, 0.148]",
                           sp.real < 0 and _close(sp.real, -6.109) and _close(sp.imag, 40.726)
                           and _close(wn, 41.18) and _close(zeta, 0.148)))

    info = alpha_step_info(p)
    k_ka = info["StaticGain"]
    rows.append(SummaryRow("rudder→α static gain k_kα", "", f"{k_ka:.4f} [0.1439]",
                           _close(k_ka, 0.1439)))
    rows.append(SummaryRow("rudder→α unit step", "Fig. 3: underdamped, overshoot",
                           f"φ = {info['Overshoot']:.1f} %, "
                           f"peak at {info['PeakTime'] * 1e3:.0f} ms, "
                           f"2 % settling {info['SettlingTime']:.2f} s [62.5 %, 78 ms, 0.63 s]",
                           info["Overshoot"] > 0 and _close(info["Overshoot"], 62.5)
                           and _close(info["PeakTime"], 0.078)
                           and _close(info["SettlingTime"], 0.63)))

    za = tfs["rudder->alpha"].zeros()
    rows.append(SummaryRow("rudder→α zero", "far right-half-plane, negligible",
                           f"{za[0].real:+.0f} rad/s [+941]",
                           len(za) == 1 and za[0].real > 10 * wn and _close(za[0].real, 941.0)))
    zw = tfs["rudder->omega"].zeros()
    rows.append(SummaryRow("rudder→ω zero", "Fig. 3 text: a negative real zero",
                           f"{zw[0].real:.3f} rad/s [−5.233]",
                           len(zw) == 1 and zw[0].real < 0 and abs(zw[0].imag) == 0
                           and _close(zw[0].real, -5.233)))

    th = loop_properties(tfs["rudder->theta"])
    rows.append(SummaryRow("rudder→θ, unity loop", "Fig. 4–5: crosses 0 dB at −20 dB/dec, "
                           "ample margins",
                           f"crossover {th.gain_crossover:.3f} rad/s at {th.crossover_slope:.1f} "
                           f"dB/dec, PM {th.phase_margin:.0f}°, GM {th.gain_margin:.3g} "
                           "[0.776, −20, 98°, inf]",
                           th.stable and _close(th.gain_crossover, 0.776)
                           and _close(th.phase_margin, 98.0) and math.isinf(th.gain_margin)
                           and abs(th.crossover_slope + 20) < 2))

    gy = tfs["rudder->altitude"]
    zy = gy.zeros()
    zy = zy[np.argmax(zy.imag)]
    n_int = int(np.sum(np.abs(gy.poles()) < 1e-9))
    rows.append(SummaryRow("rudder→y zeros", "Fig. 6: conjugate negative-real-part zeros, "
                           "two zero poles",
                           f"{zy.real:.3f} ± {zy.imag:.3f}j, {n_int} poles at 0 "
                           "[−9.419 ± 70.247j, 2]",
                           zy.real < 0 and n_int == 2 and _close(zy.real, -9.419)
                           and _close(zy.imag, 70.247)))

    yl = loop_properties(gy)
    y_low = magnitude_slope(gy, yl.gain_crossover / 10)
    p_max = p_only_max_real_poles(p)
    rows.append(SummaryRow("rudder→y, unity loop; P-only", "Fig. 6–7: crosses 0 dB at −40 dB/dec; "
                           "branches in the right half plane",
                           f"crossover {yl.gain_crossover:.2f} rad/s, {y_low:.0f} dB/dec "
                           f"a decade below, {yl.crossover_slope:.0f} local; P unstable for "
                           f"{int(np.sum(p_max > 0))}/{p_max.size} gains ±1e-6…±1e3 "
                           "[12.8, −40 (−37), all]",
                           _close(yl.gain_crossover, 12.8) and abs(yl.crossover_slope + 37) < 1.5
                           and abs(y_low + 40) < 1.5
                           and bool(np.all(p_max > 0))))

    pi_max = pi_max_real_poles(p)
    rows.append(SummaryRow("PI depth control", "Section 3: no stabilising (k_P, k_I) pair",
                           f"unstable for {int(np.sum(pi_max > 0))}/{pi_max.size} pairs "
                           "±1e-6…±1e2 each [all]", bool(np.all(pi_max > 0))))

    pid = pid_loop(p)
    poles = ", ".join(f"{z.real:.3f} ± {z.imag:.3f}j" if z.imag > 0 else f"{z.real:.3f}"
                      for z in pid.poles[::-1] if z.imag >= 0)
    expected_poles = np.array([-5.644 + 40.699j, -0.563 + 0.704j, -0.277])
    got_poles = np.array([z for z in pid.poles if z.imag >= 0])
    rows.append(SummaryRow(f"PID (28), k_P = {PID_KP:.4e}, T_D = {PID_TD:.4e}, "
                           f"1/T_I = {PID_KI:.4e}", "Fig. 8–9: stable, ample margins",
                           f"poles {poles}; crossover {pid.gain_crossover:.2f} rad/s at "
                           f"{pid.crossover_slope:.1f} dB/dec, "
                           f"PM {pid.phase_margin:.0f}°; GM "
                           f"+{20 * math.log10(pid.upper_gain_margin):.1f} dB at "
                           f"{pid.upper_phase_crossover:.1f} rad/s and "
                           f"{20 * math.log10(pid.lower_gain_margin):.1f} dB at "
                           f"{pid.lower_phase_crossover:.2f} rad/s (conditionally stable) "
                           "[−5.644 ± 40.699j, −0.563 ± 0.704j, −0.277; 1.50, 60°]",
                           pid.stable and _close(pid.gain_crossover, 1.50)
                           and _close(pid.phase_margin, 60.0)
                           and len(got_poles) == 3 and all(
                               np.min(np.abs(got_poles - e)) <= 0.01 * abs(e)
                               for e in expected_poles)))

    off = ramp_offset(p, PID_KI)
    rows.append(SummaryRow("weight-ramp offset with that PID, (27) corrected",
                           "finite with integral action",
                           f"{off * 100:.1f} cm with k_G = {weight_rate(p):.3f} N/s "
                           "[18.7 cm, 4.224]",
                           math.isfinite(off) and _close(off, 0.187)
                           and _close(weight_rate(p), 4.224)))

    dk = relay_bound(p)
    rows.append(SummaryRow("Δk bound (30)", "", f"{dk / DEG:.3f}° [2.975°]",
                           _close(dk / DEG, 2.975)))

    rise, rise_b = open_loop_rise(p), open_loop_rise(p, BOOSTER_WEIGHT_RATE)
    rows.append(SummaryRow("open loop, rudder frozen at d_0, 4 s", "the trajectory slants upward",
                           f"rises {rise:.2f} m with k_G = {weight_rate(p):.3f} N/s, "
                           f"{rise_b:.1f} m with {BOOSTER_WEIGHT_RATE:.1f} N/s [0.45 m, about 12 m]",
                           rise > 0 and _close(rise, 0.45) and _close(rise_b, 12.0, 0.05)))
    return [r._replace(value=_MINUS.sub("−", r.value)) for r in rows]


def summary_markdown(rows: Sequence[SummaryRow]) -> str:
    """The rows of :func:`summary` as a Markdown table (one line per row)."""
    lines = [
        "# Linear analysis: docs/model.md §5 recomputed",
        "",
        "Generated by `python -m supercav_env.analysis`. \"value here\" is this code's number, "
        "docs/model.md §5's in brackets; \"holds\" means the paper's claim is borne out and the numbers "
        "agree within about 1 %. The relay-law rows of §5 are closed-loop simulations of the "
        "environment, not properties of the linear model, and are not listed.",
        "",
        "| quantity | paper's claim | value here [docs/model.md §5] | holds |",
        "|---|---|---|---|",
    ]
    def cell(text: str) -> str:
        return text.replace("|", "\\|") or "—"

    for r in rows:
        lines.append(f"| {cell(r.quantity)} | {cell(r.claim)} | {cell(r.value)} | "
                     f"{'yes' if r.holds else '**no**'} |")
    return "\n".join(lines) + "\n"


def write_summary(path: str | Path, params: VehicleParams | None = None) -> Path:
    """Write :func:`summary` as Markdown to ``path``; returns the path."""
    path = Path(path)
    path.write_text(summary_markdown(summary(params)), encoding="utf-8")
    return path


# --- figures ------------------------------------------------------------------------------------
def _margin_text(lp: LoopProperties) -> str:
    """One line of margins for a Bode plot's subtitle (replaces control's, which shows one GM)."""
    def gm(factor: float, w: float) -> str:
        return f"{20 * math.log10(factor):+.1f} dB at {w:.2f} rad/s"

    margins = [gm(lp.upper_gain_margin, lp.upper_phase_crossover)
               if math.isfinite(lp.upper_gain_margin) else "∞ upward",
               gm(lp.lower_gain_margin, lp.lower_phase_crossover)
               if lp.lower_gain_margin > 0 else "∞ downward"]
    head = f"unity loop: crossover {lp.gain_crossover:.3g} rad/s, PM {lp.phase_margin:.1f}°"
    text = f"{head}, GM {', '.join(margins)}" if lp.stable else f"{head}: closed loop unstable"
    return _MINUS.sub("−", text)


def _label_bode(cplt: control.ControlPlot, magnitude: str, lp: LoopProperties) -> None:
    mag_ax, phase_ax = cplt.axes[0, 0], cplt.axes[1, 0]
    mag_ax.set_title(_margin_text(lp), fontsize=8)
    mag_ax.set_ylabel(magnitude)
    phase_ax.set_ylabel("phase (deg)")
    phase_ax.set_xlabel("frequency ω (rad/s)")
    for ax in (mag_ax, phase_ax):
        ax.grid(True, which="both", alpha=0.3)


def _locus(ax: object, sys: control.TransferFunction, gains: np.ndarray,
           xlim: tuple[float, float], ylim: tuple[float, float], title: str) -> None:
    """``control.root_locus_plot`` of 1 + K·sys on ``ax`` with the imaginary axis and labels."""
    control.root_locus_plot(sys, gains=gains, ax=ax, xlim=xlim, ylim=ylim, legend_loc=False)
    ax.axvline(0.0, color="0.5", lw=0.8, zorder=0)
    ax.axhline(0.0, color="0.8", lw=0.6, zorder=0)
    _label_locus(ax, title)


def _label_locus(ax: object, title: str) -> None:
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    ax.set_title(title, fontsize=10)


def write_figures(out: str | Path, params: VehicleParams | None = None) -> list[Path]:
    """Write Figs. 3-9 of the paper, recomputed for ``params``, as PNGs in ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = _params(params)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tfs = transfer_functions(p)
    written: list[Path] = []
    plt.rcParams.update({"font.size": 9, "figure.dpi": 100})

    def save(fig: object, name: str) -> None:
        path = out / name
        fig.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(fig)
        written.append(path)

    # Fig. 3: rudder→α step; below, the relay reversal 2Δk of (30) from α_0 − k_kα Δk.
    g_a = tfs["rudder->alpha"]
    info = alpha_step_info(p)
    k_ka = info["StaticGain"]
    t = np.linspace(0.0, 1.0, 10001)
    resp = control.step_response(g_a, timepts=t)
    a0, _ = dynamics.trim(p)
    dk = relay_bound(p)
    alpha_phys = (a0 - k_ka * dk + 2 * dk * np.asarray(resp.outputs)) / DEG
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
    ax1.plot(resp.time, resp.outputs, color="C0")
    ax1.axhline(k_ka, color="0.4", ls="--", lw=0.8, label=f"k_kα = {k_ka:.4f}")
    ax1.plot(info["PeakTime"], info["Peak"], "o", color="C3",
             label=f"peak {info['Peak']:.4f} at {info['PeakTime'] * 1e3:.0f} ms "
                   f"(φ = {info['Overshoot']:.1f} %)")
    ax1.axvline(info["SettlingTime"], color="C2", ls=":", lw=1,
                label=f"2 % settling {info['SettlingTime']:.2f} s")
    ax1.set_ylabel("α per unit rudder (rad/rad)")
    ax1.set_title("Fig. 3  Unit step response of the angle of attack (rudder → α)", fontsize=10)
    ax1.legend(loc="upper right", fontsize=8)
    ax1.grid(True, alpha=0.3)
    ax2.plot(resp.time, alpha_phys, color="C0", label="α(t)")
    for sgn in (1, -1):
        ax2.axhline(sgn * p.alpha_limit / DEG, color="C3", ls="--", lw=1,
                    label="±α_S" if sgn > 0 else None)
    ax2.axhline(a0 / DEG, color="0.4", ls=":", lw=1, label=f"α_0 = {a0 / DEG:.3f}°")
    ax2.set_ylabel("α (deg)")
    ax2.set_xlabel("time t (s)")
    ax2.set_title(f"Physical scale: rudder reversal k_0 − Δk → k_0 + Δk at t = 0, "
                  f"Δk = {dk / DEG:.3f}° (bound of eq. 30):\nthe peak just reaches α_S",
                  fontsize=10)
    ax2.legend(loc="lower right", fontsize=8, ncol=2)
    ax2.grid(True, alpha=0.3)
    fig.tight_layout()
    save(fig, "fig3_alpha_step.png")

    # Fig. 4 and 5: pitch attitude, rudder→θ.
    g_t = tfs["rudder->theta"]
    plt.figure(figsize=(6.4, 5.6))
    cplt = control.bode_plot(g_t, omega=np.logspace(-2, 3, 1000), display_margins=True, dB=True,
                             title="Fig. 4  Frequency response of pitch attitude (rudder → θ)")
    _label_bode(cplt, "|θ/k| (dB)", loop_properties(g_t))
    save(cplt.figure, "fig4_pitch_bode.png")

    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    _locus(ax, g_t, np.logspace(-3, 3, 1500), (-15, 5), (-120, 120),
           "Fig. 5  Root locus of pitch attitude, d = K(θ_c − θ), K ≥ 0")
    save(fig, "fig5_pitch_root_locus.png")

    # Fig. 6 and 7: depth, rudder→y (altitude; depth h = −y).
    g_y = tfs["rudder->altitude"]
    plt.figure(figsize=(6.4, 5.6))
    cplt = control.bode_plot(g_y, omega=np.logspace(-1, 3, 1000), display_margins=True, dB=True,
                             title="Fig. 6  Frequency response of depth (rudder → altitude y)")
    _label_bode(cplt, "|y/k| (dB re 1 m/rad)", loop_properties(g_y))
    save(cplt.figure, "fig6_depth_bode.png")

    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.8))
    _locus(axes[0], g_y, np.logspace(-6, 3, 2000), (-80, 40), (-100, 100), "whole locus")
    _locus(axes[1], g_y, np.logspace(-8, -1, 400), (-0.1, 0.2), (-3, 3),
           "near the origin: branches into the right half plane")
    fig.suptitle("Fig. 7  Root locus of depth, P control d = K(y_c − y), K ≥ 0", fontsize=10)
    fig.tight_layout()
    save(fig, "fig7_depth_root_locus.png")

    # Fig. 8 and 9: depth under the PID of (28), gain scaled by K (K = 1: the design).
    pid = pid_loop(p)
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.8))
    for ax, lims, title in ((axes[0], ((-30, 10), (-90, 90)), "whole locus"),
                            (axes[1], ((-1.5, 0.5), (-1.5, 1.5)), "near the origin")):
        _locus(ax, pid.loop, np.logspace(-4, 4, 3000), *lims, title)
        (marks,) = ax.plot(pid.poles.real, pid.poles.imag, "s", mfc="none", color="C3", ms=7,
                           label="closed-loop poles at the design gain K = 1")
        ax.legend(handles=[marks], loc="lower left", fontsize=8)
    fig.suptitle("Fig. 8  Root locus of depth under PID (28), d = K·G_c(s)(y_c − y)",
                 fontsize=10)
    fig.tight_layout()
    save(fig, "fig8_pid_root_locus.png")

    plt.figure(figsize=(6.4, 5.6))
    cplt = control.bode_plot(pid.loop, omega=np.logspace(-2, 3, 1000), display_margins=True,
                             dB=True,
                             title="Fig. 9  Frequency response of depth under PID (28), "
                                   "L = G_c·(rudder → y)")
    _label_bode(cplt, "|L| (dB)", pid)
    save(cplt.figure, "fig9_pid_bode.png")
    return written


def main(argv: list[str] | None = None) -> None:
    """``python -m supercav_env.analysis --out DIR``: figures 3-9 and summary.md into DIR."""
    parser = argparse.ArgumentParser(prog="python -m supercav_env.analysis",
                                     description="Linear analysis of the default vehicle: "
                                                 "the paper's Figs. 3-9 and docs/model.md §5.")
    parser.add_argument("--out", default="docs/figures",
                        help="output directory (default docs/figures)")
    args = parser.parse_args(argv)
    for path in write_figures(args.out):
        print(path)
    print(write_summary(Path(args.out) / "summary.md"))


if __name__ == "__main__":
    main()
