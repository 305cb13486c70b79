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
  candidates: 2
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
  - 4
  - 5
  kept:
    model: 4
    train_envs_first_reset: 1004000..1004031
    eval_callback_env: 900004
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 2 --out runs/ppo_s2 --no-progress-bar
wall_clock_s: 221.7
candidates:
- folder: candidates/c0
  seed: 4
  wall_clock_s: 197.2
  nominal_rms: 0.028277462283083213
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.047204988405820734
  randomised_alpha_endings: 0
  randomised_near_misses: 4
  nominal_pid_margin: -0.003485007472212154
  randomised_pid_margin: -0.028137214449736197
- folder: candidates/c1
  seed: 5
  wall_clock_s: 205.0
  nominal_rms: 0.03415185102853068
  nominal_alpha_endings: 0
  nominal_near_misses: 0
  randomised_rms: 0.052491515457876094
  randomised_alpha_endings: 3
  randomised_near_misses: 12
  nominal_pid_margin: 0.00290916110584972
  randomised_pid_margin: -0.022741407089852447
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
