"""supercav-env: depth control of a supercavitating vehicle as a Gymnasium environment.

Importing the package registers ``SupercavDepth-v0`` and one id per benchmark scenario
(`supercav_env.registration`), idempotently::

    import gymnasium as gym
    import supercav_env

    env = gym.make("SupercavDepth-v0")
    envs = gym.make_vec("SupercavDepth-v0", num_envs=1024)  # native numpy vector env
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from .env import SupercavDepthEnv
from .params import VehicleParams
from .registration import ENV_ID, ENV_KWARGS, SCENARIO_IDS, register_envs
from .task import TERMINATION_CAUSES, termination_name
from .vector import SupercavDepthVectorEnv

try:
    __version__ = version("supercav-env")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "ENV_ID", "ENV_KWARGS", "SCENARIO_IDS", "TERMINATION_CAUSES", "SupercavDepthEnv",
    "SupercavDepthVectorEnv", "VehicleParams", "register_envs", "termination_name", "__version__",
]

register_envs()
