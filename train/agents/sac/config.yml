algo: sac
env_id: SupercavDepth-v0
seed: 0
n_envs: 1
vec: dummy
total_timesteps: 60000
env_kwargs:
  reward_weights:
    alpha_margin: 0.8
hyperparams:
  n_envs: 1
  n_timesteps: 60000.0
  policy: MlpPolicy
  normalize: dict(norm_obs=False, norm_reward=False)
  learning_rate: 0.00073
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.02
  train_freq: 8
  gradient_steps: 8
  ent_coef: auto
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-2.0)
  env_kwargs:
    reward_weights:
      alpha_margin: 0.8
seeds:
  model: 0
  train_envs_first_reset: 1000000..1000000
  eval_callback_env: 900000
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 0 --out /tmp/final_sac --no-progress-bar
wall_clock_s: 1058.0
