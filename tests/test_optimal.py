"""Closed-loop and unit tests of the optimal controllers: `LQI` (discrete LQR with
integral action) and `LinearMPC` (OSQP, |α| ≤ 0.89 α_S), on ``gym.make("SupercavDepth-v0")``.

The 100-episode figures use seeds 0..99 (disjoint from the tuners' training and test seeds) and
are printed next to PID and SignSwitchingPID; run with ``-s`` to see them. Tolerances: see
`HOLD`.
"""

from __future__ import annotations

import json
import math

import control
import gymnasium as gym
import numpy as np
import pytest

from baselines import LQI, PID, LinearMPC, SignSwitchingPID
from baselines.lqi import lq_weights
from baselines.rollout import run_episodes
from supercav_env import ENV_ID, analysis

N_EPISODES = 100

# "Holding depth" on 100 episodes of the default task (start ±0.3 m, ±0.1° about trim, 4 s): every
# episode runs its full 4 s, and the per-episode RMS depth error, the final |h − h_c| and the worst
# |α|/α_S stay below these limits. Measured on seeds 0..99 with the default weights
# (optimal_weights.json): LQI RMS mean 0.0276 m, max 0.0591 m, final ≤ 0.0082 m, worst α 0.862;
# LinearMPC RMS mean 0.0222 m, max 0.0531 m, final ≤ 0.0012 m, worst α 0.892 (PID: RMS mean
# 0.0303 m, max 0.0641 m). Limits: about 9-10 % above the measured mean RMS (the mean of 100
# episodes is a stable statistic: its standard error is 0.0017 m, 6 % of it; the LQI's limit
# stays below the PID's mean, so a regression to the PID's level fails), 1.3-1.7x the measured
# single-episode worst cases (max RMS, final error), and for α: the tuners' margin 0.9 for the
# LQI (a property of its gain) and for the MPC its constraint 0.89 α_S plus the 1 ms samples
# between its constrained 5 ms points (measured 0.8921).
HOLD = {
    "LQI": {"rms_mean": 0.0300, "rms_max": 0.075, "final": 0.011, "alpha": 0.90},
    "LinearMPC": {"rms_mean": 0.0245, "rms_max": 0.070, "final": 0.002, "alpha": 0.90},
}


def make_env(**kwargs):
    return gym.make(ENV_ID, **kwargs)


@pytest.fixture(scope="module")
def env():
    return make_env()


def rudder_activity(rollout) -> np.ndarray:
    """(N,) total variation of the action per second, Σ|a_{j+1} − a_j| / T (1/s)."""
    a = rollout.action
    da = np.abs(np.diff(a, axis=0))
    return np.nansum(da, axis=0) / (rollout.length * rollout.control_period)


@pytest.fixture(scope="module")
def rollouts(env):
    out = {}
    for cls in (LQI, LinearMPC, PID, SignSwitchingPID):
        ctrl = cls.from_env(env)
        out[cls.__name__] = (run_episodes(ctrl, N_EPISODES, make_env), ctrl)
    lines = [f"{'controller':18s} {'RMS mean':>9s} {'RMS max':>8s} {'final max':>9s} "
             f"{'worst a/aS':>10s} {'a-limit':>7s} {'TV(a)/s':>8s} {'switch/s':>8s}"]
    for name, (r, _) in out.items():
        s = r.summary()
        lines.append(f"{name:18s} {s['rms_depth_error_mean']:9.4f} {s['rms_depth_error_max']:8.4f} "
                     f"{s['final_abs_depth_error_max']:9.4f} {s['worst_alpha_ratio']:10.4f} "
                     f"{s['alpha_limit_count']:7d} {np.mean(rudder_activity(r)):8.3f} "
                     f"{s['switches_per_second_mean']:8.3f}")
    print("\n100 episodes, seeds 0..99:\n" + "\n".join(lines))
    return out


# --- the closed loop on 100 seeded episodes ------------------------------------------------------
@pytest.mark.parametrize("name", ["LQI", "LinearMPC"])
def test_holds_depth_in_100_episodes(rollouts, name):
    rollout, ctrl = rollouts[name]
    s, m = rollout.summary(), rollout.metrics()
    print(f"\n{name}: {json.dumps(s)}")
    assert s["alpha_limit_count"] == 0, f"{name}: {s['alpha_limit_count']} alpha-limit endings"
    assert set(rollout.termination) == {None}, f"{name}: terminations {rollout.termination}"
    assert np.all(rollout.length == rollout.action.shape[0])
    limits = HOLD[name]
    assert s["rms_depth_error_mean"] < limits["rms_mean"], s
    assert s["rms_depth_error_max"] < limits["rms_max"], s
    assert s["final_abs_depth_error_max"] < limits["final"], s
    assert np.max(m["worst_alpha_ratio"]) < limits["alpha"], s
    if name == "LinearMPC":
        assert ctrl.fallback_count == 0, (ctrl.fallback_status, ctrl.fallback_kind)
        assert ctrl.solve_count == N_EPISODES * rollout.action.shape[0]


def test_optimal_beat_pid(rollouts):
    """Both improve on the tuned PID's mean RMS depth error on the same seeds, the MPC (which may
    push α to its constraint) on the LQI's."""
    rms = {k: v[0].summary()["rms_depth_error_mean"] for k, v in rollouts.items()}
    assert rms["LinearMPC"] < rms["LQI"] < rms["PID"] < rms["SignSwitchingPID"], rms


# --- LQI ----------------------------------------------------------------------------------------
def test_lqi_gain_matches_dlqr(env):
    """K is python-control's dlqr of the ZOH model with the integrator, rebuilt here by hand."""
    lqi = LQI.from_env(env)
    p, dt = env.unwrapped.params, env.unwrapped.control_period
    sys = analysis.linear_model(p, servo=True)
    d = control.c2d(sys[:, "rudder"], dt, "zoh")  # input: the rudder command, rad
    phi, gamma = d.A, d.B * p.rudder_authority  # per unit action
    A = np.zeros((6, 6))
    A[:5, :5], A[5, :5], A[5, 5] = phi, -dt * phi[0], 1.0  # I += Δt (h − h_c), h − h_c = −δy
    B = np.concatenate([gamma[:, 0], [-dt * gamma[0, 0]]])[:, None]
    Q, R = lq_weights(lqi.depth_scale, lqi.alpha_scale, lqi.integral_scale)
    K, S, E = control.dlqr(A, B, Q, R)
    np.testing.assert_allclose(lqi.K, K, rtol=1e-9, atol=1e-12)
    # S spans five decades (|S| from 1.35 to 2.3e5); built by the two routes, its smallest
    # entries have differed by 1.0e-9 relative on one machine of this kind and not on another
    np.testing.assert_allclose(lqi.S, S, rtol=1e-8)
    assert np.max(np.abs(E)) < 1.0
    # signs: too deep (δy < 0) → nose-up (positive action), like the PID
    assert lqi.K[0, 0] > 0


def test_lqi_weight_ramp_offset_matches_a_long_episode(env):
    """The integral action leaves a constant depth offset under the weight ramp, the one
    `weight_ramp_offset` computes from the linear closed loop (docs/model.md §3.5). 40 s: 6.4 times the
    slowest closed-loop time constant (6.25 s, the integral mode)."""
    lqi = LQI.from_env(env)
    tau = -env.unwrapped.control_period / np.log(np.max(np.abs(lqi.closed_loop_poles)))
    long_env = make_env(episode_time=40.0)
    assert 40.0 > 6 * tau
    obs, _ = long_env.reset(options={"state": {}})
    state, start, done = None, True, False
    while not done:
        action, state = lqi.predict(obs, state=state, episode_start=start)
        obs, _, terminated, truncated, info = long_env.step(action)
        start, done = False, terminated or truncated
    assert not terminated
    assert lqi.weight_ramp_offset < 0  # the weight falls: the vehicle rides high (h < h_c)
    assert info["depth_error"] == pytest.approx(lqi.weight_ramp_offset, rel=0.02)


def test_lqi_anti_windup(env):
    """Saturated and still driven outward, the LQI's own integrator holds its value."""
    lqi = LQI.from_env(env)
    obs, _ = env.reset(options={"state": {"depth": 4.0}})  # 2 m too deep: saturates nose-up
    action, state = lqi.predict(obs, episode_start=True)
    assert action[0] == 1.0
    for _ in range(5):
        action, new_state = lqi.predict(obs, state=state)
        assert action[0] == 1.0 and new_state[0] == state[0] == 0.0
    obs, _ = env.reset(options={"state": {"depth": 2.001}})  # unsaturated: integrates
    _, s = lqi.predict(obs, state=np.zeros(1))
    assert s[0] == pytest.approx(0.001 * 0.02, rel=1e-3)


# --- the predict contract -------------------------------------------------------------------------
@pytest.mark.parametrize("cls", [LQI, LinearMPC], ids=lambda c: c.__name__)
def test_predict_shapes_and_batching(env, cls):
    ctrl = cls.from_env(env)
    obs = np.stack([env.reset(seed=s)[0] for s in range(5)])
    a, s = ctrl.predict(obs, episode_start=np.ones(5, dtype=bool))
    assert a.shape == (5, 1) and a.dtype == np.float32 and s.shape == (5,)
    assert np.all(np.abs(a) <= 1.0)
    a1, s1 = ctrl.predict(obs[0], episode_start=True)
    assert a1.shape == (1,) and a1.dtype == np.float32 and s1.shape == (1,)
    assert a1[0] == pytest.approx(a[0, 0], abs=1e-6)
    # a batch row does not depend on the other rows
    a3, _ = ctrl.predict(obs[2:], episode_start=np.ones(3, dtype=bool))
    np.testing.assert_allclose(a3, a[2:], atol=1e-6)


@pytest.mark.parametrize("cls", [LQI, LinearMPC], ids=lambda c: c.__name__)
def test_episode_start_resets_integrator_and_warm_start(env, cls):
    """Rows with episode_start reset their integrator to 0 and (MPC) start cold: the action equals
    that of a fresh controller; the other rows continue."""
    ctrl = cls.from_env(env)
    # small offsets: unsaturated, so the anti-windup does not hold the integrators
    obs = np.stack([env.reset(options={"state": {"depth": d}})[0] for d in (2.01, 1.99, 2.02)])
    _, state = ctrl.predict(obs, episode_start=np.ones(3, dtype=bool))
    for _ in range(10):
        a, state = ctrl.predict(obs, state=state)
    assert np.all(state != 0.0)
    a, s2 = ctrl.predict(obs, state=state, episode_start=[False, True, False])
    assert s2[1] == 0.0 and s2[0] != 0.0 and s2[2] != 0.0
    fresh, _ = cls.from_env(env).predict(obs, episode_start=np.ones(3, dtype=bool))
    assert a[1, 0] == pytest.approx(fresh[1, 0], abs=1e-6)
    assert a[0, 0] != pytest.approx(fresh[0, 0], abs=1e-4)  # row 0 kept its integrator


# --- MPC ----------------------------------------------------------------------------------------
def test_mpc_without_active_constraints_is_the_lq_law(env):
    """Small excursions (no constraint active along the plan): the MPC's moves equal the
    unconstrained LQ law of the same weights, −K z, at every step of whole episodes."""
    mpc = LinearMPC.from_env(env)
    for start in ({"depth": 2.02}, {"depth": 1.98, "omega": 0.005}, {"alpha": 0.0105}):
        a_mpc = run_episodes(mpc, [0], make_env, options={"state": start}).action
        a_lq = run_episodes(mpc.lq, [0], make_env, options={"state": start}).action
        assert np.max(np.abs(a_lq)) < 1.0  # the input constraint is not active either
        np.testing.assert_allclose(a_mpc, a_lq, atol=1e-4)
    assert mpc.fallback_count == 0


def test_mpc_constraint_holds_where_the_lq_law_breaks_it(env):
    """From 0.3 m too deep the unconstrained LQ law of the MPC's weights drives α past 0.9 α_S; the
    MPC keeps it there (up to the 1 ms samples between its constrained points)."""
    mpc = LinearMPC.from_env(env)
    options = {"state": {"depth": 2.3}}
    lq = run_episodes(mpc.lq, [0], make_env, options=options).metrics()["worst_alpha_ratio"][0]
    mp = run_episodes(mpc, [0], make_env, options=options).metrics()["worst_alpha_ratio"][0]
    assert lq > 0.95 and mp < 0.905, (lq, mp)


def test_infeasible_qp_falls_back_and_is_counted(env):
    """α already at 0.95 α_S and rising: no action keeps α ≤ 0.89 α_S 5 ms later (the servo and
    the pitch dynamics cannot act that fast), so the QP is infeasible. The default fallback
    re-solves with the first two steps' α constraints released; without it (relax_steps=0) and
    with no plan yet, the saturated LQ law; after a solved step, the shifted previous plan."""
    a_s = env.unwrapped.params.alpha_limit
    bad = {"alpha": 0.95 * a_s, "theta": 0.95 * a_s, "omega": 0.5}
    obs, _ = env.reset(options={"state": bad})
    mpc = LinearMPC.from_env(env)
    action, _ = mpc.predict(obs, episode_start=True)
    assert mpc.fallback_count == 1 and mpc.fallback_kind == {"relaxed": 1}
    assert list(mpc.fallback_status) == ["primal infeasible"]
    assert action[0] < -0.5  # nose-down, hard
    hard = LinearMPC.from_env(env, relax_steps=0)
    action, _ = hard.predict(obs, episode_start=True)
    assert hard.fallback_count == 1 and hard.fallback_kind == {"lqi": 1}
    lq_action, _ = hard.lq.predict(obs, episode_start=True)
    assert action[0] == lq_action[0]
    # a solved step, then the infeasible state again: the plan's next move
    good, _ = env.reset(options={"state": {"depth": 2.1}})
    _, state = hard.predict(good, episode_start=True)
    assert hard.fallback_count == 1 and hard.last_solve["status"] == "solved"
    plan = hard._plan[0].copy()
    action, _ = hard.predict(obs, state=state)
    assert hard.fallback_count == 2 and hard.fallback_kind["shifted"] == 1
    assert action[0] == np.float32(plan[1])
    hard.reset_counters()
    assert hard.fallback_count == 0 and not hard.fallback_status


def test_mpc_follows_its_lq_law_under_the_weight_ramp():
    """From trim under the weight ramp (8 s) no constraint becomes active: the MPC flies its LQ
    law's trajectory, so it inherits that law's integral action and ramp offset
    (``mpc.lq.weight_ramp_offset``; offset-free for a constant disturbance)."""
    make_long = lambda: make_env(episode_time=8.0)  # noqa: E731
    mpc = LinearMPC.from_env(make_long())
    options = {"state": {}}
    a = run_episodes(mpc, [0], make_long, options=options)
    b = run_episodes(mpc.lq, [0], make_long, options=options)
    assert a.length[0] == b.length[0] == 400 and a.termination == (None,)
    np.testing.assert_allclose(a.depth_error, b.depth_error, atol=1e-5)
    assert mpc.fallback_count == 0 and mpc.lq.weight_ramp_offset < 0


# --- construction -------------------------------------------------------------------------------
def test_from_env_defaults_overrides_and_errors(env):
    lqi = LQI.from_env(env)
    assert lqi.depth_scale == LQI.default_gains()["depth_scale"]
    assert LQI.from_env(env, depth_scale=0.5).depth_scale == 0.5
    mpc = LinearMPC.from_env(env, horizon=10)
    assert mpc.horizon == 10 and mpc.alpha_margin == 0.89
    assert mpc.n_variables == 6 * 11 + 10
    with pytest.raises(ValueError, match="depth_scale must be a finite number > 0"):
        LQI.from_env(env, depth_scale=-1.0)
    with pytest.raises(ValueError, match="horizon must be an int >= 1"):
        LinearMPC.from_env(env, horizon=0)
    with pytest.raises(ValueError, match=r"relax_steps must be an int in \[0, horizon = 10\]"):
        LinearMPC.from_env(env, horizon=10, relax_steps=11)
    with pytest.raises(ValueError, match=r"alpha_margin must be a number in \(0, 1\]"):
        LinearMPC.from_env(env, alpha_margin=1.5)
    with pytest.raises(ValueError, match="osqp_settings has unknown key"):
        LinearMPC.from_env(env, osqp_settings={"polish": True})
    with pytest.raises(TypeError, match="SupercavDepthEnv"):
        LQI.from_env(gym.make("CartPole-v1"))
    assert "depth_scale" in repr(lqi) and "horizon=10" in repr(mpc)
    assert math.isfinite(lqi.weight_ramp_offset)
