"""Closed-loop tests of the classical baselines: the paper's sign-switching PID (29)-(30),
PID (28), PI (Section 3's negative result) and trim hold, on ``gym.make("SupercavDepth-v0")``.

Figures checked against docs/model.md §5; thresholds of "holding depth" measured on seeds 0..99 (they
are disjoint from the tuner's training and test seeds) and set with a margin, see `HOLD`.
Run with ``-s`` to see the measured figures printed.
"""

from __future__ import annotations

import json
import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

from baselines import (
    PI,
    PID,
    NominalModel,
    RelayAmplitudeWarning,
    SignSwitchingPID,
    TrimHold,
    golden,
)
from baselines.rollout import run_episodes, simulate
from supercav_env import ENV_ID
from supercav_env.params import VehicleParams

DEG = math.pi / 180.0
N_EPISODES = 100

# "Holding depth" on 100 episodes of the default task (start ±0.3 m, ±0.1° about trim, 4 s):
# every episode runs its full 4 s (no termination of any cause), and the final |h − h_c| and the
# per-episode RMS depth error stay below these limits (m). Measured (seeds 0..99, tuned gains):
# SignSwitchingPID final ≤ 0.069, RMS mean 0.054, max 0.113; PID final ≤ 0.0063, RMS mean 0.030,
# max 0.064. Limits: about 1.5x the measured worst, and far below what TrimHold does on the same
# seeds (final up to 0.74 m, RMS mean 0.21 m). The RMS includes the transient from the initial
# offset, so it cannot be small in 4 s.
HOLD = {
    "SignSwitchingPID": {"final": 0.10, "rms_mean": 0.08, "rms_max": 0.17},
    "PID": {"final": 0.01, "rms_mean": 0.045, "rms_max": 0.10},
}


def make_env(**kwargs):
    return gym.make(ENV_ID, **kwargs)


@pytest.fixture(scope="module")
def env():
    return make_env()


def assert_holds(name: str, rollout) -> dict[str, float]:
    s = rollout.summary()
    m = rollout.metrics()
    print(f"\n{name}: {json.dumps(s)}")
    assert s["alpha_limit_count"] == 0, f"{name}: {s['alpha_limit_count']} alpha-limit endings"
    assert set(rollout.termination) == {None}, f"{name}: terminations {rollout.termination}"
    assert np.all(rollout.length == rollout.action.shape[0])
    limits = HOLD[name]
    assert s["final_abs_depth_error_max"] < limits["final"], s
    assert s["rms_depth_error_mean"] < limits["rms_mean"], s
    assert s["rms_depth_error_max"] < limits["rms_max"], s
    assert np.all(m["worst_alpha_ratio"] < 1.0)
    return s


# --- the closed loop on 100 seeded episodes ------------------------------------------------------
@pytest.mark.parametrize("cls", [SignSwitchingPID, PID], ids=lambda c: c.__name__)
def test_holds_depth_in_100_episodes(env, cls):
    rollout = run_episodes(cls.from_env(env), N_EPISODES, make_env)
    s = assert_holds(cls.__name__, rollout)
    if cls is SignSwitchingPID:  # a relay: it switches about every other step at 20 ms
        assert s["switches_per_second_mean"] > 5.0
    else:
        assert s["switches_per_second_mean"] < 5.0


def test_pi_fails_to_hold_depth(env):
    """Section 3: no PI pair stabilises. In the 4 s task PI does no better than trim hold; over
    longer runs the oscillation grows until the vehicle broaches or leaves the depth band."""
    pi = PI.from_env(env)
    short = run_episodes(pi, N_EPISODES, make_env).summary()
    print(f"\nPI (4 s): {json.dumps(short)}")
    assert short["final_abs_depth_error_max"] > 10 * HOLD["PID"]["final"]
    assert short["rms_depth_error_mean"] > 2 * HOLD["PID"]["rms_mean"]

    def make_long():
        return make_env(episode_time=40.0)

    long = run_episodes(PI.from_env(make_long()), 10, make_long)
    print(f"PI (40 s): terminations {long.termination}, lengths {long.length * 0.02} s")
    assert all(t is not None for t in long.termination), long.termination
    # the oscillation's envelope grows (measured: 3.6x to 50x from the first to the last
    # quarter of each run) until the vehicle broaches (measured: all 10 within 8.8..23.3 s)
    for i in range(10):
        e = np.abs(long.depth_error[: long.length[i] + 1, i])
        quarter = long.length[i] // 4
        assert e[-quarter:].max() > 3.0 * e[:quarter].max(), (i, e[:quarter].max(), e[-quarter:])
        assert e.max() > 1.5  # 5x the largest start offset (0.3 m)
    # linear check written by the tuner: every PI pair on its grid has a closed-loop |z| > 1
    from baselines.gains import load_gains_file
    scan = load_gains_file()["PI"]["provenance"]["linear_stability_scan"]
    assert scan["least_unstable_pole_radius"] > 1.0


def test_trim_hold_drifts_upward():
    """docs/model.md §5: rudder frozen at d_0 from trim, the vehicle rises 0.45 m in 4 s."""
    rollout = run_episodes(TrimHold.from_env(make_env()), [0], make_env,
                           options={"state": {}})
    assert np.all(rollout.action == 0.0)
    e = rollout.depth_error[: rollout.length[0] + 1, 0]
    print(f"\nTrimHold from trim: depth error after 4 s {e[-1]:.4f} m")
    assert e[-1] == pytest.approx(-0.45, rel=0.01)
    assert np.all(np.diff(e[50:]) < 0)  # still rising


# --- the paper's relay at 240 ms sampling ---------------------------------------------------------
@pytest.fixture(scope="module")
def paper_sampling():
    def make():
        return make_env(control_period=0.24, terminate_on_alpha_limit=False)
    return make


def relay_from_trim(make, delta_k_deg: float):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RelayAmplitudeWarning)
        ctrl = SignSwitchingPID.from_env(make(), delta_k=delta_k_deg * DEG)
    return run_episodes(ctrl, [0], make, options={"state": {}})


@pytest.mark.parametrize("delta_k_deg, expected_deg, rel", [(1.0, 0.91, 0.01), (0.5, 0.72, 0.10)])
def test_relay_240ms_alpha_peak(paper_sampling, delta_k_deg, expected_deg, rel):
    """docs/model.md §5: Δk = 1.0° keeps max|α| ≈ 0.91° (about 1 %), Δk = 0.5° ≈ 0.72° (±10 %)."""
    r = relay_from_trim(paper_sampling, delta_k_deg)
    peak = math.degrees(np.nanmax(r.alpha_peak))
    print(f"\nrelay 240 ms, delta_k {delta_k_deg} deg: max|alpha| {peak:.4f} deg")
    assert r.termination == (None,)
    assert peak == pytest.approx(expected_deg, rel=rel)


def test_relay_240ms_at_the_bound_crosses_alpha_s(paper_sampling):
    """docs/model.md §5: Δk = 2.98° (just above the bound (30)) diverges past α_S at 240 ms."""
    r = relay_from_trim(paper_sampling, 2.98)
    alpha_s = VehicleParams().alpha_limit
    first = int(np.argmax(r.alpha_peak[:, 0] > alpha_s))
    print(f"\nrelay 240 ms, delta_k 2.98 deg: |alpha| > alpha_S in step {first}, "
          f"end {r.termination[0]} after {r.length[0]} steps")
    assert np.nanmax(r.alpha_peak) > alpha_s
    assert r.termination[0] in ("broach", "depth_limit")  # diverged before 4 s


def test_relay_amplitude_checked_against_bound(env):
    with pytest.warns(RelayAmplitudeWarning, match="exceeds the bound"):
        SignSwitchingPID.from_env(env, delta_k=3.0 * DEG)
    with pytest.raises(ValueError, match="exceeds the bound"):
        SignSwitchingPID.from_env(env, delta_k=3.0 * DEG, on_bound="error")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SignSwitchingPID.from_env(env, delta_k=2.9 * DEG)
        SignSwitchingPID.from_env(env, delta_k=3.0 * DEG, on_bound="ignore")


# --- golden trajectories --------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(golden.CONTROLLERS))
def test_golden_trajectory(name):
    """Regenerate with ``python -m baselines.golden`` only after an intended change."""
    path = golden.GOLDEN_DIR / f"{name}.json"
    stored = json.loads(path.read_text(encoding="utf-8"))
    assert len(stored["depth"]) == stored["steps"] + 1 == len(stored["action"]) + 1
    problems = golden.compare(name, stored)
    assert not problems, "\n".join(problems)


def test_golden_detects_a_change():
    stored = json.loads((golden.GOLDEN_DIR / "PID.json").read_text(encoding="utf-8"))
    stored["alpha"][100] *= 1.0 + 1e-8
    assert golden.compare("PID", stored)


# --- the stable-baselines3 contract ---------------------------------------------------------------
@pytest.mark.parametrize("cls", [SignSwitchingPID, PID, PI, TrimHold], ids=lambda c: c.__name__)
def test_evaluate_policy(cls):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    venv = make_vec_env("SupercavDepth-v0", n_envs=2, seed=0)
    ctrl = cls.from_env(venv.envs[0])
    returns, lengths = evaluate_policy(ctrl, venv, n_eval_episodes=4, return_episode_rewards=True)
    venv.close()
    assert len(returns) == 4 and np.all(np.isfinite(returns))
    if cls in (SignSwitchingPID, PID):
        assert lengths == [200] * 4


def test_evaluate_policy_matches_own_runner():
    """evaluate_policy (integrator passed back as state) gives the env's own episodes."""
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([make_env])
    venv.seed(3)
    ctrl = PID.from_env(venv.envs[0])
    returns, _ = evaluate_policy(ctrl, venv, n_eval_episodes=1, return_episode_rewards=True,
                                 warn=False)
    env = make_env()
    obs, _ = env.reset(seed=3)
    state, total, start, done = None, 0.0, True, False
    while not done:
        action, state = ctrl.predict(obs, state=state, episode_start=start)
        obs, reward, terminated, truncated, _ = env.step(action)
        total, start, done = total + reward, False, terminated or truncated
    assert returns[0] == pytest.approx(total, rel=1e-6)


@pytest.mark.parametrize("cls", [SignSwitchingPID, PID, PI, TrimHold], ids=lambda c: c.__name__)
def test_predict_shapes_and_batching(env, cls):
    ctrl = cls.from_env(env)
    obs = np.stack([env.reset(seed=s)[0] for s in range(5)])
    a1, s1 = ctrl.predict(obs[0])
    assert a1.shape == (1,) and a1.dtype == np.float32
    a, s = ctrl.predict(obs, episode_start=np.ones(5, dtype=bool))
    assert a.shape == (5, 1) and a.dtype == np.float32
    assert np.all(np.abs(a) <= 1.0)
    assert a[0, 0] == a1[0]
    if s is not None:
        assert s.shape == (5,)
        # rows continue from the state, and reset where episode_start is true
        a2, s2 = ctrl.predict(obs, state=s + 1.0, episode_start=[True, False, False, False, False])
        assert s2[0] == 0.0 and np.all(s2[1:] != 0.0)
    else:
        assert cls is TrimHold and np.all(a == 0.0)


@pytest.mark.parametrize("cls", [SignSwitchingPID, PID, PI], ids=lambda c: c.__name__)
def test_too_deep_commands_nose_up(env, cls):
    """Signs: too deep (h − h_c > 0) → rudder above trim (nose-up, positive action); too shallow →
    below."""
    obs, _ = env.reset(options={"state": {"depth": 2.2}})
    assert cls.from_env(env).predict(obs, episode_start=True)[0][0] > 0
    obs, _ = env.reset(options={"state": {"depth": 1.8}})
    assert cls.from_env(env).predict(obs, episode_start=True)[0][0] < 0


def test_relay_holds_trim_exactly_at_trim(env):
    """sgn(0) = 0: exactly at trim the switching function is 0 and the rudder stays at k_0."""
    obs, _ = env.reset(options={"state": {}})
    ctrl = SignSwitchingPID.from_env(env)
    phys = env.unwrapped.decode_observation(obs[None, :])
    assert ctrl.switching_function(phys, np.zeros(1))[0] == 0.0
    assert ctrl.predict(obs, episode_start=True)[0][0] == 0.0


def test_pid_anti_windup(env):
    """Saturated and still driven outward, the PID's own integrator holds its value."""
    ctrl = PID.from_env(env)
    obs, _ = env.reset(options={"state": {"depth": 4.0}})  # 2 m too deep: saturates nose-up
    action, state = ctrl.predict(obs, episode_start=True)
    assert action[0] == 1.0
    for _ in range(5):
        action, new_state = ctrl.predict(obs, state=state)
        assert action[0] == 1.0 and new_state[0] == state[0] == 0.0
    unsaturated = PID.from_env(env, k_p=0.0, t_d=0.0)
    _, s2 = unsaturated.predict(obs, state=np.zeros(1))
    assert s2[0] == pytest.approx(2.0 * 0.02, rel=1e-6)


def test_state_none_uses_observed_integral(env):
    ctrl = PID.from_env(env)
    obs, _ = env.reset(seed=1)
    for _ in range(10):
        obs, *_ = env.step(np.zeros(1, dtype=np.float32))
    _, state = ctrl.predict(obs)
    assert state[0] == pytest.approx(env.unwrapped.decode_observation(obs)["depth_error_integral"])


@pytest.mark.parametrize("bad, match", [
    (np.zeros(6, dtype=np.float32), r"shape \(7,\) or \(N, 7\).*\(6,\)"),
    (np.zeros((2, 3, 7), dtype=np.float32), r"shape .*\(2, 3, 7\)"),
    (np.array([0, 0, np.nan, 0, 0, 0, 0], dtype=np.float32), r"finite.*theta"),
    (np.array([[0] * 7, [0, 0, 0, 0, 0, 0, np.inf]], dtype=np.float32),
     r"finite.*depth_error_integral.*row 1"),
    (np.array(["a"] * 7), "real numbers"),
])
@pytest.mark.parametrize("cls", [SignSwitchingPID, PID, TrimHold], ids=lambda c: c.__name__)
def test_predict_rejects_bad_observations(env, cls, bad, match):
    with pytest.raises(ValueError, match=match):
        cls.from_env(env).predict(bad)


def test_predict_rejects_bad_state_and_episode_start(env):
    ctrl = PID.from_env(env)
    obs = np.zeros((3, 7), dtype=np.float32)
    with pytest.raises(ValueError, match=r"state must be .* shape \(3,\)"):
        ctrl.predict(obs, state=np.zeros(2))
    with pytest.raises(ValueError, match=r"episode_start must have shape \(3,\)"):
        ctrl.predict(obs, episode_start=np.zeros(4, dtype=bool))
    with pytest.raises(ValueError, match="state must be finite"):
        ctrl.predict(obs, state=np.full(3, np.nan))


def test_from_env_reads_nominal_model_and_overrides(env):
    model = NominalModel.from_env(env)
    task = env.unwrapped.task
    assert (model.k_0, model.alpha_0, model.control_period) == (task.k_0, task.alpha_0, 0.02)
    ctrl = PID.from_env(env, k_p=0.01)
    assert ctrl.k_p == 0.01 and ctrl.k_i == PID.default_gains()["k_i"]
    with pytest.raises(TypeError, match="SupercavDepthEnv"):
        PID.from_env(gym.make("CartPole-v1"))
    with pytest.raises(ValueError, match="k_p must be >= 0"):
        PID.from_env(env, k_p=-1.0)


def test_batched_core_matches_the_env(env):
    """The tuner's runner (`simulate`) reproduces the environment's own episodes, bit for bit."""
    ctrl = SignSwitchingPID.from_env(env)
    a = run_episodes(ctrl, range(8), make_env)
    b = simulate(ctrl, make_env(), range(8))
    for field in ("depth_error", "alpha", "alpha_peak", "action"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)
    assert a.termination == b.termination and np.array_equal(a.length, b.length)


@pytest.mark.slow
def test_tuner_reproduces_the_default_gains():
    """``python -m baselines.tune`` (about a minute) gives the gains stored in gains.json."""
    from baselines.gains import load_gains_file
    from baselines.tune import tune

    fresh = tune(verbose=False)
    stored = load_gains_file()
    for name in ("SignSwitchingPID", "PID", "PI"):
        assert fresh[name]["gains"] == pytest.approx(stored[name]["gains"], rel=1e-12), name
