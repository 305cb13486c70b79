algo: sac
env_id: SupercavDepth-v0
seed: 3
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
  - 6
  - 7
  kept:
    model: 6
    train_envs_first_reset: 1006000..1006031
    eval_callback_env: 900006
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 3 --out runs/SC/L2_s3 --no-progress-bar
wall_clock_s: 197.2
candidates:
- folder: candidates/c0
  seed: 6
  wall_clock_s: 190.5
  nominal_rms: 0.027775155876729327
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04727915296021055
  randomised_alpha_endings: 0
  randomised_near_misses: 1
  nominal_pid_margin: -0.003921796220427166
  randomised_pid_margin: -0.028043719352897005
- folder: candidates/c1
  seed: 7
  wall_clock_s: 191.3
  nominal_rms: 0.02735546037640505
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.046444799147636474
  randomised_alpha_endings: 0
  randomised_near_misses: 4
  nominal_pid_margin: -0.004409924477280727
  randomised_pid_margin: -0.028921436273886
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
