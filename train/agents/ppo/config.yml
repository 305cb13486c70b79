algo: ppo
env_id: SupercavDepth-v0
seed: 78
n_envs: 32
nominal_envs: 0
vec: native
total_timesteps: 2007040
env_kwargs:
  reward_weights:
    depth_linear: 0.2
    alpha_margin: 0.8
    alpha_weight: 3.0
    termination_weight: 0.02
  domain_randomization: true
hyperparams:
  candidates: 2
  opening_limit:
    steps: 3
    bound: 0.4
    flight_steps: 4
  n_envs: 32
  n_timesteps: 2000000.0
  policy: MlpPolicy
  normalize: dict(norm_obs=False, norm_reward=True)
  n_steps: 256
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
      depth_linear: 0.2
    domain_randomization: true
seeds:
  candidates:
  - 156
  - 157
  kept:
    model: 157
    train_envs_first_reset: 1157000..1157031
    eval_callback_env: 900157
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 78 --out runs/ppo_s78 --no-progress-bar
wall_clock_s: 143.4
candidates:
- folder: candidates/c0
  seed: 156
  wall_clock_s: 132.6
  nominal_rms: 0.030328742917889322
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.05044583624044034
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  nominal_pid_margin: -0.0013412199211249025
  randomised_pid_margin: -0.024857927678066
- folder: candidates/c1
  seed: 157
  wall_clock_s: 125.3
  nominal_rms: 0.028118121716959835
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.047225673407525946
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  nominal_pid_margin: -0.003719090918327024
  randomised_pid_margin: -0.028063985224908536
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
