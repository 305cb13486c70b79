"""Rendering of SupercavDepth-v0: frames, determinism (rendering changes nothing), the modes."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

import supercav_env  # noqa: F401  (registers the id)
from supercav_env import SupercavDepthEnv, VehicleParams
from supercav_env.render import (
    ALPHA_OK,
    ALPHA_RED,
    ALPHA_WARN,
    CAVITY,
    WETTED,
    SupercavRenderer,
    cavity_radius,
    cavity_size,
    cg_from_nose,
    polygon_mask,
    strip,
    text_mask,
)


def episode(env: gym.Env, seed: int, n_steps: int, render: bool, options=None):
    """Observations, rewards, flags, infos and frames of an episode under seeded random actions
    (from a generator of the test's own, not the env's)."""
    rng = np.random.default_rng(123)
    obs, info = env.reset(seed=seed, options=options)
    out = {"obs": [obs], "reward": [], "flags": [], "info": [info], "frames": []}
    if render:
        out["frames"].append(env.render())
    for _ in range(n_steps):
        action = rng.uniform(-1.0, 1.0, size=1).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        out["obs"].append(obs)
        out["reward"].append(reward)
        out["flags"].append((terminated, truncated))
        out["info"].append(info)
        if render:
            out["frames"].append(env.render())
        if terminated or truncated:
            obs, info = env.reset()
            out["obs"].append(obs)
            out["info"].append(info)
    out["rng_state"] = env.unwrapped.np_random.bit_generator.state
    return out


def test_metadata_declares_the_modes_and_fps_follows_the_control_period() -> None:
    assert SupercavDepthEnv.metadata["render_modes"] == ["human", "rgb_array"]
    assert gym.make("SupercavDepth-v0").metadata["render_fps"] == pytest.approx(50.0)
    paper = gym.make("SupercavDepth-v0", scenario="paper", render_mode="rgb_array")
    assert paper.metadata["render_fps"] == pytest.approx(1 / 0.24)


def test_frames_are_hwc_uint8_and_the_checker_accepts_rgb_array() -> None:
    env = gym.make("SupercavDepth-v0", render_mode="rgb_array")  # passive checker on
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8
    assert frame.shape == (400, 600, 3) and frame.flags.c_contiguous
    frame[:] = 0  # a fresh array each call: writing to it changes no later frame
    assert env.render().any()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from gymnasium.utils.passive_env_checker import env_render_passive_checker
        env_render_passive_checker(env.unwrapped)


def test_different_states_give_different_frames() -> None:
    env = SupercavDepthEnv(render_mode="rgb_array")
    frames = []
    for state in ({}, {"depth": 2.5}, {"theta": 0.02}, {"rudder": 0.1}, {"alpha": 0.02}):
        env.reset(options={"state": state})
        frames.append(env.render())
    for i in range(len(frames)):
        for j in range(i):
            assert not np.array_equal(frames[i], frames[j]), (i, j)
    env.reset(options={"state": {}})
    first = env.render()
    env.step(np.zeros(1, dtype=np.float32))
    assert not np.array_equal(first, env.render())  # time, trace


def test_alpha_gauge_turns_red_above_the_warning_fraction() -> None:
    env = SupercavDepthEnv(render_mode="rgb_array")
    a_s = env.params.alpha_limit

    def colours(alpha: float) -> tuple[bool, bool]:
        env.reset(options={"state": {"alpha": alpha, "theta": alpha}})
        frame = env.render()
        return (bool(np.all(frame == ALPHA_RED, axis=-1)[250:].sum() > 100),
                bool(np.all(frame == ALPHA_OK, axis=-1).sum() > 100))

    assert colours(0.5 * a_s) == (False, True)
    assert colours((ALPHA_WARN - 0.05) * a_s) == (False, True)
    assert colours((ALPHA_WARN + 0.05) * a_s) == (True, False)
    assert colours(-(ALPHA_WARN + 0.05) * a_s) == (True, False)


@pytest.mark.parametrize("kwargs, options", [
    ({}, None),
    ({"observation_noise": 0.05, "domain_randomization": True}, None),
    ({}, {"state": {"depth": 0.3, "theta": 0.02}}),  # broach: a termination and a reset
], ids=["default", "noise_and_randomization", "broach"])
def test_rendering_every_step_changes_nothing(kwargs, options) -> None:
    plain = episode(gym.make("SupercavDepth-v0", **kwargs), 7, 260, render=False, options=options)
    shown = episode(gym.make("SupercavDepth-v0", render_mode="rgb_array", **kwargs), 7, 260,
                    render=True, options=options)
    assert len(shown["frames"]) == len(plain["reward"]) + 1
    assert len(plain["obs"]) == len(shown["obs"])
    for a, b in zip(plain["obs"], shown["obs"]):
        assert a.dtype == b.dtype and np.array_equal(a, b)  # bitwise
    assert plain["reward"] == shown["reward"] and plain["flags"] == shown["flags"]
    assert plain["info"] == shown["info"]
    assert plain["rng_state"] == shown["rng_state"]


def test_render_without_mode_warns_and_returns_none() -> None:
    env = SupercavDepthEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert env.render() is None


def test_render_before_reset_raises() -> None:
    with pytest.raises(RuntimeError, match="reset"):
        SupercavDepthEnv(render_mode="rgb_array").render()


def test_human_without_a_display_raises_a_clear_error(monkeypatch) -> None:
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    with pytest.raises((RuntimeError, gym.error.DependencyNotInstalled),
                       match=r'render_mode="human" needs (a display|pygame)'):
        SupercavDepthEnv(render_mode="human")


def test_human_mode_runs_with_the_dummy_video_driver(monkeypatch) -> None:
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make("SupercavDepth-v0", render_mode="human", episode_time=0.1)
    env.unwrapped.metadata["render_fps"] = 1000.0  # do not sleep in real time
    env.unwrapped._renderer.render_fps = 1000.0
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(1, dtype=np.float32))
        done = terminated or truncated
    assert env.render() is None
    env.close()
    from gymnasium.utils.env_checker import check_env
    check_env(gym.make("SupercavDepth-v0").unwrapped)  # every declared mode, as Gymnasium does


def test_record_video_writes_a_video(tmp_path) -> None:
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make("SupercavDepth-v0", render_mode="rgb_array", episode_time=0.2),
                      str(tmp_path / "videos"), episode_trigger=lambda i: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(1, dtype=np.float32))
        done = terminated or truncated
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


# --- geometry and primitives ----------------------------------------------------------------------
def test_cavity_size_matches_model_md_section_4(params: VehicleParams) -> None:
    r_n, r_max, length = cavity_size(params)
    assert r_n == pytest.approx(9.88e-3, abs=1e-5)
    assert r_max == pytest.approx(0.1177, abs=1e-4)  # R_n sqrt(C_x / sigma) = 117.7 mm
    assert 6.5 <= length <= 7.05  # docs/model.md: 6.5-7.0 m; Garabedian's formula gives 7.01 m
    assert r_max > params.body_radius and length > params.length
    x = np.linspace(0.0, length, 1001)
    r = cavity_radius(x, params)
    assert r.max() == pytest.approx(r_max, rel=1e-5) and r.min() == pytest.approx(r_n)
    assert cavity_radius(np.array([-0.1, length + 0.1]), params).tolist() == [0.0, 0.0]
    assert cg_from_nose(params) == pytest.approx(1.20, abs=1e-3)
    with pytest.raises(ValueError, match="cavitation_number"):
        cavity_size(params.replace(cavitation_number=0.0))


def test_polygon_mask_fills_a_rectangle_and_a_triangle_exactly() -> None:
    mask, box = polygon_mask(np.array([2.0, 7.0, 7.0, 2.0]), np.array([1.0, 1.0, 4.0, 4.0]),
                             10, 10)
    expected = np.zeros((10, 10), dtype=bool)
    expected[1:4, 2:7] = True  # pixel centres in [2, 7) x [1, 4)
    assert np.array_equal(mask, expected)
    assert mask[box].sum() == mask.sum()
    tri, _ = polygon_mask(np.array([0.0, 8.0, 0.0]), np.array([0.0, 8.0, 8.0]), 10, 10)
    assert tri.sum() == 28  # row r holds the columns [0, r): 0 + 1 + ... + 7 (half-open spans)
    off, _ = polygon_mask(np.array([-9.0, -5.0, -5.0]), np.array([0.0, 0.0, 5.0]), 10, 10)
    assert not off.any()


def test_text_mask_and_strip() -> None:
    assert text_mask("AB", 1).shape == (7, 11) and text_mask("A", 2).shape == (14, 10)
    assert np.array_equal(text_mask("depth"), text_mask("DEPTH"))
    assert text_mask("α θ °").any()
    with pytest.raises(ValueError, match="no glyph"):
        text_mask("€")
    frames = [np.zeros((4, 5, 3), np.uint8), np.ones((4, 5, 3), np.uint8)]
    assert strip(frames, gap=2).shape == (4, 12, 3)
    with pytest.raises(ValueError, match="at least one frame"):
        strip([])


def test_renderer_arguments_are_validated(params: VehicleParams) -> None:
    with pytest.raises(ValueError, match="render_mode must be one of"):
        SupercavRenderer(params, 0.06, 2.0, 4.0, 0.02, render_mode="ansi")
    with pytest.raises(ValueError, match="width must be an int >= 300"):
        SupercavRenderer(params, 0.06, 2.0, 4.0, 0.02, width=100)
    with pytest.raises(ValueError, match="episode_time must be a finite number > 0"):
        SupercavRenderer(params, 0.06, 2.0, math.nan, 0.02)
    renderer = SupercavRenderer(params, 0.06, 2.0, 4.0, 0.02, width=800, height=300)
    with pytest.raises(KeyError, match="alpha_peak"):
        renderer.reset({"time": 0.0, "depth": 2.0})
    env = SupercavDepthEnv(render_mode="rgb_array", terminate_on_alpha_limit=False)
    _, info = env.reset(options={"state": {"alpha": 0.03, "theta": 0.03}})  # beyond α_S
    renderer.reset(info)
    frame = renderer.render()
    assert frame.shape == (300, 800, 3)
    assert np.all(frame == WETTED, axis=-1).any() and np.all(frame == CAVITY, axis=-1).any()


def test_long_episodes_scroll_and_keep_a_bounded_history() -> None:
    env = SupercavDepthEnv(render_mode="rgb_array", episode_time=30.0,
                           terminate_on_alpha_limit=False)
    renderer = env._renderer
    env.reset(options={"state": {}})
    _, info = env.reset(options={"state": {}})
    for step in range(800):
        info = {**info, "time": 0.02 * (step + 1)}  # feed the renderer directly: fast
        renderer.record(info)
    assert len(renderer._times) <= renderer._times.maxlen < 800
    assert env.render().shape == (400, 600, 3)
