algo: sac
env_id: SupercavDepth-v0
seed: 0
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
  candidates: 2
  n_envs: 32
  n_timesteps: 1920000.0
  policy: MlpPolicy
  normalize: dict(norm_obs=False, norm_reward=True)
  learning_rate: lin_1e-3
  buffer_size: 1000000
  batch_size: 512
  learning_starts: 10000
  gamma: 0.95
  n_steps: 8
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  target_entropy: -1.0
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-2.0, optimizer_kwargs=dict(foreach=True))
  env_kwargs:
    reward_weights:
      alpha_margin: 0.8
      alpha_weight: 3.0
      termination_weight: 0.02
    domain_randomization: true
seeds:
  candidates:
  - 0
  - 1
  kept:
    model: 0
    train_envs_first_reset: 1000000..1000031
    eval_callback_env: 900000
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 0 --out runs/SK2_s0 --no-progress-bar
wall_clock_s: 29.7
candidates:
- folder: candidates/c0
  seed: 0
  wall_clock_s: 487.7
  nominal_rms: 0.0267993481049964
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.045767606235780876
  randomised_alpha_endings: 2
  randomised_near_misses: 4
  nominal_pid_margin: -0.00479957799704578
  randomised_pid_margin: -0.029517345387319354
- folder: candidates/c1
  seed: 1
  wall_clock_s: 489.7
  nominal_rms: 0.027380489754156075
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04803167811258952
  randomised_alpha_endings: 3
  randomised_near_misses: 7
  nominal_pid_margin: -0.0042148266053709795
  randomised_pid_margin: -0.027326273140475157
chosen: 0
selection:
  first_seed: 800000
  episodes:
    nominal: 100
    randomised: 1000
  rule: 'among the candidates that beat the tuned PID on every scenario''s selection
    episodes (paired 95 % upper bound of the RMS difference below zero; all, if none
    does): fewest near misses (|alpha| above 0.95 alpha_S, endings included), then
    lowest nominal RMS depth error'
