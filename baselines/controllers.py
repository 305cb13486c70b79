"""Classical depth controllers of the paper, Section 3, in this project's signs (docs/model.md §1, §3).

Signs: depth h positive down, depth error e = h − h_c (m, positive = too deep), rudder k positive
nose-up. The environment's action is a = (k_c − k_0) / k_auth, clipped to [−1, 1].

* `SignSwitchingPID`: the relay law (29) with the bound (30) on its amplitude Δk (docs/model.md §3.7-8):
  k_c = k_0 − Δk · sgn( k_P (h_c − h) + T_D (θ − θ_ref) + (1/T_I) ∫ (h_c − h) dt ).
* `PID`: the linear law (28), k_c = k_0 − [k_P (h_c − h) + T_D d/dt (h_c − h) + (1/T_I) ∫ (h_c − h) dt]
  = k_0 + k_P e + T_D ė + (1/T_I) ∫ e dt, with ė = ḣ the observed depth rate; output saturated
  to the action range, integrator with conditional-integration anti-windup.
* `PI`: (28) without the derivative term. Section 3: no (k_P, 1/T_I) pair stabilises the depth
  loop; it is here as the paper's negative result.
* `TrimHold`: the rudder frozen at the nominal trim k_0 (action 0).

All four implement the stable-baselines3 ``predict`` contract, batched over the leading axis, and
see observations only (decoded with the environment's nominal scaling), never the true state.

Internal state (the integrators' memory)
----------------------------------------
The integrating controllers keep their own integral of depth error I ≈ ∫ (h − h_c) dt (m·s), one
per batch row, and hand it back as the ``state`` of ``predict`` (like a recurrent policy's hidden
state; `stable_baselines3.common.evaluation.evaluate_policy` passes it back each step). The rule
copies the environment's own integral (rectangle rule at each control instant, clipped to
±INTEGRAL_LIMIT): I ← I + e · Δt at each call, I ← 0 where ``episode_start`` is true. Where
``state`` is None, I is taken from the observation's ``depth_error_integral`` (zero at a reset),
so a plain loop ``action, _ = ctrl.predict(obs)`` still integrates, through the environment's
integral (which has no anti-windup of its own beyond its clip). Passing the returned state back is
the intended use; `PID` and `PI` apply their anti-windup only to their own integrator.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from supercav_env import analysis
from supercav_env.params import INTEGRAL_LIMIT, VehicleParams
from supercav_env.task import OBSERVATION_NAMES

N_OBS = len(OBSERVATION_NAMES)

Decoder = Callable[[np.ndarray], dict[str, np.ndarray]]

class RelayAmplitudeWarning(UserWarning):
    """A `SignSwitchingPID` amplitude Δk above the bound (30): α may cross α_S."""


# --- the nominal model a controller is built on ---------------------------------------------------
@dataclass(frozen=True)
class NominalModel:
    """What a controller knows of the plant: nominal trim, limits, sampling and the observation map.

    Built by `from_env` from the environment's nominal parameters, never from an episode's true
    (possibly randomised) state.
    """

    params: VehicleParams  # nominal vehicle
    k_0: float  # rad, nominal trim rudder, eq. (15)
    alpha_0: float  # rad, nominal balanced angle of attack α_0, eq. (14)
    control_period: float  # s, Δt between calls of predict
    decode: Decoder = field(repr=False)  # scaled (..., 7) observation -> physical values by name

    @property
    def rudder_authority(self) -> float:
        """k_auth, rad: the rudder command per unit action."""
        return self.params.rudder_authority

    @classmethod
    def from_env(cls, env: Any) -> NominalModel:
        """The nominal model of a (possibly wrapped) ``SupercavDepthEnv``."""
        base = env.unwrapped
        for name in ("params", "task", "control_period", "decode_observation"):
            if not hasattr(base, name):
                raise TypeError(
                    f"env must be a SupercavDepthEnv (or wrap one); {type(base).__name__} has no "
                    f"attribute {name!r}")
        task = base.task
        # task.decode is what env.decode_observation delegates to; holding it (not the bound
        # method of the env) keeps the controller free of a reference to the environment.
        return cls(params=base.params, k_0=float(task.k_0), alpha_0=float(task.alpha_0),
                   control_period=float(task.control_period), decode=task.decode)


def _gain(name: str, value: Any, *, positive: bool = False) -> np.ndarray | float:
    """A validated gain: a finite float >= 0 (> 0 if ``positive``), or an array of them (a batch
    of controllers, one per row: the tuner's use)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a number or a 1-D array, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite, got {value!r}")
    if (arr <= 0).any() if positive else (arr < 0).any():
        raise ValueError(f"{name} must be {'> 0' if positive else '>= 0'}, got {value!r}")
    return float(arr) if arr.ndim == 0 else arr


# --- the predict contract -------------------------------------------------------------------------
class Controller:
    """Base of the classical controllers: the stable-baselines3 ``predict`` contract.

    Subclasses implement `_command`, the rudder command k_c (rad) of a batch.
    """

    uses_integral: ClassVar[bool] = False

    def __init__(self, model: NominalModel) -> None:
        if not isinstance(model, NominalModel):
            raise TypeError(f"model must be a NominalModel, got {type(model).__name__}")
        self.model = model

    @classmethod
    def from_env(cls, env: Any, **overrides: Any) -> Controller:
        """The controller for ``env``'s nominal model with the default gains, any of them
        replaced by keyword (e.g. ``SignSwitchingPID.from_env(env, delta_k=math.radians(1))``)."""
        return cls(NominalModel.from_env(env), **{**cls.default_gains(), **overrides})

    @classmethod
    def default_gains(cls) -> dict[str, float]:
        """Default keyword arguments of the constructor (gains), see `baselines.gains`."""
        return {}

    # --- SB3 contract ---------------------------------------------------------------------------
    def predict(
        self,
        observation: np.ndarray,
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Actions for a batch of observations, stable-baselines3 style.

        Args:
            observation: scaled observation, shape (7,) or (N, 7).
            state: the integrator returned by the previous call, shape (N,) in m·s, or None (take
                it from the observation's depth_error_integral, see the module docstring).
            episode_start: bool, shape (N,) (or a scalar for a single observation), or None (no
                episode starts): rows where it is true reset the integrator to 0.
            deterministic: accepted for the contract; every controller here is deterministic.

        Returns:
            (actions, state): float32 actions in [-1, 1] of shape (1,) for a (7,) observation and
            (N, 1) for (N, 7); state the new (N,) integrator (None for `TrimHold`).

        Raises:
            ValueError: an observation of the wrong shape or with NaN/inf, or a state or
                episode_start whose shape does not match the batch.
        """
        obs = np.asarray(observation)
        single = obs.ndim == 1
        if obs.ndim not in (1, 2) or obs.shape[-1] != N_OBS:
            raise ValueError(
                f"observation must have shape ({N_OBS},) or (N, {N_OBS}), got shape {obs.shape}")
        if not np.issubdtype(obs.dtype, np.number) or np.issubdtype(obs.dtype, np.complexfloating):
            raise ValueError(f"observation must be real numbers, got dtype {obs.dtype}")
        obs = np.atleast_2d(obs.astype(np.float64))
        n = obs.shape[0]
        bad = ~np.isfinite(obs)
        if bad.any():
            rows, cols = np.nonzero(bad)
            raise ValueError(
                f"observation must be finite; got {obs[rows[0], cols[0]]!r} in component "
                f"{cols[0]} ({OBSERVATION_NAMES[cols[0]]}) of row {rows[0]} "
                f"({int(bad.sum())} non-finite value(s))")
        start = self._episode_start(episode_start, n)
        phys = self.model.decode(obs)
        integral = self._integral(phys, state, start, n) if self.uses_integral else None
        command, integral = self._command(phys, integral)
        action = (command - self.model.k_0) / self.model.rudder_authority
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        action = action.reshape(1) if single else action.reshape(n, 1)
        return action, integral

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """Actions only, for a memoryless call (``state`` None, see `predict`)."""
        return self.predict(observation)[0]

    # --- helpers ---------------------------------------------------------------------------------
    @staticmethod
    def _episode_start(episode_start: Any, n: int) -> np.ndarray:
        if episode_start is None:
            return np.zeros(n, dtype=bool)
        start = np.asarray(episode_start)
        if start.ndim == 0:
            start = start.reshape(1)
        if start.shape != (n,):
            raise ValueError(
                f"episode_start must have shape ({n},) to match the batch of observations, got "
                f"shape {start.shape}")
        return start.astype(bool)

    def _integral(self, phys: dict[str, np.ndarray], state: Any, start: np.ndarray, n: int
                  ) -> np.ndarray:
        """The integrator I (m·s) after this control instant, before any anti-windup hold."""
        error = phys["depth_error"]
        if state is None:
            integral = phys["depth_error_integral"].copy()
        else:
            prev = np.asarray(state, dtype=float)
            if prev.ndim == 0:
                prev = prev.reshape(1)
            if prev.shape != (n,):
                raise ValueError(
                    f"state must be the (N,) integrator returned by predict, shape ({n},) for "
                    f"this batch, got shape {prev.shape}")
            if not np.isfinite(prev).all():
                raise ValueError(f"state must be finite, got {prev!r}")
            integral = self._advance(prev, error)
        integral[start] = 0.0
        return integral

    def _advance(self, prev: np.ndarray, error: np.ndarray) -> np.ndarray:
        """I + e Δt, clipped to ±INTEGRAL_LIMIT (the environment's rule); PID overrides it."""
        return np.clip(prev + error * self.model.control_period, -INTEGRAL_LIMIT, INTEGRAL_LIMIT)

    def _command(self, phys: dict[str, np.ndarray], integral: np.ndarray | None
                 ) -> tuple[np.ndarray, np.ndarray | None]:
        raise NotImplementedError

    def _gain_repr(self) -> str:
        return ""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._gain_repr()})"


class TrimHold(Controller):
    """The rudder frozen at the nominal trim k_0, eq. (15): action 0. Without integral action the
    falling weight lifts the vehicle (0.45 m in 4 s from trim, docs/model.md §5)."""

    def _command(self, phys: dict[str, np.ndarray], integral: None) -> tuple[np.ndarray, None]:
        return np.full(phys["depth_error"].shape, self.model.k_0), None


class PID(Controller):
    """The linear depth law (28) in this project's signs, with saturation and anti-windup.

    k_c = k_0 + k_P e + T_D ė + (1/T_I) I,  e = h − h_c (m), ė = ḣ (m/s, observed), I = ∫ e dt.

    The command is saturated to the action range k_0 ± k_auth. Anti-windup by conditional
    integration: where the unsaturated command with the new integral lies beyond the range and
    the error would drive it further out, the integrator keeps its previous value.

    Args:
        model: the nominal model (`NominalModel.from_env`).
        k_p: k_P, rad/m.
        t_d: T_D, rad·s/m (a gain, docs/model.md §3.6).
        k_i: 1/T_I, rad/(m·s).
    """

    uses_integral = True
    gains_key: ClassVar[str] = "PID"

    def __init__(self, model: NominalModel, k_p: float, t_d: float, k_i: float) -> None:
        super().__init__(model)
        self.k_p = _gain("k_p", k_p)  # k_P, rad/m
        self.t_d = _gain("t_d", t_d)  # T_D, rad·s/m
        self.k_i = _gain("k_i", k_i)  # 1/T_I, rad/(m·s)

    @classmethod
    def default_gains(cls) -> dict[str, float]:
        from .gains import default_gains
        return default_gains(cls.gains_key)

    def _linear(self, phys: dict[str, np.ndarray], integral: np.ndarray) -> np.ndarray:
        """Unsaturated k_c − k_0, rad."""
        return (self.k_p * phys["depth_error"] + self.t_d * phys["depth_rate"]
                + self.k_i * integral)

    def _integral(self, phys: dict[str, np.ndarray], state: Any, start: np.ndarray, n: int
                  ) -> np.ndarray:
        integral = super()._integral(phys, state, start, n)
        if state is not None:  # anti-windup: conditional integration on our own integrator
            prev = np.asarray(state, dtype=float).reshape(n)
            u = self._linear(phys, integral) / self.model.rudder_authority
            winding = (np.abs(u) > 1.0) & (np.sign(phys["depth_error"]) == np.sign(u))
            hold = winding & ~start
            integral = np.where(hold, prev, integral)
        return integral

    def _command(self, phys: dict[str, np.ndarray], integral: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        return self.model.k_0 + self._linear(phys, integral), integral

    def _gain_repr(self) -> str:
        return f"k_p={self.k_p!r}, t_d={self.t_d!r}, k_i={self.k_i!r}"


class PI(PID):
    """(28) without the derivative: k_c = k_0 + k_P e + (1/T_I) ∫ e dt (saturated, anti-windup).

    The paper's negative result (Section 3, docs/model.md §5): no (k_P, 1/T_I) pair stabilises the
    depth loop (the root locus keeps two branches in the right half plane). Kept to show it.

    Args:
        model: the nominal model.
        k_p: k_P, rad/m.
        k_i: 1/T_I, rad/(m·s).
    """

    gains_key = "PI"

    def __init__(self, model: NominalModel, k_p: float, k_i: float) -> None:
        super().__init__(model, k_p=k_p, t_d=0.0, k_i=k_i)

    def _gain_repr(self) -> str:
        return f"k_p={self.k_p!r}, k_i={self.k_i!r}"


class SignSwitchingPID(Controller):
    """The paper's sign-switching (relay) depth law (29), in this project's signs (docs/model.md §3.7):

        k_c = k_0 − Δk · sgn( k_P (h_c − h) + T_D (θ − θ_ref) + (1/T_I) ∫ (h_c − h) dt )

    with θ_ref = α̂_0, the nominal balanced angle of attack (14) ("the expectant pitch attitude
    angle should be set to the estimated value of the balanced attack angle"), and k_0 the nominal
    trim (15). θ stands in for the depth rate (ḣ = −vΘ ≈ −v (θ − α_0)), so T_D here is v times
    the T_D of (28). Only the sign of the switching function matters, so the gains set its
    direction, not its size.

    sgn(0) = 0: where the switching function is exactly zero the rudder stays at k_0. θ_ref is
    rounded through the observation's float32 encoding, so exactly at trim (depth error, integral
    and θ − α_0 all zero) the function is exactly 0 and the relay holds the trim; any other state
    gives a nonzero value in practice, so the output is a two-level relay ±Δk about k_0.

    Args:
        model: the nominal model.
        delta_k: Δk, rad, the relay amplitude; checked against the bound (30).
        k_p: k_P, rad/m.
        t_d: T_D, rad/rad (of θ − θ_ref).
        k_i: 1/T_I, rad/(m·s).
        on_bound: what to do when Δk exceeds the bound (30): "warn" (default,
            `RelayAmplitudeWarning`), "error" (`ValueError`) or "ignore".
    """

    uses_integral = True

    def __init__(self, model: NominalModel, delta_k: float, k_p: float, t_d: float, k_i: float,
                 on_bound: str = "warn") -> None:
        super().__init__(model)
        self.delta_k = _gain("delta_k", delta_k, positive=True)  # Δk, rad
        self.k_p = _gain("k_p", k_p)  # k_P, rad/m
        self.t_d = _gain("t_d", t_d)  # T_D, rad/rad
        self.k_i = _gain("k_i", k_i)  # 1/T_I, rad/(m·s)
        if on_bound not in ("warn", "error", "ignore"):
            raise ValueError(f"on_bound must be 'warn', 'error' or 'ignore', got {on_bound!r}")
        self.delta_k_bound = analysis.relay_bound(model.params)  # (30), rad
        worst = float(np.max(self.delta_k))
        if worst > self.delta_k_bound and on_bound != "ignore":
            msg = (f"SignSwitchingPID: delta_k = {math.degrees(worst):.4g} deg exceeds the bound "
                   f"(30) (alpha_S - alpha_0) / (k_k_alpha (1 + 2 phi)) = "
                   f"{math.degrees(self.delta_k_bound):.4g} deg: the angle of attack may cross "
                   f"alpha_S = {math.degrees(model.params.alpha_limit):.4g} deg")
            if on_bound == "error":
                raise ValueError(msg)
            warnings.warn(msg, RelayAmplitudeWarning, stacklevel=2)
        # θ_ref = α̂_0 as the observation encodes it (float32 of θ / α_S), see the class docstring.
        scaled = np.zeros((1, N_OBS))
        scaled[0, OBSERVATION_NAMES.index("theta")] = model.alpha_0 / model.params.alpha_limit
        self.theta_ref = float(model.decode(scaled.astype(np.float32).astype(np.float64))["theta"][0])

    @classmethod
    def default_gains(cls) -> dict[str, float]:
        from .gains import default_gains
        return default_gains("SignSwitchingPID")

    def switching_function(self, phys: dict[str, np.ndarray], integral: np.ndarray) -> np.ndarray:
        """k_P (h_c − h) + T_D (θ − θ_ref) + (1/T_I) ∫ (h_c − h) dt, rad (the argument of sgn)."""
        return (-self.k_p * phys["depth_error"] + self.t_d * (phys["theta"] - self.theta_ref)
                - self.k_i * integral)

    def _command(self, phys: dict[str, np.ndarray], integral: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        s = self.switching_function(phys, integral)
        return self.model.k_0 - self.delta_k * np.sign(s), integral

    def _gain_repr(self) -> str:
        return (f"delta_k={self.delta_k!r}, k_p={self.k_p!r}, t_d={self.t_d!r}, "
                f"k_i={self.k_i!r}")
