"""Tests of ``supercav_env.analysis`` against docs/model.md §5 and against the environment's own step.

Expected values are docs/model.md §5's (tolerance about 1 % unless a row says otherwise). The
discretisation test linearises ``dynamics.Plant.step`` by finite differences about trim and
compares it with the zero-order-hold discretisation of the analytic model, to 1e-6 relative.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from supercav_env import analysis, dynamics
from supercav_env.params import (
    BOOSTER_WEIGHT_RATE,
    CONTROL_PERIOD,
    DEG,
    PAPER_CONTROL_PERIOD,
    VehicleParams,
)

RTOL = 0.01  # docs/model.md §5: "tolerance about 1 % unless noted"


@pytest.fixture(scope="module")
def params() -> VehicleParams:
    return VehicleParams()


@pytest.fixture(scope="module")
def tfs(params: VehicleParams) -> dict[str, control.TransferFunction]:
    return analysis.transfer_functions(params)


@pytest.fixture(scope="module")
def pid(params: VehicleParams) -> analysis.LoopProperties:
    return analysis.pid_loop(params)


def upper(roots: np.ndarray) -> np.ndarray:
    """Roots with imaginary part ≥ 0 (one of each conjugate pair), sorted by real part."""
    r = np.asarray(roots)
    return np.sort_complex(r[r.imag >= 0])


# --- the model ----------------------------------------------------------------------------------
def test_linear_model_names_and_depth_sign(params: VehicleParams) -> None:
    sys = analysis.linear_model(params)
    assert sys.state_labels == ["altitude", "theta", "alpha", "omega"]
    assert sys.input_labels == ["rudder", "weight"]
    assert sys.output_labels == ["alpha", "omega", "theta", "altitude", "depth"]
    A, B = dynamics.state_matrices(params, servo=False)
    np.testing.assert_array_equal(sys.A, A)
    np.testing.assert_array_equal(sys.B, B)
    np.testing.assert_array_equal(sys.C[4], -sys.C[3])  # depth h = −y
    servo = analysis.linear_model(params, servo=True)
    assert servo.state_labels[-1] == "rudder" and servo.nstates == 5


def test_trim(params: VehicleParams) -> None:
    alpha_0, d_0 = dynamics.trim(params)
    assert alpha_0 / DEG == pytest.approx(0.5371, rel=RTOL)
    assert d_0 / DEG == pytest.approx(3.6328, rel=RTOL)
    assert abs(alpha_0) < params.alpha_limit


def test_characteristic_polynomial(params: VehicleParams) -> None:
    # docs/model.md §5 normalisation: X̄(s) of (21) with leading coefficient m v J_z = 5e5.
    np.testing.assert_allclose(analysis.characteristic_polynomial(params),
                               [5.0000e5, 6.1089e6, 8.4796e8], rtol=RTOL)


def test_transfer_functions_are_eqs_17_to_21(params: VehicleParams, tfs: dict) -> None:
    """The state-space route gives exactly the paper's polynomials (altitude convention)."""
    c = dynamics.coefficients(params)
    m, v, J = params.mass, params.speed, params.inertia
    mv = m * v
    Ma = c.M_alpha_s
    X = np.array([mv * J, c.A_alpha * J - mv * c.M_omega,
                  c.A_omega * Ma - c.A_alpha * c.M_omega - mv * Ma])  # (21)
    num_alpha_d = np.array([-c.A_d * J, c.A_d * c.M_omega - c.A_omega * c.M_d + mv * c.M_d])  # (17)
    num_alpha_G = np.array([J, -c.M_omega])  # (17)
    num_omega_d = np.array([mv * c.M_d, c.A_alpha * c.M_d - c.A_d * Ma])  # (18)
    num_omega_G = np.array([Ma])  # (18)
    N_yd = np.array([c.A_d * J, c.A_omega * c.M_d - c.A_d * c.M_omega,
                     c.A_alpha * c.M_d - c.A_d * Ma])  # docs/model.md §3.4
    expected = {
        "rudder->alpha": (num_alpha_d, X),
        "weight->alpha": (num_alpha_G, X),
        "rudder->omega": (num_omega_d, X),
        "weight->omega": (num_omega_G, X),
        "rudder->theta": (num_omega_d, np.append(X, 0.0)),  # (19)
        "weight->theta": (num_omega_G, np.append(X, 0.0)),
        "rudder->altitude": (v * N_yd, np.append(X, [0.0, 0.0])),  # (20), y = +v(θ − α)/s
        "weight->altitude": (v * np.array([-J, c.M_omega, Ma]), np.append(X, [0.0, 0.0])),
    }
    assert set(tfs) == set(expected)
    for key, (num, den) in expected.items():
        got_num, got_den = tfs[key].num[0][0], tfs[key].den[0][0]
        scale = den[0] / got_den[0]
        assert len(got_num) == len(num) and len(got_den) == len(den), key
        np.testing.assert_allclose(got_den * scale, den, rtol=1e-12, atol=1e-9 * abs(den[0]),
                                   err_msg=key)
        np.testing.assert_allclose(got_num * scale, num, rtol=1e-12, err_msg=key)


def test_short_period_poles(tfs: dict) -> None:
    (pole,) = upper(tfs["rudder->alpha"].poles())
    assert pole.real == pytest.approx(-6.109, rel=RTOL)
    assert pole.imag == pytest.approx(40.726, rel=RTOL)
    assert abs(pole) == pytest.approx(41.18, rel=RTOL)
    assert -pole.real / abs(pole) == pytest.approx(0.148, rel=RTOL)


def test_zeros_and_integrators(tfs: dict) -> None:
    (z_alpha,) = tfs["rudder->alpha"].zeros()
    assert z_alpha.real == pytest.approx(941.0, rel=RTOL) and z_alpha.imag == 0
    (z_omega,) = tfs["rudder->omega"].zeros()
    assert z_omega.real == pytest.approx(-5.233, rel=RTOL) and z_omega.imag == 0
    (z_y,) = upper(tfs["rudder->altitude"].zeros())
    assert z_y.real == pytest.approx(-9.419, rel=RTOL)
    assert z_y.imag == pytest.approx(70.247, rel=RTOL)
    assert np.sum(np.abs(tfs["rudder->altitude"].poles()) < 1e-9) == 2  # Fig. 6: two zero poles
    assert np.sum(np.abs(tfs["rudder->theta"].poles()) < 1e-9) == 1
    assert np.sum(np.abs(tfs["weight->altitude"].poles()) < 1e-9) == 2  # Section 2
    assert np.sum(np.abs(tfs["weight->theta"].poles()) < 1e-9) == 1


# --- rudder→α step, eq. (30) --------------------------------------------------------------------
def test_alpha_step(params: VehicleParams) -> None:
    info = analysis.alpha_step_info(params)
    assert info["StaticGain"] == pytest.approx(0.1439, rel=RTOL)
    assert info["Overshoot"] == pytest.approx(62.5, rel=RTOL)
    assert info["PeakTime"] == pytest.approx(0.078, rel=RTOL)
    assert info["SettlingTime"] == pytest.approx(0.63, rel=RTOL)


def test_relay_bound(params: VehicleParams) -> None:
    assert analysis.relay_bound(params) / DEG == pytest.approx(2.975, rel=RTOL)


def test_relay_bound_reaches_alpha_s_exactly(params: VehicleParams, tfs: dict) -> None:
    """At the bound, a 2Δk reversal from α_0 − k_kα Δk peaks at α_S (docs/model.md §3.8)."""
    dk = analysis.relay_bound(params)
    info = analysis.alpha_step_info(params)
    alpha_0, _ = dynamics.trim(params)
    peak = alpha_0 - info["StaticGain"] * dk + 2 * dk * info["Peak"]
    assert peak == pytest.approx(params.alpha_limit, rel=1e-9)


def test_d_min_delegates(params: VehicleParams) -> None:
    alpha = 2.0 * DEG
    assert analysis.d_min(params, alpha) == dynamics.d_min(params, alpha)
    c = dynamics.coefficients(params)
    assert analysis.d_min(params, alpha) == pytest.approx(-c.M_alpha_b / c.M_d * alpha)  # (16)


# --- loops --------------------------------------------------------------------------------------
def test_pitch_unity_loop(tfs: dict) -> None:
    loop = analysis.loop_properties(tfs["rudder->theta"])
    assert loop.gain_crossover == pytest.approx(0.776, rel=RTOL)
    assert loop.phase_margin == pytest.approx(98.0, rel=RTOL)
    assert math.isinf(loop.gain_margin)
    assert loop.crossover_slope == pytest.approx(-20.0, abs=2.0)
    assert loop.stable


def test_depth_unity_loop(tfs: dict) -> None:
    g = tfs["rudder->altitude"]
    loop = analysis.loop_properties(g)
    assert loop.gain_crossover == pytest.approx(12.8, rel=RTOL)
    assert loop.crossover_slope == pytest.approx(-37.0, abs=1.0)  # local slope at crossover
    assert analysis.magnitude_slope(g, loop.gain_crossover / 10) == pytest.approx(-40.0, abs=1.0)
    assert not loop.stable


def test_p_only_depth_control_unstable_for_every_gain(params: VehicleParams) -> None:
    mags = np.logspace(-6, 3, 91)  # 9 decades, both signs
    gains = np.concatenate((-mags, mags))
    worst = analysis.p_only_max_real_poles(params, gains)
    assert worst.shape == gains.shape
    assert np.all(worst > 0), gains[worst <= 0]


def test_no_pi_pair_stabilises(params: VehicleParams) -> None:
    mags = np.logspace(-6, 2, 17)  # 8 decades, both signs, in each gain
    both = np.concatenate((-mags, mags))
    worst = analysis.pi_max_real_poles(params, both, both)
    assert worst.shape == (both.size, both.size)
    bad = np.argwhere(worst <= 0)
    assert bad.size == 0, [(both[i], both[j]) for i, j in bad]


def test_pid_closed_loop(pid: analysis.LoopProperties) -> None:
    assert pid.stable
    got = upper(pid.poles)
    expected = np.sort_complex(np.array([-5.644 + 40.699j, -0.563 + 0.704j, -0.277 + 0j]))
    assert got.shape == expected.shape
    for g, e in zip(got, expected):
        assert abs(g - e) <= RTOL * abs(e), (g, e)
    assert pid.gain_crossover == pytest.approx(1.50, rel=RTOL)
    assert pid.phase_margin == pytest.approx(60.0, rel=RTOL)


def test_pid_gain_margins_bracket_the_design(params: VehicleParams,
                                             pid: analysis.LoopProperties) -> None:
    """The PID loop is conditionally stable: stable at K = 1, unstable just outside the lower
    and upper gain margins that ``control.stability_margins(returnall=True)`` reports."""
    assert 0 < pid.lower_gain_margin < 1 < pid.upper_gain_margin < math.inf
    assert pid.crossover_slope == pytest.approx(-20.0, abs=3.0)  # Section 3: "by −20 dB/dec"
    for factor, stable in ((1.0, True), (0.95 * pid.lower_gain_margin, False),
                           (1.05 * pid.lower_gain_margin, True),
                           (0.95 * pid.upper_gain_margin, True),
                           (1.05 * pid.upper_gain_margin, False)):
        poles = control.feedback(factor * pid.loop, 1).poles()
        assert bool(np.all(poles.real < 0)) is stable, factor


def test_pid_sign_convention(params: VehicleParams, pid: analysis.LoopProperties) -> None:
    """d = G_c (y_c − y) with positive gains is negative feedback in the altitude convention;
    the same gains with the opposite sign (a depth-convention slip) are unstable."""
    plant = analysis.transfer_functions(params)["rudder->altitude"]
    flipped = control.feedback(-analysis.pid_controller() * plant, 1)
    assert np.max(flipped.poles().real) > 0
    step = control.step_response(pid.closed_loop, timepts=np.linspace(0, 60, 6001))
    assert step.outputs[-1] == pytest.approx(1.0, abs=1e-3)  # y follows y_c


def test_ramp_offset(params: VehicleParams, tfs: dict) -> None:
    assert analysis.weight_rate(params) == pytest.approx(4.224, rel=RTOL)
    offset = analysis.ramp_offset(params, analysis.PID_KI)
    assert offset == pytest.approx(0.187, rel=RTOL)
    assert math.isinf(analysis.ramp_offset(params, 0.0))
    # The corrected (27) is the exact final value of the closed loop under G(s) = −k_G/s²:
    # y_ss = lim s·y(s) = −k_G · lim T_G(s)/s, T_G = P_yG / (1 + G_c P_yd) (docs/model.md §3.4).
    s = control.tf("s")
    loop = analysis.pid_controller() * tfs["rudder->altitude"]
    T_over_s = control.minreal(tfs["weight->altitude"] * control.feedback(1, loop) / s,
                               verbose=False)
    exact = -analysis.weight_rate(params) * float(np.real(control.dcgain(T_over_s)))
    assert offset == pytest.approx(exact, rel=1e-6)


def test_open_loop_rise(params: VehicleParams) -> None:
    assert analysis.open_loop_rise(params) == pytest.approx(0.45, rel=RTOL)
    assert analysis.open_loop_rise(params, BOOSTER_WEIGHT_RATE) == pytest.approx(
        12.0, rel=0.05)  # docs/model.md: "about 12 m"


# --- agreement with the environment's discrete-time step ----------------------------------------
def _fd_discrete_model(params: VehicleParams, dt: float, method: str
                       ) -> tuple[np.ndarray, np.ndarray]:
    """(A_d, B_d) of ``Plant.step`` about trim by central differences.

    States [y, θ, α, ω, k]; inputs [rudder command k_c, weight G]. The step is affine in the
    state, the command and the weight, so the differences are exact up to round-off; the
    weight ramp is an affine offset common to both sides and cancels. A perturbation of G at
    the start of the step is held over it (the ramp runs on from the perturbed value), which is
    the zero-order hold of the weight input.
    """
    plant = dynamics.Plant(params, dt)
    alpha_0, d_0 = dynamics.trim(params)
    x0 = plant.initial_state(altitude=0.0, theta=alpha_0, alpha=alpha_0, omega=0.0,
                             rudder=d_0)[:, 0]
    rows = (dynamics.Y, dynamics.THETA, dynamics.ALPHA, dynamics.OMEGA, dynamics.RUDDER,
            dynamics.WEIGHT)
    h_state = (1.0, 1e-4, 1e-4, 1e-3, 1e-4, 1.0)  # m, rad, rad, rad/s, rad, N
    h_cmd = 1e-4  # rad
    n = len(rows) + 1
    X = np.tile(x0[:, None], (1, 2 * n))
    cmd = np.full(2 * n, d_0)
    for j, (row, h) in enumerate(zip(rows, h_state)):
        X[row, 2 * j] += h
        X[row, 2 * j + 1] -= h
    cmd[2 * (n - 1)] += h_cmd
    cmd[2 * (n - 1) + 1] -= h_cmd
    new, peak = plant.step(X, cmd, np.zeros(2 * n), method=method)
    assert np.all(peak < params.alpha_limit)  # the linear regime throughout
    diff = (new[:5, 0::2] - new[:5, 1::2]) / (2 * np.array(h_state + (h_cmd,)))
    A_d = diff[:, :5]
    B_d = np.column_stack((diff[:, 6], diff[:, 5]))  # [rudder command, weight]
    return A_d, B_d


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("dt", [CONTROL_PERIOD, PAPER_CONTROL_PERIOD])
@pytest.mark.parametrize("method", ["auto", "rk4"])
def test_plant_step_matches_zoh_of_linear_model(params: VehicleParams, dt: float,
                                                method: str) -> None:
    A_d, B_d = _fd_discrete_model(params, dt, method)
    zoh = control.c2d(analysis.linear_model(params, servo=True), dt, "zoh")
    assert _rel(A_d, zoh.A) < 1e-6
    for col in range(2):  # each input column on its own scale
        assert _rel(B_d[:, col], zoh.B[:, col]) < 1e-6


def test_transfer_functions_match_plant_step(params: VehicleParams, tfs: dict) -> None:
    """Each analytic transfer function (with the servo lag on the rudder channels), discretised
    with a zero-order hold, has the frequency response of the environment's linearised step."""
    dt = CONTROL_PERIOD
    A_d, B_d = _fd_discrete_model(params, dt, "auto")
    C = analysis.linear_model(params, servo=True).C
    env = control.ss(A_d, B_d, C, np.zeros((C.shape[0], 2)), dt)
    servo = control.tf([1.0], [params.servo_time_constant, 1.0])  # docs/model.md §6
    omegas = np.array([0.05, 0.5, 2.0, 10.0, 40.0, 100.0])  # rad/s, below π/dt = 157
    z = np.exp(1j * omegas * dt)
    for key, g in tfs.items():
        u, y = key.split("->")
        g_in = servo * g if u == "rudder" else g
        g_d = control.c2d(control.ss(g_in), dt, "zoh")
        sub = env[analysis.OUTPUTS.index(y), analysis.INPUTS.index(u)]
        got = np.array([complex(sub(zi)) for zi in z])
        want = np.array([complex(g_d(zi)) for zi in z])
        np.testing.assert_allclose(got, want, rtol=1e-6, err_msg=key)


# --- summary and command line -------------------------------------------------------------------
def test_summary_rows_all_hold(params: VehicleParams) -> None:
    rows = analysis.summary(params)
    assert len(rows) == 15
    for row in rows:
        quantity, claim, value, holds = row
        assert isinstance(holds, bool)
        assert holds, row
    table = analysis.summary_markdown(rows)
    assert table.count("\n| ") == len(rows) + 1  # header + rows
    assert "**no**" not in table


def test_command_line_writes_figures_and_summary(tmp_path: object) -> None:
    import matplotlib.image

    analysis.main(["--out", str(tmp_path)])
    for name in ("fig3_alpha_step", "fig4_pitch_bode", "fig5_pitch_root_locus",
                 "fig6_depth_bode", "fig7_depth_root_locus", "fig8_pid_root_locus",
                 "fig9_pid_bode"):
        image = matplotlib.image.imread(tmp_path / f"{name}.png")
        assert image.shape[1] >= 600, name  # readable at ~600 px wide
    assert "| Δk bound (30) |" in (tmp_path / "summary.md").read_text(encoding="utf-8")
