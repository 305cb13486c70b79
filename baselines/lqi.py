"""Linear-quadratic regulator with integral action (LQI) on the nominal discrete model.

Design model
------------
`supercav_env.analysis.linear_model(params, servo=True)` (eqs. (3)-(7) with M^α = M^α_s and the
head-rudder servo, a first-order lag of time constant t_conv/3), input "rudder" (the command),
discretised with a zero-order hold at the environment's control period (``control.c2d``, "zoh":
exactly what the environment does between control instants while |α| ≤ α_S). The input is the
action a = (k_c − k_0)/k_auth (-), so the rudder authority is the unit of the input weight.

Everything is a deviation from the nominal trim at the target depth (eqs. (14)-(15), weight G_0):

    z = [δy, δθ, δα, δω_z, δk, I]      (m, rad, rad, rad/s, rad, m·s)
    δy = −(h − h_c),  δθ = θ − α_0,  δα = α − α_0,  δω_z = ω_z,  δk = k − k_0,
    I = Σ (h − h_c) Δt   (the controller's integrator, the environment's rule, see
                          `baselines.controllers`)

so that z = 0 is the trimmed, level flight at h_c (θ = α_0: Θ = 0). The integrator follows the
samples after each step, I_{j+1} = I_j + Δt · e_{j+1}, and is part of the discrete model:

    z_{j+1} = A_d z_j + B_d a_j,   A_d = [[Φ, 0], [Δt C_e Φ, 1]],  B_d = [[Γ], [Δt C_e Γ]]

with (Φ, Γ) the ZOH pair and C_e = [−1, 0, 0, 0, 0] (e = h − h_c = −δy). The law is
a = −K z, K = ``control.dlqr(A_d, B_d, Q, R, method="scipy")``, then saturated to [−1, 1].

No estimator: every component of z is in the observation (depth_error, theta, alpha, omega,
rudder, and the integral the controller keeps itself), so the LQI is a full state feedback; the
observation's depth_rate is redundant (ḣ = −v(θ − α)) and unused.

The weight (Section 2, eqs. (22)-(24)). The linear model is about the trim at G_0; the fuel burns
and G falls at k_G = 4.224 N/s, so the trim moves (α_0 ∝ G, 1.7 % of it in 4 s). The controller
does not model it: the drift is a slowly varying input disturbance that the integral action
rejects. For a ramp the integral leaves a constant depth offset (the loop has one integrator
against a ramp disturbance, docs/model.md §3.5); `LQI.weight_ramp_offset` gives it from the discrete
closed loop: h − h_c = −6.2 mm with the default weights (the vehicle rides high), against
−18.7 cm for the PID of docs/model.md §5 (whose 1/T_I the tuned `baselines.PID` keeps). The default
integral weight is light (integral_scale 1.25 m·s: the tuner's 4 s RMS objective hardly sees a
slow offset), so the integral mode is slow (time constant 6.25 s).

Weights (Bryson's rule). Q = diag(1/depth_scale², 0, 1/alpha_scale², 0, 0, 1/integral_scale²),
R = 1: a depth error of depth_scale (m), an angle-of-attack excursion of alpha_scale (rad) about
α_0 or an integral of integral_scale (m·s) costs as much as a full-authority action. θ, ω_z and
k are not weighted (they are free to do what depth and α need). The default scales come from a
small documented search on training seeds, `baselines.tune_optimal` (``optimal_weights.json``).

Saturation and anti-windup: the action is clipped to [−1, 1]; the own integrator holds its value
at an instant where the unsaturated action lies outside [−1, 1] and integrating would push it
further out (conditional integration, the rule of `baselines.PID`).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from .controllers import Controller, NominalModel

STATE_NAMES = ("altitude", "theta", "alpha", "omega", "rudder", "integral")
"""Components of the deviation state z of the LQI and MPC models (see the module docstring)."""
N_Z = len(STATE_NAMES)
Z_INTEGRAL = N_Z - 1
Z_ALPHA = STATE_NAMES.index("alpha")
WEIGHT_NAMES = ("depth_scale", "alpha_scale", "integral_scale")
"""Keyword arguments of the LQ weights (Bryson's rule, see the module docstring)."""


# --- the design model -----------------------------------------------------------------------------
@functools.lru_cache(maxsize=32)
def _zoh_pair(params: Any, control_period: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Φ (5, 5), Γ (5, 1) per unit action, Γ_G (5, 1) per N of weight): ZOH at the period."""
    import control  # local imports: python-control is slow to import (see baselines.controllers)

    from supercav_env import analysis

    sys = analysis.linear_model(params, servo=True)
    B = np.asarray(sys.B)
    rudder, weight = sys.input_labels.index("rudder"), sys.input_labels.index("weight")
    B = np.column_stack((B[:, rudder] * params.rudder_authority, B[:, weight]))
    d = control.c2d(control.ss(sys.A, B, np.eye(sys.nstates), 0.0), control_period, "zoh")
    out = (np.asarray(d.A), np.asarray(d.B[:, [0]]), np.asarray(d.B[:, [1]]))
    for m in out:
        m.setflags(write=False)
    return out


def augmented_model(model: NominalModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The discrete design model with the integrator: (A_d (6, 6), B_d (6, 1), E_d (6, 1)).

    State z (``STATE_NAMES``, SI units, deviations from the nominal trim), input the action a
    (-), E_d the input matrix of the weight deviation G − G_0 (N, held over a step). See the
    module docstring for the equations.
    """
    if not isinstance(model, NominalModel):
        raise TypeError(f"model must be a NominalModel, got {type(model).__name__}")
    phi, gamma, gamma_g = _zoh_pair(model.params, model.control_period)
    dt = model.control_period
    c_e = np.zeros((1, 5))
    c_e[0, 0] = -1.0  # e = h − h_c = −δy
    A = np.block([[phi, np.zeros((5, 1))], [dt * c_e @ phi, np.ones((1, 1))]])
    B = np.vstack((gamma, dt * c_e @ gamma))
    E = np.vstack((gamma_g, dt * c_e @ gamma_g))
    return A, B, E


def lq_weights(depth_scale: float, alpha_scale: float, integral_scale: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """(Q (6, 6), R (1, 1)) of Bryson's rule on z and the action (see the module docstring).

    Args:
        depth_scale: m, depth error that costs as much as a full action.
        alpha_scale: rad, α − α_0 that costs as much as a full action.
        integral_scale: m·s, integral of depth error that costs as much as a full action.
    """
    for name, value in zip(WEIGHT_NAMES, (depth_scale, alpha_scale, integral_scale)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            raise TypeError(f"{name} must be a number, got {value!r}")
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    q = np.zeros(N_Z)
    q[0] = 1.0 / depth_scale ** 2
    q[Z_ALPHA] = 1.0 / alpha_scale ** 2
    q[Z_INTEGRAL] = 1.0 / integral_scale ** 2
    return np.diag(q), np.eye(1)


def deviation_state(model: NominalModel, phys: dict[str, np.ndarray], integral: np.ndarray
                    ) -> np.ndarray:
    """(N, 6) deviation state z from decoded observations (SI, each (N,)) and the integrator."""
    return np.stack((
        -phys["depth_error"],  # δy = −(h − h_c)
        phys["theta"] - model.alpha_0,  # δθ: level flight path at trim, θ = α_0
        phys["alpha"] - model.alpha_0,
        phys["omega"],
        phys["rudder"] - model.k_0,
        integral,
    ), axis=1)


# --- the controller -------------------------------------------------------------------------------
class LQI(Controller):
    """Discrete LQR with integral action on the depth error: a = sat(−K z), see the module
    docstring.

    Args:
        model: the nominal model (`NominalModel.from_env`).
        depth_scale: m, Bryson scale of the depth error.
        alpha_scale: rad, Bryson scale of α − α_0.
        integral_scale: m·s, Bryson scale of the integral of depth error.

    Attributes:
        K: (1, 6) gain on z (``STATE_NAMES``), action per SI unit.
        S: (6, 6) solution of the discrete Riccati equation (the cost-to-go z' S z).
        A_d, B_d, E_d: the design model (`augmented_model`).
        Q, R: the weights.
        closed_loop_poles: (6,) complex, eigenvalues of A_d − B_d K (|z| < 1).
        weight_ramp_offset: m, steady depth error h − h_c of the unsaturated linear closed loop
            under the nominal weight ramp (k_G of the last ramp segment).
    """

    uses_integral = True

    def __init__(self, model: NominalModel, depth_scale: float, alpha_scale: float,
                 integral_scale: float) -> None:
        super().__init__(model)
        import control  # local import, see _zoh_pair

        self.depth_scale, self.alpha_scale, self.integral_scale = (
            float(depth_scale), float(alpha_scale), float(integral_scale))
        self.Q, self.R = lq_weights(depth_scale, alpha_scale, integral_scale)
        self.A_d, self.B_d, self.E_d = augmented_model(model)
        # scipy's Riccati solver, whether or not slycot is installed (python-control prefers
        # slycot's sg02ad when it is, which fails outright on some weight sets the robust tuner
        # tries, and would change the nominal design in its last digits)
        K, S, E = control.dlqr(self.A_d, self.B_d, self.Q, self.R, method="scipy")
        self.K, self.S = np.asarray(K), np.asarray(S)
        self.closed_loop_poles = np.asarray(E)
        self.weight_ramp_offset = self._ramp_offset()

    @classmethod
    def default_gains(cls) -> dict[str, float]:
        """The default weights: ``baselines/optimal_weights.json`` (`baselines.tune_optimal`)."""
        from .tune_optimal import default_weights
        return default_weights(cls.__name__)

    def _ramp_offset(self) -> float:
        """Steady h − h_c (m) under G − G_0 = −k_G t, linear closed loop (module docstring).

        With z_j = a + b j, b = −(I − A_cl)^{-1} E_d k_G Δt, and the integrator's increment
        b_I = Δt e gives e = b_I / Δt.
        """
        dt = self.model.control_period
        k_g = self.model.params.weight_ramp[-1][1]  # N/s
        a_cl = self.A_d - self.B_d @ self.K
        b = -np.linalg.solve(np.eye(N_Z) - a_cl, self.E_d[:, 0] * k_g * dt)
        return float(b[Z_INTEGRAL] / dt)

    def unsaturated_action(self, phys: dict[str, np.ndarray], integral: np.ndarray) -> np.ndarray:
        """−K z, (N,) actions before saturation, for decoded observations and the integrator."""
        return -(deviation_state(self.model, phys, integral) @ self.K[0])

    def _integral(self, phys: dict[str, np.ndarray], state: Any, start: np.ndarray, n: int
                  ) -> np.ndarray:
        integral = super()._integral(phys, state, start, n)
        if state is not None:  # anti-windup: conditional integration on our own integrator
            prev = np.asarray(state, dtype=float).reshape(n)
            u = self.unsaturated_action(phys, integral)
            push = -self.K[0, Z_INTEGRAL] * phys["depth_error"]  # sign of d(−K z)/dI · ΔI
            winding = (np.abs(u) > 1.0) & (np.sign(push) == np.sign(u))
            integral = np.where(winding & ~start, prev, integral)
        return integral

    def _command(self, phys: dict[str, np.ndarray], integral: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        a = np.clip(self.unsaturated_action(phys, integral), -1.0, 1.0)
        return self.model.k_0 + a * self.model.rudder_authority, integral

    def _gain_repr(self) -> str:
        return (f"depth_scale={self.depth_scale!r}, alpha_scale={self.alpha_scale!r}, "
                f"integral_scale={self.integral_scale!r}")
