"""Every default of the model, in one place, with unit and provenance.

Source: docs/model.md §4 (the default vehicle, a documented component build-up:
the paper gives almost no numbers) and the paper, "Studies on Fixed-depth Control of
Supercavitating Vehicles", Acta Automatica Sinica 2010 (equation numbers are the paper's).

Everything is SI inside: metres, seconds, kilograms, newtons, radians.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .dynamics import trim

DEG = math.pi / 180.0  # rad per degree


def water_ramjet_weight_rate(
    fuel_flow: float, fuel_density: float, water_density: float, gravity: float
) -> float:
    """k_G of a water-ramjet whose tank refills with sea water, eq. (24), N/s."""
    return fuel_flow * gravity * (fuel_density - water_density) / fuel_density


def rocket_weight_rate(thrust: float, specific_impulse: float) -> float:
    """k_G of a rocket, eq. (23) k_G = ṁ_f g with ṁ_f = T / (I_sp g): k_G = T / I_sp, N/s.

    The paper's booster (25 kN, I_sp 220 s) gives 113.6 N/s (`BOOSTER_WEIGHT_RATE`).
    """
    return thrust / specific_impulse


@dataclass(frozen=True)
class VehicleParams:
    """The pitch-plane vehicle of eqs. (3)-(13): a 200 mm, 100 kg body cruising at 200 m/s.

    Each field gives its unit and its provenance ("paper" for a number the paper prints,
    "estimate" for docs/model.md §4's component build-up). Construction validates every field and
    the trim (|α_0| < α_S); an invalid value raises ``ValueError`` naming the field.

    Replace fields with ``dataclasses.replace(params, speed=180.0)`` or ``params.replace(...)``.
    """

    speed: float = 200.0
    """v, m/s: cruise speed, held constant (paper assumption 5; docs/model.md §3.10 reads the garbled
    Section 4 item 5 as 200 m/s)."""
    water_density: float = 1025.0
    """ρ, kg/m³: sea water."""
    cavitation_number: float = 0.00581
    """σ, -: natural cavity at 2 m depth, 2(p_atm + ρgh − p_v)/(ρv²) with p_v = 2.34 kPa (eq. 2).
    Used for the cavity outline (rendering); the coefficients below already include it."""
    mass: float = 100.0
    """m, kg: paper, Section 4 item 1."""
    gravity: float = 9.81
    """g, m/s²."""
    length: float = 2.0
    """L, m: body length, estimate."""
    inertia: float = 25.0
    """J_z, kg·m²: pitch moment of inertia, estimate (radius of gyration L/4)."""
    cavitator_area: float = 3.0663e-4
    """A_d, m²: disk cavitator (the head rudder) of radius 9.88 mm, estimate (docs/model.md §3.9)."""
    body_area: float = 3.1416e-2
    """A_b, m²: body cross-section, radius 0.100 m (paper: calibre 200 mm)."""
    lift_rudder: float = 0.82476
    """C_D^d, 1/rad on A_d, eq. (8): cavitator lift slope 0.82(1+σ), estimate."""
    lift_alpha: float = 0.10805
    """C_D^α, 1/rad on A_b, eq. (9): fins and cavitator, estimate."""
    lift_omega: float = 0.03267
    """C_D^ω, - on A_b per unit ωL/v, eq. (10) as corrected in docs/model.md §3.2, estimate."""
    moment_rudder: float = 0.49486
    """m_d^d, 1/rad on A_d L, eq. (11): cavitator 1.20 m ahead of the CG, estimate."""
    moment_alpha_stable: float = -0.03267
    """m_bs^α, 1/rad on A_b L, eq. (12) for |α| ≤ α_S: fins in the flow, statically stable."""
    moment_alpha_beyond: float = 0.00483
    """m_bb^α, 1/rad on A_b L, eq. (12) for |α| > α_S: fins lost, statically unstable."""
    moment_omega: float = -0.01696
    """m_b^ω, - on A_b L² per unit ω/v, eq. (13): pitch damping, estimate."""
    alpha_limit: float = 1.5 * DEG
    """α_S, rad: edge of the linear, fins-in-cavity regime, estimate (1.5°)."""
    fuel_flow: float = 1.0
    """ṁ_f, kg/s: water-ramjet sustainer fuel flow, estimate."""
    fuel_density: float = 1800.0
    """ρ_f, kg/m³: hydro-reactive metal fuel, estimate."""
    weight_ramp: tuple[tuple[float, float], ...] | None = None
    """Weight ramp of eqs. (22)-(24) as segments ``((duration s, k_G N/s), ...)``: the weight G
    falls at k_G during each segment in turn and stays constant after the last. ``None`` (the
    default) means one endless segment with k_G from eq. (24) and the fields above, 4.224 N/s.
    The paper's booster: ``((0.5, rocket_weight_rate(25e3, 220.0)), (math.inf, 4.224))``."""
    rudder_conversion_time: float = 0.020
    """t_conv, s: head-rudder limit-to-limit conversion time (paper, Section 4 item 10)."""
    rudder_authority: float = 5.0 * DEG
    """k_auth, rad: command range about the trim, k_c = k_0 ± k_auth. Estimate: large enough that
    full rudder from trim overshoots α_S (the constraint is the controller's job), small enough
    to keep the cavitator in its linear range."""
    servo: str = "lag"
    """Head-rudder servo model: "lag" (first-order, time constant t_conv/3: 95 % of a full swing in
    t_conv, keeps the plant linear) or "rate_limit" (|k̇| ≤ 2 k_auth / t_conv, docs/model.md §6)."""
    speed_model: str = "constant"
    """"constant" (paper assumption 5: v fixed, the linear exact step applies) or "varying"
    (docs/model.md §6: v̇ = (T(t) − D(v))/m − g sin Θ, coefficients (8)-(13) recomputed with v at
    every RK4 stage; every step takes the RK4 path)."""
    drag_coefficient: float = 0.00805
    """C_D, - on A_b: whole-vehicle drag D = ½ ρ A_b C_D v² of eq. (1), the paper's 0.00805 read
    as in docs/model.md §3.9 (a disk cavitator of radius 9.88 mm at σ = 0.00581). Used only by
    ``speed_model="varying"``."""
    thrust: tuple[tuple[float, float], ...] | None = None
    """Thrust T(t) as segments ``((duration s, thrust N), ...)``, the last one lasting; ``None``
    (default) means a sustainer whose thrust equals the drag at ``speed``, so the cruise is an
    equilibrium. Used only by ``speed_model="varying"``."""

    def __post_init__(self) -> None:
        positive = (
            "speed", "water_density", "mass", "gravity", "length", "inertia", "cavitator_area",
            "body_area", "alpha_limit", "fuel_density", "rudder_conversion_time",
            "rudder_authority",
        )
        for name in dataclasses.fields(self):
            value = getattr(self, name.name)
            if name.name in ("weight_ramp", "servo", "speed_model", "thrust"):
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TypeError(
                    f"VehicleParams.{name.name} must be a real number, got {value!r}"
                )
            if not math.isfinite(value):
                raise ValueError(f"VehicleParams.{name.name} must be finite, got {value!r}")
            if name.name in positive and value <= 0:
                raise ValueError(f"VehicleParams.{name.name} must be > 0, got {value!r}")
        if self.cavitation_number < 0:
            raise ValueError(
                f"VehicleParams.cavitation_number must be >= 0, got {self.cavitation_number!r}"
            )
        if self.drag_coefficient < 0:
            raise ValueError(
                f"VehicleParams.drag_coefficient must be >= 0, got {self.drag_coefficient!r}")
        if self.fuel_flow < 0:
            raise ValueError(f"VehicleParams.fuel_flow must be >= 0, got {self.fuel_flow!r}")
        if self.servo not in ("lag", "rate_limit"):
            raise ValueError(
                f"VehicleParams.servo must be 'lag' or 'rate_limit', got {self.servo!r}"
            )
        if self.speed_model not in ("constant", "varying"):
            raise ValueError(f"VehicleParams.speed_model must be 'constant' or 'varying', "
                             f"got {self.speed_model!r}")
        if self.thrust is None:
            object.__setattr__(self, "thrust", ((math.inf, self.cruise_drag),))
        object.__setattr__(self, "thrust", _validated_ramp(self.thrust, "thrust", "thrust N"))
        if self.weight_ramp is None:
            rate = water_ramjet_weight_rate(
                self.fuel_flow, self.fuel_density, self.water_density, self.gravity
            )
            object.__setattr__(self, "weight_ramp", ((math.inf, rate),))
        object.__setattr__(self, "weight_ramp", _validated_ramp(self.weight_ramp, "weight_ramp",
                                                                "k_G N/s"))
        # Trim feasibility, eq. (14): |α_0| < α_S at the initial weight G_0 = m g.
        alpha_0, _ = trim(self)
        if not abs(alpha_0) < self.alpha_limit:
            raise ValueError(
                f"VehicleParams gives an infeasible trim: |alpha_0| = {abs(alpha_0):.6g} rad "
                f"(eq. 14) must be < alpha_limit = {self.alpha_limit:.6g} rad; raise speed or "
                f"lift, or lower mass"
            )

    @property
    def initial_weight(self) -> float:
        """G_0 = m g, N: the weight not carried by buoyancy at launch (minimal in the cavity)."""
        return self.mass * self.gravity

    @property
    def cruise_drag(self) -> float:
        """D(v) = ½ ρ A_b C_D v² at ``speed``, N, eq. (1) as read in docs/model.md §3.9."""
        return 0.5 * self.water_density * self.body_area * self.drag_coefficient * self.speed ** 2

    @property
    def body_radius(self) -> float:
        """m: radius of the body cross-section A_b."""
        return math.sqrt(self.body_area / math.pi)

    @property
    def servo_time_constant(self) -> float:
        """τ = t_conv / 3, s: time constant of the first-order head-rudder servo."""
        return self.rudder_conversion_time / 3.0

    @property
    def servo_rate_limit(self) -> float:
        """rad/s: limit-to-limit (2 k_auth) in t_conv, for ``servo="rate_limit"``."""
        return 2.0 * self.rudder_authority / self.rudder_conversion_time

    def replace(self, **changes: object) -> VehicleParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


def _validated_ramp(ramp: object, name: str, unit: str) -> tuple[tuple[float, float], ...]:
    """Segments ((duration s, value), ...) of ``VehicleParams.<name>``, validated."""
    try:
        segments = tuple((float(d), float(r)) for d, r in ramp)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise ValueError(
            f"VehicleParams.{name} must be a sequence of (duration s, {unit}) pairs, got {ramp!r}"
        ) from None
    if not segments:
        raise ValueError(f"VehicleParams.{name} must hold at least one segment, got ()")
    for duration, rate in segments:
        if not (duration > 0) or math.isnan(duration):
            raise ValueError(
                f"VehicleParams.{name} durations must be > 0 (inf allowed), got {duration!r}"
            )
        if not math.isfinite(rate):
            raise ValueError(f"VehicleParams.{name} values must be finite, got {rate!r}")
    return segments


# --- Task defaults of SupercavDepth-v0 (the environment's arguments) -----------------------------
CONTROL_PERIOD = 0.02
"""s: zero-order-hold control period of the default task (the paper samples at 0.24 s; 0.02 s is
the rudder conversion time, a rate at which the short period (6.6 Hz) is well resolved)."""
PAPER_CONTROL_PERIOD = 0.24
"""s: the paper's pitch-control sampling period (Section 4 item 11)."""
EPISODE_TIME = 4.0
"""s: the paper's sailing time (Section 4 item 3)."""
TARGET_DEPTH = 2.0
"""m: the paper's firing depth, held (Section 4 item 2)."""
MAX_EPISODE_STEPS = 1_000_000
"""-: the most control periods an episode may have (episode_time / control_period); a longer one
is refused, since it would almost surely be a unit slip (a period in ms given as s)."""
DEPTH_BAND = 5.0
"""m: the episode ends ("depth_limit") when the depth leaves target ± this band."""
OBSERVATION_BOUND = 10.0
"""-: every scaled observation component is clipped to ± this (the observation space's bounds);
with the default scales it is reached only in states where the episode ends (5 m depth band)."""
INTEGRAL_LIMIT = 5.0
"""m·s: the running integral of depth error in the observation is clipped to ± this (a
documented anti-windup of the observation itself, so it stays bounded)."""


# --- Scenarios: the vehicle and control period of each named case (the env's `scenario`) --------
PAPER_BOOSTER_THRUST = 25e3
"""N: the paper's booster thrust (Section 4 item 6)."""
PAPER_BOOSTER_IMPULSE = 220.0
"""s: the booster's specific impulse (Section 4 item 6)."""
PAPER_BOOSTER_TIME = 0.5
"""s: the booster's burn time (Section 4 item 6)."""
BOOSTER_WEIGHT_RATE = rocket_weight_rate(PAPER_BOOSTER_THRUST, PAPER_BOOSTER_IMPULSE)
"""N/s: k_G of the paper's booster through (23), 113.6 N/s."""
SCENARIOS = ("nominal", "booster", "paper")
"""The env's ``scenario`` values (see `scenario_params`)."""


def scenario_params(scenario: str, params: VehicleParams) -> tuple[VehicleParams, float]:
    """The vehicle and default control period of a named scenario, built on ``params``.

    "nominal": ``params`` as given, 20 ms control period. "booster": the booster's weight ramp
    for 0.5 s (eq. 23, 25 kN at I_sp 220 s: 113.6 N/s), then the water-ramjet sustainer's
    (``params``' last ramp segment, eq. 24), at 20 ms. "paper": Section 4 as far as a
    pitch-plane, constant-speed model allows: that ramp at the paper's 240 ms sampling, 20 ms
    rudder conversion. Not represented: the launch at 44 m/s (below supercavitation speed,
    docs/model.md §4), the thrust misalignment in the horizontal plane and the initial roll (out
    of plane, docs/model.md §3.10).
    """
    if scenario not in SCENARIOS:
        raise ValueError(f"scenario must be one of {SCENARIOS}, got {scenario!r}")
    if scenario == "nominal":
        return params, CONTROL_PERIOD
    ramp = ((PAPER_BOOSTER_TIME, BOOSTER_WEIGHT_RATE), (math.inf, params.weight_ramp[-1][1]))
    period = PAPER_CONTROL_PERIOD if scenario == "paper" else CONTROL_PERIOD
    return params.replace(weight_ramp=ramp), period


@dataclass(frozen=True)
class StartDistribution:
    """Uniform perturbations of the start about trim at the target depth (default task)."""

    depth: float = 0.3
    """m: depth offset drawn from U(−depth, +depth)."""
    alpha: float = 0.1 * DEG
    """rad: angle-of-attack offset drawn from U(−alpha, +alpha); the flight path starts level,
    so θ moves with α (Θ = θ − α = 0)."""
    omega: float = 0.02
    """rad/s: pitch-rate offset drawn from U(−omega, +omega)."""


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (see ``SupercavDepthEnv``'s docstring for the formula)."""

    depth_scale: float = 0.5
    """m: depth error that costs 1 per 20 ms."""
    depth_cap: float = 4.0
    """-: cap of the depth term per 20 ms (reached at 2 × depth_scale), keeps the reward bounded."""
    depth_linear: float = 0.0
    """-: weight of a linear depth term w · min(|e| / depth_scale, √depth_cap) per 20 ms beside
    the square. The square's slope vanishes at the target, so a steady offset of a few mm costs
    almost nothing; the linear term keeps a slope there. 0: the square alone."""
    alpha_margin: float = 0.6
    """-: fraction of α_S above which |α| starts to cost."""
    alpha_weight: float = 1.0
    """-: cost per 20 ms when |α| reaches α_S."""
    rudder_rate_weight: float = 0.01
    """-: cost per 20 ms of a full-range (Δa = 1) change of action between steps."""
    termination_weight: float = 1.0
    """-: the termination penalty as a fraction of the worst cost of every step left (1: ending
    early never pays; below 1 a smaller, less dominant penalty for learners to train with)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TypeError(f"reward_weights['{f.name}'] must be a number, got {value!r}")
            low_open = f.name in ("depth_scale", "depth_cap")
            ok = math.isfinite(value) and (value > 0 if low_open else value >= 0)
            if f.name == "alpha_margin":
                ok = ok and value < 1.0
            if not ok:
                allowed = {"depth_scale": "> 0", "depth_cap": "> 0",
                           "alpha_margin": "in [0, 1)"}.get(f.name, ">= 0")
                raise ValueError(f"reward_weights['{f.name}'] must be finite and {allowed}, "
                                 f"got {value!r}")



DISK_DRAG_COEFFICIENT = 0.82
"""C_x0, -: drag coefficient of a disk cavitator at σ = 0; C_x = C_x0 (1 + σ) (docs/model.md §4, §3.9).
Sizes the cavity (rendering)."""


HYDRODYNAMIC_FIELDS = (
    "lift_rudder", "lift_alpha", "lift_omega", "moment_rudder", "moment_alpha_stable",
    "moment_alpha_beyond", "moment_omega",
)
"""The non-dimensional coefficients of eqs. (8)-(13) that domain randomisation scales."""


@dataclass(frozen=True)
class RandomizationRanges:
    """Ranges of domain randomisation (``domain_randomization=True`` or a dict of these fields).

    Each relative field r draws a factor U(1 − r, 1 + r) per episode, independently per
    quantity. Estimates of plausible uncertainty for a vehicle whose coefficients come from a
    component build-up (docs/model.md §4), not measured data.
    """

    hydrodynamics: float = 0.15
    """-: each coefficient of ``HYDRODYNAMIC_FIELDS`` scaled by U(0.85, 1.15)."""
    mass: float = 0.05
    """-: mass m (and so G_0 = m g) scaled by U(0.95, 1.05)."""
    inertia: float = 0.15
    """-: J_z scaled by U(0.85, 1.15)."""
    weight_rate: float = 0.5
    """-: every k_G of the weight ramp scaled by U(0.5, 1.5) (fuel flow and density)."""
    speed: float = 0.05
    """-: cruise speed scaled by U(0.95, 1.05) (190-210 m/s)."""
    servo_time: float = 0.5
    """-: head-rudder conversion time t_conv scaled by U(0.5, 1.5) (10-30 ms)."""
    start: float = 1.5
    """-: the start perturbation ranges (StartDistribution) multiplied by this (not drawn)."""
    observation_noise: float = 0.01
    """-: std of Gaussian noise on each scaled observation component, drawn U(0, this) per
    episode (added to the ``observation_noise`` argument)."""
    observation_delay: int = 1
    """steps: the observation lags the state by an integer drawn from {0, ..., this}."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "observation_delay":
                if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                    raise ValueError(f"domain_randomization['observation_delay'] must be an "
                                     f"int >= 0 (steps), got {value!r}")
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TypeError(f"domain_randomization['{f.name}'] must be a number, got {value!r}")
            upper = math.inf if f.name in ("start", "observation_noise") else 1.0
            if not (0.0 <= value < upper) or not math.isfinite(value):
                allowed = ">= 0" if upper == math.inf else "in [0, 1)"
                raise ValueError(f"domain_randomization['{f.name}'] must be {allowed}, "
                                 f"got {value!r}")

    @classmethod
    def from_argument(cls, value: object) -> RandomizationRanges | None:
        """The ranges for the env's ``domain_randomization`` argument: False/None (off), True
        (these defaults) or a dict overriding some fields."""
        if value is None or value is False:
            return None
        if value is True:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, dict):
            unknown = set(value) - {f.name for f in dataclasses.fields(cls)}
            if unknown:
                raise ValueError(
                    f"unknown domain_randomization key(s) {sorted(unknown)}; allowed: "
                    f"{[f.name for f in dataclasses.fields(cls)]}")
            return cls(**value)
        raise TypeError(f"domain_randomization must be a bool or a dict of ranges, got {value!r}")

    def draw(self, nominal: VehicleParams, rng: object) -> tuple[VehicleParams, float, int]:
        """One episode's vehicle, extra noise std and delay, drawn from ``rng`` (a numpy
        Generator) in a fixed order. Draws that give an infeasible trim are drawn again."""
        for _ in range(100):
            u = rng.uniform(-1.0, 1.0, size=len(HYDRODYNAMIC_FIELDS) + 5)
            changes: dict[str, object] = {
                name: getattr(nominal, name) * (1.0 + self.hydrodynamics * u[i])
                for i, name in enumerate(HYDRODYNAMIC_FIELDS)}
            j = len(HYDRODYNAMIC_FIELDS)
            changes["mass"] = nominal.mass * (1.0 + self.mass * u[j])
            changes["inertia"] = nominal.inertia * (1.0 + self.inertia * u[j + 1])
            factor = 1.0 + self.weight_rate * u[j + 2]
            changes["weight_ramp"] = tuple((d, r * factor) for d, r in nominal.weight_ramp)
            changes["speed"] = nominal.speed * (1.0 + self.speed * u[j + 3])
            changes["rudder_conversion_time"] = (
                nominal.rudder_conversion_time * (1.0 + self.servo_time * u[j + 4]))
            noise = float(rng.uniform(0.0, self.observation_noise))
            delay = int(rng.integers(0, self.observation_delay + 1))
            try:
                return dataclasses.replace(nominal, **changes), noise, delay
            except ValueError:  # an infeasible trim: draw again
                continue
        raise ValueError("domain_randomization ranges give an infeasible trim in 100 draws; "
                         "narrow them")
