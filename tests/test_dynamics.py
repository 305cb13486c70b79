"""The physics core against docs/model.md §4-5 and against independent integrators."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from supercav_env import dynamics, kernels
from supercav_env.dynamics import ALPHA, RUDDER, WEIGHT, Plant, Y
from supercav_env.params import DEG, VehicleParams


def test_dimensional_coefficients_model_md_section_4(params: VehicleParams) -> None:
    c = dynamics.coefficients(params)
    expected = {
        "A_d": 5184.4, "A_alpha": 6.9587e4, "A_omega": 210.40, "M_d": 6221.3,
        "M_alpha_s": -4.2081e4, "M_alpha_b": 6221.3, "M_omega": -218.46,
    }
    for name, value in expected.items():
        assert getattr(c, name) == pytest.approx(value, rel=1e-3), name


def test_coefficients_scale_with_speed(params: VehicleParams) -> None:
    c, c2 = dynamics.coefficients(params), dynamics.coefficients(params, speed=100.0)
    assert c2.A_d == pytest.approx(c.A_d / 4) and c2.M_alpha_s == pytest.approx(c.M_alpha_s / 4)
    assert c2.A_omega == pytest.approx(c.A_omega / 2) and c2.M_omega == pytest.approx(c.M_omega / 2)


def test_trim_eqs_14_15(params: VehicleParams) -> None:
    alpha_0, k_0 = dynamics.trim(params)
    assert math.degrees(alpha_0) == pytest.approx(0.5371, rel=1e-3)
    assert math.degrees(k_0) == pytest.approx(3.6328, rel=1e-3)
    # trim is an equilibrium of (3)-(4): zero path and pitch acceleration at G_0
    c = dynamics.coefficients(params)
    assert c.A_d * k_0 + c.A_alpha * alpha_0 - params.initial_weight == pytest.approx(0, abs=1e-9)
    assert c.M_d * k_0 + c.M_alpha_s * alpha_0 == pytest.approx(0, abs=1e-9)
    # half the weight, half the trim
    a_half, _ = dynamics.trim(params, weight=params.initial_weight / 2)
    assert a_half == pytest.approx(alpha_0 / 2)


def test_the_alpha_samples_steady_state(params: VehicleParams) -> None:
    """The period map's α*, ω* columns (the steady state the α samples are taken about): at the
    trim's weight and rudder they are the trim of eqs. (14)-(15) with ω* = 0; for any weight
    and command a linear step from (α*, ω*, k = k_c) with the ramp held stays there, and every
    1 ms sample of α is α*."""
    alpha_0, k_0 = dynamics.trim(params)
    P = dynamics.step_matrices(params, 0.02)[0]
    z = np.zeros(8)
    z[5], z[6] = params.initial_weight, k_0
    a_eq, w_eq = z @ P[:, kernels.EQUILIBRIUM[0]], z @ P[:, kernels.EQUILIBRIUM[1]]
    assert a_eq == pytest.approx(alpha_0, rel=1e-12)
    assert w_eq == pytest.approx(0.0, abs=1e-15)
    plant = Plant(params.replace(weight_ramp=((math.inf, 0.0),)), 0.02)
    for weight, command in ((0.6 * params.initial_weight, 0.01), (params.initial_weight, -0.02)):
        z[5], z[6] = weight, command
        a_eq, w_eq = z @ P[:, kernels.EQUILIBRIUM[0]], z @ P[:, kernels.EQUILIBRIUM[1]]
        state = plant.initial_state(-3.0, 0.0, a_eq, w_eq, command)
        state[WEIGHT] = weight
        new, peak = plant.step(state, np.array([command]), np.array([0.0]), method="exact")
        np.testing.assert_allclose(new[[ALPHA, dynamics.OMEGA, RUDDER], 0], [a_eq, w_eq, command],
                                   rtol=1e-12, atol=1e-15)
        assert peak[0] == pytest.approx(abs(a_eq), rel=1e-12)
        assert w_eq != 0.0  # off the trim, the steady state is a steady turn


def test_a_vehicle_without_a_steady_state_is_refused() -> None:
    """No restoring moment and no pitch damping: the α, ω block of eqs. (3)-(4) is singular, so
    the α samples of the exact path have no steady state to be taken about; the plant says so,
    naming params. With a rate-limited servo (RK4 only) nothing needs it, and it runs."""
    p = VehicleParams(moment_alpha_stable=0.0, moment_omega=0.0)
    with pytest.raises(ValueError, match="params: the linear regime .* moment_alpha_stable=0.0"):
        Plant(p, 0.02)
    plant = Plant(p.replace(servo="rate_limit"), 0.02)
    state = plant.initial_state(-2.0, 0.0, 0.0, 0.0, 0.0)
    new, peak = plant.step(state, np.array([0.01]), np.array([0.0]))
    assert np.isfinite(new).all() and np.isfinite(peak).all()


def test_a_vehicle_alone_gets_the_bits_it_gets_in_a_batch(params: VehicleParams) -> None:
    """``kernels.step_physics`` on a batch of one (the single env) and on 400 vehicles (the
    vector env), linear and switched steps, at 20 ms and at 3 ms (fewer sub-steps than one
    block of α samples): the same bits."""
    rng = np.random.default_rng(5)
    alpha_0, k_0 = dynamics.trim(params)
    for control_period in (0.02, 0.003):
        plant = Plant(params, control_period)
        n = 400
        state = plant.initial_state(rng.uniform(-4, -1, n), alpha_0 + rng.normal(0, 0.01, n),
                                    alpha_0 + rng.normal(0, 0.012, n), rng.normal(0, 0.3, n),
                                    k_0 + rng.normal(0, 0.03, n))
        command = k_0 + rng.uniform(-1, 1, n) * params.rudder_authority
        rate = np.full(n, 4.2)
        new, peak = np.empty_like(state), np.empty(n)
        kernels.step_physics(state, command, rate, *plant.matrices, params.alpha_limit, 1,
                             dynamics._NO_HOLD, new, peak)
        switched = 0
        for i in range(n):
            one, p1 = np.empty((7, 1)), np.empty(1)
            kernels.step_physics(np.ascontiguousarray(state[:, i:i + 1]), command[i:i + 1],
                                 rate[i:i + 1], *plant.matrices, params.alpha_limit, 1,
                                 dynamics._NO_HOLD, one, p1)
            np.testing.assert_array_equal(one[:, 0], new[:, i])
            assert p1[0] == peak[i]
            switched += p1[0] > params.alpha_limit
        assert 20 < switched < n - 20, switched  # both paths taken


def test_d_min_eq_16(params: VehicleParams) -> None:
    c = dynamics.coefficients(params)
    assert dynamics.d_min(params, 0.03) == pytest.approx(-c.M_alpha_b / c.M_d * 0.03)


def test_weight_ramp_segments() -> None:
    p = VehicleParams(weight_ramp=((0.5, 100.0), (1.0, 10.0)))
    t = np.array([0.0, 0.25, 0.5, 1.0, 1.5, 3.0])
    expected = p.initial_weight - np.array([0.0, 25.0, 50.0, 55.0, 60.0, 60.0])
    np.testing.assert_allclose(dynamics.weight(p, t), expected, rtol=0, atol=1e-12)
    ramp = dynamics.weight_ramp(p)
    np.testing.assert_array_equal(ramp.rate(t), [100.0, 100.0, 10.0, 10.0, 0.0, 0.0])


def _rollout(plant: Plant, commands: np.ndarray, start: np.ndarray, method: str
             ) -> tuple[np.ndarray, np.ndarray]:
    state, states, peaks = start, [start[:, 0]], []
    for i, k_c in enumerate(commands):
        state, peak = plant.step(state, np.array([k_c]), np.array([i * plant.control_period]),
                                 method=method)
        states.append(state[:, 0])
        peaks.append(peak[0])
    return np.array(states), np.array(peaks)


def _trim_start(plant: Plant, depth: float = 2.0) -> np.ndarray:
    alpha_0, k_0 = dynamics.trim(plant.params)
    return plant.initial_state(-depth, alpha_0, alpha_0, 0.0, k_0)


@pytest.mark.parametrize("k_G, rise", [(4.224, 0.45), (113.7, 12.0)])
def test_open_loop_rise_model_md_section_5(k_G: float, rise: float) -> None:
    """Rudder frozen at k_0 for 4 s from exact trim: the vehicle climbs as the weight falls."""
    plant = Plant(VehicleParams(weight_ramp=((math.inf, k_G),)), 0.02)
    _, k_0 = dynamics.trim(plant.params)
    states, _ = _rollout(plant, np.full(200, k_0), _trim_start(plant), "auto")
    assert states[-1, Y] - states[0, Y] == pytest.approx(rise, rel=0.05)


def _varying_commands(params: VehicleParams, n: int) -> np.ndarray:
    _, k_0 = dynamics.trim(params)
    rng = np.random.default_rng(7)
    return k_0 + 0.8 * DEG * np.sin(np.arange(n) * 0.37) + rng.uniform(-0.3, 0.3, n) * DEG


def test_exact_and_rk4_agree_in_the_linear_regime(params: VehicleParams) -> None:
    plant = Plant(params, 0.02)
    commands = _varying_commands(params, 200)
    exact, peak_exact = _rollout(plant, commands, _trim_start(plant), "exact")
    rk4, peak_rk4 = _rollout(plant, commands, _trim_start(plant), "rk4")
    assert np.abs(exact[:, ALPHA]).max() < params.alpha_limit  # the run stays linear
    assert np.abs(np.diff(exact[:, ALPHA])).max() > 1e-3  # and the action really varies it
    assert np.abs(exact[:, Y] - rk4[:, Y]).max() < 1e-6
    assert np.abs(exact[:, ALPHA] - rk4[:, ALPHA]).max() < 1e-7
    assert np.abs(peak_exact - peak_rk4).max() < 1e-7
    # "auto" takes the exact path here, bit for bit
    auto, _ = _rollout(plant, commands, _trim_start(plant), "auto")
    np.testing.assert_array_equal(auto, exact)


def test_both_agree_with_solve_ivp(params: VehicleParams) -> None:
    """An independent integration of eqs. (3)-(7) plus the first-order servo, by LSODA-class
    adaptive RK (DOP853) at tight tolerance, the command held over each period."""
    dt = 0.02
    plant = Plant(params, dt)
    commands = _varying_commands(params, 200)
    c = dynamics.coefficients(params)
    m, J, v, tau = params.mass, params.inertia, params.speed, params.servo_time_constant
    k_G = params.weight_ramp[0][1]

    def rhs(t: float, x: np.ndarray, k_c: float) -> list[float]:
        y, theta, alpha, omega, k = x
        G = params.initial_weight - k_G * t  # (22)
        path_rate = (c.A_d * k + c.A_alpha * alpha + c.A_omega * omega - G) / (m * v)  # (3)
        omega_dot = (c.M_d * k + c.M_alpha_s * alpha + c.M_omega * omega) / J  # (4)
        return [v * (theta - alpha), omega, omega - path_rate, omega_dot, (k_c - k) / tau]

    x = _trim_start(plant)[:5, 0]
    ref = [x]
    for i, k_c in enumerate(commands):
        sol = solve_ivp(rhs, (i * dt, (i + 1) * dt), x, method="DOP853", args=(k_c,),
                        rtol=1e-12, atol=1e-14)
        x = sol.y[:, -1]
        ref.append(x)
    ref = np.array(ref)
    exact, _ = _rollout(plant, commands, _trim_start(plant), "exact")
    rk4, _ = _rollout(plant, commands, _trim_start(plant), "rk4")
    for ours in (exact, rk4):
        assert np.abs(ours[:, Y] - ref[:, 0]).max() < 1e-6
        assert np.abs(ours[:, ALPHA] - ref[:, 2]).max() < 1e-7
        assert np.abs(ours[:, RUDDER] - ref[:, 4]).max() < 1e-9
    np.testing.assert_allclose(exact[:, WEIGHT], params.initial_weight - k_G * dt * np.arange(201))


def test_a_step_beyond_alpha_limit_takes_the_nonlinear_path(params: VehicleParams) -> None:
    """Full nose-up rudder from trim overshoots α_S inside the first 240 ms step (the peak is at
    about 80 ms) although the linear map would be back inside at the step's end: the regime
    check sees it at the 1 ms samples, and the RK4 path with the fins-lost moment of (12) shows
    the divergence the linear map would hide."""
    plant = Plant(params, 0.24)
    start = _trim_start(plant)
    alpha_0, k_0 = dynamics.trim(params)
    command = np.array([k_0 + params.rudder_authority])
    auto, peak = plant.step(start, command, np.zeros(1))
    linear, _ = plant.step(start, command, np.zeros(1), method="exact")
    assert peak[0] > params.alpha_limit
    assert abs(linear[ALPHA, 0]) < params.alpha_limit  # the linear map: inside at the end
    assert abs(auto[ALPHA, 0]) > 10 * params.alpha_limit  # statically unstable beyond α_S


def test_batched_step_equals_one_at_a_time(params: VehicleParams) -> None:
    plant = Plant(params, 0.02)
    alpha_0, k_0 = dynamics.trim(params)
    rng = np.random.default_rng(3)
    n = 5
    state = plant.initial_state(-2.0 + rng.uniform(-0.3, 0.3, n), alpha_0, alpha_0,
                                rng.uniform(-0.05, 0.05, n), k_0)
    command = k_0 + rng.uniform(-1, 1, n) * params.rudder_authority
    time = rng.uniform(0, 3, n)
    batch, peak = plant.step(state, command, time)
    for i in range(n):
        one, p1 = plant.step(state[:, i:i + 1], command[i:i + 1], time[i:i + 1])
        np.testing.assert_allclose(one[:, 0], batch[:, i], rtol=1e-14, atol=1e-15)
        assert p1[0] == pytest.approx(peak[i], rel=1e-14)


def test_rate_limited_servo_moves_at_most_its_rate() -> None:
    p = VehicleParams(servo="rate_limit")
    plant = Plant(p, 0.005)
    alpha_0, k_0 = dynamics.trim(p)
    state = plant.initial_state(-2.0, alpha_0, alpha_0, 0.0, k_0)
    new, _ = plant.step(state, np.array([k_0 + p.rudder_authority]), np.zeros(1))
    assert new[RUDDER, 0] - k_0 == pytest.approx(p.servo_rate_limit * 0.005)


def test_control_period_is_validated(params: VehicleParams) -> None:
    for bad in (0.0, -0.02, math.nan, math.inf):
        with pytest.raises(ValueError, match="control_period must be a finite number > 0"):
            Plant(params, bad)


@pytest.mark.parametrize("control_period", [0.02, 0.013, 0.004, 0.24])
def test_a_vehicle_alone_equals_it_in_a_batch_and_held_vehicles_stay(
        params: VehicleParams, control_period: float) -> None:
    """The compiled step treats columns independently: vehicle 0 stepped alone (the single
    env's batch of one) equals it inside a batch of 5 with other commands, over linear and
    switched steps and a ramp segment that ends inside a step; ``hold`` leaves vehicles exactly
    as they are (from the RK4 step, numpy, on: to 1e-13). The linear steps equal the numpy
    product z @ P of the same matrices, the α samples included (taken about the steady state by
    the kernels; 13 ms ends on a block of 3 samples and 4 ms has only a block of 4,
    ``kernels._SAMPLE_BLOCK``)."""
    p = params.replace(weight_ramp=((0.51, 113.6), (math.inf, 4.2)))
    plant = Plant(p, control_period)
    alpha_0, k_0 = dynamics.trim(p)
    rng = np.random.default_rng(11)
    batch = plant.initial_state(-2.0, alpha_0, alpha_0, 0.0, k_0 * np.ones(5))
    one = batch[:, :1].copy()
    hold = np.array([False, True, False, False, True])
    held = batch[:, hold].copy()
    P = dynamics.step_matrices(p, control_period)[0]
    paths = set()
    for i in range(int(round(2.0 / control_period))):
        commands = k_0 + rng.uniform(-0.6, 0.6, size=5) * p.rudder_authority
        t = i * control_period
        z = np.vstack((one[:6], commands[None, :1], plant.ramp.rate(np.array([t]))[None]))
        reference = (z.T @ P)[0]
        before = one.copy()
        batch, peaks = plant.step(batch, commands, np.full(5, t), hold=hold)
        one, peak = plant.step(one, commands[:1], np.array([t]))
        if "rk4" in paths or t < 0.51 < t + control_period:
            # numpy RK4 (BLAS may sum in another order for another N), and every step after
            np.testing.assert_allclose(one[:, 0], batch[:, 0], rtol=1e-13, atol=1e-15)
        else:  # the compiled paths: bit for bit
            np.testing.assert_array_equal(one[:, 0], batch[:, 0])
            assert peak[0] == peaks[0]
        np.testing.assert_array_equal(batch[:, hold], held)
        np.testing.assert_array_equal(peaks[hold], np.abs(held[dynamics.ALPHA]))
        if t < 0.51 < t + control_period:
            paths.add("rk4")
        elif peak[0] > p.alpha_limit:
            paths.add("switched")
        else:
            paths.add("exact")
            np.testing.assert_allclose(one[:6, 0], reference[:6], rtol=1e-13, atol=1e-15)
            assert peak[0] == pytest.approx(max(np.abs(reference[kernels.FIRST_SAMPLE:]).max(),
                                                abs(before[dynamics.ALPHA, 0])), rel=1e-13)
    assert {"exact", "rk4"} <= paths


def test_varying_speed_conserves_the_trim_when_thrust_equals_drag() -> None:
    """docs/model.md §6 speed mode: at trim, with the sustainer's thrust equal to the drag (the
    default) and no weight change, nothing moves: v̇ = (T − D)/m − g sin 0 = 0."""
    p = VehicleParams(speed_model="varying", weight_ramp=((math.inf, 0.0),))
    assert p.thrust == ((math.inf, pytest.approx(5185.0, rel=1e-3)),)  # ½ρ A_b C_D v²
    plant = Plant(p, 0.02)
    alpha_0, k_0 = dynamics.trim(p)
    state = _trim_start(plant)
    start = state.copy()
    for i in range(50):
        state, _ = plant.step(state, np.array([k_0]), np.array([i * 0.02]))
    np.testing.assert_allclose(state, start, rtol=1e-12, atol=1e-12)


def test_varying_speed_follows_thrust_and_drag() -> None:
    """The booster's 25 kN against the cruise drag of 5.19 kN accelerates at about 198 m/s², and
    the coefficients follow: the constant-speed model with the same inputs stays at 200 m/s."""
    p = VehicleParams(speed_model="varying", thrust=((0.5, 25e3), (math.inf, 5185.0)))
    plant = Plant(p, 0.02)
    _, k_0 = dynamics.trim(p)
    state = _trim_start(plant)
    state, _ = plant.step(state, np.array([k_0]), np.zeros(1))
    assert state[dynamics.SPEED, 0] - 200.0 == pytest.approx(
        0.02 * (25e3 - p.cruise_drag) / p.mass, rel=0.01)
    with pytest.raises(ValueError, match="speed_model must be 'constant' or 'varying'"):
        VehicleParams(speed_model="fast")


def _reference_with_switching(params: VehicleParams, x0: np.ndarray, k_c: float, t0: float,
                              t1: float) -> np.ndarray:
    """solve_ivp (DOP853, tight) of eqs. (3)-(7) + servo with the moment of (12) switched at
    the exact crossings of |α| = α_S, located as events."""
    c = dynamics.coefficients(params)
    m, J, v, tau = params.mass, params.inertia, params.speed, params.servo_time_constant
    k_G = params.weight_ramp[0][1]

    def rhs(t, x, beyond):
        y, theta, alpha, omega, k = x
        G = params.initial_weight - k_G * t
        M_alpha = c.M_alpha_b if beyond else c.M_alpha_s
        path_rate = (c.A_d * k + c.A_alpha * alpha + c.A_omega * omega - G) / (m * v)
        return [v * (theta - alpha), omega, omega - path_rate,
                (c.M_d * k + M_alpha * alpha + c.M_omega * omega) / J, (k_c - k) / tau]

    t, x = t0, np.array(x0, dtype=float)
    beyond = abs(x[2]) > params.alpha_limit
    while t < t1 - 1e-15:
        def crossing(tt, xx, *args):
            return abs(xx[2]) - params.alpha_limit
        crossing.terminal, crossing.direction = True, (-1 if beyond else 1)
        sol = solve_ivp(rhs, (t, t1), x, args=(beyond,), method="DOP853", rtol=1e-12,
                        atol=1e-14, events=crossing)
        t, x = sol.t[-1], sol.y[:, -1]
        if sol.status == 1:
            beyond = not beyond
    return x


@pytest.mark.parametrize("control_period, steps", [(0.02, 5), (0.24, 1)])
def test_switched_path_across_the_alpha_limit_against_located_switching(
        params: VehicleParams, control_period: float, steps: int) -> None:
    """Full rudder from trim crosses α_S at about 60 ms: the switched path (1 ms sub-steps,
    regimes blended in the crossing sub-step) follows a reference with the switching instant
    located exactly, within 1e-4 relative in α (1e-3 in y) as α diverges (to 38° at 240 ms);
    RK4 (1 ms, the switch seen only at its stage points) only within 1e-2."""
    plant = Plant(params, control_period)
    _, k_0 = dynamics.trim(params)
    command = k_0 + params.rudder_authority
    start = _trim_start(plant)
    switched, rk4, ref = start, start, start[:5, 0]
    for i in range(steps):
        t = i * control_period
        switched, peak = plant.step(switched, np.array([command]), np.array([t]))
        rk4, _ = plant.step(rk4, np.array([command]), np.array([t]), method="rk4")
        ref = _reference_with_switching(params, ref, command, t, t + control_period)
    assert peak[0] > params.alpha_limit and abs(ref[2]) > params.alpha_limit
    assert switched[ALPHA, 0] == pytest.approx(ref[2], rel=1e-4)
    assert switched[Y, 0] == pytest.approx(ref[0], rel=1e-3)
    assert rk4[ALPHA, 0] == pytest.approx(ref[2], rel=1e-2)
    assert abs(rk4[ALPHA, 0] - ref[2]) > 5 * abs(switched[ALPHA, 0] - ref[2])
