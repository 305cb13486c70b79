"""What one SAC gradient step of ``sac.yml`` costs on SupercavDepth-v0, beside the same step on
Gymnasium's Pendulum-v1, in one run.

    python benchmarks/learner_cost.py [--steps 300] [--batch-sizes 128 256 512 1024]

For each environment: SB3's SAC with the shipped ``train/hyperparams/sac.yml`` (its nets, n-step
returns, reward normalisation and 32 envs; Pendulum in SB3's DummyVecEnv), the replay buffer
filled by a short run, then ``SAC.train`` alone timed at each minibatch size (CPU time, with
training's thread settings, best of three). Prints ms per gradient step and the ratio of the
two environments. ``SAC.train`` steps no env: the two differ only in the data of the replay
buffer (observations of 7 numbers against 3), so a ratio near 1 says a gradient step costs here
what it costs on any small control task. The last line times a fixed reference (an Adam step of
two 64×64 tanh MLPs on 1024 samples), so that figures taken while a machine's speed drifts can
be compared.

A SAC candidate of ``sac.yml`` is 60 000 of these steps at a minibatch of 512: ms per step ×
60 is the gradient steps' share of its training time in s, about four fifths of the whole (the
rest is mostly the rollouts).
"""

from __future__ import annotations

import argparse
import time

import supercav_env  # registers the id


def sac_model(env_id: str, seed: int = 0):
    """SAC of ``sac.yml`` on ``env_id``, its replay buffer holding ``learning_starts`` + 4096 steps."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.env_util import make_vec_env as sb3_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from train.config import load_hyperparams, parse_hyperparams
    from train.training import make_vec_env

    cfg = parse_hyperparams(load_hyperparams("sac"))
    if cfg.privileged_critic or cfg.previous_action or cfg.frame_stack != 1 or cfg.nominal_envs:
        raise ValueError("sac.yml uses an option this benchmark does not build (privileged "
                         "critic, previous action, frame stack or nominal envs)")
    if env_id == supercav_env.ENV_ID:
        venv = make_vec_env(cfg.n_envs, cfg.env_kwargs, seed)
    else:
        venv = sb3_vec_env(env_id, n_envs=cfg.n_envs, seed=seed)
    venv = VecNormalize(venv, **cfg.normalize)
    model = SAC(cfg.policy, venv, seed=seed, device="cpu", verbose=0, **cfg.algo_kwargs)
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
    parser.add_argument("--steps", type=int, default=300, help="gradient steps per timing")
    parser.add_argument("--batch-sizes", type=int, nargs="+", default=[128, 256, 512, 1024])
    args = parser.parse_args(argv)

    import torch

    from train.training import _same_numbers_less_time

    torch.set_num_threads(1)  # one torch thread, as each candidate of a run
    ours = sac_model(supercav_env.ENV_ID)
    theirs = sac_model("Pendulum-v1")
    print("## SAC gradient step of sac.yml, CPU ms (one thread, best of three)")
    with _same_numbers_less_time(ours):  # training's settings: one BLAS thread, no arg checks
        for b in args.batch_sizes:
            a, p = step_ms(ours, b, args.steps), step_ms(theirs, b, args.steps)
            print(f"minibatch {b:5d}: SupercavDepth-v0 {a:6.2f}   Pendulum-v1 {p:6.2f}   "
                  f"ratio {a / p:5.2f}")
        print(f"\nreference (Adam step of two 64x64 MLPs, 1024 samples): {reference_ms():.2f} ms")


if __name__ == "__main__":
    main()
