# PPO at the paper's 240 ms control period (the benchmark's paper_sampling scenario: the nominal
# vehicle sampled at 0.24 s), rl-baselines3-zoo format. `python -m train ppo --conf-file
# train/hyperparams/ppo_240ms.yml` makes `train/agents/ppo_240ms/`. The settings of ppo.yml with
# 1024-sample minibatches replaced by 512 and lin_5e-4, and these differences:
#  * the nominal vehicle, as the PID of that scenario is tuned for it. The randomised reset at
#    240 ms rebuilds the period's 240 α-sample maps for every episode of 17 steps: the
#    randomised vector env steps at about 1 000 steps/s there, the nominal one at 150 000;
#  * the termination penalty at its full weight: at a tenth, ending an episode at the first
#    step cost less than the α and depth costs of the early policy's 17 steps, and PPO learned
#    to end every episode at once (RMS 1.64 m, every episode at the α-limit).
SupercavDepth-v0:
  n_envs: 32
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  n_steps: 64             # per env: 2048 steps (about 120 episodes of 17 steps) per update
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_5e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0, activation_fn=nn.Tanh)"
  env_kwargs:
    reward_weights: {alpha_margin: 0.8, termination_weight: 1.0}
    control_period: 0.24
