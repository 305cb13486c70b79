"""The registered environment ids: the default task and one id per benchmark scenario.

Each id is ``SupercavDepthEnv`` with fixed keyword arguments (as Gymnasium registers
CartPole-v0 and -v1), so every scenario of the benchmark is something a user can ``gym.make``:

=================================  ===========================  ===============================
id                                 benchmark scenario           keyword arguments
=================================  ===========================  ===============================
``SupercavDepth-v0``               ``nominal``                  none (the default task)
``SupercavDepthRandomized-v0``     ``randomised``               ``domain_randomization=True``
``SupercavDepthBooster-v0``        ``booster``                  ``scenario="booster"``
``SupercavDepthPaperSampling-v0``  ``paper_sampling``           ``control_period=0.24``
``SupercavDepthPaper-v0``          (Section 4 in full)          ``scenario="paper"``
=================================  ===========================  ===============================

Keyword arguments given to ``gym.make`` override the id's.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

ENV_ID = "SupercavDepth-v0"
"""The default task's id."""
ENV_KWARGS: dict[str, dict[str, Any]] = {
    ENV_ID: {},
    "SupercavDepthRandomized-v0": {"domain_randomization": True},
    "SupercavDepthBooster-v0": {"scenario": "booster"},
    "SupercavDepthPaperSampling-v0": {"control_period": 0.24},
    "SupercavDepthPaper-v0": {"scenario": "paper"},
}
"""Every registered id and its keyword arguments."""
SCENARIO_IDS = {
    "nominal": ENV_ID,
    "randomised": "SupercavDepthRandomized-v0",
    "booster": "SupercavDepthBooster-v0",
    "paper_sampling": "SupercavDepthPaperSampling-v0",
}
"""The benchmark's scenarios, in table order: name → registered id."""


def register_envs() -> None:
    """Register every id with Gymnasium; calling it again changes nothing."""
    for env_id, kwargs in ENV_KWARGS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="supercav_env.env:SupercavDepthEnv",
                vector_entry_point="supercav_env.vector:SupercavDepthVectorEnv",
                kwargs=dict(kwargs),
            )
