"""H∞ mixed-sensitivity depth controller on the nominal linear model, weights from the
randomisation ranges.

Design model
------------
G(s): the action a (-) to the altitude deviation δy (m) and the depth rate ḣ = −v (θ − α)
(m/s, eqs. (6)-(7)), `supercav_env.dynamics.state_matrices` with the servo (eqs. (3)-(7),
M^α = M^α_s, first-order rudder lag t_conv/3), the rudder input scaled by k_auth. The controller
sees what the PID (28) sees, the observed depth error e = h − h_c = −δy and ḣ (``MEASURED``), and
a = K(s) [e, ḣ]: e > 0, too deep, gives a nose-up action.

G has two poles at s = 0 (y and θ are integrators), on the imaginary axis, where the
γ-iteration of the H∞ Riccati solution (Doyle, Glover, Khargonekar & Francis, IEEE TAC 34(8),
1989, the assumptions of their Section III) does not apply; they are moved to s = −ε
(``shift``, 0.05 rad/s, far below the crossover), the usual remedy (Skogestad & Postlethwaite,
*Multivariable Feedback Control*, 2nd ed. 2005, §9.3.4 remark). The closed loop is checked on
the unshifted model at every corner of the box (`corner_radius`).

Generalised plant (`generalized_plant`; Skogestad & Postlethwaite 2005, §9.3)
---------------------------------------------------------------------------
Exogenous inputs: the reference r (on e), an input disturbance d added to the action (size
``disturbance``, 1 action unit: the weight ramp, the trim error of the true vehicle), and the
measurement noises n_e, n_ḣ, sized by the largest observation noise of the ranges
(`noise_levels`: 1 % of the observation scales, 5 mm and 0.01 m/s). Errors: z1 = W1 e,
z2 = W2 a, z3 = W3 δy. With d in the problem the synthesis cannot cancel the plant's slow poles
with controller zeros (what a plain S/KS/T design, ``control.mixsyn``, does: there the input
disturbance decays with the plant's own pole at −ε, and the depth drifts by 0.4 m in 4 s under
randomisation); ``control.hinfsyn`` solves it.

Weights (Skogestad & Postlethwaite 2005, eqs. (2.105), (7.38))
--------------------------------------------------------------
* W1(s) = (s/M_S + ω_B) / (s + ω_B A_S), eq. (2.105): |S| ≤ 1/|W1| means a peak sensitivity at
  most M_S = 2 (a gain margin ≥ 2, a phase margin ≥ 29°), a bandwidth ω_B and a steady error
  A_S = 1e-3 (a near integrator: the weight ramp is a slow input disturbance).
* W3(s) = (τ s + r_0) / ((τ/r_∞) s + 1), eq. (7.38): a bound on the multiplicative
  uncertainty l_I(ω) = max over the corners of the randomisation box (`uncertainty_profile`:
  the 2^11 corners of `baselines.robust.corner_params`, each with the one-step observation delay
  e^{−jωΔt}) of |G_p(jω)/G(jω) − 1|. Robust stability for every corner needs |T| < 1/l_I (eq.
  (7.33)). r_0 = 0.7 covers the low-frequency value 0.645 (the ±15 % moment and lift
  coefficients change the rudder-to-curvature gain by up to 65 %); 1/τ = 10 rad/s, below the
  20 rad/s where l_I reaches 1 (the servo lag ±50 % and the 20 ms delay); r_∞ = 2. The cover
  holds up to 27 rad/s (tested); about the short period l_I exceeds it (2.1 at 35 rad/s, 5.4
  near 65 rad/s), where |T| has rolled off; there the corners are checked directly.
* W2(s) = k_u (s/ω_u + 1) / (s/ω_h + 1): the control effort on KS (action per metre), rising
  past ω_u = 20 rad/s so that K rolls off before the short period (41 rad/s), whose α excursion
  under the uncertain moment coefficients is what ends episodes, and so that the observation
  noise is not amplified.

(ω_B, k_u) are chosen by `tune` (``python -m baselines.hinf``): on a grid, the designs whose
linear closed loop is stable at every corner of the box (delay 0 and 1) compete on the robust
objective on randomised training seeds. The γ that ``hinfsyn`` reaches is recorded (about 5:
the weights are bounds, not targets; what is checked is the closed loop at the corners).

Implementation
--------------
K is reduced by balanced truncation (``control.balred``, "matchdc") to ``order`` states and
discretised at the env's control period Δt by the bilinear (Tustin) rule (``control.c2d``,
"tustin"): x_{j+1} = A_k x_j + B_k m_j, a_j = C_k x_j + D_k m_j, m_j = [e_j, ḣ_j]. The design is made at
``DESIGN_PERIOD``; `from_env` on another period raises `baselines.robust.DesignPeriodError`.

Saturation: a is clipped to [−1, 1]; anti-windup in the observer form (Åström & Rundqwist,
"Integrator windup and how to avoid it", ACC 1989; Åström & Wittenmark 1997 §9.4): the state is
corrected by the part of the action the plant did not receive,
x_{j+1} = A_k x_j + B_k m_j + L (sat(a_j) − a_j), with L (`antiwindup_gain`) such that
A_k − L C_k is stable, so that x stays bounded while the action is saturated. (Hanus'
conditioning, L = B_e / D_e through the depth-error channel, is the special case; for this
controller it gives an unstable A_k − L C_k, radius 1.23.)

State per env: the controller state x (N, order) is the ``state`` of ``predict`` (zero where
``episode_start``; None also starts from zero).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from .controllers import Controller, NominalModel
from .robust import DESIGN_PERIOD, check_period, corner_params, robust_gains

MEASURED = ("depth_error", "depth_rate")
"""What the controller feeds back (the PID's information): e (m) and ḣ (m/s), observed."""
HINF_DEFAULTS = {
    "bandwidth": 8.0,       # ω_B, rad/s: the performance weight's crossover
    "peak_sensitivity": 2.0,  # M_S, -
    "steady_error": 1e-3,   # A_S, -
    "effort": 0.25,         # k_u, action per metre at low frequency
    "effort_corner": 20.0,  # ω_u, rad/s
    "effort_high": 2000.0,  # ω_h, rad/s: keeps W2 proper
    "r_0": 0.7,             # -, W3 at low frequency (≥ l_I there)
    "r_inf": 2.0,           # -, W3 at high frequency
    "tau": 0.1,             # s, 1/τ where W3 ≈ 1
    "shift": 0.05,          # ε, rad/s: the integrator poles moved to −ε for the synthesis
    "disturbance": 1.0,     # -, size of the input disturbance d (action units)
    "order": 6,             # states kept by the balanced reduction
}
"""Design parameters of `design` (units in the comments; see the module docstring)."""


def design_plant(params: Any, shift: float = 0.0) -> Any:
    """G(s): action → [δy (m), ḣ (m/s)], continuous, the two integrators at −``shift``
    (ḣ = −v (θ − α), eqs. (6)-(7); module docstring)."""
    import control

    from supercav_env import dynamics

    A, B = dynamics.state_matrices(params, servo=True)
    A = A.copy()
    A[dynamics.Y, dynamics.Y] -= shift
    A[dynamics.THETA, dynamics.THETA] -= shift
    C = np.zeros((2, A.shape[0]))
    C[0, dynamics.Y] = 1.0
    C[1, dynamics.THETA], C[1, dynamics.ALPHA] = -params.speed, params.speed
    return control.ss(A, B[:, [0]] * params.rudder_authority, C, 0.0)


def uncertainty_profile(params: Any, omega: np.ndarray, delay: float = DESIGN_PERIOD
                        ) -> np.ndarray:
    """l_I(ω) = max over the corners of |G_p(jω) e^{−jω delay} / G(jω) − 1| (module docstring)."""
    from supercav_env import dynamics

    def response(p: Any) -> np.ndarray:
        A, B = dynamics.state_matrices(p, servo=True)
        b = B[:, 0] * p.rudder_authority
        M = (1j * omega)[:, None, None] * np.eye(A.shape[0]) - A
        x = np.linalg.solve(M, np.broadcast_to(b, (omega.size, b.size))[..., None])[..., 0]
        return x[:, dynamics.Y]

    g0 = response(params)
    out = np.zeros(omega.size)
    for p in corner_params(params):
        out = np.maximum(out, np.abs(response(p) * np.exp(-1j * omega * delay) / g0 - 1.0))
    return out


def weights(p: dict[str, float]) -> tuple[Any, Any, Any]:
    """(W1, W2, W3) of the module docstring from the design parameters ``p``."""
    import control

    wb, ms, a_s = p["bandwidth"], p["peak_sensitivity"], p["steady_error"]
    w1 = control.tf([1.0 / ms, wb], [1.0, wb * a_s])
    w2 = p["effort"] * control.tf([1.0 / p["effort_corner"], 1.0], [1.0 / p["effort_high"], 1.0])
    w3 = control.tf([p["tau"], p["r_0"]], [p["tau"] / p["r_inf"], 1.0])
    return w1, w2, w3


def noise_levels(task: Any = None) -> tuple[float, float]:
    """(σ_e m, σ_ḣ m/s): the largest observation noise of the randomisation
    (`RandomizationRanges.observation_noise`, a std in scaled units) on the depth error and the
    depth rate, in SI through the observation scales."""
    from supercav_env.params import RandomizationRanges
    from supercav_env.task import OBSERVATION_NAMES

    r = RandomizationRanges().observation_noise
    if task is None:
        import gymnasium as gym
        task = gym.make("SupercavDepth-v0").unwrapped.task
    scale = np.asarray(task.obs_scale, dtype=float)
    return (r * float(scale[OBSERVATION_NAMES.index("depth_error")]),
            r * float(scale[OBSERVATION_NAMES.index("depth_rate")]))


def generalized_plant(params: Any, p: dict[str, float], noise: tuple[float, float]) -> Any:
    """The generalised plant: inputs [r, d, n_e, n_ḣ, a], outputs [z1, z2, z3, e_m, ḣ_m] with
    e = r − δy, z1 = W1 e, z2 = W2 a, z3 = W3 δy, d an input disturbance of size
    ``disturbance`` (action units) added to the action, and the measurements
    e_m = e + σ_e n_e, ḣ_m = ḣ + σ_ḣ n_ḣ (``noise``; module docstring)."""
    import control

    g = design_plant(params, p["shift"])
    g = control.ss(g.A, g.B, g.C, g.D, inputs=["ug"], outputs=["y", "hdot"], name="G")
    w1, w2, w3 = weights(p)
    blocks = [
        g,
        control.ss(w1, inputs=["e"], outputs=["z1"], name="W1"),
        control.ss(w2, inputs=["u"], outputs=["z2"], name="W2"),
        control.ss(w3, inputs=["y"], outputs=["z3"], name="W3"),
        control.ss([], [], [], [[p["disturbance"]]], inputs=["d"], outputs=["dd"], name="Wd"),
        control.summing_junction(inputs=["u", "dd"], output="ug", name="plant_input"),
        control.summing_junction(inputs=["r", "-y"], output="e", name="error"),
        control.ss([], [], [], [[1.0, noise[0]]], inputs=["e", "ne"], outputs=["em"], name="Ne"),
        control.ss([], [], [], [[1.0, noise[1]]], inputs=["hdot", "nh"], outputs=["hm"],
                   name="Nh"),
    ]
    return control.interconnect(blocks, inplist=["r", "d", "ne", "nh", "u"],
                                outlist=["z1", "z2", "z3", "em", "hm"])


@functools.lru_cache(maxsize=64)
def _design(params: Any, control_period: float, items: tuple[tuple[str, float], ...],
            noise: tuple[float, float]) -> dict[str, Any]:
    import control

    p = dict(items)
    k, _, gamma, _ = control.hinfsyn(generalized_plant(params, p, noise), len(MEASURED), 1)
    k_red = control.balred(k, int(p["order"]), method="matchdc") if k.nstates > p["order"] else k
    kd = control.c2d(k_red, control_period, "tustin")
    A, B, C, D = (np.asarray(m, dtype=float) for m in (kd.A, kd.B, kd.C, kd.D))
    return {"gamma": float(gamma), "full_order": int(k.nstates), "K": k_red, "A": A, "B": B,
            "C": C[0], "D": D[0]}


def antiwindup_gain(A_k: np.ndarray, C_k: np.ndarray) -> np.ndarray:
    """L of the observer-form anti-windup (module docstring): the steady Kalman-type gain of
    the pair (A_k, C_k) with unit weights, L = A_k P C_k' / (1 + C_k P C_k'), P the stabilising
    solution of the discrete Riccati equation P = A_k P A_k' + I − L (1 + C_k P C_k') L'
    (Åström & Wittenmark, *Computer-Controlled Systems*, 3rd ed. 1997, §11.3), so that
    A_k − L C_k is stable whatever the controller's own zeros."""
    import scipy.linalg

    c = C_k.reshape(1, -1)
    P = scipy.linalg.solve_discrete_are(A_k.T, c.T, np.eye(A_k.shape[0]), np.eye(1))
    return (A_k @ P @ c.T / (1.0 + (c @ P @ c.T).item()))[:, 0]


class HinfController(Controller):
    """The reduced, discretised H∞ mixed-sensitivity controller a = K(z) e (module docstring).

    Args:
        model: the nominal model (`NominalModel.from_env`).
        **design: overrides of `HINF_DEFAULTS` (units there).

    Attributes:
        gamma: the H∞ norm mixsyn achieved on the weighted plant.
        A_k, B_k, C_k, D_k: the discrete controller (state x, input e in m, output a).
        order: states of x.
    """

    uses_integral = True  # the state machinery of the base class carries x

    def __init__(self, model: NominalModel, **design: float) -> None:
        super().__init__(model)
        unknown = set(design) - set(HINF_DEFAULTS)
        if unknown:
            raise ValueError(f"unknown design parameter(s) {sorted(unknown)}; allowed: "
                             f"{sorted(HINF_DEFAULTS)}")
        p = {**HINF_DEFAULTS, **design}
        for name, value in p.items():
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating,
                                                                 np.integer)):
                raise TypeError(f"{name} must be a number, got {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        self.design = p
        d = _design(model.params, model.control_period, tuple(sorted(p.items())),
                    noise_levels())
        self.gamma, self.full_order, self.K = d["gamma"], d["full_order"], d["K"]
        self.A_k, self.B_k, self.C_k, self.D_k = d["A"], d["B"], d["C"], d["D"]
        self.order = self.A_k.shape[0]
        # anti-windup gain L of the observer form: A_k − L C_k stable (module docstring)
        self._aw = antiwindup_gain(self.A_k, self.C_k)
        self.antiwindup_radius = float(np.max(np.abs(np.linalg.eigvals(
            self.A_k - np.outer(self._aw, self.C_k)))))

    @classmethod
    def default_gains(cls) -> dict[str, float]:
        """The design parameters recorded in ``robust_gains.json`` ("hinf")."""
        return {k: float(v) for k, v in robust_gains("hinf").items()}

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> HinfController:
        model = NominalModel.from_env(env)
        check_period(model)
        return cls(model, **{**cls.default_gains(), **overrides})

    def _integral(self, phys: dict[str, np.ndarray], state: Any, start: np.ndarray, n: int
                  ) -> np.ndarray:
        """The controller state x before this instant, (n, order)."""
        if state is None:
            return np.zeros((n, self.order))
        x = np.asarray(state, dtype=float)
        if x.shape != (n, self.order):
            raise ValueError(f"state must be the ({n}, {self.order}) controller state returned "
                             f"by predict, got shape {x.shape}")
        if not np.isfinite(x).all():
            raise ValueError("state must be finite")
        return np.where(start[:, None], 0.0, x)

    def _command(self, phys: dict[str, np.ndarray], x: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        m = np.stack([phys[name] for name in MEASURED], axis=1)
        a = x @ self.C_k + m @ self.D_k
        a_sat = np.clip(a, -1.0, 1.0)
        x_next = x @ self.A_k.T + m @ self.B_k.T + np.outer(a_sat - a, self._aw)
        return self.model.k_0 + a_sat * self.model.rudder_authority, x_next

    def _gain_repr(self) -> str:
        return ", ".join(f"{k}={v!r}" for k, v in self.design.items()
                         if v != HINF_DEFAULTS[k])


def linear_controller(ctrl: HinfController) -> tuple[tuple[np.ndarray, ...], tuple[str, ...]]:
    """(A_k, B_k, C_k, D_k) on the measurements ``MEASURED``, for
    `baselines.robust.closed_loop_radius` (the unsaturated law)."""
    return (ctrl.A_k, ctrl.B_k, ctrl.C_k[None, :], ctrl.D_k[None, :]), MEASURED


# --- choosing the design ----------------------------------------------------------------------
BANDWIDTHS = (2.0, 4.0, 6.0, 8.0, 12.0, 16.0)
"""rad/s: ω_B of the selection grid (`tune`)."""
EFFORTS = (0.25, 0.5, 1.0)
"""action per metre: k_u of the selection grid."""


def corner_radius(ctrl: HinfController, delays: tuple[int, ...] = (0, 1)) -> float:
    """Largest closed-loop spectral radius over the nominal vehicle and the corners of the
    randomisation box (`baselines.robust.corner_margin`), for each observation delay."""
    from .robust import corner_margin

    K, meas = linear_controller(ctrl)
    return max(corner_margin(K, meas, ctrl.model.params, ctrl.model.control_period,
                             delays).values())


def tune(verbose: bool = True, bandwidths: tuple[float, ...] = BANDWIDTHS,
         efforts: tuple[float, ...] = EFFORTS, seeds: tuple[int, ...] | None = None
         ) -> dict[str, Any]:
    """Choose (ω_B, k_u): among the grid points whose linear closed loop is stable at every
    corner of the randomisation box with and without the one-step delay (`corner_radius` < 1),
    the lowest robust objective (`baselines.tune.robust_objective`) on the randomised training
    seeds. The other weights are fixed by the ranges (module docstring). Returns {"hinf": entry}."""
    import time

    import gymnasium as gym

    from .robust import ROBUST_CHECK_SEEDS, ROBUST_ENV_KWARGS, ROBUST_TRAIN_SEEDS, robust_provenance
    from .tune import TEST_SEEDS, evaluate, robust_objective
    from .tune_optimal import Stacked

    t = time.perf_counter()
    seeds = ROBUST_TRAIN_SEEDS if seeds is None else tuple(seeds)
    env = gym.make("SupercavDepth-v0", **ROBUST_ENV_KWARGS)
    model = NominalModel.from_env(env)
    table = []
    for bw in bandwidths:
        for effort in efforts:
            ctrl = HinfController(model, bandwidth=bw, effort=effort)
            table.append({"bandwidth": bw, "effort": effort, "gamma": ctrl.gamma,
                          "corner_radius": corner_radius(ctrl)})
    feasible = [row for row in table if row["corner_radius"] < 1.0]
    if not feasible:
        raise RuntimeError("no grid point is stable at every corner of the randomisation box")

    def build(block: int) -> Any:
        def make(g: dict[str, np.ndarray]) -> Stacked:
            n = len(g["bandwidth"])
            return Stacked([HinfController(model, bandwidth=float(g["bandwidth"][i]),
                                           effort=float(g["effort"][i]))
                            for i in range(0, n, block)], block)
        return make

    points = [{"bandwidth": r["bandwidth"], "effort": r["effort"]} for r in feasible]
    scores = evaluate(build(len(seeds)), env, points, seeds, robust_objective)
    for row, score in zip(feasible, scores):
        row["train_objective"] = score["objective"]
    best = int(np.argmin([s["objective"] for s in scores]))
    choice = points[best]
    check = evaluate(build(len(ROBUST_CHECK_SEEDS)), env, [choice], ROBUST_CHECK_SEEDS,
                     robust_objective)[0]
    nominal = evaluate(build(len(TEST_SEEDS)), gym.make("SupercavDepth-v0"), [choice],
                       TEST_SEEDS)[0]
    entry = {"gains": {k: float(v) for k, v in choice.items()}, "provenance": {
        **robust_provenance("python -m baselines.hinf"),
        "search": (f"{len(table)} weight sets: bandwidth {list(bandwidths)} rad/s x effort "
                   f"{list(efforts)}; feasible only if the linear closed loop is stable at the "
                   f"nominal vehicle and all {len(corner_params(model.params))} corners of the "
                   f"randomisation box, delay 0 and 1 step; then the lowest objective"),
        "fixed_weights": {k: v for k, v in HINF_DEFAULTS.items()
                          if k not in ("bandwidth", "effort")},
        "grid": table, "runtime_s": round(time.perf_counter() - t, 1),
        "train": scores[best], "test_randomised": check, "test_nominal": nominal}}
    if verbose:
        for row in table:
            print(row)
        print(f"hinf {choice}\n  train {scores[best]}\n  randomised test {check}\n"
              f"  nominal test {nominal}", flush=True)
    return {"hinf": entry}


def main(argv: list[str] | None = None) -> int:
    import argparse

    from .robust import write_entries

    parser = argparse.ArgumentParser(prog="python -m baselines.hinf", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dry-run", action="store_true", help="print, do not write")
    args = parser.parse_args(argv)
    entries = tune()
    if not args.dry_run:
        write_entries(entries)
        print("wrote hinf to robust_gains.json")
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
