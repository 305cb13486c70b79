algo: ppo
env_id: SupercavDepth-v0
seed: 3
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
  - 6
  - 7
  kept:
    model: 7
    train_envs_first_reset: 1007000..1007031
    eval_callback_env: 900007
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 3 --out runs/ppo_s3 --no-progress-bar
wall_clock_s: 148.3
candidates:
- folder: candidates/c0
  seed: 6
  wall_clock_s: 130.6
  nominal_rms: 0.030337681289905164
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.050228958259757
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  nominal_pid_margin: -0.0013784026550556971
  randomised_pid_margin: -0.025066474610364896
- folder: candidates/c1
  seed: 7
  wall_clock_s: 138.5
  nominal_rms: 0.029733933568779746
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04932600940603115
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  nominal_pid_margin: -0.0020095596641952302
  randomised_pid_margin: -0.025968919001908473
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
