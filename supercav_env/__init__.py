"""supercav-env: depth control of a supercavitating vehicle as a Gymnasium environment.

Importing the package registers ``SupercavDepth-v0`` (idempotently)::

    import gymnasium as gym
    import supercav_env

    env = gym.make("SupercavDepth-v0")
    envs = gym.make_vec("SupercavDepth-v0", num_envs=1024)  # native numpy vector env
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

import gymnasium as gym

from . import _kernel_cache

_kernel_cache.drop_stale()  # before any kernel module is imported (see _kernel_cache)

from .env import SupercavDepthEnv  # noqa: E402
from .params import VehicleParams  # noqa: E402
from .task import TERMINATION_CAUSES, termination_name  # noqa: E402
from .vector import SupercavDepthVectorEnv  # noqa: E402

try:
    __version__ = version("supercav-env")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

ENV_ID = "SupercavDepth-v0"

__all__ = [
    "ENV_ID", "TERMINATION_CAUSES", "SupercavDepthEnv", "SupercavDepthVectorEnv", "VehicleParams",
    "register_envs", "termination_name", "__version__",
]


def register_envs() -> None:
    """Register the environment ids with Gymnasium; calling it again changes nothing."""
    if ENV_ID not in gym.registry:
        gym.register(
            id=ENV_ID,
            entry_point="supercav_env.env:SupercavDepthEnv",
            vector_entry_point="supercav_env.vector:SupercavDepthVectorEnv",
        )


register_envs()
