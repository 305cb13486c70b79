"""SupercavDepth-v0: the Gymnasium contract, determinism, bad input and every episode end."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import supercav_env
from supercav_env import SupercavDepthEnv, VehicleParams
from supercav_env.params import DEG
from supercav_env.task import OBSERVATION_NAMES, TERMINATION_CAUSES

BROACH, ALPHA_LIMIT, DEPTH_LIMIT = (TERMINATION_CAUSES.index(c)
                                    for c in ("broach", "alpha_limit", "depth_limit"))

INFO_KEYS = {"depth", "depth_error", "alpha", "alpha_peak", "theta", "omega", "rudder",
             "rudder_command", "weight", "speed", "time", "termination", "reward_terms"}


def run(env: gym.Env, actions, seed: int | None = 0, options=None):
    obs, info = env.reset(seed=seed, options=options)
    out = [(obs, 0.0, False, False, info)]
    for a in actions:
        step = env.step(np.array([a], dtype=np.float32))
        out.append(step)
        if step[2] or step[3]:
            break
    return out


def test_make_by_id_and_by_module_path_and_registration_is_idempotent() -> None:
    supercav_env.register_envs()
    supercav_env.register_envs()
    env = gym.make("SupercavDepth-v0")
    assert isinstance(env.unwrapped, SupercavDepthEnv)
    assert isinstance(gym.make("supercav_env:SupercavDepth-v0").unwrapped, SupercavDepthEnv)


def test_checkers_pass_without_warnings() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # the render modes are checked in tests/test_render.py ("human" needs pygame and a display)
        gym_check_env(gym.make("SupercavDepth-v0").unwrapped, skip_render_check=True)
        sb3_check_env(SupercavDepthEnv(), warn=True)
        gym_check_env(gym.make("SupercavDepth-v0", scenario="paper").unwrapped,
                      skip_render_check=True)


def test_spaces_and_info_keys() -> None:
    env = SupercavDepthEnv()
    assert env.action_space == gym.spaces.Box(-1, 1, (1,), np.float32)
    assert env.observation_space.shape == (len(OBSERVATION_NAMES),)
    assert env.observation_space.dtype == np.float32
    obs, info = env.reset(seed=1)
    assert set(info) == INFO_KEYS
    obs, reward, terminated, truncated, info = env.step(np.zeros(1, np.float32))
    assert set(info) == INFO_KEYS and info["termination"] == 0
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert set(info["reward_terms"]) == {"depth", "alpha", "rudder_rate", "termination"}
    assert reward == pytest.approx(sum(info["reward_terms"].values()), rel=0, abs=1e-15)
    assert env.observation_space.contains(obs)


def test_exact_trim_start_and_decoding(params: VehicleParams, trim_point) -> None:
    env = SupercavDepthEnv()
    obs, info = env.reset(seed=0, options={"state": {}})
    alpha_0, k_0 = trim_point
    decoded = env.decode_observation(obs)
    assert decoded["depth_error"] == 0.0 and decoded["omega"] == 0.0
    assert decoded["alpha"] == pytest.approx(alpha_0, rel=1e-6)
    assert decoded["theta"] == pytest.approx(alpha_0, rel=1e-6)
    assert decoded["rudder"] == pytest.approx(k_0, rel=1e-6)
    assert info["depth"] == 2.0 and info["weight"] == params.initial_weight
    # a chosen start state, the rest trimmed
    obs, info = env.reset(options={"state": {"depth": 2.5, "omega": 0.1}})
    decoded = env.decode_observation(obs)
    assert decoded["depth_error"] == pytest.approx(0.5, rel=1e-6)
    assert decoded["omega"] == pytest.approx(0.1, rel=1e-6)
    assert info["alpha"] == pytest.approx(alpha_0)


def test_random_start_is_perturbed_within_the_documented_ranges(trim_point) -> None:
    env = SupercavDepthEnv()
    alpha_0, _ = trim_point
    depths, alphas = [], []
    for seed in range(200):
        _, info = env.reset(seed=seed)
        depths.append(info["depth"])
        alphas.append(info["alpha"])
        assert info["theta"] == info["alpha"]  # level flight path
        assert abs(info["omega"]) <= 0.02
    assert 1.7 <= min(depths) < 1.75 and 2.25 < max(depths) <= 2.3
    assert abs(max(alphas) - alpha_0 - 0.1 * DEG) < 0.01 * DEG


def test_open_loop_from_trim_rises_045_m_in_4_s() -> None:
    """docs/model.md §5: rudder frozen at d_0 (action 0) for 4 s rises 0.45 m with k_G = 4.224 N/s."""
    env = gym.make("SupercavDepth-v0")
    out = run(env, [0.0] * 1000, options={"state": {}})
    info = out[-1][4]
    assert out[-1][3] and not out[-1][2]  # truncated, not terminated
    assert info["time"] == pytest.approx(4.0)
    assert 2.0 - info["depth"] == pytest.approx(0.45, rel=0.05)


@pytest.mark.parametrize("weight", [1.0, 0.1])
def test_the_termination_penalty_is_the_worst_cost_of_every_step_left(weight: float) -> None:
    """At a broaching end the termination term is −(steps left + 1) × 5.04 × termination_weight
    (5.04 = depth cap 4 + α weight 1 + 4 × rudder-rate weight 0.01, per 20 ms)."""
    env = SupercavDepthEnv(params=VehicleParams(weight_ramp=((math.inf, 113.7),)),
                           reward_weights={"termination_weight": weight})
    out = run(env, [0.0] * 1000, options={"state": {}})
    info = out[-1][4]
    steps = round(info["time"] / 0.02)
    assert info["termination"] == BROACH and steps < 200
    expected = -(200 - steps + 1) * (4.0 + 1.0 + 0.04) * weight
    assert info["reward_terms"]["termination"] == pytest.approx(expected, rel=1e-12)


def test_booster_weight_ramp_broaches() -> None:
    """With the booster's k_G = 113.7 N/s the open-loop climb is about 12 m (test_dynamics):
    from 2 m the episode must end by broaching, and by nothing else."""
    env = SupercavDepthEnv(params=VehicleParams(weight_ramp=((math.inf, 113.7),)))
    out = run(env, [0.0] * 1000, options={"state": {}})
    obs, reward, terminated, truncated, info = out[-1]
    assert terminated and not truncated and info["termination"] == BROACH
    assert info["depth"] < env.params.body_radius
    assert info["time"] < 4.0


def test_same_seed_same_actions_bitwise_identical() -> None:
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.3, 0.3, 200)
    a = run(SupercavDepthEnv(observation_noise=0.01), actions, seed=42)
    b = run(SupercavDepthEnv(observation_noise=0.01), actions, seed=42)
    assert len(a) == len(b) > 100
    for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(a, b):
        assert o1.tobytes() == o2.tobytes()
        assert r1 == r2 and te1 == te2 and tr1 == tr2 and i1 == i2
    c = run(SupercavDepthEnv(observation_noise=0.01), actions, seed=43)
    assert a[0][0].tobytes() != c[0][0].tobytes()


@pytest.mark.parametrize("action, message", [
    (np.array([np.nan], np.float32), "action must be finite"),
    (np.array([np.inf], np.float32), "action must be finite"),
    (np.zeros((1, 1), np.float32), r"action must have shape \(1,\).*got shape \(1, 1\)"),
    (np.zeros(2, np.float32), r"got shape \(2,\)"),
])
def test_bad_actions_raise(action, message: str) -> None:
    env = SupercavDepthEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)


def test_out_of_range_actions_are_clipped_and_scalars_accepted() -> None:
    a = run(SupercavDepthEnv(), [1.0] * 5, options={"state": {}})
    b = run(SupercavDepthEnv(), [7.5] * 5, options={"state": {}})
    assert a[-1][0].tobytes() == b[-1][0].tobytes()
    env = SupercavDepthEnv()
    env.reset(seed=0, options={"state": {}})
    assert env.step(0.25)[4]["rudder_command"] == pytest.approx(
        env.task.k_0 + 0.25 * env.params.rudder_authority)


@pytest.mark.parametrize("kwargs, error, message", [
    ({"control_period": 0.0}, ValueError, "control_period must be a finite number > 0"),
    ({"control_period": math.nan}, ValueError, "control_period"),
    ({"episode_time": -4.0}, ValueError, "episode_time must be a finite number > 0"),
    ({"target_depth": math.inf}, ValueError, "target_depth"),
    ({"scenario": "ocean"}, ValueError, r"scenario must be one of \('nominal', 'booster', 'paper'\)"),
    ({"observation_noise": -0.1}, ValueError, "observation_noise must be finite and >= 0"),
    ({"terminate_on_alpha_limit": "yes"}, TypeError, "terminate_on_alpha_limit must be a bool"),
    ({"params": {"mass": 1.0}}, TypeError, "params must be a VehicleParams"),
    ({"render_mode": "ansi"}, ValueError, "render_mode must be one of"),
    ({"control_period": 1e-9}, ValueError,
     r"4000000000 steps per episode; at most MAX_EPISODE_STEPS = 1000000 are allowed"),
])
def test_bad_kwargs_raise_naming_the_argument(kwargs, error, message: str) -> None:
    with pytest.raises(error, match=message):
        SupercavDepthEnv(**kwargs)


@pytest.mark.parametrize("options, error, message", [
    ({"state": {"pitch": 0.0}}, ValueError, r"unknown options\['state'\] key\(s\) \['pitch'\]"),
    ({"state": {"depth": math.nan}}, ValueError, r"options\['state'\]\['depth'\] must be finite"),
    ({"state": {"depth": -1.0}}, ValueError, r"options\['state'\]\['depth'\] must be >= 0"),
    ({"state": {"alpha": "0"}}, TypeError, r"options\['state'\]\['alpha'\] must be a number"),
    ({"low": 0.1}, ValueError, r"unknown reset option\(s\) \['low'\]"),
    ({"state": {"alpha": 1.0}}, ValueError,
     r"options\['state'\]\['alpha'\] must satisfy \|alpha\| <= alpha_S = 0.0261"),
])
def test_bad_reset_options_raise(options, error, message: str) -> None:
    with pytest.raises(error, match=message):
        SupercavDepthEnv().reset(seed=0, options=options)


def test_a_start_beyond_the_alpha_limit_needs_the_limit_switched_off() -> None:
    env = SupercavDepthEnv(terminate_on_alpha_limit=False)
    _, info = env.reset(options={"state": {"alpha": 2.0 * env.params.alpha_limit}})
    assert info["alpha"] == 2.0 * env.params.alpha_limit
    _, _, terminated, _, info = env.step(np.zeros(1, np.float32))
    assert info["termination"] == 0 or TERMINATION_CAUSES[info["termination"]] != "alpha_limit"


def test_every_info_is_a_number_and_the_codes_decode() -> None:
    """The infos of a whole episode ending by each cause are Python numbers (or a dict of
    them), so a vector env batches them to fixed-dtype arrays; the code names its cause."""
    env = SupercavDepthEnv()
    for state, action, cause in (({"depth": 2.0}, 1.0, "alpha_limit"),
                                 ({"depth": 0.3, "theta": 0.02}, 0.0, "broach")):
        _, info = env.reset(options={"state": state})
        infos = [info]
        terminated = False
        while not terminated:
            _, _, terminated, _, info = env.step(np.array([action], np.float32))
            infos.append(info)
        for info in infos:
            assert all(type(v) in (float, int) for k, v in info.items() if k != "reward_terms")
            assert all(type(v) is float for v in info["reward_terms"].values())
        assert type(infos[-1]["termination"]) is int
        assert supercav_env.termination_name(infos[-1]["termination"]) == cause
        assert [i["termination"] for i in infos[:-1]] == [0] * (len(infos) - 1)
    assert supercav_env.termination_name(0) == "none"
    np.testing.assert_array_equal(supercav_env.termination_name(np.array([0, 3])),
                                  ["none", "depth_limit"])
    for bad in (4, -1, 1.0, "broach"):
        with pytest.raises(ValueError, match="code must be integers in 0..3"):
            supercav_env.termination_name(bad)


def test_full_rudder_ends_by_alpha_limit(params: VehicleParams) -> None:
    out = run(SupercavDepthEnv(), [1.0] * 300, options={"state": {}})
    obs, reward, terminated, truncated, info = out[-1]
    assert terminated and info["termination"] == ALPHA_LIMIT
    assert info["alpha_peak"] > params.alpha_limit
    assert info["time"] <= 0.1  # the overshoot peaks at about 80 ms
    assert info["reward_terms"]["termination"] < -100.0
    assert all(np.isfinite(o[0]).all() and math.isfinite(o[1]) for o in out)


def test_large_upward_start_ends_by_broach() -> None:
    """A start 0.3 m deep climbing at Θ = 0.6° (2.1 m/s) breaks the surface within 0.2 s."""
    alpha_0 = SupercavDepthEnv().task.alpha_0
    theta = alpha_0 + 0.6 * DEG
    out = run(SupercavDepthEnv(), [0.0] * 300, options={"state": {"depth": 0.3, "theta": theta}})
    assert out[-1][2] and out[-1][4]["termination"] == BROACH


def test_leaving_the_depth_band_ends_by_depth_limit() -> None:
    out = run(SupercavDepthEnv(), [-1.0] * 300, options={"state": {"depth": 6.5}})
    info = out[-1][4]
    assert out[-1][2] and info["termination"] == DEPTH_LIMIT
    assert info["depth"] > 2.0 + 5.0


def test_alpha_limit_can_be_switched_off() -> None:
    out = run(SupercavDepthEnv(terminate_on_alpha_limit=False), [1.0] * 300,
              options={"state": {}})
    assert out[-1][4]["termination"] in (DEPTH_LIMIT, BROACH)  # fins lost: it diverges
    assert len(out) > 6
    assert all(np.isfinite(o[0]).all() and math.isfinite(o[1]) for o in out)


@pytest.mark.parametrize("control_period, n_steps", [(0.01, 400), (0.02, 200), (0.24, 17)])
def test_truncation_at_4_s_for_any_control_period(control_period: float, n_steps: int) -> None:
    env = SupercavDepthEnv(control_period=control_period)
    out = run(env, [0.0] * 1000, options={"state": {}})
    assert len(out) - 1 == n_steps
    assert out[-1][3] and not out[-1][2]
    assert not any(o[3] for o in out[:-1])
    assert out[-1][4]["time"] >= 4.0 - 1e-12
    assert out[-2][4]["time"] < 4.0


def test_paper_scenario_booster_then_sustainer() -> None:
    env = SupercavDepthEnv(scenario="paper")
    assert env.control_period == 0.24
    assert env.params.weight_ramp[0] == (0.5, pytest.approx(113.64, rel=1e-3))
    out = run(env, [0.0] * 3, options={"state": {}})
    # 0.5 s of booster: the weight drops by 56.8 N, then 4.224 N/s
    assert env.params.initial_weight - out[3][4]["weight"] == pytest.approx(
        113.636 * 0.5 + 4.22375 * 0.22, rel=1e-4)


def test_domain_randomization_draws_within_ranges_and_is_seeded() -> None:
    env = SupercavDepthEnv(domain_randomization=True)
    nominal = env.params
    speeds, delays = [], set()
    for seed in range(60):
        env.reset(seed=seed)
        p = env.true_params
        assert 0.95 * nominal.speed <= p.speed <= 1.05 * nominal.speed
        assert 0.85 * nominal.lift_alpha <= p.lift_alpha <= 1.15 * nominal.lift_alpha
        assert 0.5 * nominal.weight_ramp[0][1] <= p.weight_ramp[0][1] <= 1.5 * nominal.weight_ramp[0][1]
        speeds.append(p.speed)
        delays.add(env._delayed.maxlen - 1)
        assert env.params is nominal  # the nominal vehicle, scaling and k_0 stay
    assert len(set(speeds)) == 60 and delays == {0, 1}
    env.reset(seed=3)
    first = env.true_params
    env.reset(seed=3)
    assert env.true_params == first
    # off: the nominal vehicle every episode
    off = SupercavDepthEnv()
    off.reset(seed=3)
    assert off.true_params is off.params


def test_domain_randomization_starts_at_the_drawn_trim_and_delays() -> None:
    from supercav_env import dynamics
    env = SupercavDepthEnv(domain_randomization={"observation_delay": 1, "observation_noise": 0.0})
    for seed in range(20):
        obs0, info = env.reset(seed=seed, options={"state": {}})
        alpha_0, k_0 = dynamics.trim(env.true_params)
        assert info["alpha"] == pytest.approx(alpha_0) and info["rudder"] == pytest.approx(k_0)
        obs1 = env.step(np.zeros(1, np.float32))[0]
        obs2 = env.step(np.zeros(1, np.float32))[0]
        if env._delayed.maxlen == 2:  # one step late: the first step still shows the start
            np.testing.assert_array_equal(obs1, obs0)
            assert not np.array_equal(obs2, obs1)
        else:
            assert not np.array_equal(obs1, obs0)


@pytest.mark.parametrize("depth", [2.01, 2.3, 4.0])
def test_the_linear_depth_term_adds_its_slope_and_caps_where_the_square_does(depth: float) -> None:
    """depth_linear 0.2: the depth term is −(min((e/0.5)², 4) + 0.2 · min(|e|/0.5, 2)) per 20 ms
    (e = 10 mm: −0.0004 − 0.004), in the single env and in the native vector env; the
    termination penalty's worst step cost grows by 0.2 · 2."""
    weights = {"depth_linear": 0.2}
    env = SupercavDepthEnv(reward_weights=weights)
    plain = SupercavDepthEnv()
    _, info = env.reset(seed=0, options={"state": {"depth": depth}})
    _, _, _, _, info = env.step(np.zeros(1, np.float32))
    plain.reset(seed=0, options={"state": {"depth": depth}})
    _, _, _, _, plain_info = plain.step(np.zeros(1, np.float32))
    e = info["depth_error"] / 0.5
    assert info["depth_error"] == plain_info["depth_error"]
    expected = -(min(e * e, 4.0) + 0.2 * min(abs(e), 2.0))
    assert info["reward_terms"]["depth"] == pytest.approx(expected, rel=1e-12)
    assert info["reward_terms"]["depth"] < plain_info["reward_terms"]["depth"]
    assert env.unwrapped.task.worst_step_cost == pytest.approx(4.0 + 0.4 + 1.0 + 0.04, rel=1e-15)
    vec = gym.make_vec("SupercavDepth-v0", num_envs=1, reward_weights=weights)
    vec.reset(seed=0, options={"state": {"depth": depth}})
    _, reward, _, _, vinfo = vec.step(np.zeros((1, 1), np.float32))
    assert vinfo["depth_error"][0] == info["depth_error"]
    assert reward[0] == pytest.approx(sum(info["reward_terms"].values()), rel=0, abs=1e-15)


@pytest.mark.parametrize("value, error, message", [
    ({"speed": 1.5}, ValueError, r"domain_randomization\['speed'\] must be in \[0, 1\)"),
    ({"mass": -0.1}, ValueError, r"domain_randomization\['mass'\]"),
    ({"wind": 0.1}, ValueError, r"unknown domain_randomization key\(s\) \['wind'\]"),
    ({"observation_delay": 0.5}, ValueError, r"observation_delay'\] must be an int >= 0"),
    ("yes", TypeError, "domain_randomization must be a bool or a dict"),
])
def test_bad_domain_randomization_raises(value, error, message: str) -> None:
    with pytest.raises(error, match=message):
        SupercavDepthEnv(domain_randomization=value)


def test_target_depth_schedule_steps_the_target() -> None:
    """A depth-change task: 2 m, then 3 m from t = 1 s; the error, the integral, the reward and
    the depth band follow the target in force."""
    env = SupercavDepthEnv(target_depth=((0.0, 2.0), (1.0, 3.0)))
    obs, info = env.reset(seed=0, options={"state": {}})
    assert info["depth"] == 2.0 and info["depth_error"] == 0.0
    for _ in range(50):
        obs, reward, terminated, truncated, info = env.step(np.zeros(1, np.float32))
    assert info["time"] == pytest.approx(1.0)
    assert info["depth_error"] == pytest.approx(info["depth"] - 3.0)
    assert env.decode_observation(obs)["depth_error"] == pytest.approx(info["depth_error"], abs=1e-6)
    assert info["reward_terms"]["depth"] == pytest.approx(-min((info["depth_error"] / 0.5) ** 2, 4))
    native = gym.make_vec("SupercavDepth-v0", num_envs=2, target_depth=((0.0, 2.0), (1.0, 3.0)))
    sync = gym.make_vec("SupercavDepth-v0", num_envs=2, vectorization_mode="sync",
                        target_depth=((0.0, 2.0), (1.0, 3.0)))
    o1, _ = native.reset(seed=1)
    o2, _ = sync.reset(seed=1)
    for _ in range(60):
        a = np.zeros((2, 1), np.float32)
        r1, r2 = native.step(a), sync.step(a)
        np.testing.assert_allclose(r1[4]["depth_error"], r2[4]["depth_error"], atol=1e-12)
        np.testing.assert_allclose(r1[1], r2[1], atol=1e-12)


@pytest.mark.parametrize("value, error, message", [
    (((1.0, 2.0),), ValueError, "must start at time 0 s"),
    (((0.0, 2.0), (0.0, 3.0)), ValueError, "times must be finite and increasing"),
    (((0.0, -2.0),), ValueError, "depths must be finite and > 0 m"),
    ("deep", TypeError, "target_depth must be a number"),
    (((0.0,),), TypeError, r"\(time s, depth m\) pairs"),
])
def test_bad_target_schedule_raises(value, error, message: str) -> None:
    with pytest.raises(error, match=message):
        SupercavDepthEnv(target_depth=value)
