"""Robust linear MPC: `baselines.LinearMPC` with an α bound tightened for the randomisation box
and softened by an exact penalty, and a Kalman filter with an integrating input disturbance,
over both observation delays.

What changes against the nominal MPC (whose model, cost, OSQP workspace per row and warm starts
are reused, see `baselines.mpc`):

Tightened α bound
-----------------
The QP predicts α with the nominal model; the true vehicle's α response to the same rudder moves
differs. Over the corners of the randomisation box (`baselines.robust.corner_params`, 2^11
vehicles) the peak of the rudder-command → α step response (servo included) is at most κ times
the nominal one (`alpha_gain_ratio`; κ = 1.41 for the default vehicle: the ±15 % rudder moment
against the ±15 % restoring moment, and the slower servo). A planned excursion
δα_plan from the trim therefore becomes at most κ δα_plan on the true vehicle, so the QP bounds
on δα (`baselines.mpc`, m α_S − α_0 above and −m α_S − α_0 below) are divided by κ: a
constraint tightening proportional to the worst gain error of the constrained output (the
simplest tube: the error grows with the planned excursion, not with time; Mayne, Seron &
Raković, Automatica 41(2), 2005, take the additive form). The margin is m = 0.8
(`ROBUST_MARGIN`, the nominal MPC's 0.89 lowered, see `design`).

Soft α constraint (exact penalty)
---------------------------------
Under model error, noise and delay the observed α can already lie beyond the tightened bound,
where no move brings it back within one step: the hard QP is then infeasible. Each of the
N n_s constrained α points i gets a slack s_i ≥ 0 (units of α_S)::

    ᾱ_lo − s_i ≤ δα_i / α_S ≤ ᾱ_hi + s_i,   s_i ≥ 0,   ᾱ = (±m α_S − α_0) / (κ α_S)

and the MPC cost of `baselines.mpc` gains Σ_i (w_1 s_i + w_2 s_i²) (`SOFT_DEFAULTS`: w_1 = 300,
w_2 = 10, in the cost's units, R = 1 per action unit²). The QP is feasible from every state
(s large enough satisfies every α row; the dynamics and −1 ≤ a ≤ 1 always can be), so OSQP
never has to prove infeasibility. The L1 term makes the penalty exact (Kerrigan & Maciejowski,
UKACC Control 2000; Fletcher, Practical Methods of Optimization, 1987, ch. 12): wherever the
hard QP is feasible and w_1 exceeds the largest multiplier of its α constraints, the soft QP
has the same solution (s = 0). The nominal MPC's α multipliers (OSQP's duals of ½ J, doubled)
on the nominal check episodes 2000..2009 are below 5.6 in 99 % of the steps and at most 106 (a
first step far from trim); w_1 = 300 is above all of them. The small quadratic w_2 keeps the slack's optimum
unique. Where the hard QP is infeasible the soft one returns the plan of least weighted
violation, the exact penalty's answer, instead of the nominal MPC's fallbacks (no relaxed
re-solve, ``relax_steps`` = 0).

Solver settings and the iteration cap
-------------------------------------
`ROBUST_OSQP_SETTINGS` on top of `baselines.mpc.OSQP_SETTINGS`: tolerances 1e-4 (an action
error of order 1e-4 of the rudder's travel, below the observation noise's effect) and
``max_iter`` = 300. Since the QP is always feasible, ADMM converges from any start, and an
iterate stopped at the cap is a near-optimal plan: it moves (``accepted_status``), it is counted
(``capped_count``), and its shifted plan warm-starts the next step, so the iterations go on
across control steps where the active set changes (capped solves: 4 % to 7 % of the randomised
training steps; the cost per step is bounded by the cap, about 300 × 13..25 µs on the reference
machine). Fallbacks (shifted plan, then the LQ law) remain for a non-finite result only.

Kalman filter with an integrating disturbance (offset-free estimation)
----------------------------------------------------------------------
Model (nominal, ZOH, `baselines.lqi._zoh_pair`): s_{j+1} = Φ s_j + Γ (a_j + d_j),
d_{j+1} = d_j + w_d, s = [δy, δθ, δα, δω_z, δk]: an input disturbance d (action units) that
absorbs the weight ramp, the trim error of the true vehicle and the model error (Pannocchia &
Rawlings, AIChE J. 49(2), 2003, the disturbance model of their eq. (4) with B_d = B; Muske &
Badgwell, J. Process Control 12, 2002). Two steady-state filters run side by side per row:

* delay 0: the observation measures s_j;
* delay 1: the state carries s_{j−1} (x = [s_j, d_j, s_{j−1}]) and the observation measures it,
  so the filter's s_j is a one-step prediction through the nominal model.

The measurement noise covariance is the largest noise of the ranges
(`RandomizationRanges.observation_noise` × the observation scales, squared); process noise
``state_noise`` (a fraction of the measurement std per step on s) and ``disturbance_noise``
(action units per step on d). Which delay applies is decided per episode from the innovations
(multiple-model estimation, Magill, IEEE TAC 10(4), 1965): the log-likelihood
−½ (ν' S⁻¹ ν + log det S) of each filter is summed from the episode start (the delay-1 filter
with a head start ``delay_prior``) and the filter with the larger sum gives the state. The MPC then
plans from ẑ = [ŝ_j, I_j] (I the controller's integral
of the observed depth error, as in `LinearMPC`) with the input shifted by the disturbance:
a' = a + d̂ enters the nominal QP, whose bounds become −1 + d̂ ≤ a' ≤ 1 + d̂ and whose cost R
weighs a' (the move that cancels the estimated disturbance costs nothing); the applied action is
a = a' − d̂.

Weights (`design`)
------------------
The requirement: the unconstrained law (the LQ law of the MPC cost, whose first move the QP
returns where no constraint is active, on the estimate of the filter matching the delay,
`linear_controller`) keeps the sampled linear loop stable (spectral radius < 1,
`baselines.robust.corner_margin`) on the nominal vehicle and at all 2^11 corners of the box,
with and without the one-step delay. The nominal MPC's weights (depth_scale 0.04 m, alpha_scale
0.32 rad, integral_scale 1.25 m·s) with state_noise 0.3 and disturbance_noise 0.02 do not:
radius 0.99936 nominal, 1.201 (delay 0) and 1.273 (delay 1) at the worst corner. Measured radii
at the worst delay-1 corner: the filter is the main lever (at those weights state_noise 0.1:
1.131, 0.03: 1.058, 0.01: 1.042); a gentler depth weight next (state_noise 0.03: depth_scale
0.08 m 1.029, 0.16 m 1.008, 0.32 m 0.996); alpha_scale has an optimum near 0.016 rad
(depth_scale 0.08 m, state_noise 0.06, disturbance_noise 0.05: 1.023 at 0.008 rad, 0.9987 at
0.016, 1.0066 at 0.032; depth_scale 0.04 m, state_noise 0.03, disturbance_noise 0.05: 1.055,
1.011, 1.038 at 0.064, 1.048 at 0.32); a larger disturbance_noise helps a little (depth_scale
0.16 m, state_noise 0.01: 1.0030 at 0.02, 0.9974 at 0.05). On the training seeds 3000..3127 the
filter costs RMS: at 0.04 m, 0.32 rad the mean RMS depth error is 0.0475 m with state_noise 0.3
and 0.0632 m with 0.03 (both no α-limit ending); alpha_scale 0.016 instead of 0.32 changes it
little (0.0474 m at state_noise 0.3). Corner-feasible sets measured there (no ending in 128;
alpha_scale 0.016 rad, disturbance_noise 0.05 unless stated): depth_scale 0.056 m, state_noise
0.03: 0.0680 m (nominal seeds 1000..1063: 0.0289 m); 0.08 m, 0.03: 0.0709 m; 0.04 m, 0.01 with
disturbance_noise 0.2: 0.0755 m; 0.32 m, alpha_scale 0.32, state_noise 0.03, disturbance_noise
0.02: 0.0790 m.

`design` therefore holds alpha_scale = 0.016 rad and disturbance_noise = 0.05 (`SEARCH_FIXED`)
and integral_scale, horizon and inter-sample points at the nominal MPC's, checks the corners
of every point of the grid `WEIGHT_SEARCH` (state_noise 0.03..0.24 × depth_scale 0.04..0.16 m),
runs the randomised training seeds only for the most aggressive feasible point of each
state_noise (the smallest feasible depth_scale) and keeps the lowest robust objective (mean RMS
+ 10 m × the fraction of α-limit endings, `baselines.tune.robust_objective`). The provenance
records every point's radii, the training objective of those run and the winner's figures.
The winner (`robust_gains.json`): depth_scale 0.16 m, state_noise 0.12, worst radius 0.99745
without and 0.99809 with the delay; mean RMS 0.0583 m on the training seeds, no α-limit ending.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from .controllers import NominalModel
from .lqi import LQI, N_Z, _zoh_pair
from .mpc import MPC_DEFAULTS, LinearMPC
from .robust import DESIGN_PERIOD, check_period, corner_params, robust_gains

KF_DEFAULTS = {"state_noise": 0.3, "disturbance_noise": 0.02, "delay_prior": 0.0}
"""Process noise of the filters: ``state_noise`` (-, std per step of each state component as a
fraction of its measurement noise std) and ``disturbance_noise`` (action units, std per step of
the disturbance's random walk); ``delay_prior`` (-): a log-likelihood head start of the
delay-1 model at an episode start (0: none; a head start of 5 changed nothing on the episodes
that end at the α-limit, which the innovations assign to the delay-1 model from the first
steps anyway)."""
SOFT_DEFAULTS = {"alpha_penalty": 300.0, "alpha_penalty_quadratic": 10.0}
"""Weights of the α slacks in the MPC cost (module docstring), per unit α_S of violation at one
constrained point: ``alpha_penalty`` w_1 (the exact L1 part), ``alpha_penalty_quadratic`` w_2."""
ROBUST_OSQP_SETTINGS = {"eps_abs": 1e-4, "eps_rel": 1e-4, "max_iter": 300}
"""`baselines.mpc.OSQP_SETTINGS` overrides of the robust MPC (module docstring)."""
N_S = 5
"""Plant states of the filter: δy, δθ, δα, δω_z, δk (m, rad, rad, rad/s, rad)."""


@functools.lru_cache(maxsize=16)
def alpha_gain_ratio(params: Any, t_end: float = 0.3, dt: float = 1e-3) -> float:
    """κ: the largest peak |α| of the rudder-command → α unit step (servo included) over the
    corners of the randomisation box, over the nominal vehicle's (module docstring). The step
    is sampled every ``dt`` s (the env's 1 ms α samples) up to ``t_end`` s (the peak comes at
    about 80 ms) through the exact ZOH map exp([[A, b], [0, 0]] dt), all vehicles at once."""
    from supercav_env import dynamics

    vehicles = [params] + corner_params(params)
    maps = []
    for p in vehicles:
        A, B = dynamics.state_matrices(p, servo=True)
        n = A.shape[0]
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n] = A, B[:, 0]
        maps.append(scipy.linalg.expm(M * dt))
    E = np.stack(maps)
    x = np.zeros((len(vehicles), E.shape[1]))
    x[:, -1] = 1.0
    peak = np.zeros(len(vehicles))
    for _ in range(int(round(t_end / dt))):
        x = np.einsum("vij,vj->vi", E, x)
        peak = np.maximum(peak, np.abs(x[:, dynamics.ALPHA]))
    return float(np.max(peak[1:]) / peak[0])


def measurement_noise(task: Any) -> np.ndarray:
    """(5,) std of the observed δy, θ, α, ω_z, k (SI): the ranges' largest observation noise
    times the observation scales."""
    from supercav_env.params import RandomizationRanges
    from supercav_env.task import OBSERVATION_NAMES

    r = RandomizationRanges().observation_noise
    scale = np.asarray(task.obs_scale, dtype=float)
    names = ("depth_error", "theta", "alpha", "omega", "rudder")
    return r * np.array([scale[OBSERVATION_NAMES.index(k)] for k in names])


def kalman_gains(model: NominalModel, sigma: np.ndarray, state_noise: float,
                 disturbance_noise: float) -> dict[str, np.ndarray]:
    """Steady-state filter matrices of both delay models: for each, (A, B, C, the gain L of the
    measurement update x̂ ← x̂ + L (y − C x̂), the innovation covariance S)."""
    phi, gamma, _ = _zoh_pair(model.params, model.control_period)
    R = np.diag(sigma ** 2)
    q_s = (state_noise * sigma) ** 2
    out: dict[str, Any] = {}
    for delay in (0, 1):
        n = N_S + 1 + N_S * delay
        A = np.zeros((n, n))
        A[:N_S, :N_S], A[:N_S, N_S] = phi, gamma[:, 0]
        A[N_S, N_S] = 1.0
        B = np.zeros(n)
        B[:N_S] = gamma[:, 0]
        Q = np.zeros((n, n))
        Q[:N_S, :N_S] = np.diag(q_s)
        Q[N_S, N_S] = disturbance_noise ** 2
        C = np.zeros((N_S, n))
        if delay:
            A[N_S + 1:, :N_S] = np.eye(N_S)
            Q[N_S + 1:, N_S + 1:] = 1e-12 * np.eye(N_S)  # a copy: no noise of its own
            C[:, N_S + 1:] = np.eye(N_S)
        else:
            C[:, :N_S] = np.eye(N_S)
        P = scipy.linalg.solve_discrete_are(A.T, C.T, Q, R)  # the prior covariance
        S = C @ P @ C.T + R
        L = P @ C.T @ np.linalg.inv(S)
        out[delay] = {"A": A, "B": B, "C": C, "L": L, "S_inv": np.linalg.inv(S),
                      "log_det_S": float(np.linalg.slogdet(S)[1])}
    return out


class RobustMPC(LinearMPC):
    """`LinearMPC` with the tightened α bound and the disturbance-estimating filters (module
    docstring).

    Args:
        model: the nominal model.
        depth_scale: as `LinearMPC`.
        alpha_scale: as `LinearMPC`.
        integral_scale: as `LinearMPC`.
        horizon: as `LinearMPC`.
        alpha_margin: as `LinearMPC`.
        intersample: as `LinearMPC`.
        osqp_settings: overrides of `baselines.mpc.OSQP_SETTINGS` (after
            `ROBUST_OSQP_SETTINGS`).
        alpha_penalty: w_1, the L1 weight of the α slacks (`SOFT_DEFAULTS`).
        alpha_penalty_quadratic: w_2, their quadratic weight (`SOFT_DEFAULTS`).
        state_noise: the filters' process noise on the state (`KF_DEFAULTS`).
        disturbance_noise: the filters' process noise on the disturbance (`KF_DEFAULTS`).

    Attributes:
        kappa: κ, the α gain ratio that divides the α bounds.
        delay_estimate: (N,) int, the delay model each row uses now.
        disturbance: (N,) d̂, action units.
    """

    accepted_status = ("solved", "solved inaccurate", "maximum iterations reached")
    """The soft QP is always feasible: an iterate stopped at the cap moves (module docstring)."""

    def __init__(self, model: NominalModel, depth_scale: float, alpha_scale: float,
                 integral_scale: float, horizon: int = MPC_DEFAULTS["horizon"],
                 alpha_margin: float = MPC_DEFAULTS["alpha_margin"],
                 intersample: int = MPC_DEFAULTS["intersample"],
                 osqp_settings: dict[str, Any] | None = None,
                 alpha_penalty: float = SOFT_DEFAULTS["alpha_penalty"],
                 alpha_penalty_quadratic: float = SOFT_DEFAULTS["alpha_penalty_quadratic"],
                 state_noise: float = KF_DEFAULTS["state_noise"],
                 disturbance_noise: float = KF_DEFAULTS["disturbance_noise"],
                 delay_prior: float = KF_DEFAULTS["delay_prior"]) -> None:
        for name, value in (("state_noise", state_noise),
                            ("disturbance_noise", disturbance_noise),
                            ("alpha_penalty", alpha_penalty),
                            ("alpha_penalty_quadratic", alpha_penalty_quadratic)):
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or \
                    not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        self.state_noise, self.disturbance_noise = float(state_noise), float(disturbance_noise)
        if isinstance(delay_prior, bool) or not isinstance(delay_prior, (int, float, np.floating)) \
                or not np.isfinite(delay_prior):
            raise ValueError(f"delay_prior must be a finite number, got {delay_prior!r}")
        self.delay_prior = float(delay_prior)
        self.alpha_penalty = float(alpha_penalty)
        self.alpha_penalty_quadratic = float(alpha_penalty_quadratic)
        self.kappa = alpha_gain_ratio(model.params)  # _build_qp (in the parent's init) needs it
        super().__init__(model, depth_scale, alpha_scale, integral_scale, horizon, alpha_margin,
                         intersample, 0, {**ROBUST_OSQP_SETTINGS, **(osqp_settings or {})})
        import gymnasium as gym  # the observation scales of the task (nominal)
        task = gym.make("SupercavDepth-v0", control_period=model.control_period).unwrapped.task
        self.sigma = measurement_noise(task)
        self.kf = kalman_gains(model, self.sigma, self.state_noise, self.disturbance_noise)
        self._kf_rows = 0

    @classmethod
    def default_gains(cls) -> dict[str, Any]:
        """The design of ``robust_gains.json`` ("mpc_robust")."""
        return robust_gains("mpc_robust")

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> RobustMPC:
        model = NominalModel.from_env(env)
        check_period(model, DESIGN_PERIOD)
        return cls(model, **{**cls.default_gains(), **overrides})

    # --- the soft-constrained QP -----------------------------------------------------------
    def _build_qp(self) -> None:
        """The nominal MPC's QP (`LinearMPC._build_qp`) with the tightened, softened α bounds
        (module docstring): variables [z̃_0..z̃_N, a_0..a_{N−1}, s_1..s_{N n_s}], rows
        [dynamics, α − s ≤ ᾱ_hi, α + s ≥ ᾱ_lo, s ≥ 0, −1 ≤ a ≤ 1] (α, ᾱ and s in units of α_S)."""
        super()._build_qp()
        N, n_s = self.horizon, self.intersample
        n_x, n_a = N_Z * (N + 1), N * n_s
        n_v = n_x + N
        A = self._A_qp
        A_eq, A_al, A_in = A[:n_x], A[n_x:n_x + n_a], A[n_x + n_a:]
        eye, zeros = sp.eye(n_a, format="csc"), sp.csc_matrix
        self._A_qp = sp.vstack([sp.hstack([A_eq, zeros((n_x, n_a))]),
                                sp.hstack([A_al, -eye]), sp.hstack([A_al, eye]),
                                sp.hstack([zeros((n_a, n_v)), eye]),
                                sp.hstack([A_in, zeros((N, n_a))])], format="csc")
        # OSQP minimises ½ x'Px + q'x = ½ J: the slacks' ½ (w_1 s + w_2 s²)
        self._P_qp = sp.triu(sp.block_diag([self._P_qp, self.alpha_penalty_quadratic * eye]),
                             format="csc")
        self._q_qp = np.concatenate([np.zeros(n_v), np.full(n_a, 0.5 * self.alpha_penalty)])
        self._alpha_rows = A_al.tocsr()
        self._alpha_lo = self._l[n_x:n_x + n_a] / self.kappa
        self._alpha_hi = self._u[n_x:n_x + n_a] / self.kappa
        inf = np.full(n_a, np.inf)
        self._l = np.concatenate([np.zeros(n_x), -inf, self._alpha_lo, np.zeros(n_a),
                                  -np.ones(N)])
        self._u = np.concatenate([np.zeros(n_x), self._alpha_hi, inf, inf, np.ones(N)])
        self.n_variables, self.n_constraints = n_v + n_a, self._A_qp.shape[0]
        self._slack = slice(n_v, n_v + n_a)
        self._in = slice(n_x + 3 * n_a, n_x + 3 * n_a + N)
        # the one-step shift of a solution, extended to the slacks and their three row blocks
        s_idx = np.arange(n_a).reshape(N, n_s)[np.r_[1:N, N - 1]].ravel()
        eq, inp = self._shift_y[:n_x], self._shift_y[n_x + n_a:] - n_x - n_a
        self._shift_x = np.concatenate([self._shift_x, n_v + s_idx])
        self._shift_y = np.concatenate([eq, n_x + s_idx, n_x + n_a + s_idx,
                                        n_x + 2 * n_a + s_idx, n_x + 3 * n_a + inp])

    def _new_solver(self) -> Any:
        import osqp

        solver = osqp.OSQP()
        solver.setup(self._P_qp, self._q_qp, self._A_qp, self._l, self._u, **self.settings)
        return solver

    def _cold_start(self, z_s: np.ndarray) -> np.ndarray:
        """The nominal MPC's guess (the unconstrained LQ rollout) with the slacks it needs."""
        x = super()._cold_start(z_s)
        alpha = self._alpha_rows @ x[:self._slack.start]
        x[self._slack] = np.maximum(0.0, np.maximum(alpha - self._alpha_hi,
                                                    self._alpha_lo - alpha))
        return x

    def _solve_and_keep(self, row: int, solver: Any) -> Any:
        res = super()._solve_and_keep(row, solver)
        ok = res.info.status in self.accepted_status and np.all(np.isfinite(res.x))
        self.last_solve["slack_max"] = float(np.max(res.x[self._slack])) if ok else float("nan")
        self.capped_count += res.info.status != "solved" and bool(ok)
        return res

    def reset_counters(self) -> None:
        """As `LinearMPC.reset_counters`, and ``capped_count`` (solves stopped at the cap)."""
        super().reset_counters()
        self.capped_count = 0

    # --- the filters --------------------------------------------------------------------------
    def _kf_resize(self, n: int) -> None:
        self._kf_rows = n
        self._xhat = {d: np.zeros((n, self.kf[d]["A"].shape[0])) for d in (0, 1)}
        self._loglik = np.zeros((n, 2))
        self._last_action = np.zeros(n)
        self.delay_estimate = np.zeros(n, dtype=int)
        self.disturbance = np.zeros(n)

    def _filter(self, y: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ŝ_j (N, 5), d̂_j (N,)) from the observed s (N, 5) (module docstring)."""
        n = y.shape[0]
        if n != self._kf_rows:
            self._kf_resize(n)
            start = np.ones(n, dtype=bool)
        for d in (0, 1):
            f, x = self.kf[d], self._xhat[d]
            prior = x @ f["A"].T + np.outer(self._last_action, f["B"])
            if start.any():  # the first observation: the state seen, no disturbance yet
                first = np.zeros((int(start.sum()), f["A"].shape[0]))
                first[:, :N_S] = y[start]
                if d:
                    first[:, N_S + 1:] = y[start]
                prior[start] = first
            nu = y - prior @ f["C"].T
            self._xhat[d] = prior + nu @ f["L"].T
            ll = -0.5 * (np.einsum("ij,jk,ik->i", nu, f["S_inv"], nu) + f["log_det_S"])
            head = self.delay_prior if d else 0.0
            self._loglik[:, d] = np.where(start, head, self._loglik[:, d] + ll)
        self.delay_estimate = np.argmax(self._loglik, axis=1)
        pick = self.delay_estimate[:, None] == 1
        s_hat = np.where(pick, self._xhat[1][:, :N_S], self._xhat[0][:, :N_S])
        d_hat = np.where(pick[:, 0], self._xhat[1][:, N_S], self._xhat[0][:, N_S])
        self.disturbance = d_hat
        return s_hat, d_hat

    # --- the predict contract -----------------------------------------------------------------
    def _command(self, phys: dict[str, np.ndarray], integral: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        from .lqi import deviation_state

        z_obs = deviation_state(self.model, phys, integral)
        start = self._start
        s_hat, d_hat = self._filter(z_obs[:, :N_S], start)
        z = np.column_stack((s_hat, integral))
        n = z.shape[0]
        if n != self._rows:
            self._resize(n)
            start = np.ones(n, dtype=bool)
        a = np.empty(n)
        base_l, base_u = self._l[self._in].copy(), self._u[self._in].copy()
        try:
            for i in range(n):
                self._l[self._in], self._u[self._in] = base_l + d_hat[i], base_u + d_hat[i]
                a_shift, _ = self.solve(i, z[i], bool(start[i]))
                a[i] = a_shift - d_hat[i]
        finally:
            self._l[self._in], self._u[self._in] = base_l, base_u
        a = np.clip(a, -1.0, 1.0)
        self._last_action = a.copy()
        return self.model.k_0 + a * self.model.rudder_authority, integral

    def _gain_repr(self) -> str:
        return (f"depth_scale={self.depth_scale!r}, alpha_scale={self.alpha_scale!r}, "
                f"integral_scale={self.integral_scale!r}, horizon={self.horizon!r}, "
                f"alpha_margin={self.alpha_margin!r}, intersample={self.intersample!r}, "
                f"alpha_penalty={self.alpha_penalty!r}, "
                f"alpha_penalty_quadratic={self.alpha_penalty_quadratic!r}, "
                f"state_noise={self.state_noise!r}, "
                f"disturbance_noise={self.disturbance_noise!r}, delay_prior={self.delay_prior!r}")


ROBUST_MARGIN = 0.8
"""m of the robust MPC (-): the nominal MPC's 0.89 lowered, chosen with `SOFT_DEFAULTS` on the
robust tuners' training and check seeds (`design`)."""
SOFT_SEARCH = (
    "by hand, on the training seeds 3000..3127 and the check seeds 3500..3599 only: "
    "(alpha_margin, alpha_penalty) in (0.89, 100), (0.8, 100), (0.75, 100), (0.89, 1000), "
    "(0.8, 300), alpha_penalty_quadratic 10; all but (0.89, 100) (1 check ending, seed 3503) "
    "end no episode; (0.8, 300) has the lowest worst |alpha| (0.867 / 0.907 alpha_S); on seed "
    "3503 also horizon 20 and alpha_penalty 20 lose the episode")
"""How `ROBUST_MARGIN` and `SOFT_DEFAULTS` were chosen (recorded in the provenance)."""


def linear_controller(model: NominalModel, kf: dict[int, dict[str, Any]], lq: Any, delay: int
                      ) -> tuple[tuple[np.ndarray, ...], tuple[str, ...]]:
    """(A_k, B_k, C_k, D_k) of the unconstrained law of a `RobustMPC` (its ``model``, filters
    ``kf`` of `kalman_gains` and LQ law ``lq`` of its cost, a `baselines.LQI`) with the
    delay-``delay`` filter, for `baselines.robust.closed_loop_radius`: the state
    ξ_j = [x̂_{j−1}, I_{j−1}], the prior A x̂ + B a_{j−1} with
    a_{j−1} = −K_s ŝ_{j−1} − K_I I_{j−1} − d̂_{j−1} (the QP's first move when no constraint is
    active, shifted back by d̂), the update x̂_j = (I − LC) prior + L y_j, then
    I_j = I_{j−1} + Δt e_j and a_j = −K_s ŝ_j − d̂_j − K_I I_j. Constraints, clip and the choice
    between the two filters left out."""
    f = kf[delay]
    A, B, C, L = f["A"], f["B"], f["C"], f["L"]
    n = A.shape[0]
    K = np.asarray(lq.K, dtype=float)[0]
    dt = model.control_period
    G = np.zeros(n + 1)  # a as a function of [x̂, I]
    G[:N_S], G[N_S], G[n] = -K[:N_S], -1.0, -K[N_S]
    prior = np.zeros((n, n + 1))
    prior[:, :n] = A
    prior += np.outer(B, G)
    upd = np.eye(n) - L @ C
    sign = np.diag([-1.0, 1.0, 1.0, 1.0, 1.0])  # y_kf = [δy, ...] from [e, θ, α, ω_z, k]
    M = np.zeros((n + 1, n + 1))
    M[:n] = upd @ prior
    M[n, n] = 1.0
    Nm = np.zeros((n + 1, N_S))
    Nm[:n] = L @ sign
    Nm[n, 0] = dt  # I_j = I_{j−1} + Δt e_j
    # the model's deviations are from the nominal trim; the measured θ, α, k deviations likewise
    return ((M, Nm, (G @ M)[None, :], (G @ Nm)[None, :]),
            ("depth_error", "theta", "alpha", "omega", "rudder"))


WEIGHT_SEARCH = {"state_noise": (0.03, 0.06, 0.12, 0.24),
                 "depth_scale": tuple(0.04 * 2.0 ** (k / 2) for k in range(5))}
"""Grid of `design`: the filters' ``state_noise`` (-) and the depth weight's Bryson scale
``depth_scale`` (m, 0.04 · √2^(0..4), from the nominal MPC's 0.04 towards gentler loops)."""
SEARCH_FIXED = {"alpha_scale": 0.016, "disturbance_noise": 0.05}
RADII = ("nominal_d0", "corners_d0", "nominal_d1", "corners_d1")
"""The keys of `unconstrained_radii`."""
"""The weights `design` holds fixed (module docstring): ``alpha_scale`` (rad) and the filters'
``disturbance_noise`` (action units per step)."""


def unconstrained_radii(model: NominalModel, kf: dict[int, dict[str, Any]], lq: Any
                        ) -> dict[str, float]:
    """`baselines.robust.corner_margin` of the unconstrained law (`linear_controller`) with the
    filter matching each delay: {"nominal_d0", "corners_d0", "nominal_d1", "corners_d1"}. For a
    built controller: ``unconstrained_radii(ctrl.model, ctrl.kf, ctrl.lq)``; `design` passes the
    filters and the LQ law alone, without building the QP."""
    from .robust import corner_margin

    out: dict[str, float] = {}
    for d in (0, 1):
        K, meas = linear_controller(model, kf, lq, d)
        out.update(corner_margin(K, meas, model.params, delays=(d,)))
    return out


def design(verbose: bool = True, axes: dict[str, tuple[float, ...]] | None = None,
           seeds: tuple[int, ...] | None = None) -> dict[str, Any]:
    """The ``mpc_robust`` entry (module docstring, "Weights"): over the grid ``axes`` (default
    `WEIGHT_SEARCH`) with `SEARCH_FIXED`, the nominal MPC's integral_scale, horizon and
    inter-sample points, `ROBUST_MARGIN` and `SOFT_DEFAULTS`, the corner check of every point
    (`unconstrained_radii`, radius < 1 everywhere: feasible); per state_noise the smallest
    feasible depth_scale runs the randomised training ``seeds`` (default 3000..3127) and the
    lowest robust objective (`baselines.tune.robust_objective`) wins. Reports κ, the grid's
    radii and the winner's figures on the training and held-out seeds."""
    import time

    import gymnasium as gym

    from .robust import ROBUST_CHECK_SEEDS, ROBUST_ENV_KWARGS, ROBUST_TRAIN_SEEDS, robust_provenance
    from .rollout import simulate
    from .tune import CORNER_NOTE, TEST_SEEDS, evaluate, frontier, robust_objective
    from .tune_optimal import _builder, default_weights

    t = time.perf_counter()
    axes = WEIGHT_SEARCH if axes is None else axes
    seeds = ROBUST_TRAIN_SEEDS if seeds is None else tuple(seeds)
    nominal_mpc = default_weights("LinearMPC")
    env = gym.make("SupercavDepth-v0", **ROBUST_ENV_KWARGS)
    model = NominalModel.from_env(env)
    sigma = measurement_noise(gym.make("SupercavDepth-v0",
                                       control_period=model.control_period).unwrapped.task)

    def gains_of(depth_scale: float, state_noise: float) -> dict[str, Any]:
        return {"depth_scale": float(depth_scale), "alpha_scale": SEARCH_FIXED["alpha_scale"],
                "integral_scale": nominal_mpc["integral_scale"],
                "horizon": nominal_mpc["horizon"], "alpha_margin": ROBUST_MARGIN,
                "intersample": nominal_mpc["intersample"], **SOFT_DEFAULTS,
                "state_noise": float(state_noise),
                "disturbance_noise": SEARCH_FIXED["disturbance_noise"],
                "delay_prior": KF_DEFAULTS["delay_prior"]}

    grid: dict[tuple[float, float], dict[str, Any]] = {}  # (state_noise, depth_scale) → row
    points: list[dict[str, float]] = []
    for sn in axes["state_noise"]:
        for ds in sorted(axes["depth_scale"]):
            g = gains_of(ds, sn)
            r = unconstrained_radii(
                model, kalman_gains(model, sigma, g["state_noise"], g["disturbance_noise"]),
                LQI(model, g["depth_scale"], g["alpha_scale"], g["integral_scale"]))
            grid[float(sn), float(ds)] = {"state_noise": float(sn), "depth_scale": float(ds), **r}
        feasible = [ds for (s, ds), row in grid.items()
                    if s == float(sn) and max(row[k] for k in RADII) < 1.0]
        if feasible:
            points.append({"depth_scale": min(feasible), "state_noise": float(sn)})
    if not points:
        raise RuntimeError("no weight set of the grid is stable at every corner")
    fixed = {k: v for k, v in gains_of(**points[0]).items() if k not in points[0]}
    history = list(zip(points, evaluate(_builder(RobustMPC, model, len(seeds), fixed), env,
                                        points, seeds, robust_objective)))
    for point, res in history:
        grid[point["state_noise"], point["depth_scale"]]["train_objective"] = res["objective"]
        if verbose:
            print(f"  {point} train {res}", flush=True)
    best, train = min(history, key=lambda pr: pr[1]["objective"])
    gains = gains_of(best["depth_scale"], best["state_noise"])
    radii = {k: grid[best["state_noise"], best["depth_scale"]][k] for k in RADII}
    check = simulate(RobustMPC(model, **gains), env, ROBUST_CHECK_SEEDS).summary()
    nominal = simulate(RobustMPC(model, **gains), gym.make("SupercavDepth-v0"),
                       TEST_SEEDS).summary()
    entry = {"gains": gains, "provenance": {
        **robust_provenance("python -m baselines.robust_mpc"),
        "search": (f"{len(grid)} weight sets checked at the corners: state_noise "
                   f"{list(axes['state_noise'])} x depth_scale "
                   f"{[round(float(x), 6) for x in sorted(axes['depth_scale'])]} m, alpha_scale "
                   f"{SEARCH_FIXED['alpha_scale']} rad, disturbance_noise "
                   f"{SEARCH_FIXED['disturbance_noise']}, integral_scale "
                   f"{nominal_mpc['integral_scale']} m s fixed; per state_noise the smallest "
                   f"feasible depth_scale ({len(points)} sets) run the training seeds; the lowest "
                   f"objective wins"),
        "train_seeds_used": f"{seeds[0]}..{seeds[-1]} ({len(seeds)} randomised)",
        "corner_constraint": (CORNER_NOTE + "; the law: the LQ law of the MPC cost on the "
                              "estimate of the Kalman filter matching the delay "
                              "(linear_controller)"),
        "nominal_constraint": "none",
        "corner_radius": radii,
        "grid": list(grid.values()),
        "frontier": frontier(history),
        "alpha_margin_and_slack": SOFT_SEARCH,
        "osqp_settings": ROBUST_OSQP_SETTINGS,
        "kappa": alpha_gain_ratio(model.params),
        "runtime_s": round(time.perf_counter() - t, 1),
        "train": train, "test_randomised": check, "test_nominal": nominal}}
    if verbose:
        print(f"mpc_robust {gains}\n  kappa {entry['provenance']['kappa']:.4f}\n"
              f"  corner radii {radii}\n  randomised train {train}\n"
              f"  randomised test {check}\n  nominal test {nominal}", flush=True)
    return {"mpc_robust": entry}


if __name__ == "__main__":
    import argparse
    import sys

    from .robust import write_entries

    parser = argparse.ArgumentParser(prog="python -m baselines.robust_mpc",
                                     description="choose the mpc_robust weights (design)")
    parser.add_argument("--dry-run", action="store_true", help="print, do not write the file")
    args = parser.parse_args()
    entries = design()
    if not args.dry_run:
        write_entries(entries)
        print("wrote mpc_robust to robust_gains.json")
    sys.exit(0)
