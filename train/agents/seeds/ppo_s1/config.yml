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
  - 2
  - 3
  kept:
    model: 2
    train_envs_first_reset: 1002000..1002031
    eval_callback_env: 900002
resumed_from: null
resumed_at_timesteps: null
command: python -m train ppo --seed 1 --out runs/RX_s1 --no-progress-bar
wall_clock_s: 153.5
candidates:
- folder: candidates/c0
  seed: 2
  wall_clock_s: 138.6
  nominal_rms: 0.02966140378547537
  nominal_alpha_endings: 0
  randomised_rms: 0.04866405760022734
  randomised_alpha_endings: 0
- folder: candidates/c1
  seed: 3
  wall_clock_s: 140.6
  nominal_rms: 0.028053366709749627
  nominal_alpha_endings: 0
  randomised_rms: 0.04637268437809148
  randomised_alpha_endings: 2
chosen: 0
selection:
  first_seed: 800000
  episodes:
    nominal: 100
    randomised: 1000
  rule: fewest alpha-limit endings on the selection episodes (all scenarios), then
    lowest nominal RMS depth error
