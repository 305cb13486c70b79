"""rl-zoo3: `python -m rl_zoo3.train` on SupercavDepth-v0 with the project's PPO hyperparameter
file (train/hyperparams/ppo.yml) less the keys only `python -m train` knows (``candidates``: one
run; ``opening_limit``: applied by `train.training` and `train.load_policy`), cut down to one tiny
update, then the saved agent reloaded."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("rl_zoo3")
from stable_baselines3 import PPO

pytestmark = pytest.mark.compat

ROOT = Path(__file__).resolve().parents[2]


TRAIN_ONLY_KEYS = ("nominal_fraction", "privileged_critic", "previous_action", "candidates",
                   "opening_limit")
"""`train.config.SPECIAL_KEYS` that rl-zoo3 does not know."""


def test_rl_zoo3_train_ppo(tmp_path: Path) -> None:
    written = yaml.safe_load((ROOT / "train/hyperparams/ppo.yml").read_text())
    recipe = {k: v for k, v in written["SupercavDepth-v0"].items() if k not in TRAIN_ONLY_KEYS}
    conf = tmp_path / "ppo.yml"
    conf.write_text(yaml.safe_dump({"SupercavDepth-v0": recipe}))
    cmd = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "SupercavDepth-v0",
        "--gym-packages", "supercav_env", "--conf-file", str(conf),
        "-n", "256", "--seed", "0", "--device", "cpu", "--num-threads", "1",
        "--eval-freq", "-1", "--log-folder", str(tmp_path), "--verbose", "0",
        # The file's recipe (32 envs x 128 steps, 10 epochs) shrunk to 2 x 128, one epoch:
        # the env_kwargs (domain randomisation, the alpha margin) and the rest stay as written.
        "--hyperparams", "n_envs:2", "n_steps:128", "batch_size:64", "n_epochs:1",
    ]
    run = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300,
                         check=False)  # the assertion below shows its output
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    run_dir = tmp_path / "ppo" / "SupercavDepth-v0_1"
    saved = run_dir / "SupercavDepth-v0.zip"
    assert saved.is_file(), sorted(p.name for p in tmp_path.rglob("*"))
    # rl-zoo3 saved the hyperparameters it used (an OrderedDict): the file's, overrides applied.
    config = dict(yaml.unsafe_load((run_dir / "SupercavDepth-v0" / "config.yml").read_text()))
    assert (config["n_envs"], config["n_steps"], config["n_epochs"]) == (2, 128, 1)
    assert config["env_kwargs"] == written["SupercavDepth-v0"]["env_kwargs"]
    assert config["env_kwargs"]["domain_randomization"]  # the file's randomised vehicles
    # Its Monitor files: the rollout covered whole episodes (a header, a column line, rows).
    episodes = sum(len(f.read_text().splitlines()) - 2 for f in run_dir.glob("*.monitor.csv"))
    assert episodes > 0
    model = PPO.load(saved, device="cpu")
    assert model.num_timesteps == 256
    action, _ = model.predict(np.zeros(7, dtype=np.float32), deterministic=True)
    assert action.shape == (1,) and np.all(np.abs(action) <= 1)
