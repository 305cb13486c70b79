# SAC on SupercavDepth-v0, rl-baselines3-zoo format (keyed by env id). Used by `python -m train sac`
# and by `python -m rl_zoo3.train --algo sac --env SupercavDepth-v0 --gym-packages supercav_env
# --conf-file train/hyperparams/sac.yml` (delete the `candidates` line there: one run).
SupercavDepth-v0:
  # Two candidates per training seed (run seeds 2S and 2S + 1), trained side by side, one per
  # core (a SAC run keeps one core busy, so two take the wall-clock of one); the run keeps one
  # by ppo.yml's rule (train/selection.py): of those ahead of the PID on the selection
  # episodes, the fewest near misses of the α-limit. Single runs end from none to 36 of 5000
  # randomised validation episodes at the α-limit, and their near misses on the selection
  # episodes rank them in much the same order (docs/agents.md).
  candidates: 2
  # 32 envs on the native vector env, one gradient step per 32 env steps: the budget is
  # gradient steps (a SAC step, three nets and three Adam steps, costs about 6 ms at a batch of
  # 256 and 10 ms at 1024 on one core, more in a slow hour: benchmarks/learner_cost.py; plus
  # the env step and the replay sampling). 60 000
  # steps of 512 over 1.92M env steps: 430 to 520 s per candidate on this 2-core machine,
  # the two at once, and up to 960 s on a slow day (over the 10 minutes). Seeds that beat the
  # PID on the nominal vehicle (validation episodes): 1 of 5 with 30 000 steps of 1024 (960k
  # env steps), 4 of 7 with 50 000 of 1024, 7 of 7 with these 60 000 of 512; 60 000 of 1024
  # (3 of 3) take 626 s, over the 10 minutes.
  # Every seed and every variant tried: docs/agents.md.
  n_envs: 32
  n_timesteps: !!float 1.92e6
  policy: 'MlpPolicy'
  # Rewards normalised (the replay buffer keeps raw rewards and scales them at sampling): raw
  # per-step costs near the target are about 0.01, the size of the entropy bonus.
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: lin_1e-3  # linear decay to 0: at a constant rate the final policy was worse
                           # than its own checkpoint at 400k steps (0.054 m against 0.038 m)
  buffer_size: 1000000
  batch_size: 512
  learning_starts: 10000
  # A horizon of about 20 steps (0.4 s, the transient's length), and 8-step returns: with 0.98
  # and one-step returns the seeds spread from 0.037 to 0.070 m on the nominal vehicle; with
  # these, ppo.yml's reward weights and the entropy target below, 0.032 to 0.045 m.
  gamma: 0.95
  n_steps: 8
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  # The default −1 for one action dimension: at −3 (a pre-tanh σ of about 0.012) the policy
  # had stopped exploring by 400k steps, and its checkpoints stopped improving there.
  target_entropy: -1.0
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0, optimizer_kwargs=dict(foreach=True))"
  env_kwargs:
    reward_weights: {alpha_margin: 0.8, alpha_weight: 3.0, termination_weight: 0.02}  # ppo.yml's
    domain_randomization: true
