# SAC at the paper's 240 ms control period (the benchmark's paper_sampling scenario, the nominal
# vehicle), rl-baselines3-zoo format. `python -m train sac --conf-file
# train/hyperparams/sac_240ms.yml` makes `train/agents/sac_240ms/`. sac.yml with 16 envs,
# 480k steps (30 000 gradient steps), and, as ppo_240ms.yml, the nominal vehicle and the full
# termination penalty. Every run at this period: docs/agents.md.
SupercavDepth-v0:
  n_envs: 16
  n_timesteps: !!float 4.8e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: lin_1e-3
  buffer_size: 1000000
  batch_size: 1024
  learning_starts: 10000
  # A horizon of about 20 steps (4.8 s), the episode's 17: with γ 0.99 (24 s) and the target
  # entropy of −3 no seed beat the PID here, with both changes every seed tried does.
  gamma: 0.95
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  # The default −1 for one action dimension. At −3 (a pre-tanh σ of about 0.012) the 20 ms
  # runs had stopped exploring by 400k steps.
  target_entropy: -1.0
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0, optimizer_kwargs=dict(foreach=True))"
  env_kwargs:
    reward_weights: {alpha_margin: 0.8, termination_weight: 1.0}
    control_period: 0.24
