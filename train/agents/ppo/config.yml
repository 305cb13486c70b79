algo: ppo
env_id: SupercavDepth-v0
seed: 1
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
  - 3
  - 4
  - 5
  kept:
    model: 5
    train_envs_first_reset: 1005000..1005031
    eval_callback_env: 900005
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 1 --out runs/K3_s1 --no-progress-bar
wall_clock_s: 81.4
candidates:
- folder: candidates/c0
  seed: 3
  wall_clock_s: 140.6
  nominal_rms: 0.028053366709749627
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.0034510214481582695
  randomised_rms: 0.04637268437809148
  randomised_alpha_endings: 2
  randomised_near_misses: 12
  randomised_pid_margin: -0.0289681331321157
- folder: candidates/c1
  seed: 4
  wall_clock_s: 225.2
  nominal_rms: 0.027419692043183872
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.004216625555377053
  randomised_rms: 0.04645226310065302
  randomised_alpha_endings: 2
  randomised_near_misses: 2
  randomised_pid_margin: -0.028921761056436276
- folder: candidates/c2
  seed: 5
  wall_clock_s: 229.8
  nominal_rms: 0.030388616572040675
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.0014505270298446852
  randomised_rms: 0.05029076851773379
  randomised_alpha_endings: 0
  randomised_near_misses: 0
  randomised_pid_margin: -0.025010992607381488
chosen: 2
selection:
  first_seed: 800000
  episodes:
    nominal: 100
    randomised: 1000
  rule: 'among the candidates that beat the tuned PID on every scenario''s selection
    episodes (paired 95 % upper bound of the RMS difference below zero; all, if none
    does): fewest near misses (|alpha| above 0.95 alpha_S, endings included), then
    lowest nominal RMS depth error'
