algo: ppo
env_id: SupercavDepth-v0
seed: 2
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
  - 6
  - 7
  - 8
  kept:
    model: 6
    train_envs_first_reset: 1006000..1006031
    eval_callback_env: 900006
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 2 --out runs/K3_s2 --no-progress-bar
wall_clock_s: 61.5
candidates:
- folder: candidates/c0
  seed: 6
  wall_clock_s: 147.4
  nominal_rms: 0.029836839008828477
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.0017401071021226184
  randomised_rms: 0.04913534210036666
  randomised_alpha_endings: 1
  randomised_near_misses: 3
  randomised_pid_margin: -0.026241747761147967
- folder: candidates/c1
  seed: 7
  wall_clock_s: 151.2
  nominal_rms: 0.0293345859237767
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.0025183072465565213
  randomised_rms: 0.04905021815200808
  randomised_alpha_endings: 4
  randomised_near_misses: 14
  randomised_pid_margin: -0.026239020807701366
- folder: candidates/c2
  seed: 8
  wall_clock_s: 139.7
  nominal_rms: 0.030713919451775103
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.001063714072932584
  randomised_rms: 0.05006481560704084
  randomised_alpha_endings: 3
  randomised_near_misses: 9
  randomised_pid_margin: -0.025291002359124348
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
