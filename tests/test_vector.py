"""The native vector env against N single envs, and its Gymnasium contract."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence

import supercav_env
from supercav_env import SupercavDepthVectorEnv

FLOAT_KEYS = ("depth", "depth_error", "alpha", "alpha_peak", "theta", "omega", "rudder",
              "rudder_command", "weight", "speed", "time")


def _pair(n: int, **kwargs):
    native = gym.make_vec("SupercavDepth-v0", num_envs=n, **kwargs)
    sync = gym.make_vec("SupercavDepth-v0", num_envs=n, vectorization_mode="sync", **kwargs)
    return native, sync


def _compare(native, sync, steps: int, amplitude: float, seed: int = 3) -> tuple[float, int]:
    """Max difference of rewards and float infos over a run with random actions, and the
    number of episodes that ended (so the run crosses autoresets)."""
    o1, i1 = native.reset(seed=seed)
    o2, i2 = sync.reset(seed=seed)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(seed)
    worst, ended = 0.0, 0
    for _ in range(steps):
        a = rng.uniform(-amplitude, amplitude, (native.num_envs, 1)).astype(np.float32)
        r1, r2 = native.step(a), sync.step(a)
        np.testing.assert_array_equal(r1[2], r2[2])
        np.testing.assert_array_equal(r1[3], r2[3])
        np.testing.assert_array_equal(r1[4]["termination"], r2[4]["termination"])
        assert r1[4]["termination"].dtype == r2[4]["termination"].dtype == np.int64
        np.testing.assert_allclose(r1[0], r2[0], rtol=0, atol=2e-6)  # float32 rounding only
        worst = max(worst, float(np.abs(r1[1] - r2[1]).max()))
        for key in FLOAT_KEYS:
            worst = max(worst, float(np.abs(r1[4][key] - r2[4][key]).max()))
        for key in ("depth", "alpha", "rudder_rate", "termination"):
            worst = max(worst, float(np.abs(r1[4]["reward_terms"][key]
                                            - r2[4]["reward_terms"][key]).max()))
        ended += int(r1[2].sum() + r1[3].sum())
    return worst, ended


def test_make_vec_returns_the_native_vector_env() -> None:
    envs = gym.make_vec("SupercavDepth-v0", num_envs=4)
    assert isinstance(envs, SupercavDepthVectorEnv)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert envs.autoreset_mode == gym.vector.AutoresetMode.NEXT_STEP  # as SyncVectorEnv has it
    assert envs.observation_space.shape == (4, 7) and envs.action_space.shape == (4, 1)
    assert envs.single_observation_space == supercav_env.SupercavDepthEnv().observation_space


@pytest.mark.parametrize("amplitude", [0.3, 1.0])
def test_same_trajectories_as_single_envs_across_autoresets(amplitude: float) -> None:
    """Seeds s + i, the same actions: equal to SyncVectorEnv of single envs within 1e-12,
    over enough steps that episodes end (by α-limit with full random rudder) and restart."""
    native, sync = _pair(8)
    worst, ended = _compare(native, sync, 450, amplitude)
    assert worst <= 1e-12
    assert ended >= 16


def test_the_default_configuration_gives_the_single_envs_bits() -> None:
    """One compiled step for a vehicle alone (a batch of one) and in a
    batch (the one-call step): the native env equals SyncVectorEnv of single envs bit for bit,
    observations, rewards, ends and float infos, over autoresets and α-limit endings."""
    native, sync = _pair(8)
    np.testing.assert_array_equal(native.reset(seed=5)[0], sync.reset(seed=5)[0])
    rng = np.random.default_rng(5)
    ended = alpha_limit = 0
    for _ in range(450):
        a = rng.uniform(-1.0, 1.0, (8, 1)).astype(np.float32)
        r1, r2 = native.step(a), sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        for key in FLOAT_KEYS:
            np.testing.assert_array_equal(r1[4][key], r2[4][key])
        ended += int(r1[2].sum() + r1[3].sum())
        alpha_limit += int(np.sum(r1[4]["termination"] == 1))  # TERMINATION_CAUSES[1]
    assert ended >= 16 and alpha_limit >= 8


def test_same_trajectories_with_the_padding_vehicles() -> None:
    """num_envs a multiple of 512 runs with idle padding vehicles (cache-set stride): the
    user still sees exactly num_envs vehicles, equal to single envs, across autoresets."""
    native, sync = _pair(512)
    assert native.unwrapped._m == 520
    worst, ended = _compare(native, sync, 40, 1.0)
    assert worst <= 1e-12 and ended >= 100
    obs, infos = native.reset(seed=1, options={"reset_mask": np.arange(512) % 2 == 0})
    assert obs.shape == (512, 7) and infos["depth"].shape == (512,)


def test_same_trajectories_with_noise_and_at_paper_sampling() -> None:
    native, sync = _pair(4, observation_noise=0.02, control_period=0.24)
    worst, ended = _compare(native, sync, 60, 0.5)
    assert worst <= 1e-12 and ended >= 8


def _assert_same_bits(native, sync, steps: int, amplitude: float, seed: int) -> tuple[int, int]:
    """Every returned array equal bit for bit over ``steps`` random actions; the number of
    episodes that ended and of α-limit endings."""
    np.testing.assert_array_equal(native.reset(seed=seed)[0], sync.reset(seed=seed)[0])
    rng = np.random.default_rng(seed)
    ended = alpha_limit = 0
    for _ in range(steps):
        a = rng.uniform(-amplitude, amplitude, (native.num_envs, 1)).astype(np.float32)
        r1, r2 = native.step(a), sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        for key in FLOAT_KEYS:
            np.testing.assert_array_equal(r1[4][key], r2[4][key])
        np.testing.assert_array_equal(r1[4]["termination"], r2[4]["termination"])
        ended += int(r1[2].sum() + r1[3].sum())
        alpha_limit += int(np.sum(r1[4]["termination"] == 1))  # TERMINATION_CAUSES[1]
    return ended, alpha_limit


@pytest.mark.parametrize("scenario", ["nominal", "booster"])
def test_domain_randomization_gives_the_single_envs_bits(scenario: str) -> None:
    """Under domain randomisation every vehicle has its own plant, noise and delay, drawn at
    each reset from its own stream: the native env (one compiled step for the nominal
    scenario's single ramp segment, the general path for the booster's) equals SyncVectorEnv of
    single envs bit for bit, over autoresets and α-limit endings."""
    native, sync = _pair(6, domain_randomization=True, scenario=scenario)
    assert native.unwrapped._fast == (scenario == "nominal")
    ended, alpha_limit = _assert_same_bits(native, sync, 400, 1.0, seed=7)
    assert ended >= 12 and alpha_limit >= 6
    ended, _ = _assert_same_bits(native, sync, 250, 0.2, seed=8)  # episodes that run out
    assert ended >= 6


def test_reset_options_apply_to_every_vehicle_and_autoreset() -> None:
    envs = gym.make_vec("SupercavDepth-v0", num_envs=3)
    obs, infos = envs.reset(seed=0, options={"state": {"depth": 2.4}})
    np.testing.assert_allclose(infos["depth"], 2.4)
    assert infos["_depth"].all()
    ones = np.ones((3, 1), np.float32)
    for _ in range(10):
        obs, rew, term, trunc, infos = envs.step(ones)  # full rudder: α-limit
        if term.all():
            break
    assert list(supercav_env.termination_name(infos["termination"])) == ["alpha_limit"] * 3
    obs, rew, term, trunc, infos = envs.step(ones)
    np.testing.assert_allclose(infos["depth"], 2.4)  # restarted from the same option
    np.testing.assert_array_equal(rew, 0.0)
    assert not term.any() and list(infos["termination"]) == [0] * 3


def test_seeding_is_reproducible_and_per_vehicle() -> None:
    a = gym.make_vec("SupercavDepth-v0", num_envs=3)
    b = gym.make_vec("SupercavDepth-v0", num_envs=3)
    oa, _ = a.reset(seed=[5, 6, 7])
    ob, _ = b.reset(seed=5)
    assert data_equivalence(oa, ob)
    single = supercav_env.SupercavDepthEnv()
    for i in range(3):
        np.testing.assert_array_equal(single.reset(seed=5 + i)[0], oa[i])


@pytest.mark.parametrize("actions, message", [
    (np.full((2, 1), np.nan, np.float32), "actions must be finite"),
    (np.zeros((3, 1), np.float32), r"actions must have shape \(2, 1\), got shape \(3, 1\)"),
])
def test_bad_actions_raise(actions, message: str) -> None:
    envs = gym.make_vec("SupercavDepth-v0", num_envs=2)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        envs.step(actions)


def test_bad_arguments_raise() -> None:
    with pytest.raises(ValueError, match="num_envs must be >= 1"):
        SupercavDepthVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="control_period"):
        SupercavDepthVectorEnv(num_envs=2, control_period=-1.0)
    envs = SupercavDepthVectorEnv(num_envs=2)
    with pytest.raises(ValueError, match="seed must be an int, None or a list of 2 seeds"):
        envs.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match=r"unknown reset option\(s\)"):
        envs.reset(options={"low": 0})


def test_the_one_call_step_equals_the_general_path_bit_for_bit() -> None:
    """The default configuration steps in one compiled call (``kernels.step_batch``); the general path
    (Plant.step, then Task.step) must give the very same bits, autoresets included."""
    fast = gym.make_vec("SupercavDepth-v0", num_envs=6)
    general = gym.make_vec("SupercavDepth-v0", num_envs=6)
    assert fast.unwrapped._fast
    general.unwrapped._fast = False
    o1, _ = fast.reset(seed=4)
    o2, _ = general.reset(seed=4)
    rng = np.random.default_rng(4)
    ended = 0
    for _ in range(300):
        a = rng.uniform(-1.0, 1.0, (6, 1)).astype(np.float32)
        r1, r2 = fast.step(a), general.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        assert data_equivalence(r1[4], r2[4])
        ended += int(r1[2].sum())
    assert ended >= 20


def test_returned_observations_and_infos_stay_as_returned() -> None:
    """What a step or reset returned is the caller's: later steps (with autoresets) and partial
    resets leave it alone, and writing into a returned info does not reach the env."""
    envs = gym.make_vec("SupercavDepth-v0", num_envs=4)
    returned, kept = [], []
    for out in [envs.reset(seed=0)] + [envs.step(np.full((4, 1), 1.0, np.float32))
                                        for _ in range(12)]:  # full rudder: α-limit, autoreset
        returned.append(out)
        kept.append(copy.deepcopy(out))
    assert any(out[2].any() for out in returned[1:])
    obs, _ = envs.reset(options={"reset_mask": np.array([True, False, True, False])})
    np.testing.assert_array_equal(obs[[1, 3]], returned[-1][0][[1, 3]])
    for out, copied in zip(returned, kept):
        assert data_equivalence(out, copied)
    returned[-1][-1]["alpha"][:] = 1.0
    returned[-1][-1]["depth"][:] = 100.0
    after = envs.step(np.zeros((4, 1), np.float32))
    assert np.abs(after[-1]["alpha"]).max() < envs.unwrapped.params.alpha_limit
    assert np.abs(after[-1]["depth"] - 2.0).max() < 1.0


def test_every_compiled_kernel_lives_in_the_kernels_module() -> None:
    """numba checks a cached kernel against its own file only, so a kernel that calls one in
    another module would keep stale code after an edit there: all of them are in one module."""
    import importlib
    import pkgutil

    from numba.core.registry import CPUDispatcher

    found = []
    for info in pkgutil.iter_modules(supercav_env.__path__):
        module = importlib.import_module(f"supercav_env.{info.name}")
        for name, value in vars(module).items():
            if isinstance(value, CPUDispatcher):
                found.append((info.name, name, value.py_func.__module__))
    assert found and all(origin == "supercav_env.kernels" for _, _, origin in found), found
    assert {"step_physics", "step_task", "step_batch"} <= {n for m, n, _ in found if m == "kernels"}


def test_every_plant_hands_the_compiled_step_matrices_of_one_type() -> None:
    """The nominal vector env, the randomised one and the single env (its plant's stacks of
    one) pass their step matrices with the same numba types (read-only, C order), so the step
    kernels compile once for all of them."""
    import numba

    nominal = gym.make_vec("SupercavDepth-v0", num_envs=3).unwrapped
    randomised = gym.make_vec("SupercavDepth-v0", num_envs=3, domain_randomization=True).unwrapped
    single = gym.make("SupercavDepth-v0").unwrapped
    types = [tuple(numba.typeof(m) for m in matrices) for matrices in
             (nominal._matrices, randomised._matrices, single.plant.stacked_matrices)]
    assert types[0] == types[1] == types[2], types
    assert all(t.layout == "C" and not t.mutable for t in types[0]), types[0]
    randomised.reset(seed=0)  # the per-vehicle stacks are written through their own arrays
    assert not np.array_equal(randomised._matrices.PT[0], randomised._matrices.PT[1])


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_a_reset_mask_of_no_vehicle_changes_nothing(noise: float) -> None:
    envs = gym.make_vec("SupercavDepth-v0", num_envs=3, observation_noise=noise)
    first, _ = envs.reset(seed=0)
    obs, infos = envs.reset(options={"reset_mask": np.zeros(3, dtype=bool)})
    np.testing.assert_array_equal(obs, first)
    assert not infos["_depth"].any()


@pytest.mark.parametrize("mode", ["vector_entry_point", "sync"])
def test_infos_are_fixed_dtype_numeric_arrays(mode: str) -> None:
    """Every info, in the native vector env and under SyncVectorEnv alike, is a numeric array of
    one dtype per key (bool masks), so torch.as_tensor takes each as it is."""
    import torch

    envs = gym.make_vec("SupercavDepth-v0", num_envs=4, vectorization_mode=mode)
    seen = []
    _, infos = envs.reset(seed=0)
    seen.append(infos)
    for _ in range(12):  # full rudder: every vehicle ends by the α-limit, then autoresets
        seen.append(envs.step(np.ones((4, 1), np.float32))[4])

    def leaves(d, prefix=""):
        for key, value in d.items():
            if isinstance(value, dict):
                yield from leaves(value, prefix + key + ".")
            else:
                yield prefix + key, value

    dtypes = {}
    for infos in seen:
        for key, value in leaves(infos):
            assert isinstance(value, np.ndarray) and value.shape == (4,), key
            kind = "b" if key.rsplit(".", 1)[-1].startswith("_") else ("i" if key == "termination"
                                                                         else "f")
            assert value.dtype.kind == kind, (key, value.dtype)
            assert dtypes.setdefault(key, value.dtype) == value.dtype, key
            torch.as_tensor(value)
    codes = np.concatenate([i["termination"] for i in seen])
    assert set(supercav_env.termination_name(codes)) == {"none", "alpha_limit"}
