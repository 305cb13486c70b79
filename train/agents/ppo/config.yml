algo: ppo
env_id: SupercavDepth-v0
seed: 66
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
  candidates: 2
  opening_limit:
    steps: 3
    bound: 0.4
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
  - 132
  - 133
  kept:
    model: 132
    train_envs_first_reset: 1132000..1132031
    eval_callback_env: 900132
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 66 --out runs/SC/PP_s66 --no-progress-bar
wall_clock_s: 74.5
candidates:
- folder: candidates/c0
  seed: 132
  wall_clock_s: 69.9
  nominal_rms: 0.02838759933211422
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.04723773009453485
  randomised_alpha_endings: 0
  randomised_near_misses: 3
  nominal_pid_margin: -0.0034517896503266053
  randomised_pid_margin: -0.028065481274975247
- folder: candidates/c1
  seed: 133
  wall_clock_s: 69.3
  nominal_rms: 0.03197783017462014
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.05195841136264183
  randomised_alpha_endings: 1
  randomised_near_misses: 4
  nominal_pid_margin: 0.00032023989346873156
  randomised_pid_margin: -0.023349521946248265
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
