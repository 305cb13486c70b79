algo: sac
env_id: SupercavDepth-v0
seed: 33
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
  - 66
  - 67
  kept:
    model: 67
    train_envs_first_reset: 1067000..1067031
    eval_callback_env: 900067
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 33 --out runs/sac_s33 --no-progress-bar
wall_clock_s: 181.4
candidates:
- folder: candidates/c0
  seed: 66
  wall_clock_s: 174.3
  nominal_rms: 0.02815343356427941
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04683379356397822
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  nominal_pid_margin: -0.0035400911701024165
  randomised_pid_margin: -0.028483547047513443
- folder: candidates/c1
  seed: 67
  wall_clock_s: 174.8
  nominal_rms: 0.026784738533270094
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04567289215304365
  randomised_alpha_endings: 0
  randomised_near_misses: 1
  nominal_pid_margin: -0.004943614877138668
  randomised_pid_margin: -0.029695071367867056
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
