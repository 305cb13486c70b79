"""What the learners of ``ppo.yml`` and ``sac.yml`` cost on SupercavDepth-v0, beside the same
learners on Gymnasium's Pendulum-v1, in one run.

    python benchmarks/learner_cost.py [--algo ppo sac] [--steps 300] [--batch-sizes 128 256 512 1024]

For each environment the recipe's own settings (its nets, its 32 envs, reward normalisation;
SupercavDepth-v0 with the recipe's env kwargs on the native vector env, Pendulum in SB3's
DummyVecEnv), CPU time with training's thread settings (PPO best of five, SAC best of three):

* PPO: one update of ``ppo.yml`` (its ``n_steps`` of the 32 envs, then its 10 epochs of
  minibatches of 1024), split into the rollout (the env steps, the policy's forward passes,
  VecNormalize and the rollout buffer) and ``PPO.train`` (the gradient steps).
* SAC: ``SAC.train`` alone at each minibatch size, on a replay buffer filled by a short run.
  It steps no env, so the two environments differ only in the data (observations of 7 numbers
  against 3).

Prints ms per update (PPO) and per gradient step (SAC), and the ratio of the two environments:
a ratio near 1 says the learner costs here what it costs on any small control task. The last
line times a fixed reference (an Adam step of two 64×64 tanh MLPs on 1024 samples), so that
figures taken while a machine's speed drifts can be compared.

A PPO candidate of ``ppo.yml`` is its ``n_timesteps`` over the steps of one update; the script
prints that count and what the updates take at the measured rate, about nine tenths
of the whole when last compared (the rest: start-up, evaluations and checkpoints). The model
timed is fresh, so its episodes end early, with more resets per step than late in training. A
SAC candidate of ``sac.yml`` is 60 000 gradient steps at a minibatch of 256: ms per step × 60 is
the gradient steps' share of its training time in s, about three quarters of the whole (73 % of
a py-spy profile's samples; the rest is mostly the rollouts).
"""

from __future__ import annotations

import argparse
import math
import time

from stable_baselines3.common.callbacks import BaseCallback

import supercav_env  # registers the id

REPEATS = 5
"""Runs of a PPO timing, the best kept."""


class RolloutTime(BaseCallback):
    """SB3 callback: the CPU time (s) of a model's rollouts, each from its start to its end
    (the env steps, the policy's forward passes, the rollout buffer and its advantages), summed
    in ``spent``."""

    def __init__(self) -> None:
        super().__init__()
        self.spent = 0.0
        self._start = 0.0

    def _on_rollout_start(self) -> None:
        self._start = time.process_time()

    def _on_rollout_end(self) -> None:
        self.spent += time.process_time() - self._start

    def _on_step(self) -> bool:
        return True


def _recipe(algo: str):
    """``algo``'s shipped recipe (`train.config.AlgoConfig`), refused if it uses an option this
    benchmark does not build."""
    from train.config import load_hyperparams, parse_hyperparams

    cfg = parse_hyperparams(load_hyperparams(algo))
    if cfg.privileged_critic or cfg.previous_action or cfg.frame_stack != 1:
        raise ValueError(f"{algo}.yml uses an option this benchmark does not build (privileged "
                         "critic, previous action or frame stack)")
    return cfg


def _venv(cfg, env_id: str, seed: int):
    """The recipe's training VecEnv on ``env_id``, its nominal envs included (Pendulum: SB3's
    DummyVecEnv), normalised."""
    from stable_baselines3.common.env_util import make_vec_env as sb3_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from train.training import make_vec_env

    if env_id == supercav_env.ENV_ID:
        venv = make_vec_env(cfg.n_envs, cfg.env_kwargs, seed, nominal_envs=cfg.nominal_envs)
    else:
        venv = sb3_vec_env(env_id, n_envs=cfg.n_envs, seed=seed)
    return VecNormalize(venv, **cfg.normalize)


def ppo_model(env_id: str, seed: int = 0):
    """PPO of ``ppo.yml`` on ``env_id``, after one update (the warm-up)."""
    from stable_baselines3 import PPO

    cfg = _recipe("ppo")
    model = PPO(cfg.policy, _venv(cfg, env_id, seed), seed=seed, device="cpu", verbose=0,
                **cfg.algo_kwargs)
    model.learn(model.n_steps * model.n_envs)
    return model


def update_ms(models: list, updates: int = 3, repeats: int = REPEATS) -> list[tuple[float, float]]:
    """CPU ms per PPO update of each of ``models``, (rollout, ``PPO.train``), from the best of
    ``repeats`` runs of ``updates`` updates each; the models take turns, so that a drift of the
    machine's speed falls on all of them alike. The rollouts are timed by an SB3 callback
    (`RolloutTime`), the rest of each update is ``PPO.train``."""
    best = [(float("inf"), 0.0) for _ in models]
    for _ in range(repeats):
        for i, model in enumerate(models):
            timer = RolloutTime()
            t0 = time.process_time()
            model.learn(updates * model.n_steps * model.n_envs, callback=timer,
                        reset_num_timesteps=False)
            total = time.process_time() - t0
            if total < sum(best[i]):
                best[i] = (timer.spent, total - timer.spent)
    return [(r / updates * 1e3, g / updates * 1e3) for r, g in best]


def sac_model(env_id: str, seed: int = 0):
    """SAC of ``sac.yml`` on ``env_id``, its replay buffer holding ``learning_starts`` + 4096 steps."""
    from stable_baselines3 import SAC

    cfg = _recipe("sac")
    model = SAC(cfg.policy, _venv(cfg, env_id, seed), seed=seed, device="cpu", verbose=0,
                **cfg.algo_kwargs)
    model.learn(model.learning_starts + 4096)
    return model


def step_ms(model, batch_size: int, steps: int, repeats: int = 3) -> float:
    """Best of ``repeats`` CPU times (ms) per gradient step of ``model.train``."""
    model.train(gradient_steps=10, batch_size=batch_size)  # warm-up
    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        model.train(gradient_steps=steps, batch_size=batch_size)
        best = min(best, (time.process_time() - t0) / steps * 1e3)
    return best


def reference_ms(steps: int = 300) -> float:
    """CPU ms of one Adam step of two 64×64 tanh MLPs (8 inputs) on 1024 samples."""
    import torch
    from torch import nn

    nets = [nn.Sequential(nn.Linear(8, 64), nn.Tanh(), nn.Linear(64, 64), nn.Tanh(),
                          nn.Linear(64, 1)) for _ in range(2)]
    opt = torch.optim.Adam([p for net in nets for p in net.parameters()])
    x = torch.randn(1024, 8, generator=torch.Generator().manual_seed(0))

    def step() -> None:
        loss = sum(net(x).pow(2).mean() for net in nets)
        opt.zero_grad()
        loss.backward()
        opt.step()
    for _ in range(20):
        step()
    t0 = time.process_time()
    for _ in range(steps):
        step()
    return (time.process_time() - t0) / steps * 1e3


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", nargs="+", choices=("ppo", "sac"), default=["ppo", "sac"],
                        help="the learners to time (default both)")
    parser.add_argument("--steps", type=int, default=300, help="SAC gradient steps per timing")
    parser.add_argument("--batch-sizes", type=int, nargs="+", default=[128, 256, 512, 1024],
                        help="SAC minibatch sizes")
    args = parser.parse_args(argv)
    for name, value in (("--steps", args.steps), *(("--batch-sizes", b) for b in args.batch_sizes)):
        if value < 1:
            parser.error(f"{name} must be a positive integer, got {value}")

    import torch
    from threadpoolctl import threadpool_limits

    from train.training import _same_numbers_less_time

    torch.set_num_threads(1)  # one torch thread, as each candidate of a run
    if "ppo" in args.algo:
        ours, theirs = ppo_model(supercav_env.ENV_ID), ppo_model("Pendulum-v1")
        minibatches = ours.n_epochs * ours.n_steps * ours.n_envs // ours.batch_size
        print(f"## PPO update of ppo.yml ({ours.n_steps * ours.n_envs} steps, {minibatches} "
              f"minibatches of {ours.batch_size}), CPU ms (one thread, best of {REPEATS})")
        with _same_numbers_less_time(ours), _same_numbers_less_time(theirs):
            a, p = update_ms([ours, theirs], repeats=REPEATS)
        for i, part in enumerate(("rollout", "PPO.train")):
            print(f"{part:10s}: SupercavDepth-v0 {a[i]:7.1f}   Pendulum-v1 {p[i]:7.1f}   "
                  f"ratio {a[i] / p[i]:5.2f}")
        print(f"{'update':10s}: SupercavDepth-v0 {sum(a):7.1f}   Pendulum-v1 {sum(p):7.1f}   "
              f"ratio {sum(a) / sum(p):5.2f}")
        updates = math.ceil(_recipe("ppo").n_timesteps / (ours.n_steps * ours.n_envs))
        print(f"a candidate's {updates} updates at this rate: {updates * sum(a) / 1000:.0f} s\n")
    if "sac" in args.algo:
        ours, theirs = sac_model(supercav_env.ENV_ID), sac_model("Pendulum-v1")
        print("## SAC gradient step of sac.yml, CPU ms (one thread, best of three)")
        with _same_numbers_less_time(ours):  # training's settings: one BLAS thread, no arg checks
            for b in args.batch_sizes:
                a, p = step_ms(ours, b, args.steps), step_ms(theirs, b, args.steps)
                print(f"minibatch {b:5d}: SupercavDepth-v0 {a:6.2f}   Pendulum-v1 {p:6.2f}   "
                      f"ratio {a / p:5.2f}")
        print()
    with threadpool_limits(limits=1, user_api="blas"):
        print(f"reference (Adam step of two 64x64 MLPs, 1024 samples): {reference_ms():.2f} ms")


if __name__ == "__main__":
    main()
