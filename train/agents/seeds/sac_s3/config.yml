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
  - 6
  - 7
  kept:
    model: 7
    train_envs_first_reset: 1007000..1007031
    eval_callback_env: 900007
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 3 --out runs/SK2_s3 --no-progress-bar
wall_clock_s: 502.6
candidates:
- folder: candidates/c0
  seed: 6
  wall_clock_s: 450.7
  nominal_rms: 0.02884235591826147
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04989339930299627
  randomised_alpha_endings: 5
  randomised_near_misses: 9
  nominal_pid_margin: -0.0029502992403631243
  randomised_pid_margin: -0.025372946347446933
- folder: candidates/c1
  seed: 7
  wall_clock_s: 482.4
  nominal_rms: 0.027652775648680863
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04637865142718705
  randomised_alpha_endings: 0
  randomised_near_misses: 0
  nominal_pid_margin: -0.003697519106561661
  randomised_pid_margin: -0.02900020695703646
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
