algo: sac
env_id: SupercavDepth-v0
seed: 4
n_envs: 32
nominal_envs: 8
vec: native
total_timesteps: 1920000
env_kwargs:
  reward_weights:
    depth_linear: 0.2
    alpha_margin: 0.8
    alpha_weight: 3.0
    termination_weight: 0.02
  domain_randomization:
    observation_delay: 2
hyperparams:
  candidates: 2
  n_envs: 32
  nominal_fraction: 0.25
  n_timesteps: 1920000.0
  policy: MlpPolicy
  normalize: dict(norm_obs=False, norm_reward=True)
  learning_rate: lin_1e-3
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.95
  n_steps: 8
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  target_entropy: -1.0
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-2.0, optimizer_kwargs=dict(fused=True))
  env_kwargs:
    reward_weights:
      alpha_margin: 0.8
      alpha_weight: 3.0
      termination_weight: 0.02
      depth_linear: 0.2
    domain_randomization:
      observation_delay: 2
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
command: python -m train sac --seed 4 --out runs/SC/L2_s4 --no-progress-bar
wall_clock_s: 200.4
candidates:
- folder: candidates/c0
  seed: 8
  wall_clock_s: 193.4
  nominal_rms: 0.03025728640720748
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04890407892088931
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  nominal_pid_margin: -0.0011239981084570296
  randomised_pid_margin: -0.026432626754386495
- folder: candidates/c1
  seed: 9
  wall_clock_s: 192.1
  nominal_rms: 0.02895497379588158
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04884068647934816
  randomised_alpha_endings: 0
  randomised_near_misses: 0
  nominal_pid_margin: -0.002753868564910455
  randomised_pid_margin: -0.026499129341471646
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
