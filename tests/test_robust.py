"""Tests of the robust baselines (`baselines.robust`, `baselines.hinf`, `baselines.robust_mpc`):
each design reproduces from its command's recorded training figures, the linear closed loop is
stable on the nominal vehicle and at the corners of the randomisation box (with and without the
one-step observation delay), and bad input gets a clear error.

The reproduction tests re-run the recorded gains on the recorded randomised training seeds and
compare the objective to what the tuner wrote (bit-for-bit reproducible: the episodes are
seeded). The full searches are behind ``-m slow``.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from baselines import DesignPeriodError, HinfController, RobustLQI, RobustMPC, RobustPID
from baselines.controllers import NominalModel
from baselines.robust import (
    ALPHA_LIMIT_PENALTY,
    ROBUST_ENV_KWARGS,
    ROBUST_TRAIN_SEEDS,
    corner_margin,
    corner_params,
    lqi_linear,
    pid_linear,
)
from supercav_env import ENV_ID


@pytest.fixture(scope="module")
def env() -> gym.Env:
    return gym.make(ENV_ID)


@pytest.fixture(scope="module")
def renv() -> gym.Env:
    return gym.make(ENV_ID, **ROBUST_ENV_KWARGS)


def _entry(name: str) -> dict:
    from baselines.robust import _load
    return _load()[name]


# --- the design reproduces ------------------------------------------------------------------
@pytest.mark.parametrize("name,cls", [("pid_robust", RobustPID), ("lqi_robust", RobustLQI)])
def test_training_objective_reproduces(name: str, cls: type, renv: gym.Env) -> None:
    """The recorded gains give the recorded training objective on the recorded seeds."""
    from baselines.tune import evaluate, robust_objective
    from baselines.tune_optimal import _builder

    entry = _entry(name)
    model = NominalModel.from_env(renv)
    base = cls.__mro__[1]  # PID or LQI: the structure the tuner builds
    build = (lambda g: base(model, **g)) if base.__name__ == "PID" else _builder(
        base, model, len(ROBUST_TRAIN_SEEDS))
    got = evaluate(build, renv, [entry["gains"]], ROBUST_TRAIN_SEEDS, robust_objective)[0]
    assert got["objective"] == pytest.approx(entry["provenance"]["train"]["objective"], rel=1e-9)
    assert got["alpha_limit_count"] == 0


def test_hinf_training_objective_reproduces(renv: gym.Env) -> None:
    from baselines.hinf import HinfController as H
    from baselines.rollout import simulate

    entry = _entry("hinf")
    ctrl = H(NominalModel.from_env(renv), **entry["gains"])
    rollout = simulate(ctrl, renv, ROBUST_TRAIN_SEEDS)
    m = rollout.metrics()
    objective = float(np.mean(m["rms_depth_error"])) + ALPHA_LIMIT_PENALTY * float(
        np.mean(m["alpha_limit"]))
    assert objective == pytest.approx(entry["provenance"]["train"]["objective"], rel=1e-9)


def test_robust_objective_charges_alpha_limit_endings() -> None:
    from baselines.tune import robust_objective

    rms = np.full(128, 0.05)
    assert robust_objective(rms, 0, 0.8) == pytest.approx(0.05)
    # one ending in 128 costs more than the whole mean RMS of a useful design
    assert robust_objective(rms, 1, 1.2) - robust_objective(rms, 0, 0.8) > 0.07


@pytest.mark.slow
def test_search_on_a_reduced_grid_picks_the_recorded_pid() -> None:
    """The search of `python -m baselines.tune --robust` on a 2-point grid, the recorded gains
    and the frontier's best point with one training ending (lower RMS), keeps the recorded
    gains: the penalty outweighs the RMS it gains."""
    from baselines.tune import tune_robust

    entry = _entry("pid_robust")
    g = entry["gains"]
    other = next(f["at"] for f in entry["provenance"]["frontier"] if f["alpha_limit_count"] == 1)
    axes = {k: np.array(sorted({g[k], other[k]})) for k in g}
    out = tune_robust(verbose=False, axes=axes, n_fine=1)
    assert out["pid_robust"]["gains"] == pytest.approx(g)


@pytest.mark.slow
def test_full_pid_search_reproduces() -> None:
    from baselines.tune import tune_robust

    out = tune_robust(verbose=False)["pid_robust"]
    assert out["gains"] == pytest.approx(_entry("pid_robust")["gains"])


@pytest.mark.slow
def test_full_lqi_search_reproduces() -> None:
    from baselines.tune_optimal import tune_robust

    out = tune_robust(verbose=False)["lqi_robust"]
    assert out["gains"] == pytest.approx(_entry("lqi_robust")["gains"])


# --- linear stability at the corners of the box ---------------------------------------------
def test_corners_cover_the_box(params) -> None:
    corners = corner_params(params)
    assert len(corners) == 2 ** 11  # every corner has a feasible trim
    j = np.array([c.inertia for c in corners])
    assert j.min() == pytest.approx(0.85 * params.inertia) and j.max() == pytest.approx(
        1.15 * params.inertia)


@pytest.mark.parametrize("cls,linear", [(RobustPID, pid_linear), (RobustLQI, lqi_linear)])
def test_tuned_laws_stable_at_every_corner(cls: type, linear, env: gym.Env) -> None:
    ctrl = cls.from_env(env)
    K, meas = linear(ctrl)
    radii = corner_margin(K, meas, ctrl.model.params)
    assert max(radii.values()) < 1.0, radii


def test_hinf_stable_at_every_corner(env: gym.Env) -> None:
    from baselines.hinf import corner_radius

    ctrl = HinfController.from_env(env)
    assert corner_radius(ctrl) < 1.0
    assert ctrl.antiwindup_radius < 1.0  # the observer-form anti-windup loop is stable


def test_nominal_lqi_unstable_at_a_delayed_corner(env: gym.Env) -> None:
    """What the robust designs fix: the nominal LQI's loop diverges at a corner of the box with
    the one-step delay (radius 1.061 per step)."""
    from baselines import LQI

    ctrl = LQI.from_env(env)
    K, meas = lqi_linear(ctrl)
    radii = corner_margin(K, meas, ctrl.model.params, delays=(1,))
    assert radii["nominal_d1"] < 1.0 < radii["corners_d1"]


def test_pid_linear_matches_the_controller(env: gym.Env) -> None:
    """The linear form of the PID gives the controller's action (inside the saturation)."""
    ctrl = RobustPID.from_env(env)
    (A, B, C, D), _ = pid_linear(ctrl)
    obs, _ = env.reset(seed=5)
    phys = ctrl.model.decode(obs[None, :].astype(float))
    a, state = ctrl.predict(obs, state=np.array([0.01]))
    m = np.array([phys["depth_error"][0], phys["depth_rate"][0]])
    assert float(a[0]) == pytest.approx((C @ [0.01] + D @ m).item(), abs=1e-6)


def test_hinf_weight_covers_the_uncertainty_below_the_short_period(params) -> None:
    """|W3(jω)| ≥ l_I(ω) up to 27 rad/s; about the short period (41 rad/s) l_I exceeds it
    (2.1 at 35 rad/s, 5.4 near 65 rad/s), where |T| has rolled off and the corners are checked
    directly (`test_hinf_stable_at_every_corner`)."""
    from baselines.hinf import HINF_DEFAULTS, uncertainty_profile, weights

    omega = np.logspace(-1, np.log10(27.0), 60)
    l_i = uncertainty_profile(params, omega)
    _, _, w3 = weights(HINF_DEFAULTS)
    mag = np.abs(w3(1j * omega))
    assert np.all(mag >= l_i)
    assert 0.6 < l_i[0] < 0.7  # the low-frequency gain spread of the box


def test_alpha_gain_ratio(params) -> None:
    from baselines.robust_mpc import alpha_gain_ratio

    assert alpha_gain_ratio(params) == pytest.approx(1.409, abs=0.002)


# --- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize("cls", [RobustPID, RobustLQI, RobustMPC, HinfController])
def test_other_control_period_raises(cls: type) -> None:
    env = gym.make(ENV_ID, control_period=0.24)
    with pytest.raises(ValueError, match=r"control_period must be 0.02 s.*got 0.24"):
        cls.from_env(env)
    with pytest.raises(FileNotFoundError):  # the benchmark's "no design for this env" rule
        cls.from_env(env)
    assert issubclass(DesignPeriodError, ValueError)


@pytest.mark.parametrize("cls", [RobustPID, RobustLQI, RobustMPC, HinfController])
def test_non_finite_observation_raises(cls: type, env: gym.Env) -> None:
    ctrl = cls.from_env(env)
    obs, _ = env.reset(seed=0)
    bad = obs.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match=r"observation must be finite.*alpha"):
        ctrl.predict(bad)


def test_hinf_bad_state_and_design_raise(env: gym.Env) -> None:
    ctrl = HinfController.from_env(env)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=r"state must be the \(1, 6\) controller state"):
        ctrl.predict(obs, state=np.zeros(3))
    with pytest.raises(ValueError, match="unknown design parameter"):
        HinfController(ctrl.model, bandwith=3.0)
    with pytest.raises(ValueError, match=r"bandwidth must be a finite number > 0, got -1"):
        HinfController(ctrl.model, bandwidth=-1.0)


def test_mpc_filter_noise_raises(env: gym.Env) -> None:
    with pytest.raises(ValueError, match=r"disturbance_noise must be a finite number > 0"):
        RobustMPC.from_env(env, disturbance_noise=math.inf)


# --- behaviour ----------------------------------------------------------------------------------
def test_hinf_state_per_env_and_reset(env: gym.Env) -> None:
    """Two rows carry their own controller state; episode_start zeroes a row's."""
    ctrl = HinfController.from_env(env)
    o0, _ = env.reset(seed=1)
    o1, _ = env.reset(seed=2)
    obs = np.stack([o0, o1])
    _, s = ctrl.predict(obs, state=None, episode_start=np.array([True, True]))
    _, s = ctrl.predict(obs, state=s)
    assert s.shape == (2, ctrl.order) and not np.allclose(s[0], s[1])
    _, s2 = ctrl.predict(obs, state=s, episode_start=np.array([True, False]))
    _, fresh = ctrl.predict(obs[:1], state=None, episode_start=True)
    assert np.allclose(s2[0], fresh[0])


def test_mpc_filter_finds_no_delay_on_the_nominal_task(env: gym.Env) -> None:
    """The multiple-model filter picks the delay-0 model where there is no delay, and the
    episode holds depth."""
    from baselines.rollout import run_episodes

    ctrl = RobustMPC.from_env(env)
    r = run_episodes(ctrl, [7])
    assert int(ctrl.delay_estimate[0]) == 0
    assert r.metrics()["final_abs_depth_error"][0] < 0.01


def test_mpc_tightened_bound(env: gym.Env) -> None:
    """The soft α bounds of the QP are the nominal MPC's (at the same margin) divided by κ."""
    from baselines import LinearMPC
    from baselines.lqi import N_Z

    robust = RobustMPC.from_env(env)
    nominal = LinearMPC.from_env(env, alpha_margin=robust.alpha_margin)
    n_x = N_Z * (robust.horizon + 1)
    n_a = robust.horizon * robust.intersample
    assert robust._alpha_hi * robust.kappa == pytest.approx(nominal._u[n_x:n_x + n_a])
    assert robust._alpha_lo * robust.kappa == pytest.approx(nominal._l[n_x:n_x + n_a])
    assert robust.relax_steps == 0


def _beyond_bound_state(ctrl: RobustMPC) -> np.ndarray:
    """A deviation state z (6,) with α at 0.95 α_S and rising, beyond the tightened bound."""
    from baselines.lqi import Z_ALPHA

    z = np.zeros(6)
    z[Z_ALPHA] = 0.95 * ctrl.model.params.alpha_limit - ctrl.model.alpha_0
    z[3] = 0.5  # δω_z, rad/s: α still rising
    return z


def test_mpc_soft_qp_feasible_beyond_the_tightened_bound(env: gym.Env) -> None:
    """From a state beyond the tightened bound, where the hard QP (the nominal MPC with the same
    bounds) is infeasible, the soft QP returns a move within the iteration cap, with a positive
    slack and no fallback; the capped iterate's move is within 0.01 of the converged one."""
    from baselines import LinearMPC
    from baselines.lqi import N_Z

    ctrl = RobustMPC.from_env(env)
    z = _beyond_bound_state(ctrl)
    ctrl._resize(1)
    a, ok = ctrl.solve(0, z, True)
    assert ok and ctrl.fallback_count == 0
    assert ctrl.last_solve["iterations"] <= ctrl.settings["max_iter"] == 300
    assert ctrl.last_solve["slack_max"] > 0.01
    assert -1.0 <= a < 0.0  # the rudder moves to bring α down

    exact = RobustMPC.from_env(env, osqp_settings={"eps_abs": 1e-7, "eps_rel": 1e-7,
                                                   "max_iter": 100_000})
    exact._resize(1)
    a_exact, ok = exact.solve(0, z, True)
    assert ok and exact.last_solve["status"] == "solved"
    assert a == pytest.approx(a_exact, abs=0.01)

    hard = LinearMPC.from_env(env, alpha_margin=ctrl.alpha_margin, relax_steps=0)
    n_x, n_a = N_Z * (hard.horizon + 1), hard.horizon * hard.intersample
    hard._l[n_x:n_x + n_a], hard._u[n_x:n_x + n_a] = ctrl._alpha_lo, ctrl._alpha_hi
    hard._resize(1)
    hard.solve(0, z, True)
    assert hard.fallback_count == 1 and "infeasible" in next(iter(hard.fallback_status))


def test_mpc_soft_qp_exact_where_the_hard_one_is_feasible(env: gym.Env) -> None:
    """Exact penalty: from an episode's first state (far from trim, α constraints active) the
    soft QP's move equals the hard QP's and its slacks are zero."""
    from baselines import LinearMPC
    from baselines.lqi import N_Z, deviation_state

    tight = {"eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 100_000}
    soft = RobustMPC.from_env(env, osqp_settings=tight)
    hard = LinearMPC.from_env(env, alpha_margin=soft.alpha_margin, relax_steps=0,
                              osqp_settings=tight, depth_scale=soft.depth_scale,
                              alpha_scale=soft.alpha_scale, integral_scale=soft.integral_scale,
                              horizon=soft.horizon, intersample=soft.intersample)
    n_x, n_a = N_Z * (hard.horizon + 1), hard.horizon * hard.intersample
    hard._l[n_x:n_x + n_a], hard._u[n_x:n_x + n_a] = soft._alpha_lo, soft._alpha_hi
    soft._resize(1)
    hard._resize(1)
    active = 0
    for seed in range(2000, 2005):  # the nominal check seeds
        obs, _ = env.reset(seed=seed)
        z = deviation_state(soft.model, soft.model.decode(obs[None, :]), np.zeros(1))[0]
        a_soft, ok_soft = soft.solve(0, z, True)
        a_hard, ok_hard = hard.solve(0, z, True)
        assert ok_soft and ok_hard
        assert a_soft == pytest.approx(a_hard, abs=1e-4)
        assert soft.last_solve["slack_max"] < 1e-5
        lq = float(np.clip(-(hard.lq.K[0] @ z), -1.0, 1.0))
        active += abs(a_hard - lq) > 1e-3  # a binding constraint moves it off the LQ law
    assert active >= 1


def test_mpc_cost_per_step_bounded_by_the_cap(renv: gym.Env) -> None:
    """A randomised episode that rides the bound: every QP returns within the cap and moves
    (no fallback), some stopped at it."""
    from baselines.rollout import run_episodes

    ctrl = RobustMPC.from_env(renv)
    run_episodes(ctrl, [3510])  # a check seed whose QPs stop at the cap in 3 of 200 steps
    assert ctrl.fallback_count == 0
    assert 0 < ctrl.capped_count < ctrl.solve_count


def test_load_policy_names(env: gym.Env) -> None:
    from train.policies import load_policy

    for spec, cls in (("pid_robust", RobustPID), ("lqi_robust", RobustLQI),
                      ("mpc_robust", RobustMPC), ("hinf", HinfController)):
        assert isinstance(load_policy(spec, env), cls)


def test_mpc_unconstrained_law_stable_at_every_corner(env: gym.Env) -> None:
    """The robust MPC's unconstrained law (the LQ law of its cost on the estimate of the filter
    matching the delay) keeps the linear loop stable on the nominal vehicle and at every corner
    of the box, with and without the one-step delay: worst radius 0.99745 without delay and
    0.99809 with it (the integral mode, 0.99744 on the nominal vehicle)."""
    from baselines.robust_mpc import unconstrained_radii

    ctrl = RobustMPC.from_env(env)
    r = unconstrained_radii(ctrl.model, ctrl.kf, ctrl.lq)
    assert max(r.values()) < 1.0
    assert r["corners_d0"] == pytest.approx(0.99745, abs=1e-4)
    assert r["corners_d1"] == pytest.approx(0.99809, abs=1e-4)
    assert r["nominal_d0"] == pytest.approx(0.99744, abs=1e-4)


def test_mpc_nominal_weights_unstable_at_a_corner(env: gym.Env) -> None:
    """What the search fixes: the nominal MPC's weights (depth_scale 0.04 m, alpha_scale
    0.32 rad) with the filter of state_noise 0.3, disturbance_noise 0.02 keep the nominal loop
    stable (radius 0.99936) but not every corner (1.20 without delay, 1.27 with)."""
    from baselines.robust_mpc import unconstrained_radii

    ctrl = RobustMPC.from_env(env, depth_scale=0.04, alpha_scale=0.32, state_noise=0.3,
                              disturbance_noise=0.02)
    r = unconstrained_radii(ctrl.model, ctrl.kf, ctrl.lq)
    assert r["nominal_d0"] == pytest.approx(0.99936, abs=1e-4)
    assert r["corners_d0"] == pytest.approx(1.20, abs=0.01)
    assert r["corners_d1"] == pytest.approx(1.27, abs=0.01)
