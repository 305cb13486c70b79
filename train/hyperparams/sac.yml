# SAC on SupercavDepth-v0, rl-baselines3-zoo format (keyed by env id). Used by `python -m train sac`
# and by `python -m rl_zoo3.train --algo sac --env SupercavDepth-v0 --gym-packages supercav_env
# --conf-file train/hyperparams/sac.yml` (delete the `candidates` and `nominal_fraction` lines
# there: one run, every env randomised).
SupercavDepth-v0:
  # Two candidates per training seed (run seeds 2S and 2S + 1), trained side by side, one per
  # core (a SAC run keeps one core busy, so two take the wall-clock of one); the run keeps one
  # by ppo.yml's rule (train/selection.py): of those ahead of the PID on the selection
  # episodes, the fewest near misses of the α-limit.
  candidates: 2
  # 32 envs on the native vector env, one gradient step per 32 env steps: the budget is gradient
  # steps, and a SAC step (three nets, three Adam steps) costs mostly PyTorch's time per
  # operation, some of it per sample (benchmarks/learner_cost.py). 60 000 steps of 256 over
  # 1.92M env steps: 173 to 393 s for a seed (473 to 546 s on a slower morning, when a seed with
  # minibatches of 512 took 671 s, over the 10 minutes). 128 envs with four gradient steps per
  # step (the same ratio) lost most of the nominal margin over the PID on the one run seed
  # tried.
  n_envs: 32
  # A quarter of the training envs (8) fly the nominal vehicle, the rest the randomised ones
  # with the delay widened below: the longer delay costs nominal precision, these envs give it
  # back (on the seed where the delay alone left SAC behind the PID on the nominal vehicle).
  nominal_fraction: 0.25
  n_timesteps: !!float 1.92e6
  policy: 'MlpPolicy'
  # Rewards normalised (the replay buffer keeps raw rewards and scales them at sampling): raw
  # per-step costs near the target are about 0.01, the size of the entropy bonus.
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: lin_1e-3  # linear decay to 0: at a constant rate the final policy was worse
                           # than its own checkpoint at 400k steps (0.054 m against 0.038 m)
  buffer_size: 1000000
  batch_size: 256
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
  # Adam's fused CPU kernel: the same update as `foreach`, about 3 % faster.
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0, optimizer_kwargs=dict(fused=True))"
  env_kwargs:
    # ppo.yml's weights, the linear depth term among them: the square alone costs a steady offset
    # of 14 mm 0.0008 per step, too little for the critic to see, and one seed in nine sat on one
    # (level with the PID on the nominal vehicle); the linear term makes it 0.0064, and fourteen
    # seeds of fourteen beat the PID (docs/agents.md).
    reward_weights: {alpha_margin: 0.8, alpha_weight: 3.0, termination_weight: 0.02, depth_linear: 0.2}
    # Observation delays of 0 to 2 control periods in training, where the randomised scenario draws
    # 0 or 1: SAC's α-limit endings were a growing rudder oscillation on the delayed vehicles;
    # trained on the longer delay (and with the linear term), fourteen seeds' kept runs end 1 of
    # 70 000 randomised validation episodes, where the recipe before's 24 ended 112 of 120 000
    # (docs/agents.md).
    domain_randomization: {observation_delay: 2}
