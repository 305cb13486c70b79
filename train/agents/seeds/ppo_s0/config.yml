algo: ppo
env_id: SupercavDepth-v0
seed: 0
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
  - 0
  - 1
  - 2
  kept:
    model: 2
    train_envs_first_reset: 1002000..1002031
    eval_callback_env: 900002
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 0 --out runs/K3_s0 --no-progress-bar
wall_clock_s: 81.3
candidates:
- folder: candidates/c0
  seed: 0
  wall_clock_s: 155.4
  nominal_rms: 0.029608978185612936
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.002191319300706136
  randomised_rms: 0.049360201889953194
  randomised_alpha_endings: 1
  randomised_near_misses: 4
  randomised_pid_margin: -0.02599244883624186
- folder: candidates/c1
  seed: 1
  wall_clock_s: 153.5
  nominal_rms: 0.02822367008127535
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.0036110933835557294
  randomised_rms: 0.04719447244314457
  randomised_alpha_endings: 3
  randomised_near_misses: 11
  randomised_pid_margin: -0.028155844729015906
- folder: candidates/c2
  seed: 2
  wall_clock_s: 138.6
  nominal_rms: 0.02966140378547537
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  nominal_pid_margin: -0.0020658976564679058
  randomised_rms: 0.04866405760022734
  randomised_alpha_endings: 0
  randomised_near_misses: 3
  randomised_pid_margin: -0.026679535558521202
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
