algo: ppo
env_id: SupercavDepth-v0
seed: 4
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
  - 12
  - 13
  - 14
  kept:
    model: 13
    train_envs_first_reset: 1013000..1013031
    eval_callback_env: 900013
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 4 --out runs/K3_s4 --no-progress-bar
wall_clock_s: 57.2
candidates:
- folder: candidates/c0
  seed: 12
  wall_clock_s: 201.6
  nominal_rms: 0.032655176156642034
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: 0.0015472110864049096
  randomised_rms: 0.049757289162464406
  randomised_alpha_endings: 2
  randomised_near_misses: 7
  randomised_pid_margin: -0.02557501809445201
- folder: candidates/c1
  seed: 13
  wall_clock_s: 199.7
  nominal_rms: 0.027219339808475223
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.004397763237858381
  randomised_rms: 0.04594276083864794
  randomised_alpha_endings: 0
  randomised_near_misses: 2
  randomised_pid_margin: -0.02939885212286199
- folder: candidates/c2
  seed: 14
  wall_clock_s: 167.0
  nominal_rms: 0.03166101550422728
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: 0.0002346887000069242
  randomised_rms: 0.05059524275188852
  randomised_alpha_endings: 10
  randomised_near_misses: 26
  randomised_pid_margin: -0.024731566129644268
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
