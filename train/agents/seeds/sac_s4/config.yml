algo: sac
env_id: SupercavDepth-v0
seed: 4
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
  - 8
  - 9
  kept:
    model: 9
    train_envs_first_reset: 1009000..1009031
    eval_callback_env: 900009
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 4 --out runs/SK2_s4 --no-progress-bar
wall_clock_s: 489.4
candidates:
- folder: candidates/c0
  seed: 8
  wall_clock_s: 476.3
  nominal_rms: 0.031083278314721564
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.05005661585597555
  randomised_alpha_endings: 4
  randomised_near_misses: 6
  nominal_pid_margin: -0.00030521437226507645
  randomised_pid_margin: -0.025283541469611884
- folder: candidates/c1
  seed: 9
  wall_clock_s: 475.7
  nominal_rms: 0.027478172540951112
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.047269112656316566
  randomised_alpha_endings: 0
  randomised_near_misses: 0
  nominal_pid_margin: -0.004014501906210572
  randomised_pid_margin: -0.028090184290540623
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
