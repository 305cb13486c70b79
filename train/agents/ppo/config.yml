algo: ppo
env_id: SupercavDepth-v0
seed: 3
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
  candidates: 3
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
  - 9
  - 10
  - 11
  kept:
    model: 9
    train_envs_first_reset: 1009000..1009031
    eval_callback_env: 900009
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 3 --out runs/K3_s3 --no-progress-bar
wall_clock_s: 61.9
candidates:
- folder: candidates/c0
  seed: 9
  wall_clock_s: 141.0
  nominal_rms: 0.02922399827718898
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.002549430194779906
  randomised_rms: 0.047810919197892446
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  randomised_pid_margin: -0.027514138889007174
- folder: candidates/c1
  seed: 10
  wall_clock_s: 217.2
  nominal_rms: 0.028868511383117586
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.002940111873167527
  randomised_rms: 0.049771613340236796
  randomised_alpha_endings: 5
  randomised_near_misses: 19
  randomised_pid_margin: -0.025661475499654147
- folder: candidates/c2
  seed: 11
  wall_clock_s: 217.6
  nominal_rms: 0.031332678800051895
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.00010825519291504041
  randomised_rms: 0.0496650531513682
  randomised_alpha_endings: 1
  randomised_near_misses: 8
  randomised_pid_margin: -0.025711184367471978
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
