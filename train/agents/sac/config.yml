algo: sac
env_id: SupercavDepth-v0
seed: 3
n_envs: 32
nominal_envs: 0
vec: native
total_timesteps: 1920000
env_kwargs:
  reward_weights:
    alpha_margin: 0.8
    alpha_weight: 3.0
    termination_weight: 0.02
  domain_randomization: true
hyperparams:
  n_envs: 32
  n_timesteps: 1920000.0
  policy: MlpPolicy
  normalize: dict(norm_obs=False, norm_reward=True)
  learning_rate: lin_1e-3
  buffer_size: 1000000
  batch_size: 512
  learning_starts: 10000
  gamma: 0.95
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  target_entropy: -1.0
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-2.0, optimizer_kwargs=dict(foreach=True))
  env_kwargs:
    reward_weights:
      alpha_margin: 0.8
      termination_weight: 0.02
      alpha_weight: 3.0
    domain_randomization: true
  n_steps: 8
seeds:
  model: 3
  train_envs_first_reset: 1003000..1003031
  eval_callback_env: 900003
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 3 --conf-file runs/hp/SR.yml --out runs/SR_s3
  --no-progress-bar
wall_clock_s: 498.8
