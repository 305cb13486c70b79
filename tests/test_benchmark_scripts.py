"""The benchmark scripts build what they time from the shipped recipes (they run outside the test
suite, so a recipe option one of them does not know would otherwise go unnoticed)."""

import importlib.util
from pathlib import Path

import pytest

import supercav_env

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def load_script(name: str):
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_learner_cost_builds_the_shipped_recipes_training_env(algo):
    learner_cost = load_script("learner_cost")
    cfg = learner_cost._recipe(algo)
    venv = learner_cost._venv(cfg, supercav_env.ENV_ID, seed=0)
    try:
        assert venv.num_envs == cfg.n_envs
    finally:
        venv.close()
