# PPO on SupercavDepth-v0, rl-baselines3-zoo format (keyed by env id). Used by `python -m train ppo`
# and by `python -m rl_zoo3.train --algo ppo --env SupercavDepth-v0 --gym-packages supercav_env
# --conf-file train/hyperparams/ppo.yml` (rl-zoo3 passes env_kwargs to gym.make as given: see
# train/agents/README.md for the reward_weights dict).
SupercavDepth-v0:
  # 32 envs of 64 steps (2048 per update, as 8 of 256 were) and minibatches of 512: 15.8 s per 100k
  # steps against 28.4 s for 8 × 256 with minibatches of 256 (fewer policy calls per env step, half
  # the gradient steps); a full 3M run takes 9 min (553 s here, 18.6 s per 100k). At 2M steps, 8
  # envs, minibatches of 256, the agents of seeds 0-2 beat the PID on the nominal vehicle once
  # (seed 1), in 10 min 40 s; with this recipe seed 0 beats it on both scenarios, seed 1 does not
  # (agents/README.md).
  n_envs: 32
  n_timesteps: !!float 3e6
  policy: 'MlpPolicy'
  # VecNormalize: reward only. The observation is already scaled to order one by the env; running
  # observation statistics (dominated by the early, wild episodes) made the policy coarse
  # (RMS 0.057 m with, 0.034 m without, same settings otherwise). gamma follows `gamma`.
  normalize: "dict(norm_obs=False, norm_reward=True)"
  n_steps: 64             # per env: 2048 steps (about 10 episodes of 200 steps) per update
  batch_size: 512
  n_epochs: 10
  gamma: 0.99             # horizon about 100 steps (2 s), the transient lasts about 0.5 s
  gae_lambda: 0.95
  learning_rate: lin_5e-4  # linear decay to 0: the deterministic policy settles at the end
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0, activation_fn=nn.Tanh)"
  env_kwargs:
    # The α penalty starts at 0.8 α_S instead of the default 0.6: the default charges the
    # α range the tuned PID uses in its transient (up to 0.77 α_S), which kept PPO slower
    # (RMS 0.034 m) than the PID (0.030 m); the α-limit termination penalty still guards α_S.
    reward_weights: {alpha_margin: 0.8}
    # Train on randomised vehicles, noise and delay (the env's documented ranges): the agent
    # trained on the nominal vehicle alone ended 46 % of the "randomised" episodes by the
    # α-limit; this one 3 %, and it is also the better one on the nominal task (0.0268 m
    # against 0.0297 m, seed 1; both with the earlier recipe, 8 envs × 256, 1M steps).
    domain_randomization: true
