"""Robust classical baselines: the PID (28) and the LQI tuned on the randomised vehicles.

The nominal tuners (`baselines.tune`, `baselines.tune_optimal`) choose gains on the nominal
vehicle only, so under domain randomisation (`supercav_env.params.RandomizationRanges`: every
hydrodynamic coefficient ±15 %, J_z ±15 %, m ±5 %, v ±5 %, t_conv ±50 %, k_G ±50 %, a 1.5 ×
wider start, observation noise up to 1 % and a one-step delay) they ride the α margin that the
nominal model allows and cross α_S on the true vehicle. The robust designs here keep each
structure and each tuner and change what they are tuned on:

* Task: ``SupercavDepth-v0`` with ``domain_randomization=True`` (20 ms, 4 s), the documented
  ranges; the controller still sees only observations and the nominal model.
* Training seeds ``ROBUST_TRAIN_SEEDS`` (3000..3127, 128 randomised episodes) choose; held-out
  ``ROBUST_CHECK_SEEDS`` (3500..3599, randomised) and ``baselines.tune.TEST_SEEDS``
  (2000..2099, nominal) report. Disjoint from the benchmark's 0..99 and from the nominal
  tuners' 1000..1063 and 2000..2099.
* Objective (`baselines.tune.robust_objective`): mean RMS depth error (m) + ALPHA_LIMIT_PENALTY ·
  (fraction of training episodes ended at the α-limit). With the penalty at 10 m one ending in
  128 costs 0.078 m, more than the whole mean RMS of any useful gain set, so the search is in
  effect lexicographic: fewest α-limit endings first, then the lowest RMS.
* No constraint on the nominal vehicle: its figures are reported (``test_nominal``). An
  experiment adds one, ``--nominal-ratio 1.3`` (`baselines.tune.nominal_constraint`: within 1.3
  × the nominal-tuned counterpart's nominal training RMS, checked before any randomised episode
  runs); docs/robust-baselines.md gives what it costs.
* Search: `baselines.tune.search` (coarse grid, then a finer one about the best), on grids
  about the nominal optimum (``ROBUST_PID_EXPONENTS``, ``ROBUST_LQI_AXES``); the provenance
  records the frontier (lowest training RMS for 0, 1, 2, ... α-limit endings).

Commands (each writes its entry of ``robust_gains.json``, keeping the others)::

    python -m baselines.tune --robust            # pid_robust
    python -m baselines.tune_optimal --robust    # lqi_robust
    python -m baselines.hinf                     # hinf (baselines.hinf)
    python -m baselines.robust_mpc               # mpc_robust (baselines.robust_mpc)
    python -m baselines.robust                   # the held-out comparison table

A design holds for the control period it was tuned at (``DESIGN_PERIOD``): `from_env` on an env
with another period raises `DesignPeriodError` (a ValueError; also a FileNotFoundError, so that
the benchmark's "no design for this env" rule skips the row, as for a missing agent).
"""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .controllers import PID, NominalModel
from .lqi import LQI

ROBUST_FILE = Path(__file__).with_name("robust_gains.json")
"""Gains and weights of the robust designs, with provenance (written by the tuners)."""
ROBUST_TRAIN_SEEDS = tuple(range(3000, 3128))
"""Randomised training episodes of the robust tuners (128)."""
ROBUST_CHECK_SEEDS = tuple(range(3500, 3600))
"""Randomised held-out episodes the tuners report (100)."""
ALPHA_LIMIT_PENALTY = 10.0
"""m: charge per unit fraction of α-limit endings in the robust objective (module docstring)."""
DESIGN_PERIOD = 0.02
"""s: control period the robust designs are tuned and synthesised at (the default task's)."""
ROBUST_ENV_KWARGS = {"domain_randomization": True}
"""``gym.make`` keyword arguments of the robust tuners' task."""


class DesignPeriodError(ValueError, FileNotFoundError):
    """An env whose control period has no robust design (see the module docstring)."""


@functools.lru_cache(maxsize=1)
def _load() -> dict[str, Any]:
    try:
        return json.loads(ROBUST_FILE.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"{ROBUST_FILE} is missing; regenerate it with `python -m "
                                f"baselines.tune --robust` and `python -m baselines.tune_optimal "
                                f"--robust`") from None


def robust_gains(name: str) -> dict[str, Any]:
    """The design of ``name`` ("pid_robust", "lqi_robust", "mpc_robust", "hinf")."""
    table = _load()
    if name not in table:
        raise KeyError(f"{ROBUST_FILE} has no entry {name!r}; it holds {sorted(table)}")
    return dict(table[name]["gains"])


def write_entries(entries: dict[str, Any]) -> None:
    """Replace ``entries`` in ``robust_gains.json``, keeping the file's other designs."""
    try:
        table = json.loads(ROBUST_FILE.read_text(encoding="utf-8"))
    except FileNotFoundError:
        table = {}
    table.update(entries)
    ROBUST_FILE.write_text(json.dumps(table, indent=2) + "\n", encoding="utf-8")
    _load.cache_clear()


def check_period(model: NominalModel, design_period: float = DESIGN_PERIOD) -> None:
    """Raise `DesignPeriodError` unless ``model`` runs at ``design_period`` (s)."""
    if not math.isclose(model.control_period, design_period, rel_tol=1e-9, abs_tol=0.0):
        raise DesignPeriodError(
            f"env control_period must be {design_period} s (the robust design's period), got "
            f"{model.control_period!r} s")


def robust_provenance(command: str) -> dict[str, str]:
    """The provenance fields every robust design records."""
    from .tune import TEST_SEEDS, provenance

    return {
        **provenance(command),
        "task": ("SupercavDepth-v0, domain_randomization=True (RandomizationRanges defaults), "
                 "20 ms, 4 s"),
        "train_seeds": f"{ROBUST_TRAIN_SEEDS[0]}..{ROBUST_TRAIN_SEEDS[-1]} (randomised)",
        "test_seeds": (f"{ROBUST_CHECK_SEEDS[0]}..{ROBUST_CHECK_SEEDS[-1]} (randomised), "
                       f"{TEST_SEEDS[0]}..{TEST_SEEDS[-1]} (nominal)"),
        "objective": (f"mean RMS depth error (m) + {ALPHA_LIMIT_PENALTY} m x fraction of "
                      f"alpha-limit endings, on the randomised training seeds"),
        "design_period_s": DESIGN_PERIOD,
    }


class RobustPID(PID):
    """`baselines.PID` (28) with the gains tuned on the randomised vehicles (module docstring)."""

    design_name = "pid_robust"

    @classmethod
    def default_gains(cls) -> dict[str, float]:
        return {k: float(v) for k, v in robust_gains(cls.design_name).items()}

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> RobustPID:
        model = NominalModel.from_env(env)
        check_period(model)
        return cls(model, **{**cls.default_gains(), **overrides})


class RobustLQI(LQI):
    """`baselines.LQI` with the Bryson scales tuned on the randomised vehicles."""

    design_name = "lqi_robust"

    @classmethod
    def default_gains(cls) -> dict[str, float]:
        return {k: float(v) for k, v in robust_gains(cls.design_name).items()}

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> RobustLQI:
        model = NominalModel.from_env(env)
        check_period(model)
        return cls(model, **{**cls.default_gains(), **overrides})


CORNER_FIELDS = ("lift_rudder", "lift_alpha", "lift_omega", "moment_rudder",
                 "moment_alpha_stable", "moment_alpha_beyond", "moment_omega", "inertia", "mass",
                 "speed", "rudder_conversion_time")
"""The quantities of the linear model (eqs. (3)-(13) with the servo) that the randomisation
draws; the weight rate k_G only drives the disturbance, not the loop."""


def corner_params(nominal: Any, ranges: Any = None) -> list[Any]:
    """The 2^11 corners of the randomisation box over ``CORNER_FIELDS`` (each field at its
    lower or upper end, `RandomizationRanges`), skipping any with an infeasible trim."""
    import dataclasses
    import itertools

    from supercav_env.params import HYDRODYNAMIC_FIELDS, RandomizationRanges

    r = ranges if ranges is not None else RandomizationRanges()
    width = {**dict.fromkeys(HYDRODYNAMIC_FIELDS, r.hydrodynamics), "inertia": r.inertia,
             "mass": r.mass, "speed": r.speed, "rudder_conversion_time": r.servo_time}
    out = []
    for signs in itertools.product((-1.0, 1.0), repeat=len(CORNER_FIELDS)):
        changes = {n: getattr(nominal, n) * (1.0 + s * width[n])
                   for n, s in zip(CORNER_FIELDS, signs)}
        try:
            out.append(dataclasses.replace(nominal, **changes))
        except ValueError:  # an infeasible trim at this corner
            continue
    return out


MEASUREMENTS = ("depth_error", "depth_rate", "theta", "alpha", "omega", "rudder")
"""Observed quantities a linear controller may feed back (`closed_loop_radius`)."""


def _measurement_rows(params: Any, names: tuple[str, ...]) -> np.ndarray:
    """Rows of the measured deviations in the plant state s = [y, θ, α, ω_z, k] (SI):
    e = h − h_c = −y, ḣ = −v (θ − α) (eqs. (6)-(7)), the others directly."""
    from supercav_env import dynamics

    rows = np.zeros((len(names), 5))
    for i, name in enumerate(names):
        if name == "depth_error":
            rows[i, dynamics.Y] = -1.0
        elif name == "depth_rate":
            rows[i, dynamics.THETA], rows[i, dynamics.ALPHA] = -params.speed, params.speed
        else:
            rows[i, {"theta": dynamics.THETA, "alpha": dynamics.ALPHA, "omega": dynamics.OMEGA,
                     "rudder": dynamics.RUDDER}[name]] = 1.0
    return rows


@functools.lru_cache(maxsize=8)
def _zoh_stack(vehicles: tuple[Any, ...], control_period: float) -> tuple[np.ndarray, ...]:
    """(Φ (V, 5, 5), Γ (V, 5) per unit action, speeds (V,)) of the servo model of each vehicle,
    ZOH at ``control_period``."""
    import scipy.linalg

    from supercav_env import dynamics

    phis, gammas = [], []
    for p in vehicles:
        A, B = dynamics.state_matrices(p, servo=True)
        n = A.shape[0]
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n] = A, B[:, 0] * p.rudder_authority
        E = scipy.linalg.expm(M * control_period)
        phis.append(E[:n, :n])
        gammas.append(E[:n, n])
    return np.stack(phis), np.stack(gammas), np.array([p.speed for p in vehicles])


def closed_loop_radii(vehicles: tuple[Any, ...], control_period: float,
                      controller: tuple[np.ndarray, ...], measurements: tuple[str, ...],
                      delay: int = 0) -> np.ndarray:
    """(V,) spectral radii of the sampled linear closed loops (< 1: stable) of ``vehicles``
    (eqs. (3)-(7) with the servo, ZOH at ``control_period``, each vehicle's true coefficients)
    under the discrete linear controller ``(A_k, B_k, C_k, D_k)``: x_{j+1} = A_k x_j + B_k m_j,
    a_j = C_k x_j + D_k m_j, m_j the ``measurements`` (SI deviations) of the plant state
    ``delay`` steps ago (the env's observation delay, `RandomizationRanges.observation_delay`)."""
    phi, gamma, speed = _zoh_stack(tuple(vehicles), float(control_period))
    A_k, B_k, C_k, D_k = (np.atleast_2d(np.asarray(m, dtype=float)) for m in controller)
    V, n = phi.shape[0], phi.shape[1]
    n_k = A_k.shape[0]
    n_p = n * (delay + 1)
    m_of = np.zeros((V, len(measurements), n_p))
    m_of[:, :, n * delay:n * (delay + 1)] = np.stack(
        [_measurement_rows(_Speed(s), measurements) for s in speed])
    shift = np.zeros((V, n_p, n_p))
    shift[:, :n, :n] = phi
    for d in range(delay):  # plant history [s_j, s_{j−1}, ..., s_{j−delay}]
        shift[:, n * (d + 1):n * (d + 2), n * d:n * (d + 1)] = np.eye(n)
    g = np.zeros((V, n_p, 1))
    g[:, :n, 0] = gamma
    closed = np.zeros((V, n_p + n_k, n_p + n_k))  # all vehicles at once
    closed[:, :n_p, :n_p] = shift + g @ D_k @ m_of
    closed[:, :n_p, n_p:] = g @ C_k
    closed[:, n_p:, :n_p] = B_k @ m_of
    closed[:, n_p:, n_p:] = A_k
    return np.max(np.abs(np.linalg.eigvals(closed)), axis=1)


class _Speed:
    """What `_measurement_rows` reads of a vehicle: its speed."""

    def __init__(self, speed: float) -> None:
        self.speed = float(speed)


def closed_loop_radius(params: Any, control_period: float, controller: tuple[np.ndarray, ...],
                       measurements: tuple[str, ...], delay: int = 0) -> float:
    """`closed_loop_radii` of one vehicle."""
    return float(closed_loop_radii((params,), control_period, controller, measurements,
                                   delay)[0])


@functools.lru_cache(maxsize=4)
def _corners(nominal: Any) -> tuple[Any, ...]:
    return tuple(corner_params(nominal))


def corner_margin(controller: tuple[np.ndarray, ...], measurements: tuple[str, ...],
                  nominal: Any, control_period: float = DESIGN_PERIOD,
                  delays: tuple[int, ...] = (0, 1)) -> dict[str, float]:
    """Closed-loop spectral radii of a linear controller on the nominal vehicle and, worst case,
    over the box corners, per delay: {"nominal_d0": r, "corners_d0": r, ...}. The stability
    margin is 1 − r (per step); the decay rate of the slowest mode is −ln r / Δt (1/s)."""
    out: dict[str, float] = {}
    for d in delays:
        out[f"nominal_d{d}"] = closed_loop_radius(nominal, control_period, controller,
                                                  measurements, d)
        out[f"corners_d{d}"] = float(np.max(closed_loop_radii(
            _corners(nominal), control_period, controller, measurements, d)))
    return out


def corner_constraint(linear: Any, build_one: Any, nominal: Any
                      ) -> Any:
    """A `baselines.tune.search` constraint: a gain set is feasible only if its unsaturated law
    (``linear(build_one(point))``, `pid_linear` / `lqi_linear`) keeps the sampled linear closed
    loop stable (radius < 1) on the nominal vehicle and at every corner of the randomisation box,
    with and without the one-step observation delay."""
    def check(points: list[dict[str, float]]) -> list[bool]:
        ok = []
        for point in points:
            K, meas = linear(build_one(point))
            m = corner_margin(K, meas, nominal)
            ok.append(max(m.values()) < 1.0)
        return ok
    return check


# --- the held-out comparison ------------------------------------------------------------------
REPORT_SETS = {"nominal 0..99": ({}, tuple(range(100))),
               "randomised 0..99": (ROBUST_ENV_KWARGS, tuple(range(100))),
               "randomised 6000..6199": (ROBUST_ENV_KWARGS, tuple(range(6000, 6200)))}
"""Episode sets of `report`: the benchmark's seeds and 200 further held-out randomised ones."""
REPORT_POLICIES = ("pid", "pid_robust", "lqi", "lqi_robust", "mpc", "mpc_robust", "hinf")


def report(policies: tuple[str, ...] = REPORT_POLICIES,
           sets: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """Mean RMS depth error, α-limit endings and worst |α|/α_S of each policy on each episode
    set (`baselines.rollout.simulate`, the project's runner), as rows."""
    import gymnasium as gym

    from train.policies import load_policy

    from .rollout import simulate

    rows = []
    for label, (kwargs, seeds) in (REPORT_SETS if sets is None else sets).items():
        env = gym.make("SupercavDepth-v0", **kwargs)
        for spec in policies:
            s = simulate(load_policy(spec, env), env, list(seeds)).summary()
            rows.append({"set": label, "controller": spec,
                         "rms_depth_error_mean": s["rms_depth_error_mean"],
                         "alpha_limit_count": s["alpha_limit_count"],
                         "episodes": s["episodes"], "worst_alpha_ratio": s["worst_alpha_ratio"]})
            print(f"{label:24s} {spec:12s} rms {s['rms_depth_error_mean']:.4f} m  alpha-limit "
                  f"{s['alpha_limit_count']:3d}/{s['episodes']}  worst |alpha|/alpha_S "
                  f"{s['worst_alpha_ratio']:.3f}", flush=True)
    return rows


# --- the unsaturated laws as linear controllers (for closed_loop_radius) ----------------------
def pid_linear(ctrl: PID) -> tuple[tuple[np.ndarray, ...], tuple[str, ...]]:
    """(A_k, B_k, C_k, D_k) of `PID` (28) on (e, ḣ), action units: the state is the integral
    before this instant, x_j = I_{j−1}; I_j = x_j + Δt e_j (the controllers' rectangle rule),
    a_j = (k_P e_j + T_D ḣ_j + (1/T_I) I_j) / k_auth. Clip and anti-windup left out."""
    dt, auth = ctrl.model.control_period, ctrl.model.rudder_authority
    k_p, t_d, k_i = float(ctrl.k_p), float(ctrl.t_d), float(ctrl.k_i)
    return ((np.ones((1, 1)), np.array([[dt, 0.0]]), np.array([[k_i / auth]]),
             np.array([[(k_p + k_i * dt) / auth, t_d / auth]])), ("depth_error", "depth_rate"))


def lqi_linear(ctrl: LQI) -> tuple[tuple[np.ndarray, ...], tuple[str, ...]]:
    """(A_k, B_k, C_k, D_k) of the LQI law a = −K z on (e, θ, α, ω_z, k) with z of
    `baselines.lqi` (δy = −e; the integral as for `pid_linear`). Clip and anti-windup left out."""
    dt = ctrl.model.control_period
    K = np.asarray(ctrl.K, dtype=float)[0]
    D = np.array([[K[0] - K[5] * dt, -K[1], -K[2], -K[3], -K[4]]])
    B = np.array([[dt, 0.0, 0.0, 0.0, 0.0]])
    return ((np.ones((1, 1)), B, np.array([[-K[5]]]), D),
            ("depth_error", "theta", "alpha", "omega", "rudder"))


if __name__ == "__main__":
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="python -m baselines.robust",
                                     description="the held-out comparison of the robust designs")
    parser.add_argument("--policy", nargs="*", default=list(REPORT_POLICIES))
    args = parser.parse_args()
    report(tuple(args.policy))
    sys.exit(0)
