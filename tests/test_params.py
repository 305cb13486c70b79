"""VehicleParams: the defaults of docs/model.md §4 and the validation of every field."""

from __future__ import annotations

import math

import pytest

from supercav_env.params import (
    DEG,
    VehicleParams,
    rocket_weight_rate,
    water_ramjet_weight_rate,
)


def test_defaults_are_model_md_section_4(params: VehicleParams) -> None:
    assert params.speed == 200.0 and params.mass == 100.0 and params.length == 2.0
    assert params.inertia == 25.0 and params.water_density == 1025.0
    assert params.alpha_limit == pytest.approx(0.02618, rel=1e-4)
    assert params.initial_weight == pytest.approx(981.0)
    assert params.body_radius == pytest.approx(0.100, rel=1e-4)
    assert params.servo_time_constant == pytest.approx(0.020 / 3)


def test_weight_rates_eqs_23_24(params: VehicleParams) -> None:
    # (24): water ramjet, 1 kg/s of 1800 kg/m³ fuel replaced by 1025 kg/m³ sea water
    assert water_ramjet_weight_rate(1.0, 1800.0, 1025.0, 9.81) == pytest.approx(4.224, rel=1e-3)
    assert params.weight_ramp == ((math.inf, pytest.approx(4.22375, rel=1e-9)),)
    # (23): the paper's booster, 25 kN at I_sp 220 s, docs/model.md §4: 113.7 N/s
    assert rocket_weight_rate(25e3, 220.0) == pytest.approx(113.7, rel=1e-3)


@pytest.mark.parametrize("field", [
    "speed", "mass", "length", "inertia", "cavitator_area", "body_area", "water_density",
    "gravity", "alpha_limit", "rudder_conversion_time", "rudder_authority",
])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_non_positive_fields_are_refused_by_name(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=rf"VehicleParams\.{field} must be > 0, got {value!r}"):
        VehicleParams(**{field: value})


@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_non_finite_fields_are_refused(value: float) -> None:
    with pytest.raises(ValueError, match=r"VehicleParams\.lift_alpha must be finite"):
        VehicleParams(lift_alpha=value)


def test_wrong_types_are_refused() -> None:
    with pytest.raises(TypeError, match=r"VehicleParams\.mass must be a real number"):
        VehicleParams(mass="100")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"VehicleParams\.servo must be 'lag' or 'rate_limit'"):
        VehicleParams(servo="fast")


def test_infeasible_trim_is_refused() -> None:
    # docs/model.md §4: at 100 m/s α_0 ≈ 2.1° > α_S
    with pytest.raises(ValueError, match=r"infeasible trim: \|alpha_0\| = 0\.03[0-9]* rad"):
        VehicleParams(speed=100.0)
    with pytest.raises(ValueError, match="infeasible trim"):
        VehicleParams(alpha_limit=0.5 * DEG)


@pytest.mark.parametrize("ramp, message", [
    ((), "at least one segment"),
    (((0.0, 1.0),), "durations must be > 0"),
    (((1.0, math.nan),), "values must be finite"),
    ("fast", "sequence of"),
])
def test_bad_weight_ramp_is_refused(ramp: object, message: str) -> None:
    with pytest.raises(ValueError, match=rf"VehicleParams\.weight_ramp.*{message}"):
        VehicleParams(weight_ramp=ramp)  # type: ignore[arg-type]


def test_params_are_frozen_and_replace_validates(params: VehicleParams) -> None:
    with pytest.raises(AttributeError):
        params.mass = 1.0  # type: ignore[misc]
    assert params.replace(mass=110.0).mass == 110.0
    with pytest.raises(ValueError, match="mass"):
        params.replace(mass=-1.0)


@pytest.mark.parametrize("field, value, allowed", [
    ("depth_scale", 0.0, "> 0"), ("depth_cap", -1.0, "> 0"), ("alpha_margin", 1.0, r"in \[0, 1\)"),
    ("alpha_weight", -0.1, ">= 0"), ("rudder_rate_weight", math.nan, ">= 0"),
])
def test_reward_weights_are_validated(field: str, value: float, allowed: str) -> None:
    """A reward weight out of range is refused naming it (alpha_margin = 1 would divide by 0)."""
    from supercav_env.params import RewardWeights
    with pytest.raises(ValueError, match=rf"reward_weights\['{field}'\] must be finite and {allowed}"):
        RewardWeights(**{field: value})
    with pytest.raises(TypeError, match=rf"reward_weights\['{field}'\] must be a number"):
        RewardWeights(**{field: "1"})
