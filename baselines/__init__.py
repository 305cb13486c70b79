"""Classical controllers for SupercavDepth-v0: the paper's sign-switching PID law (29)-(30) and
its companions (28), PI and trim hold, all with the stable-baselines3 ``predict`` contract::

    import gymnasium as gym
    import supercav_env
    from baselines import SignSwitchingPID

    env = gym.make("SupercavDepth-v0")
    ctrl = SignSwitchingPID.from_env(env)          # nominal model, tuned default gains
    obs, info = env.reset(seed=0)
    action, state = ctrl.predict(obs, state=None, episode_start=True)
    obs, reward, terminated, truncated, info = env.step(action)
    action, state = ctrl.predict(obs, state=state)   # pass the integrator back

Default gains: ``baselines/gains.json``, written by ``python -m baselines.tune``. Golden
trajectories for the regression test: ``python -m baselines.golden``.
"""

from .controllers import (
    PI, PID, Controller, NominalModel, RelayAmplitudeWarning, RudderAlphaStep, SignSwitchingPID,
    TrimHold, relay_amplitude_bound, rudder_alpha_step,
)

__all__ = [
    "PI", "PID", "Controller", "NominalModel", "RelayAmplitudeWarning", "RudderAlphaStep",
    "SignSwitchingPID", "TrimHold", "relay_amplitude_bound", "rudder_alpha_step",
]
