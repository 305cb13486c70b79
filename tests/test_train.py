"""Tests of the training and benchmarking package: metrics on synthetic trajectories with
known answers, load_policy for every spec, save → load identity, --resume, evaluate, a benchmark
smoke test. Fast (tiny runs); the full training runs are marked ``slow``."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
import yaml

import supercav_env  # noqa: F401
import train
from supercav_env.params import RewardWeights, VehicleParams
from train.benchmark import (
    SCENARIOS,
    markdown_table,
    paired_difference,
    run_benchmark,
    write_outputs,
)
from train.config import build_env_kwargs, parse_env_kwargs, parse_hyperparams, plain_env_kwargs
from train.evaluation import Trajectories, episode_metrics, summarize
from train.policies import AGENTS_DIR, POLICY_SPECS, SB3Policy

ALPHA_S = math.radians(1.5)  # α_S of the default vehicle, rad


# --- metrics on synthetic trajectories ------------------------------------------------------------
def synthetic(depth_error, action, alpha_peak, command, reward, length, termination,
              dt=0.02) -> Trajectories:
    """Two-dimensional (T+1, N) / (T, N) arrays from per-episode lists (padded with NaN)."""
    n_steps = max(len(a) for a in action)
    n = len(action)

    def pad(rows, size):
        out = np.full((size, n), np.nan)
        for i, r in enumerate(rows):
            out[: len(r), i] = r
        return out

    de = pad(depth_error, n_steps + 1)
    return Trajectories(
        depth_error=de, alpha=np.zeros_like(de), theta=np.zeros_like(de), rudder=np.zeros_like(de),
        rudder_command=pad(command, n_steps + 1), alpha_peak=pad(alpha_peak, n_steps),
        action=pad(action, n_steps), reward=pad(reward, n_steps),
        length=np.array(length), termination=tuple(termination), seeds=tuple(range(n)),
        control_period=dt, alpha_limit=ALPHA_S, target_depth=2.0)


def test_metrics_on_synthetic_trajectories():
    # episode 0: 4 steps, error 0.3 at the start (excluded), then 0.1, -0.1, 0.1, -0.1 → RMS 0.1;
    #   actions +,-,+,- → 3 switches in 0.08 s; command 0 → 1, 0, 1, 0 (rad) → TV 4 rad / 0.08 s.
    # episode 1: 2 steps, ends by alpha_limit; errors 0.3, 0.4 → RMS sqrt((0.09 + 0.16) / 2)
    #   = 0.3536; peak 2 α_S; action 0.5, 0 → the zero keeps the side: no switch.
    traj = synthetic(
        depth_error=[[0.3, 0.1, -0.1, 0.1, -0.1], [0.0, 0.3, 0.4]],
        action=[[1.0, -1.0, 1.0, -1.0], [0.5, 0.0]],
        alpha_peak=[[0.5 * ALPHA_S, 0.9 * ALPHA_S, 0.2 * ALPHA_S, 0.1 * ALPHA_S],
                    [ALPHA_S, 2.0 * ALPHA_S]],
        command=[[0.0, 1.0, 0.0, 1.0, 0.0], [0.0, 0.5, 0.5]],
        reward=[[-1.0, -2.0, -3.0, -4.0], [-0.5, -10.0]],
        length=[4, 2], termination=[None, "alpha_limit"])
    m = episode_metrics(traj)
    np.testing.assert_allclose(m["rms_depth_error"], [0.1, math.sqrt(0.125)], rtol=1e-12)
    np.testing.assert_allclose(m["final_abs_depth_error"], [0.1, 0.4])
    np.testing.assert_allclose(m["worst_alpha_ratio"], [0.9, 2.0])
    np.testing.assert_array_equal(m["alpha_limit_rate"], [0.0, 1.0])
    np.testing.assert_array_equal(m["broach_rate"], [0.0, 0.0])
    np.testing.assert_allclose(m["rudder_tv_per_s"], [4.0 / 0.08, 0.5 / 0.04])
    np.testing.assert_allclose(m["switches_per_s"], [3 / 0.08, 0.0])
    np.testing.assert_allclose(m["mean_return"], [-10.0, -10.5])
    np.testing.assert_allclose(m["episode_time"], [0.08, 0.04])

    s = summarize(m)
    assert s["episodes"] == 2
    assert s["alpha_limit_rate_mean"] == 0.5
    assert s["worst_alpha_ratio_max"] == 2.0
    assert s["mean_return_mean"] == pytest.approx(-10.25)
    assert s["mean_return_std"] == pytest.approx(0.25)
    assert s["mean_return_ci95"] == pytest.approx(1.959964 * 0.25 / math.sqrt(2))


def test_metrics_reject_empty_episode():
    traj = synthetic([[0.0, 0.1]], [[0.0]], [[0.0]], [[0.0, 0.0]], [[0.0]], [0], [None])
    with pytest.raises(ValueError, match="at least one step"):
        episode_metrics(traj)


def test_metrics_of_a_real_episode_match_the_env():
    """On the env: the recorded reward sum is the return, and rms matches baselines' runner."""
    from baselines.rollout import run_episodes
    pid = train.load_policy("pid")
    ev = train.evaluate(pid, episodes=3, seed=5)
    ref = run_episodes(train.load_policy("pid"), [5, 6, 7]).metrics()
    np.testing.assert_allclose(ev.metrics["rms_depth_error"], ref["rms_depth_error"], rtol=1e-12)
    np.testing.assert_allclose(ev.metrics["worst_alpha_ratio"], ref["worst_alpha_ratio"])
    np.testing.assert_allclose(ev.metrics["switches_per_s"], ref["switches_per_second"])
    env = gym.make("SupercavDepth-v0")
    obs, _ = env.reset(seed=5)
    ctrl, state, start, total, done = train.load_policy("pid"), None, True, 0.0, False
    while not done:
        a, state = ctrl.predict(obs, state=state, episode_start=start)
        obs, r, term, trunc, _ = env.step(a)
        total, start, done = total + r, False, term or trunc
    assert ev.metrics["mean_return"][0] == pytest.approx(total, rel=1e-12)


# --- configuration --------------------------------------------------------------------------------
def test_env_kwargs_parse_and_build():
    spec = parse_env_kwargs(["control_period=0.24", "scenario=paper",
                             "reward_weights.alpha_margin=0.7", "params.weight_ramp=[[0.5, 100], [.inf, 4]]"])
    assert spec["control_period"] == 0.24 and spec["scenario"] == "paper"
    kwargs = build_env_kwargs(spec)
    assert kwargs["reward_weights"] == RewardWeights(alpha_margin=0.7)
    assert kwargs["params"].weight_ramp == ((0.5, 100.0), (math.inf, 4.0))
    assert build_env_kwargs(plain_env_kwargs(kwargs)) == kwargs
    with pytest.raises(ValueError, match="key=value"):
        parse_env_kwargs(["control_period"])
    with pytest.raises(ValueError, match="unknown RewardWeights field"):
        build_env_kwargs({"reward_weights": {"nope": 1}})


@pytest.mark.parametrize("name", ["ppo", "sac", "ppo_240ms", "sac_240ms"])
def test_shipped_hyperparams_parse(name):
    algo, _, period = name.partition("_")
    path = train.config.HYPERPARAMS_DIR / f"{name}.yml"
    cfg = parse_hyperparams(train.config.load_hyperparams(algo, path))
    assert cfg.n_timesteps > 0 and cfg.n_envs >= 1
    assert cfg.normalize is not None and cfg.normalize["gamma"] == cfg.algo_kwargs["gamma"]
    assert isinstance(cfg.algo_kwargs["policy_kwargs"], dict)
    kwargs = build_env_kwargs(cfg.env_kwargs)
    assert kwargs.get("control_period", 0.02) == (0.24 if period else 0.02)
    # the 240 ms recipes train on the paper_sampling scenario's nominal vehicle; the 20 ms ones
    # randomise, SAC's with observation delays of up to two steps and 8 of its 32 envs nominal
    randomisation = kwargs.get("domain_randomization", False)
    if period:
        assert randomisation is False and cfg.nominal_envs == 0
    elif algo == "sac":
        assert randomisation == {"observation_delay": 2} and cfg.nominal_envs == 8
    else:
        assert randomisation is True and cfg.nominal_envs == 0
    # the 20 ms recipes add the linear depth term to the square; the 240 ms ones do not
    weights = kwargs.get("reward_weights", RewardWeights())
    assert weights.depth_linear == (0.0 if period else 0.2)
    assert cfg.candidates == {"ppo": 2, "sac": 2}.get(name, 1)


# --- policies -------------------------------------------------------------------------------------
@pytest.mark.parametrize("spec", POLICY_SPECS)
def test_load_policy_each_spec(spec):
    env = gym.make("SupercavDepth-v0")
    if spec in ("ppo", "sac") and not (AGENTS_DIR / spec / "model.zip").is_file():
        pytest.skip(f"no shipped {spec} agent")
    policy = train.load_policy(spec, env=env)
    obs = np.stack([env.reset(seed=s)[0] for s in range(3)])
    a, _ = policy.predict(obs, episode_start=np.ones(3, dtype=bool), deterministic=True)
    assert a.shape == (3, 1)
    a1, _ = policy.predict(obs[0], episode_start=np.ones(1, dtype=bool), deterministic=True)
    assert a1.shape == (1,)


def test_load_policy_rejects_bad_specs(tmp_path):
    with pytest.raises(ValueError, match="spec must be one of"):
        train.load_policy("lqr")
    with pytest.raises(ValueError, match="ppo=PATH"):
        train.load_policy("dqn=somewhere")
    with pytest.raises(FileNotFoundError, match="no model"):
        train.load_policy(f"ppo={tmp_path}")


def ppo_conf_with_normalised_obs(folder, **changes):
    """The shipped ppo.yml with observation normalisation on (so that the frozen statistics are
    exercised), without any opening limit (so that the network's own actions are checked) and
    with ``changes``, written to ``folder/ppo.yml``; returns its path."""
    hyperparams = train.config.load_hyperparams("ppo")
    hyperparams.pop("opening_limit", None)
    hyperparams.update(normalize="dict(norm_obs=True, norm_reward=True)", candidates=1, **changes)
    conf = folder / "ppo.yml"
    conf.write_text(yaml.safe_dump({"SupercavDepth-v0": hyperparams}))
    return conf


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A 512-step PPO run (2 envs) with checkpoints every 256 steps; the shipped hyperparameters
    but with observation normalisation on, so that the frozen statistics are exercised."""
    folder = tmp_path_factory.mktemp("runs")
    conf = ppo_conf_with_normalised_obs(folder)
    out = folder / "ppo"
    train.train("ppo", timesteps=512, n_envs=2, out=out, progress_bar=False, eval_every=256,
                checkpoint_every=256, seed=3, hyperparams_file=conf)
    return out


def test_run_folder_contents(tiny_run):
    for name in ("model.zip", "vecnormalize.pkl", "config.yml", "versions.json"):
        assert (tiny_run / name).is_file(), name
    config = yaml.safe_load((tiny_run / "config.yml").read_text())
    assert config["seed"] == 3 and config["n_envs"] == 2 and config["total_timesteps"] == 512
    assert config["hyperparams"]["n_timesteps"] == 512
    assert (tiny_run / "checkpoints" / "rl_model_256_steps.zip").is_file()
    assert (tiny_run / "checkpoints" / "rl_model_vecnormalize_256_steps.pkl").is_file()
    assert (tiny_run / "eval" / "evaluations.npz").is_file()
    assert any((tiny_run / "tb").iterdir())


def test_save_load_identical_actions(tiny_run):
    """The policy loaded from the run folder acts exactly as the in-memory model + statistics."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env = gym.make("SupercavDepth-v0")
    obs = np.stack([env.reset(seed=s)[0] for s in range(8)])
    loaded = train.load_policy(f"ppo={tiny_run}")
    model = PPO.load(tiny_run / "model.zip", device="cpu")
    norm = VecNormalize.load(str(tiny_run / "vecnormalize.pkl"),
                             DummyVecEnv([lambda: gym.make("SupercavDepth-v0")]))
    expected, _ = model.predict(norm.normalize_obs(obs), deterministic=True)
    actual, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(actual, expected)
    assert isinstance(loaded, SB3Policy) and loaded.normalizer.norm_obs
    assert not np.array_equal(loaded.normalize(obs), obs)
    # frozen statistics: predicting does not move them
    mean = loaded.normalizer.obs_rms.mean.copy()
    loaded.predict(obs * 3.0)
    np.testing.assert_array_equal(loaded.normalizer.obs_rms.mean, mean)
    # the model.zip path and a checkpoint path load too
    a2, _ = train.load_policy(f"ppo={tiny_run / 'model.zip'}").predict(obs)
    np.testing.assert_array_equal(a2, expected)
    checkpoint = tiny_run / "checkpoints" / "rl_model_256_steps.zip"
    train.load_policy(f"ppo={checkpoint}").predict(obs)
    assert train.policies.resolve_run(checkpoint) == (
        checkpoint, checkpoint.with_name("rl_model_vecnormalize_256_steps.pkl"))


def test_frame_stacked_agent_acts_as_on_the_stacked_training_env(tmp_path):
    """``frame_stack: 3``: the run's model sees the last three observations, stacked by
    VecFrameStack and normalised on the stack by VecNormalize, as in training; the loaded policy
    keeps the raw stack as its state and acts exactly as the model on that env, across episode
    ends."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack, VecNormalize

    conf = ppo_conf_with_normalised_obs(tmp_path, frame_stack=3)
    run = train.train("ppo", timesteps=256, n_envs=2, out=tmp_path / "ppo", progress_bar=False,
                      eval_every=10_000, checkpoint_every=10_000, seed=1, hyperparams_file=conf)
    model = PPO.load(run / "model.zip", device="cpu")
    assert model.observation_space.shape == (21,)
    policy = train.load_policy(f"ppo={run}")
    assert policy.frame_stack == 3

    kwargs = {"episode_time": 0.1}  # 5 steps, so the comparison crosses episode ends
    ref = VecNormalize.load(str(run / "vecnormalize.pkl"), VecFrameStack(
        DummyVecEnv([lambda: gym.make("SupercavDepth-v0", **kwargs)]), 3))
    ref.training, ref.norm_reward = False, False
    assert ref.obs_rms.mean.shape == (21,)
    ref.seed(7)
    seen = ref.reset()
    state, start, ends = None, np.array([True]), 0
    for _ in range(12):
        expected, _ = model.predict(seen, deterministic=True)
        stacked = ref.get_original_obs()
        action, state = policy.predict(stacked[:, -7:], state=state, episode_start=start)
        np.testing.assert_array_equal(action, expected)
        np.testing.assert_array_equal(state, stacked)
        seen, _, start, _ = ref.step(expected)
        ends += int(start[0])
    with pytest.raises(ValueError, match=r"state must be what predict returned .* shape \(1, 21\)"):
        policy.predict(stacked[:, -7:], state=np.zeros(7))
    assert ends >= 2


def test_resume_continues_the_run(tiny_run, tmp_path):
    out = tmp_path / "resumed"
    train.train("ppo", timesteps=1024, resume=tiny_run / "checkpoints" / "rl_model_512_steps.zip",
                out=out, progress_bar=False, eval_every=10_000, checkpoint_every=10_000)
    config = yaml.safe_load((out / "config.yml").read_text())
    assert config["total_timesteps"] == 1024 and config["resumed_at_timesteps"] == 512
    assert config["hyperparams"]["n_envs"] == 2
    with pytest.raises(ValueError, match="must exceed"):
        train.train("ppo", timesteps=512, resume=out, progress_bar=False)


def test_an_interrupted_run_resumes_from_its_checkpoint(tmp_path):
    """A run stopped mid-training (here by a callback raising after the first checkpoint) has
    its config.yml already, so its checkpoint resumes."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Stop(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps >= 256:
                raise KeyboardInterrupt
            return True

    out = tmp_path / "cut"
    with pytest.raises(KeyboardInterrupt):
        train.train("ppo", timesteps=1024, n_envs=2, out=out, progress_bar=False,
                    eval_every=10_000, checkpoint_every=256, callbacks=[Stop()], candidates=1)
    assert not (out / "model.zip").exists()
    config = yaml.safe_load((out / "config.yml").read_text())
    assert config["wall_clock_s"] is None
    train.train("ppo", timesteps=512, resume=out / "checkpoints" / "rl_model_256_steps.zip",
                progress_bar=False, eval_every=10_000, checkpoint_every=10_000)
    config = yaml.safe_load((out / "config.yml").read_text())
    assert config["resumed_at_timesteps"] == 256 and config["total_timesteps"] >= 512
    # filled in at the end (256 steps can round to 0.0 s on a fast machine)
    assert (out / "model.zip").is_file() and config["wall_clock_s"] >= 0.0


def test_sac_keeps_the_replay_buffer_of_its_newest_checkpoint_only(tmp_path):
    """Every checkpoint keeps its model and statistics; only the newest keeps SAC's replay
    buffer, and resuming from an older one says that it starts with an empty buffer."""
    hyperparams = train.config.load_hyperparams("sac")
    hyperparams.update(buffer_size=2000, learning_starts=64, batch_size=64, candidates=1)
    conf = tmp_path / "sac.yml"
    conf.write_text(yaml.safe_dump({"SupercavDepth-v0": hyperparams}))
    out = train.train("sac", timesteps=768, n_envs=2, out=tmp_path / "sac", progress_bar=False,
                      eval_every=10_000, checkpoint_every=256, seed=1, hyperparams_file=conf)
    saved = sorted(p.name for p in (out / "checkpoints").iterdir())
    assert saved == sorted([f"rl_model_{n}_steps.zip" for n in (256, 512, 768)]
                           + [f"rl_model_vecnormalize_{n}_steps.pkl" for n in (256, 512, 768)]
                           + ["rl_model_replay_buffer_768_steps.pkl"])
    with pytest.warns(UserWarning, match="no replay buffer beside .*rl_model_512_steps.zip"):
        train.train("sac", timesteps=1024, resume=out / "checkpoints" / "rl_model_512_steps.zip",
                    out=tmp_path / "older", progress_bar=False, eval_every=10_000,
                    checkpoint_every=10_000)
    with warnings.catch_warnings(record=True) as caught:  # the newest checkpoint has its buffer
        warnings.simplefilter("always")
        train.train("sac", timesteps=1024, resume=out / "checkpoints" / "rl_model_768_steps.zip",
                    out=tmp_path / "newest", progress_bar=False, eval_every=10_000,
                    checkpoint_every=10_000)
    assert not [w for w in caught if "no replay buffer" in str(w.message)]
    from stable_baselines3 import SAC
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # SB3: n_steps "ignored" (the saved buffer class has it)
        resumed = SAC.load(tmp_path / "older" / "model.zip", device="cpu")
    assert resumed.replay_buffer.n_steps == hyperparams["n_steps"] > 1  # n-step returns kept
    assert resumed.replay_buffer.gamma == hyperparams["gamma"]


def test_evaluate_spec_and_object():
    ev = train.evaluate("sign_switching_pid", episodes=3, seed=0)
    assert ev["episodes"] == 3 and ev["alpha_limit_rate_mean"] == 0.0
    assert ev.trajectories.seeds == (0, 1, 2)
    ev2 = train.evaluate(train.load_policy("sign_switching_pid"), episodes=3, seed=0)
    assert ev2.summary == ev.summary
    paper = train.evaluate("pid", episodes=2, env_kwargs={"control_period": 0.24})
    assert paper.trajectories.action.shape == (17, 2)  # 4 s at 240 ms: 17 steps


def _single_env_trajectories(policy, episodes: int, seed: int, env_kwargs: dict) -> dict:
    """The episodes of `run_trajectories` on one ``gym.make`` per episode (the single-env loop,
    `baselines.rollout.lockstep`): the reference the vector-env runner must reproduce."""
    from baselines.rollout import ended_by, lockstep

    seeds = list(range(seed, seed + episodes))
    envs = [gym.make("SupercavDepth-v0", **env_kwargs) for _ in seeds]
    n_steps = envs[0].unwrapped.task.n_steps
    out = {name: np.full((n_steps + 1, episodes), np.nan)
           for name in ("depth_error", "alpha", "theta", "rudder", "rudder_command")}
    out.update({name: np.full((n_steps, episodes), np.nan)
                for name in ("alpha_peak", "action", "reward")})
    length, ends = np.zeros(episodes, dtype=int), [None] * episodes
    for k, i, action, reward, info in lockstep(policy, envs, seeds):
        for name in ("depth_error", "alpha", "theta", "rudder", "rudder_command"):
            out[name][k + 1, i] = info[name]
        if k < 0:
            continue
        out["action"][k, i] = min(max(action, -1.0), 1.0)
        out["alpha_peak"][k, i], out["reward"][k, i] = info["alpha_peak"], reward
        if info["termination"] or k + 1 >= n_steps:
            length[i], ends[i] = k + 1, ended_by(info["termination"])
    return {**out, "length": length, "termination": tuple(ends)}


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
def test_run_trajectories_are_the_single_envs_episodes(scenario: str, tiny_run) -> None:
    """`run_trajectories` (one vector env) gives, bit for bit, the episodes of one single env per
    seed, for a classical controller and a trained agent, across α-limit endings."""
    from train.benchmark import scenario_kwargs
    from train.evaluation import run_trajectories

    kwargs = scenario_kwargs(scenario)
    endings = 0
    for spec in ("sign_switching_pid", f"ppo={tiny_run}"):
        policy = train.load_policy(spec, env=gym.make("SupercavDepth-v0", **kwargs))
        ours = run_trajectories(policy, 24, 5000, kwargs)
        ref = _single_env_trajectories(policy, 24, 5000, kwargs)
        for name, value in ref.items():
            np.testing.assert_array_equal(getattr(ours, name), value, err_msg=name)
        endings += sum(t is not None for t in ours.termination)
    if scenario == "randomised":
        assert endings >= 1  # an episode ended early: the vector env went on past it


def test_benchmark_smoke(tmp_path, tiny_run):
    specs = ["pid", "trim_hold", f"ppo={tiny_run}"]
    results = run_benchmark(specs, episodes=2)
    assert set(results) == set(SCENARIOS)
    assert {"nominal", "booster", "paper_sampling"} <= set(SCENARIOS)
    for by_policy in results.values():
        assert list(by_policy) == specs
    paths = write_outputs(results, tmp_path)
    table = paths["md"].read_text()
    lines = [line for line in table.splitlines() if line.startswith("| ")]
    assert len(lines) == len(SCENARIOS) * len(specs) + 1  # header + rows
    assert "rms_depth_error_mean" in paths["csv"].read_text()
    for key in ("metrics", "trajectories_nominal", "trajectories_booster"):
        assert paths[key].stat().st_size > 10_000
    assert "| nominal | pid |" in markdown_table(results)


def test_booster_scenario_is_the_papers_ramp():
    """Each benchmark scenario is a registered id, the booster one with the paper's ramp."""
    assert SCENARIOS["booster"] == {"scenario": "booster"}
    assert SCENARIOS["booster"] == gym.spec("SupercavDepthBooster-v0").kwargs
    params = gym.make("SupercavDepthBooster-v0").unwrapped.params
    assert params.weight_ramp[0] == pytest.approx((0.5, 25e3 / 220.0))
    assert params.weight_ramp[1][0] == math.inf
    assert params.weight_ramp[1][1] == pytest.approx(VehicleParams().weight_ramp[0][1])
    assert SCENARIOS["paper_sampling"] == {"control_period": 0.24}


# --- long runs ------------------------------------------------------------------------------------
@pytest.mark.slow
def test_shipped_ppo_beats_pid_from_scratch(tmp_path):
    """Train PPO with the shipped recipe (``python -m train ppo --seed 0``); the result must end no
    episode by the α-limit and beat the tuned PID on validation episodes (seeds 5000..5099, which
    no training, tuning or benchmark run uses), nominal and randomised: the 95 % interval of the
    paired per-episode difference of RMS depth error lies below zero."""
    run = train.train("ppo", seed=0, out=tmp_path / "ppo", progress_bar=False)
    for kwargs in ({}, {"domain_randomization": True}):
        ppo = train.evaluate(f"ppo={run}", episodes=100, seed=5000, env_kwargs=kwargs)
        pid = train.evaluate("pid", episodes=100, seed=5000, env_kwargs=kwargs)
        assert ppo["alpha_limit_rate_mean"] == 0.0
        mean, half = paired_difference(ppo.metrics["rms_depth_error"],
                                       pid.metrics["rms_depth_error"])
        assert mean + half < 0.0


@pytest.mark.slow
def test_a_short_recipe_run_learns(tmp_path):
    """300k steps of the shipped PPO recipe (its YAML, the learning rate decaying over the short
    run): on validation episodes 5000..5049 the deterministic policy must hold depth within
    0.08 m RMS with no α-limit ending, where holding the trim rudder drifts beyond 0.15 m (the
    weight falls and only a controller that integrates holds depth). The bar leaves room for
    seeds and last bits: this run gives 0.046 m, trim_hold 0.230 m."""
    run = train.train("ppo", timesteps=300_000, seed=0, out=tmp_path / "ppo",
                      progress_bar=False, candidates=1)
    learned = train.evaluate(f"ppo={run}", episodes=50, seed=5000)
    trim = train.evaluate("trim_hold", episodes=50, seed=5000)
    assert trim["rms_depth_error_mean"] > 0.15
    assert learned["alpha_limit_rate_mean"] == 0.0
    assert learned["rms_depth_error_mean"] < 0.08


def test_native_vector_env_trains(tmp_path):
    """--vec native: the env's numpy vector env through train.vecenv.GymnasiumVecEnvAdapter."""
    pytest.importorskip("train.vecenv")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = train.train("ppo", timesteps=512, n_envs=2, vec="native", out=tmp_path / "nat",
                          progress_bar=False, eval_every=10_000, checkpoint_every=10_000,
                          candidates=1)
    config = yaml.safe_load((out / "config.yml").read_text())
    assert config["vec"] == "native" and config["total_timesteps"] == 512
    # The EvalCallback's env is the training env's kind: no Monitor under a VecMonitor to warn of.
    assert not [w for w in caught if "VecMonitor" in str(w.message)]
    with pytest.raises(ValueError, match="vec must be one of"):
        train.train("ppo", timesteps=512, vec="subproc", out=tmp_path / "bad")


def test_shipped_agent_follows_the_env_control_period():
    """As a classical controller is designed for the env it is given, "ppo" at the paper's
    240 ms is the shipped agent trained at 240 ms; an agent without one warns."""
    from train.policies import AGENTS_DIR, shipped_folder
    assert shipped_folder("ppo", gym.make("SupercavDepth-v0")) == AGENTS_DIR / "ppo"
    slow = gym.make("SupercavDepth-v0", control_period=0.24)
    assert shipped_folder("ppo", slow) == AGENTS_DIR / "ppo_240ms"
    assert shipped_folder("sac", slow) == AGENTS_DIR / "sac_240ms"
    other = gym.make("SupercavDepth-v0", control_period=0.1)
    with pytest.warns(UserWarning, match="trained at a 0.02 s control period, the env runs at 0.1"):
        assert shipped_folder("sac", other) == AGENTS_DIR / "sac"


def test_shipped_agents_fly_with_their_recipes_opening_limit():
    """Each shipped agent of the 20 ms period, and each of seeds/, loads inside the opening limit
    its recipe's YAML names (PPO's), or bare where the recipe has none (SAC's)."""
    from baselines import OpeningLimit
    from train.config import load_hyperparams
    for algo in ("ppo", "sac"):
        limit = parse_hyperparams(load_hyperparams(algo)).opening_limit
        folders = [AGENTS_DIR / algo, *sorted((AGENTS_DIR / "seeds").glob(f"{algo}_s[0-9]*"))]
        assert len(folders) == 6
        for folder in folders:
            policy = train.load_policy(f"{algo}={folder}")
            if limit is None:
                assert isinstance(policy, SB3Policy), folder
            else:
                assert isinstance(policy, OpeningLimit), folder
                assert (policy.steps, policy.bound) == (limit["flight_steps"], limit["bound"]), \
                    folder


def test_agent_acts_on_one_torch_thread_whatever_the_setting():
    """The network's forward pass runs on PREDICT_THREADS thread(s) with torch set to two
    outside, the setting is restored, and the actions are those of a one-thread run, bit for
    bit, at every batch size up to 12 (some of which differ between one and two threads in
    PyTorch's own matrix product)."""
    import torch

    from train.policies import PREDICT_THREADS

    policy = train.load_policy("ppo").policy  # the network, inside the recipe's opening limit
    assert isinstance(policy, SB3Policy)
    seen = []
    hook = policy.model.policy.action_net.register_forward_hook(
        lambda *_: seen.append(torch.get_num_threads()))
    rng = np.random.default_rng(3)
    batches = [rng.normal(size=(n, 7)).astype(np.float32) for n in range(1, 13)]
    before = torch.get_num_threads()
    try:
        torch.set_num_threads(1)
        alone = [policy.predict(rows)[0] for rows in batches]
        torch.set_num_threads(2)
        shared = [policy.predict(rows)[0] for rows in batches]
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)
        hook.remove()
    assert seen == [PREDICT_THREADS] * 24
    for n, (a, b) in enumerate(zip(alone, shared, strict=True), start=1):
        assert np.array_equal(a, b), n


def _without_wall_time(infos: list[dict]) -> list[dict]:
    """Infos without Monitor's episode wall-clock time ``t`` (it differs between two runs)."""
    return [{k: ({**v, "t": None} if k == "episode" else v) for k, v in i.items()} for i in infos]


def test_fresh_info_dummy_vec_env_equals_sb3s_dummy_vec_env() -> None:
    """The training VecEnv without the per-step deep copy of the infos: the same observations,
    rewards, dones and infos as SB3's DummyVecEnv over autoresets (full random rudder ends
    episodes at the α-limit), and the infos it handed out stay as they were."""
    import copy

    from gymnasium.utils.env_checker import data_equivalence
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from train.dummyvec import FreshInfoDummyVecEnv

    make = [lambda: Monitor(gym.make("SupercavDepth-v0", domain_randomization=True))] * 3
    fresh, reference = FreshInfoDummyVecEnv(make), DummyVecEnv(make)
    fresh.seed(7)
    reference.seed(7)
    assert np.array_equal(fresh.reset(), reference.reset())
    rng = np.random.default_rng(7)
    handed_out, kept, ended = [], [], 0
    for _ in range(400):
        actions = rng.uniform(-1, 1, (3, 1)).astype(np.float32)
        fresh.step_async(actions)
        reference.step_async(actions)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = fresh.step_wait(), reference.step_wait()
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2) and np.array_equal(d1, d2)
        assert data_equivalence(_without_wall_time(i1), _without_wall_time(i2))
        handed_out.append(i1)
        kept.append(copy.deepcopy(i1))
        ended += int(d1.sum())
    assert ended >= 5
    assert all(data_equivalence(a, b) for a, b in zip(handed_out, kept))


def test_nominal_fraction_mixes_nominal_and_randomised_envs(tmp_path):
    """nominal_fraction: the first ⌊f·n⌋ training envs run the nominal vehicle, the others the
    randomised ones, in one VecEnv seeded as one of that size."""
    from train.training import make_vec_env
    venv = make_vec_env(4, {"domain_randomization": True}, seed=7, nominal_envs=2)
    assert venv.num_envs == 4
    parts = venv.venv.parts
    assert [p.num_envs for p in parts] == [2, 2]
    obs = venv.reset()
    nominal = gym.make("SupercavDepth-v0")
    randomised = gym.make("SupercavDepth-v0", domain_randomization=True)
    for i, env in ((0, nominal), (1, nominal), (2, randomised), (3, randomised)):
        np.testing.assert_array_equal(obs[i], env.reset(seed=7 + i)[0])
    assert not np.array_equal(obs[2], nominal.reset(seed=9)[0])
    assert obs.shape == (4, 7)
    obs, rewards, dones, infos = venv.step(np.zeros((4, 1), dtype=np.float32))
    assert obs.shape == (4, 7) and rewards.shape == (4,) and len(infos) == 4
    with pytest.raises(ValueError, match="nominal_fraction"):
        parse_hyperparams({"n_timesteps": 10, "nominal_fraction": 1.5,
                           "env_kwargs": {"domain_randomization": True}})
    with pytest.raises(ValueError, match="domain_randomization"):
        parse_hyperparams({"n_timesteps": 10, "nominal_fraction": 0.5})
    assert parse_hyperparams({"n_timesteps": 10, "n_envs": 5, "nominal_fraction": 0.5,
                              "env_kwargs": {"domain_randomization": True}}).nominal_envs == 2


@pytest.mark.parametrize("bad", [0, -2, 2.5, True, "3"])
def test_frame_stack_must_be_a_positive_int(bad):
    with pytest.raises(ValueError, match=f"frame_stack must be an int >= 1, got {bad!r}"):
        parse_hyperparams({"n_timesteps": 10, "frame_stack": bad})
    assert parse_hyperparams({"n_timesteps": 10}).frame_stack == 1
    assert parse_hyperparams({"n_timesteps": 10, "frame_stack": 4}).frame_stack == 4


@pytest.mark.parametrize("bad, match", [
    ({"steps": 3}, "opening_limit must be a mapping with the keys steps and bound"),
    ([3, 0.4], "opening_limit must be a mapping with the keys steps and bound"),
    ({"steps": 3, "bound": 0.4, "flight": 4}, "opening_limit must be a mapping with the keys"),
    ({"steps": -1, "bound": 0.4}, r"opening_limit: steps must be an int >= 0, got -1"),
    ({"steps": 3, "bound": 2}, r"opening_limit: bound must be a number in \(0, 1\], got 2"),
    ({"steps": 3, "bound": 0.4, "flight_steps": 2},
     r"opening_limit: flight_steps must be an int >= steps \(3\), got 2"),
    ({"steps": 3, "bound": 0.4, "flight_steps": 4.0},
     r"opening_limit: flight_steps must be an int >= steps \(3\), got 4.0"),
])
def test_opening_limit_must_be_steps_and_a_bound(bad, match):
    with pytest.raises(ValueError, match=match):
        parse_hyperparams({"n_timesteps": 10, "opening_limit": bad})
    assert parse_hyperparams({"n_timesteps": 10}).opening_limit is None
    cfg = parse_hyperparams({"n_timesteps": 10, "opening_limit": {"steps": 3, "bound": 0.4}})
    assert cfg.opening_limit == {"steps": 3, "bound": 0.4, "flight_steps": 3}
    assert "opening_limit" not in cfg.algo_kwargs
    cfg = parse_hyperparams({"n_timesteps": 10,
                             "opening_limit": {"steps": 3, "bound": 0.4, "flight_steps": 4}})
    assert cfg.opening_limit == {"steps": 3, "bound": 0.4, "flight_steps": 4}


def test_a_run_with_an_opening_limit_flies_inside_it(tmp_path, tiny_run):
    """A run folder whose config.yml names an opening_limit loads as that OpeningLimit around the
    agent (its model file and its checkpoints alike); the same folder without one loads bare."""
    import shutil

    from baselines import OpeningLimit
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    assert isinstance(train.load_policy(f"ppo={run}"), SB3Policy)
    config = yaml.safe_load((run / "config.yml").read_text())
    config["hyperparams"]["opening_limit"] = {"steps": 2, "bound": 0.25}
    (run / "config.yml").write_text(yaml.safe_dump(config))
    checkpoint = next((run / "checkpoints").glob("rl_model_*_steps.zip"))
    for path in (run, run / "model.zip", checkpoint):
        policy = train.load_policy(f"ppo={path}")
        assert isinstance(policy, OpeningLimit) and isinstance(policy.policy, SB3Policy)
        assert (policy.steps, policy.bound) == (2, 0.25)
    obs = np.tile(gym.make("SupercavDepth-v0").reset(seed=0)[0], (4, 1))
    raw, _ = policy.policy.predict(obs)
    state = None
    for step in range(3):
        action, state = policy.predict(obs, state=state, episode_start=np.full(4, step == 0))
        expected = np.clip(raw, -0.25, 0.25) if step < 2 else raw
        np.testing.assert_array_equal(action, expected)


def test_a_run_with_an_opening_limit_trains_inside_it(tmp_path):
    """Training envs and the EvalCallback's both take the limited opening: their commands pass
    through the same `OpeningLimitVecEnv`, just above the envs."""
    from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
    from stable_baselines3.common.vec_env import unwrap_vec_wrapper

    from train.opening import OpeningLimitVecEnv
    found = {}

    class Look(BaseCallback):
        def _on_step(self) -> bool:
            evaluator = next(c for c in self.locals["callback"].callbacks
                             if isinstance(c, EvalCallback))
            for name, env in (("train", self.training_env), ("eval", evaluator.eval_env)):
                limit = unwrap_vec_wrapper(env, OpeningLimitVecEnv)
                found[name] = None if limit is None else (limit.steps, limit.bound,
                                                          type(limit.venv).__name__)
            return False

    conf = ppo_conf_with_normalised_obs(tmp_path, opening_limit={"steps": 2, "bound": 0.25,
                                                                 "flight_steps": 3})
    train.train("ppo", timesteps=256, n_envs=2, out=tmp_path / "run", progress_bar=False,
                eval_every=10_000, checkpoint_every=10_000, hyperparams_file=conf,
                callbacks=[Look()])
    assert found == {"train": (2, 0.25, "VecMonitor"), "eval": (2, 0.25, "VecMonitor")}
    flown = train.load_policy(f"ppo={tmp_path / 'run'}")  # flight_steps: one command more
    assert (flown.steps, flown.bound) == (3, 0.25)


def test_across_seeds_pairs_each_seed_with_the_pid(tmp_path, tiny_run):
    """run_across_seeds finds seeds/{algo}_s{seed} folders, pairs each with the PID on the same
    episodes and reports the mean over seeds, its t-interval and the worst seed."""
    import shutil

    from train.benchmark import run_across_seeds, seed_agents, seeds_table
    for s in (3, 11):
        shutil.copytree(tiny_run, tmp_path / f"ppo_s{s}")
    (tmp_path / "ppo_s9").mkdir()  # no model: not an agent
    assert [s for s, _ in seed_agents("ppo", 0.02, tmp_path)] == [3, 11]
    assert seed_agents("ppo", 0.24, tmp_path) == []
    rows = run_across_seeds(["ppo", "sac"], ["nominal"], episodes=3, seeds_dir=tmp_path)
    assert len(rows) == 1
    row = rows[0]
    assert row["seeds"] == [3, 11] and row["n_seeds"] == 2
    pid = train.evaluate("pid", episodes=3, seed=0)
    ppo = train.evaluate(f"ppo={tiny_run}", episodes=3, seed=0)
    assert row["reference_rms"] == pytest.approx(pid["rms_depth_error_mean"])
    assert row["per_seed"][0]["rms"] == pytest.approx(ppo["rms_depth_error_mean"])
    assert row["per_seed"][0]["diff"] == pytest.approx(
        ppo["rms_depth_error_mean"] - pid["rms_depth_error_mean"])
    assert row["rms_ci95"] == 0.0  # two identical agents
    assert row["worst_rms"] == pytest.approx(row["rms_mean"])
    assert "| nominal | ppo | 3,11 |" in seeds_table(rows)


def test_the_mode_flags_are_skipped_only_where_no_module_reads_them() -> None:
    """SB3's SAC and PPO MLP policies compute the same whether or not their train/eval flags are
    set, so training skips setting them: a short SAC run inside training's settings
    (`_same_numbers_less_time`) gives the same parameters bit for bit as one outside, and
    leaves the policy's own `set_training_mode` in place; a policy with a Dropout layer keeps
    its flags."""
    import torch
    from stable_baselines3 import PPO, SAC

    from train.training import _mode_blind, _same_numbers_less_time

    def trained(settings: bool) -> list[torch.Tensor]:
        model = SAC("MlpPolicy", gym.make("SupercavDepth-v0"), learning_starts=50, batch_size=32,
                    seed=0, policy_kwargs=dict(net_arch=[16, 16]))
        if settings:
            with _same_numbers_less_time(model):
                assert "set_training_mode" in vars(model.policy)  # the flags are skipped
                model.learn(150)
            assert "set_training_mode" not in vars(model.policy)
        else:
            model.learn(150)
        return [p.detach().clone() for p in model.policy.parameters()]

    assert all(torch.equal(a, b) for a, b in zip(trained(False), trained(True), strict=True))
    sac = SAC("MlpPolicy", gym.make("SupercavDepth-v0"), policy_kwargs=dict(net_arch=[16]))
    ppo = PPO("MlpPolicy", gym.make("SupercavDepth-v0"), policy_kwargs=dict(net_arch=[16]))
    assert _mode_blind(sac.policy) and _mode_blind(ppo.policy)
    action_net = ppo.policy.action_net
    ppo.policy.action_net = torch.nn.Sequential(torch.nn.Dropout(0.1), action_net)
    assert not _mode_blind(ppo.policy)
    # a torch module that reads the flag itself (attention dropout), children and all
    ppo.policy.action_net = torch.nn.Sequential(torch.nn.MultiheadAttention(16, 2, dropout=0.1))
    assert not _mode_blind(ppo.policy)
