algo: ppo
env_id: SupercavDepth-v0
seed: 2
n_envs: 32
nominal_envs: 0
vec: native
total_timesteps: 1001472
env_kwargs:
  reward_weights:
    alpha_margin: 0.8
  control_period: 0.24
hyperparams:
  n_envs: 32
  n_timesteps: 1000000.0
  policy: MlpPolicy
  normalize: dict(norm_obs=False, norm_reward=True)
  n_steps: 64
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_5e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0,
    activation_fn=nn.Tanh)
  env_kwargs:
    reward_weights:
      alpha_margin: 0.8
      termination_weight: 1.0
    control_period: 0.24
seeds:
  model: 2
  train_envs_first_reset: 1002000..1002031
  eval_callback_env: 900002
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 2 --conf-file train/hyperparams/ppo_240ms.yml
  --out runs/P240_s2 --no-progress-bar
wall_clock_s: 74.8
