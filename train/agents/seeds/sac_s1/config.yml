algo: sac
env_id: SupercavDepth-v0
seed: 1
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
  - 2
  - 3
  kept:
    model: 3
    train_envs_first_reset: 1003000..1003031
    eval_callback_env: 900003
resumed_from: null
resumed_at_timesteps: null
command: python -m train sac --seed 1 --out runs/SK2_s1 --no-progress-bar
wall_clock_s: 19.8
candidates:
- folder: candidates/c0
  seed: 2
  wall_clock_s: 487.7
  nominal_rms: 0.02892999130035796
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.047683635950150946
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  nominal_pid_margin: -0.002501402025861821
  randomised_pid_margin: -0.02767726626224615
- folder: candidates/c1
  seed: 3
  wall_clock_s: 498.8
  nominal_rms: 0.029552933466192227
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.052477844136096664
  randomised_alpha_endings: 0
  randomised_near_misses: 1
  nominal_pid_margin: -0.001686805530277802
  randomised_pid_margin: -0.022925506504182055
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
