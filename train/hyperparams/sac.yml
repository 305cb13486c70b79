# SAC on SupercavDepth-v0, rl-baselines3-zoo format (keyed by env id). Used by `python -m train sac`
# and by `python -m rl_zoo3.train --algo sac --env SupercavDepth-v0 --gym-packages supercav_env
# --conf-file train/hyperparams/sac.yml`.
SupercavDepth-v0:
  n_envs: 1
  n_timesteps: !!float 6e4
  policy: 'MlpPolicy'
  # No observation normalisation (the env scales it, see ppo.yml); rewards as they are.
  normalize: "dict(norm_obs=False, norm_reward=False)"
  learning_rate: !!float 7.3e-4
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.02
  train_freq: 8
  gradient_steps: 8
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
  env_kwargs:
    reward_weights: {alpha_margin: 0.8}   # as ppo.yml
