# PPO on SupercavDepth-v0, rl-baselines3-zoo format (keyed by env id). Used by `python -m train ppo`
# and by `python -m rl_zoo3.train --algo ppo --env SupercavDepth-v0 --gym-packages supercav_env
# --conf-file train/hyperparams/ppo.yml` (rl-zoo3 passes env_kwargs to gym.make as given; the env
# takes reward_weights as a dict of RewardWeights fields).
SupercavDepth-v0:
  # Two candidates per training seed (run seeds 2S and 2S + 1), trained side by side, one per
  # core (a run keeps one core busy, so two take the wall-clock of one); of those ahead of the
  # PID on selection episodes no validation or benchmark run uses, the run keeps the one with
  # the fewest near misses (|α| above 0.95 α_S, the α-limit endings among them), then the
  # lowest nominal RMS (train/selection.py). Single runs of the recipe before ended up to 18 of
  # 5000 randomised validation episodes (the eight candidates validated so), and 1 of this one's
  # 44 candidates is behind the PID on its nominal selection episodes; the choice keeps one
  # ahead of the PID that ends few. rl-zoo3 does not know this key (delete it there: one run).
  candidates: 2
  # The first three commands of every episode within ±0.4 of the rudder's authority in the
  # training envs, the first four whenever the agent flies (train/opening.py,
  # baselines.OpeningLimit). They are chosen before the one-step-delayed observation shows how
  # much α the vehicle's rudder makes, and a bold opening took vehicles near the edge of the
  # randomisation box past the α-limit at step 3 to 5: without the limit the kept runs of 25 seeds
  # ended 157 of 125 000 randomised validation episodes. Trained and flown with three, the kept
  # runs of 13 seeds ended 10 of 65 000, 8 of them after a fourth command made bold to catch up
  # (0.63 to 0.73 after three of 0.4) on a vehicle whose α was already high. Flown with the
  # fourth held too, the same trained networks end 0 of 65 000, for 0.2 to 0.3 mm of nominal
  # margin over the PID; the kept runs of 22 seeds end 2 of 110 000 randomised validation
  # episodes and 2 of 110 000 fresh ones. Trained with four, the policy makes the fifth bold
  # instead (docs/agents.md). rl-zoo3 does not know this key either.
  opening_limit: {steps: 3, bound: 0.4, flight_steps: 4}
  # 32 envs of 256 steps (8192 per update) and minibatches of 1024, on the native vector env (the
  # randomised vehicles in one compiled step). 2M steps, 1½ to 3 minutes of CPU per candidate
  # (24 December, evening), up to 5¾ on the slowest day seen. Every seed tried and every recipe
  # before this one: docs/agents.md.
  n_envs: 32
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  # VecNormalize: reward only. The observation is already scaled to order one by the env; running
  # observation statistics (dominated by the early, wild episodes) made the policy coarse
  # (RMS 0.057 m with, 0.034 m without, same settings otherwise). gamma follows `gamma`.
  normalize: "dict(norm_obs=False, norm_reward=True)"
  # 256 steps per env: with 64 steps and the same reward, 3 of 5 seeds ended 3 of 200 randomised
  # validation episodes at the α-limit; with 128, none of 10 seeds ended one, and with 256 (the
  # same gradient steps) the kept runs of five seeds ended 4 of 25 000 where 128's ended 9.
  # Likely why: a rollout of 5.12 s holds whole 4 s episodes, so the approach to the α-limit and
  # its cost are inside the rollout rather than behind a value estimate.
  n_steps: 256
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
    # (RMS 0.034 m) than the PID (0.030 m). Above it the penalty rises three times as steeply
    # as the default (3 per step at α_S), and the termination penalty is a fiftieth of the worst
    # cost of every step left: the α-limit is guarded by a smooth cost the value function can
    # learn rather than by a rare lump (at a tenth, an ending at step 50 cost about 76 in one
    # step). A fiftieth (0.14 per step left) still outweighs the per-step costs an early end
    # saves (about 0.004 near the target) many times over. The linear depth term (w · |e| / 0.5 m
    # per step beside the square, capped) charges a steady offset the square hardly sees; with
    # 128 steps per env it made PPO bolder (three to four times the endings); with 256, ten seeds
    # end 8 of 50 000 randomised validation episodes (12 before) with nominal margins of −1.8 to
    # −3.7 mm over the PID (−0.6 to −3.4 mm before; docs/agents.md).
    reward_weights: {alpha_margin: 0.8, alpha_weight: 3.0, termination_weight: 0.02, depth_linear: 0.2}
    # Train on randomised vehicles, noise and delay (the env's documented ranges): the agent
    # trained on the nominal vehicle alone ended 46 % of the "randomised" episodes by the
    # α-limit; this one 3 %, and it is also the better one on the nominal task (0.0268 m
    # against 0.0297 m, seed 1; both with the earlier recipe, 8 envs × 256, 1M steps).
    domain_randomization: true
