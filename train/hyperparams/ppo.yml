# PPO on SupercavDepth-v0, rl-baselines3-zoo format (keyed by env id). Used by `python -m train ppo`
# and by `python -m rl_zoo3.train --algo ppo --env SupercavDepth-v0 --gym-packages supercav_env
# --conf-file train/hyperparams/ppo.yml` (rl-zoo3 passes env_kwargs to gym.make as given: see
# train/agents/README.md for the reward_weights dict).
SupercavDepth-v0:
  # 32 envs of 64 steps (2048 per update) and minibatches of 1024, on the native vector env (the
  # randomised vehicles in one compiled step). 2M steps, 5 min 20 s of training alone on the 2
  # cores. Minibatches of 512 (40 gradient steps per update, learning rate lin_5e-4): 6 min 18 s,
  # 2 of 6 seeds beating the PID on both scenarios with no α-limit ending, against 4 of 6 here,
  # though its mean over seeds was better (one seed here failed). Every seed: docs/agents.md.
  n_envs: 32
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  # VecNormalize: reward only. The observation is already scaled to order one by the env; running
  # observation statistics (dominated by the early, wild episodes) made the policy coarse
  # (RMS 0.057 m with, 0.034 m without, same settings otherwise). gamma follows `gamma`.
  normalize: "dict(norm_obs=False, norm_reward=True)"
  n_steps: 64             # per env: 2048 steps (about 10 episodes of 200 steps) per update
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99             # horizon about 100 steps (2 s), the transient lasts about 0.5 s
  gae_lambda: 0.95
  learning_rate: lin_7e-4  # linear decay to 0: the deterministic policy settles at the end
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0, activation_fn=nn.Tanh)"
  env_kwargs:
    # The α penalty starts at 0.8 α_S instead of the default 0.6: the default charges the
    # α range the tuned PID uses in its transient (up to 0.77 α_S), which kept PPO slower
    # (RMS 0.034 m) than the PID (0.030 m); the α-limit termination penalty still guards α_S.
    # The termination penalty at a tenth of the worst cost of every step left: the full one (a
    # lump of up to -1000 against per-step costs below 1) dominated the normalised returns; a
    # tenth still outweighs what an early end saves. Seed 1 at 2M steps: nominal 0.0310 m
    # (PID 0.0329) and randomised 0.0513 m with it, 0.0332 m and 0.0612 m without (4 α-limit
    # endings in 200 against 1).
    reward_weights: {alpha_margin: 0.8, termination_weight: 0.1}
    # Train on randomised vehicles, noise and delay (the env's documented ranges): the agent
    # trained on the nominal vehicle alone ended 46 % of the "randomised" episodes by the
    # α-limit; this one 3 %, and it is also the better one on the nominal task (0.0268 m
    # against 0.0297 m, seed 1; both with the earlier recipe, 8 envs × 256, 1M steps).
    domain_randomization: true
