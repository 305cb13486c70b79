"""Linear model-predictive depth control with an angle-of-attack constraint, solved by OSQP.

Model, state and cost
---------------------
The design model of `baselines.lqi` (the nominal linear model of `supercav_env.analysis` with
the servo, ZOH at the control period, augmented with the integral of depth error): z (6,) the
deviation from the nominal trim (δy, δθ, δα, δω_z, δk, I), input the action a. Integral action
(offset-free tracking) comes from that augmentation, as in the LQI: the integrator is a state the
controller knows exactly (it keeps it), so no disturbance estimator is needed; a constant input
disturbance is rejected without offset, the weight ramp with the LQI's small constant offset.

At every control instant, per batch row, with z_0 the observed state::

    minimise    Σ_{j=0}^{N−1} (z_j' Q z_j + a_j' R a_j) + z_N' S z_N
    subject to  z_{j+1} = A_d z_j + B_d a_j,                       j = 0..N−1
                −m α_S ≤ α(t_j + i Δt/n_s) ≤ m α_S,                 i = 1..n_s, j = 0..N−1
                −1 ≤ a_j ≤ 1

with Q, R Bryson weights (`baselines.lqi.lq_weights`) and S the solution of the discrete Riccati
equation for the same Q, R (the LQI's cost-to-go). With S as terminal cost, wherever no
constraint is active the first move equals the unconstrained infinite-horizon LQ law −K z_0
exactly (the LQI with the same weights); the tests check it.

The α constraint is on the absolute angle of attack, α = α_0 + δα (the trim offset enters the
bounds, which are asymmetric about δα = 0). Between control instants α keeps moving (the short
period is 6.6 Hz, a period of 150 ms; the rudder→α step peaks 78 ms after a step): constraining
only the instants lets α overshoot the bound between them by a fraction of the oscillation's
amplitude. The model predicts α inside each step exactly (the ZOH solution at i Δt/n_s), so the
constraint is imposed at n_s points per step (``intersample``, default 4: every 5 ms at 20 ms);
the environment's α-limit checks 1 ms samples.

Defaults (`MPC_DEFAULTS`, weights in ``optimal_weights.json`` from `baselines.tune_optimal`):

* horizon N = 10 steps (0.2 s): longer than the α peak of a rudder step (78 ms) and than a
  short-period half cycle (75 ms), where the α constraint binds; beyond the horizon the terminal
  cost S prices the unconstrained LQ tail. Measured on the training seeds at the tuned weights:
  N = 10 and 25 give the same closed loop (mean RMS depth error 0.02665 m, worst 1 ms |α|
  0.8918 α_S, to every printed digit), as did N = 10, 25 and 50 at the weights of an earlier
  search (0.02706 m, 0.8915 α_S), at a per-step cost proportional to N: so the shortest.
* alpha_margin m = 0.89: one percent inside the tuners' margin 0.9
  (``baselines.tune.ALPHA_MARGIN``: a tuned controller keeps its worst 1 ms |α| ≤ 0.9 α_S), room
  for α between the constrained 5 ms points and for the solver's tolerance (measured on seeds
  0..99: worst 1 ms |α| 0.8921 α_S; with m = 0.9 the tuner's runs exceeded 0.9 α_S by 1e-4 and
  were all rejected). It is a nominal margin: the tuned MPC rides it in most episodes, so under
  model error (domain randomisation) α overshoots it; a robust design needs a wider margin.

The QP (OSQP)
-------------
Sparse, states and inputs both decision variables, built once in scaled units (each state
divided by its observation scale, `supercav_env.task.Task.obs_scale`, so that OSQP sees
variables of order 1). Per step only the bounds of the initial-state equality change
(``update(l=..., u=...)``). One OSQP workspace per batch row (created on first use), so a row's
result depends only on its own episode: warm start from the row's previous solution shifted by one
step (primal and dual), and at an episode start from the unconstrained LQ rollout (duals 0)
with the step size ρ reset to its initial value. ρ adapts on an iteration count
(`OSQP_SETTINGS`), never on time, so an episode's moves are reproducible whatever ran before.

Fallback
--------
If OSQP does not return "solved" (primal infeasible: e.g. α already so close to the bound, or
moving so fast, that no action keeps it inside within one step; or the iteration limit), in order:

1. "relaxed": the same QP with the α constraints of the first ``relax_steps`` steps (default 2,
   40 ms: the servo lag plus the α response to the rudder, before which the rudder has little
   authority over α) released, re-solved in the same workspace (only the bounds change), cold
   started; its first move if solved. The usual cause is an α already beyond the bound (noise,
   delay or model error), which no move can undo at once.
2. "shifted": the next move of the row's last accepted plan (shifted previous solution), for at
   most N − 1 consecutive steps;
3. "lqi": otherwise (no plan: an infeasible first step; or the plan used up) the saturated LQ
   law of the same weights.

Each failed QP is counted: ``fallback_count`` (total), ``fallback_status`` (by OSQP status of the
hard QP) and ``fallback_kind`` (which fallback moved).
"""

from __future__ import annotations

import collections
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from .controllers import Controller, NominalModel
from .lqi import LQI, N_Z, Z_ALPHA, deviation_state

MPC_DEFAULTS = {"horizon": 10, "alpha_margin": 0.89, "intersample": 4, "relax_steps": 2}
"""Horizon (steps), α margin (-), constrained α points per step and the steps whose α
constraints a fallback releases, see the module docstring."""
OSQP_SETTINGS = {
    "eps_abs": 1e-5, "eps_rel": 1e-5, "max_iter": 4000, "check_termination": 5, "rho": 1.0,
    "adaptive_rho": True, "adaptive_rho_interval": 25, "polishing": False, "verbose": False,
    "warm_starting": True,
}
"""Solver settings (scaled problem). Tolerances 1e-5: the unconstrained solution matches the LQ
law to about 2e-5 in action. Initial step size ρ = 1: the fewest iterations on warm-started steps
among ρ ∈ {0.3, 1, 3} (median 20 on training episodes, against 45 for OSQP's default 0.1).
ρ adapts every 25 iterations, counted, not timed (OSQP's default interval depends on the setup's
wall-clock time, which would make a run irreproducible); the adaptation is what solves the
hard QPs of an episode's first step (far from trim, many active α constraints): without it 16 of
100 first steps hit the iteration limit, with it none (median 330 iterations, max 2240).
Polishing off: OSQP 1.1 prints "Polishing not needed" to stdout on every solve with no active
constraint, whatever ``verbose`` (osqp/osqp issue #785)."""
OSQP_EXTRA_KEYS = ("sigma", "alpha", "scaling", "adaptive_rho_tolerance", "time_limit")
"""Further OSQP settings ``osqp_settings`` may set."""


def _intersample_alpha(model: NominalModel, n_s: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows of α(t_j + iΔt/n_s) − α_0 = c_z[i] · z_j + c_a[i] · a_j, i = 1..n_s: (n_s, 6), (n_s,).

    Exact ZOH of the continuous linear model (servo included) over iΔt/n_s; i = n_s is the next
    instant (the α row of A_d, B_d).
    """
    from supercav_env import analysis  # local import: it imports python-control

    p = model.params
    sys = analysis.linear_model(p, servo=True)
    A = np.asarray(sys.A)
    b = np.asarray(sys.B)[:, sys.input_labels.index("rudder")] * p.rudder_authority
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, b
    c_z, c_a = np.zeros((n_s, N_Z)), np.zeros(n_s)
    for i in range(1, n_s + 1):
        E = scipy.linalg.expm(M * (model.control_period * i / n_s))
        c_z[i - 1, :n] = E[Z_ALPHA, :n]
        c_a[i - 1] = E[Z_ALPHA, n]
    return c_z, c_a


class LinearMPC(Controller):
    """Constrained linear MPC of the depth with |α| ≤ m α_S and |a| ≤ 1 (module docstring).

    Args:
        model: the nominal model (`NominalModel.from_env`).
        depth_scale: Bryson scale of Q on the depth error, m (`baselines.lqi.lq_weights`;
            R = 1 on the action).
        alpha_scale: Bryson scale of Q on α, rad.
        integral_scale: Bryson scale of Q on the error integral, m·s.
        horizon: N, steps (≥ 1).
        alpha_margin: m, the bound on |α| as a fraction of α_S, in (0, 1].
        intersample: n_s, constrained α points per step (≥ 1; 1: at the instants only).
        relax_steps: steps whose α constraints the first fallback releases (0: no relaxation).
        osqp_settings: overrides of `OSQP_SETTINGS`.

    Attributes:
        lq: the `LQI` of the same weights (terminal cost ``lq.S``, fallback law, anti-windup).
        fallback_count: int, QP solves that did not return "solved" (since construction or
            `reset_counters`); ``fallback_status``, ``fallback_kind``: their Counters.
        solve_count: int, QPs solved (successfully or not).
        last_solve: dict of the last QP: OSQP "status", "iterations", "solve_time" (s).
        n_variables, n_constraints: size of the QP.
    """

    uses_integral = True
    accepted_status: tuple[str, ...] = ("solved",)
    """OSQP statuses whose solution moves (others fall back, module docstring)."""

    def __init__(self, model: NominalModel, depth_scale: float, alpha_scale: float,
                 integral_scale: float, horizon: int = MPC_DEFAULTS["horizon"],
                 alpha_margin: float = MPC_DEFAULTS["alpha_margin"],
                 intersample: int = MPC_DEFAULTS["intersample"],
                 relax_steps: int = MPC_DEFAULTS["relax_steps"],
                 osqp_settings: dict[str, Any] | None = None) -> None:
        super().__init__(model)
        for name, value in (("horizon", horizon), ("intersample", intersample)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"{name} must be an int >= 1, got {value!r}")
        if (isinstance(relax_steps, bool) or not isinstance(relax_steps, (int, np.integer))
                or not 0 <= relax_steps <= horizon):
            raise ValueError(f"relax_steps must be an int in [0, horizon = {horizon}], "
                             f"got {relax_steps!r}")
        if isinstance(alpha_margin, bool) or not isinstance(
                alpha_margin, (int, float, np.floating)) or not 0.0 < alpha_margin <= 1.0:
            raise ValueError(f"alpha_margin must be a number in (0, 1], got {alpha_margin!r}")
        bound = alpha_margin * model.params.alpha_limit
        if not abs(model.alpha_0) < bound:
            raise ValueError(f"alpha_margin {alpha_margin!r} puts the bound "
                             f"{bound:.4g} rad below the trim |alpha_0| = {abs(model.alpha_0):.4g}")
        unknown = set(osqp_settings or {}) - set(OSQP_SETTINGS) - set(OSQP_EXTRA_KEYS)
        if unknown:
            raise ValueError(f"osqp_settings has unknown key(s) {sorted(unknown)}; allowed: "
                             f"{sorted(set(OSQP_SETTINGS) | set(OSQP_EXTRA_KEYS))}")
        self.lq = LQI(model, depth_scale, alpha_scale, integral_scale)
        self.depth_scale, self.alpha_scale, self.integral_scale = (
            self.lq.depth_scale, self.lq.alpha_scale, self.lq.integral_scale)
        self.horizon, self.alpha_margin, self.intersample = (
            int(horizon), float(alpha_margin), int(intersample))
        self.relax_steps = int(relax_steps)
        self.settings = {**OSQP_SETTINGS, **(osqp_settings or {})}
        self._build_qp()
        self._solvers: list[Any] = []
        self._rows = 0
        self.reset_counters()

    @classmethod
    def default_gains(cls) -> dict[str, Any]:
        """Default weights, horizon, margin and inter-sample points (``optimal_weights.json``)."""
        from .tune_optimal import default_weights
        return default_weights(cls.__name__)

    # --- the QP --------------------------------------------------------------------------------
    def _build_qp(self) -> None:
        """The sparse QP matrices and the constant bound vectors, in scaled units."""
        m, N, n_s = self.model, self.horizon, self.intersample
        obs_scale = np.array([0.5, m.params.alpha_limit, m.params.alpha_limit, 0.5,
                              m.rudder_authority, 1.0])  # z = T z̃: the observation's scales
        self._T = obs_scale
        T, Ti = np.diag(obs_scale), np.diag(1.0 / obs_scale)
        A, B = Ti @ self.lq.A_d @ T, Ti @ self.lq.B_d
        Q, S = T @ self.lq.Q @ T, T @ self.lq.S @ T
        self._A_s, self._B_s = A, B
        n_x, n_u = N_Z * (N + 1), N
        self.n_variables = n_x + n_u
        self._u0 = n_x  # index of a_0
        P = sp.block_diag([sp.kron(sp.eye(N), Q), S, sp.kron(sp.eye(N), self.lq.R)], format="csc")
        # dynamics: −z_{j+1} + A z_j + B a_j = 0, and −z_0 = −z̃_0 (bounds updated per step)
        Ax = sp.kron(sp.eye(N + 1), -np.eye(N_Z)) + sp.kron(sp.eye(N + 1, k=-1), A)
        Bu = sp.kron(sp.vstack([sp.csc_matrix((1, N)), sp.eye(N)]), B)
        A_eq = sp.hstack([Ax, Bu])
        c_z, c_a = _intersample_alpha(m, n_s)
        c_z = c_z @ T / m.params.alpha_limit  # δα in units of α_S, from scaled z̃
        c_a = c_a / m.params.alpha_limit
        A_alpha = sp.hstack([sp.kron(sp.eye(N, N + 1), c_z), sp.kron(sp.eye(N), c_a[:, None])])
        A_in = sp.hstack([sp.csc_matrix((N, n_x)), sp.eye(N)])
        self._A_qp = sp.vstack([A_eq, A_alpha, A_in], format="csc")
        self._P_qp = sp.triu(P, format="csc")
        self.n_constraints = self._A_qp.shape[0]
        hi = (self.alpha_margin * m.params.alpha_limit - m.alpha_0) / m.params.alpha_limit
        lo = (-self.alpha_margin * m.params.alpha_limit - m.alpha_0) / m.params.alpha_limit
        self._l = np.concatenate([np.zeros(n_x), np.full(N * n_s, lo), -np.ones(N)])
        self._u = np.concatenate([np.zeros(n_x), np.full(N * n_s, hi), np.ones(N)])
        # index maps of the one-step shift of a solution (primal x, dual y), last block repeated
        z_idx = np.arange(n_x).reshape(N + 1, N_Z)
        u_idx = n_x + np.arange(N)
        self._shift_x = np.concatenate([z_idx[np.r_[1:N + 1, N]].ravel(), u_idx[np.r_[1:N, N - 1]]])
        eq = np.arange(n_x).reshape(N + 1, N_Z)
        al = n_x + np.arange(N * n_s).reshape(N, n_s)
        inp = n_x + N * n_s + np.arange(N)
        self._shift_y = np.concatenate([eq[np.r_[1:N + 1, N]].ravel(),
                                        al[np.r_[1:N, N - 1]].ravel(), inp[np.r_[1:N, N - 1]]])

    def _new_solver(self) -> Any:
        import osqp

        solver = osqp.OSQP()
        solver.setup(self._P_qp, np.zeros(self.n_variables), self._A_qp, self._l, self._u,
                     **self.settings)
        return solver

    def _resize(self, n: int) -> None:
        """Per-row memory for a batch of n: warm starts, last plan, steps since it was solved."""
        while len(self._solvers) < n:
            self._solvers.append(self._new_solver())
        self._rows = n
        self._x = np.zeros((n, self.n_variables))
        self._y = np.zeros((n, self.n_constraints))
        self._plan = np.zeros((n, self.horizon))
        self._age = np.full(n, self.horizon, dtype=int)  # ≥ horizon: no usable plan
        self._warm = np.zeros(n, dtype=bool)

    def reset_counters(self) -> None:
        """Zero ``fallback_count``, ``fallback_status``, ``fallback_kind`` and ``solve_count``."""
        self.fallback_count = 0
        self.solve_count = 0
        self.last_solve: dict[str, Any] = {}
        self.fallback_status: collections.Counter[str] = collections.Counter()
        self.fallback_kind: collections.Counter[str] = collections.Counter()

    def _cold_start(self, z_s: np.ndarray) -> np.ndarray:
        """Primal guess at an episode start: the unconstrained LQ rollout from z̃_0 (scaled)."""
        K_s = self.lq.K @ np.diag(self._T)  # a = −K z = −(K T) z̃
        x = np.empty(self.n_variables)
        z = z_s
        for j in range(self.horizon):
            a = -float(K_s[0] @ z)
            x[j * N_Z:(j + 1) * N_Z] = z
            x[self._u0 + j] = a
            z = self._A_s @ z + self._B_s[:, 0] * a
        x[self.horizon * N_Z:self._u0] = z
        return x

    def solve(self, row: int, z: np.ndarray, start: bool) -> tuple[float, bool]:
        """The first move a_0 of batch row ``row`` for deviation state z (6,) (SI), and whether
        the QP was solved (False: a fallback move, counted)."""
        solver = self._solvers[row]
        z_s = z / self._T
        lower, upper = self._l.copy(), self._u.copy()
        lower[:N_Z] = upper[:N_Z] = -z_s
        solver.update(l=lower, u=upper)
        if start:  # ρ back to its initial value: the episode does not inherit the last one's
            solver.update_settings(rho=self.settings["rho"])
        if start or not self._warm[row]:
            solver.warm_start(x=self._cold_start(z_s), y=np.zeros(self.n_constraints))
            self._age[row] = self.horizon
        else:
            solver.warm_start(x=self._x[row], y=self._y[row])
        res = self._solve_and_keep(row, solver)
        if res.info.status in self.accepted_status:
            return self._clip_input(res.x[self._u0]), True
        self.fallback_count += 1
        self.fallback_status[str(res.info.status)] += 1
        self._warm[row] = False  # the failed iterate is no warm start
        if self.relax_steps:  # the α constraints of the first steps released, same workspace
            n_x, n_rel = N_Z * (self.horizon + 1), self.relax_steps * self.intersample
            lower[n_x:n_x + n_rel], upper[n_x:n_x + n_rel] = -np.inf, np.inf
            solver.update(l=lower, u=upper)
            solver.warm_start(x=self._cold_start(z_s), y=np.zeros(self.n_constraints))
            res = self._solve_and_keep(row, solver)
            if res.info.status == "solved":
                self.fallback_kind["relaxed"] += 1
                return self._clip_input(res.x[self._u0]), False
            self._warm[row] = False
        if self._age[row] < self.horizon:
            self.fallback_kind["shifted"] += 1
            a = float(self._plan[row, self._age[row]])
            self._age[row] += 1
            return a, False
        self.fallback_kind["lqi"] += 1
        return self._clip_input(-(self.lq.K[0] @ z)), False

    def _clip_input(self, a: float) -> float:
        """a clipped to the QP's input bounds (the last rows of l, u: [−1, 1] here; a subclass
        may shift them, `baselines.robust_mpc`)."""
        return float(np.clip(a, self._l[-1], self._u[-1]))

    def _solve_and_keep(self, row: int, solver: Any) -> Any:
        """Solve; on an accepted status (``accepted_status``) keep the shifted solution as the next
        warm start and the plan."""
        res = solver.solve(raise_error=False)
        self.solve_count += 1
        self.last_solve = {"status": str(res.info.status), "iterations": int(res.info.iter),
                           "solve_time": float(res.info.solve_time)}
        if res.info.status in self.accepted_status:
            x = res.x
            self._x[row], self._y[row] = x[self._shift_x], res.y[self._shift_y]
            self._plan[row] = x[self._u0:self._u0 + self.horizon]
            self._age[row] = 1
            self._warm[row] = True
        return res

    # --- the predict contract --------------------------------------------------------------------
    def _integral(self, phys: dict[str, np.ndarray], state: Any, start: np.ndarray, n: int
                  ) -> np.ndarray:
        # the LQI's rule (conditional integration on the unconstrained LQ law)
        integral = self.lq._integral(phys, state, start, n)
        self._start = start  # _command needs it: warm starts reset where an episode starts
        return integral

    def _command(self, phys: dict[str, np.ndarray], integral: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        z = deviation_state(self.model, phys, integral)
        n = z.shape[0]
        start = self._start
        if n != self._rows:  # a new batch size: every row starts cold
            self._resize(n)
            start = np.ones(n, dtype=bool)
        a = np.empty(n)
        for i in range(n):
            a[i], _ = self.solve(i, z[i], bool(start[i]))
        return self.model.k_0 + a * self.model.rudder_authority, integral

    def _gain_repr(self) -> str:
        return (f"depth_scale={self.depth_scale!r}, alpha_scale={self.alpha_scale!r}, "
                f"integral_scale={self.integral_scale!r}, horizon={self.horizon!r}, "
                f"alpha_margin={self.alpha_margin!r}, intersample={self.intersample!r}, "
                f"relax_steps={self.relax_steps!r}")
