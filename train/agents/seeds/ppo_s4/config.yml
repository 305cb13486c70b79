algo: ppo
env_id: SupercavDepth-v0
seed: 4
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
  - 8
  - 9
  kept:
    model: 9
    train_envs_first_reset: 1009000..1009031
    eval_callback_env: 900009
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 4 --out runs/ppo_s4 --no-progress-bar
wall_clock_s: 263.3
candidates:
- folder: candidates/c0
  seed: 8
  wall_clock_s: 245.6
  nominal_rms: 0.031412108048728314
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.05457229026862353
  randomised_alpha_endings: 14
  randomised_near_misses: 36
  nominal_pid_margin: -0.0003586226441242062
  randomised_pid_margin: -0.0210058063699066
- folder: candidates/c1
  seed: 9
  wall_clock_s: 245.7
  nominal_rms: 0.030322857404728246
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.05036892180585003
  randomised_alpha_endings: 10
  randomised_near_misses: 20
  nominal_pid_margin: -0.0012524255001519044
  randomised_pid_margin: -0.02502085802930159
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
