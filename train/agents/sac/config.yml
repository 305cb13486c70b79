algo: sac
env_id: SupercavDepth-v0
seed: 28
n_envs: 32
nominal_envs: 8
vec: native
total_timesteps: 1920000
env_kwargs:
  reward_weights:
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
    domain_randomization:
      observation_delay: 2
seeds:
  candidates:
  - 56
  - 57
  kept:
    model: 57
    train_envs_first_reset: 1057000..1057031
    eval_callback_env: 900057
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 28 --out runs/sac_s28 --no-progress-bar
wall_clock_s: 542.0
candidates:
- folder: candidates/c0
  seed: 56
  wall_clock_s: 528.0
  nominal_rms: 0.03101782485320335
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.05273066304844178
  randomised_alpha_endings: 1
  randomised_near_misses: 2
  nominal_pid_margin: -0.00025859286504686745
  randomised_pid_margin: -0.02257975464228856
- folder: candidates/c1
  seed: 57
  wall_clock_s: 531.0
  nominal_rms: 0.02768523589590919
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.046044470845785425
  randomised_alpha_endings: 0
  randomised_near_misses: 0
  nominal_pid_margin: -0.004032550639773673
  randomised_pid_margin: -0.029302435246038518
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
