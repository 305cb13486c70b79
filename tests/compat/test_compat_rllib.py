"""RLlib: examples/rllib_ppo.py (PPO on RLlib's new API stack, the env registered with Ray
Tune) for two tiny iterations, through its command line and through its building blocks.

ray[rllib] pins gymnasium exactly, so this runs in a venv of its own (.ci/run: .venv-rllib,
``pip install torch==2.13.0 -e '.[test,rllib]'``); elsewhere it skips."""

from __future__ import annotations

import importlib.util
import math
import re
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("ray.rllib")
import ray

pytestmark = pytest.mark.compat

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "rllib_ppo.py"
BATCH = 200


@pytest.fixture(scope="module")
def rllib_ppo():
    spec = importlib.util.spec_from_file_location("rllib_ppo", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_example_command_line(rllib_ppo, capsys) -> None:
    assert rllib_ppo.main(["--iterations", "2", "--batch", str(BATCH),
                           "--eval-episodes", "1"]) == 0
    out = capsys.readouterr().out
    steps = [float(s) for s in re.findall(r"env steps ([0-9.]+)", out)]
    assert steps == [BATCH, 2 * BATCH], out
    episodes = [float(s) for s in re.findall(r"episodes ([0-9.]+)\n", out)]
    assert episodes and episodes[-1] > 0, out  # RLlib's env runner saw episodes end
    assert re.search(r"benchmark metrics over 1 episodes .*RMS depth error [0-9.]+ m", out), out


def test_ppo_losses_and_module(rllib_ppo) -> None:
    ray.init(num_cpus=1, include_dashboard=False)
    try:
        algo = rllib_ppo.build_config({"episode_time": 1.0}, batch=BATCH, seed=0).build_algo()
        for _ in range(2):
            result = algo.train()
        learner = result["learners"]["default_policy"]
        for key in ("total_loss", "policy_loss", "vf_loss"):
            assert math.isfinite(float(learner[key])), (key, learner[key])
        # episode_time reached RLlib through env_config: 1 s episodes of 50 steps, so two
        # batches of 200 steps hold at least 8 whole episodes, truncations included.
        assert result["env_runners"]["num_episodes_lifetime"] >= 8
        policy = rllib_ppo.RLlibPolicy(algo.get_module())
        action, _ = policy.predict(np.zeros((3, 7), dtype=np.float32))
        assert action.shape == (3, 1) and action.dtype == np.float32
        assert np.all(np.abs(action) <= 1)
        algo.stop()
    finally:
        ray.shutdown()
