algo: ppo
env_id: SupercavDepth-v0
seed: 36
n_envs: 32
nominal_envs: 0
vec: native
total_timesteps: 2002944
env_kwargs:
  reward_weights:
    alpha_margin: 0.8
    alpha_weight: 3.0
    termination_weight: 0.02
  domain_randomization: true
hyperparams:
  candidates: 2
  n_envs: 32
  n_timesteps: 2000000.0
  policy: MlpPolicy
  normalize: dict(norm_obs=False, norm_reward=True)
  n_steps: 128
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_7e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0,
    activation_fn=nn.Tanh)
  env_kwargs:
    reward_weights:
      alpha_margin: 0.8
      alpha_weight: 3.0
      termination_weight: 0.02
    domain_randomization: true
seeds:
  candidates:
  - 72
  - 73
  kept:
    model: 73
    train_envs_first_reset: 1073000..1073031
    eval_callback_env: 900073
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 36 --out runs/ppo_s36 --no-progress-bar
wall_clock_s: 259.2
candidates:
- folder: candidates/c0
  seed: 72
  wall_clock_s: 235.5
  nominal_rms: 0.030664923208082825
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.048087340801281575
  randomised_alpha_endings: 2
  randomised_near_misses: 5
  nominal_pid_margin: -0.0005810422178429634
  randomised_pid_margin: -0.027261228566753698
- folder: candidates/c1
  seed: 73
  wall_clock_s: 241.0
  nominal_rms: 0.028584682640687867
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04644991965969379
  randomised_alpha_endings: 0
  randomised_near_misses: 3
  nominal_pid_margin: -0.0030891145044953496
  randomised_pid_margin: -0.028894259192568328
chosen: 1
selection:
  first_seed: 800000
  episodes:
    nominal: 100
    randomised: 1000
  rule: 'among the candidates that beat the tuned PID on every scenario''s selection
    episodes (paired 95 % upper bound of the RMS difference below zero; all, if none
    does): fewest near misses (|alpha| above 0.95 alpha_S, endings included), then
    lowest nominal RMS depth error'
