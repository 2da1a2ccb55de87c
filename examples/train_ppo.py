"""Train the blind seat with sb3-contrib's MaskablePPO, save the model, evaluate it exactly.

    python examples/train_ppo.py --window 2x2 --steps 1000000 --out ppo_blind_2x2.zip
    python examples/train_ppo.py --window 2x2 --num-envs 256     # the batched vector env

Trains on :class:`bots.SingleAgentEnv` (``observation="history"``: enough for optimal play)
against ``--opponent`` (``random`` by default, the paper's setting), ``--envs`` copies stepped
one by one; or, with ``--num-envs N``, on :class:`bots.vector.VectorEnv`, ``N`` games stepped as
one batch (:class:`bots.vector_sb3.SB3VecEnv` gives it to SB3). It prints progress as it goes,
saves the model, then prints the model's exact value against the opponent (``rbt evaluate``'s
figures). The saved model plays as the bot ``ppo:model=PATH``. Needs ``pip install -e ".[rl]"``.
"""

from __future__ import annotations

import argparse
import time

import torch
from sb3_contrib import MaskablePPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecEnv, VecMonitor

import bots
from bots.adapters.ppo import PPOBot
from bots.vector import VectorEnv
from bots.vector_sb3 import SB3VecEnv
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.rules.game import Game


class Progress(BaseCallback):
    """One line per rollout-batch of ``every`` steps: steps done, mean return, time."""

    def __init__(self, total: int, every: int) -> None:
        super().__init__()
        self.total, self.every, self.next, self.printed = total, every, every, 0
        self.start = time.perf_counter()

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next:  # one line per `every` steps, however many a step takes
            while self.next <= self.num_timesteps:
                self.next += self.every
            self._print()
        return True

    def _on_training_end(self) -> None:
        if self.printed != self.num_timesteps:
            self._print()

    def _print(self) -> None:
        self.printed = self.num_timesteps
        returns = [ep["r"] for ep in self.model.ep_info_buffer or ()]
        mean = sum(returns) / len(returns) if returns else float("nan")
        print(f"steps {self.num_timesteps:>9,}/{self.total:,}  mean return (last {len(returns)} games) "
              f"{mean:+.3f}  {time.perf_counter() - self.start:6.0f} s", flush=True)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--window", default="2x2", help="window size RxC (default 2x2)")
    parser.add_argument("--opponent", default="random", help="sighted bot spec (default random)")
    parser.add_argument("--steps", type=int, default=1_000_000, help="training steps (default 1,000,000)")
    parser.add_argument("--envs", type=int, default=32, help="parallel envs in one process (default 32)")
    parser.add_argument("--num-envs", type=int, default=None,
                        help="train on the batched vector env with this many games (instead of --envs copies)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--observation", default="history", choices=("history", "planes"))
    parser.add_argument("--n-steps", type=int, default=512, help="rollout steps per env per update (default 512)")
    parser.add_argument("--batch-size", type=int, default=512, help="minibatch size (default 512)")
    parser.add_argument("--ent-coef", type=float, default=0.01, help="entropy bonus (default 0.01)")
    parser.add_argument("--out", default=None, help="model file (default ppo_blind_<window>.zip)")
    parser.add_argument("--no-evaluate", action="store_true", help="skip the exact evaluation at the end")
    args = parser.parse_args(argv)
    out = args.out or f"ppo_blind_{args.window}.zip"
    torch.set_num_threads(1)

    def make() -> bots.SingleAgentEnv:
        return bots.SingleAgentEnv(seat="blind", opponent=args.opponent, window=args.window,
                                   observation=args.observation)

    env: VecEnv
    if args.num_envs is not None:
        envs = args.num_envs
        env = VecMonitor(SB3VecEnv(VectorEnv(envs, seat="blind", opponent=args.opponent, window=args.window,
                                             observation=args.observation, autoreset_mode="same_step"), seed=args.seed))
        kind = "batched envs"
    else:
        envs, kind = args.envs, "envs"
        env = make_vec_env(make, n_envs=envs, seed=args.seed)
    n_steps = max(8, min(args.n_steps, args.steps // envs))  # shorter rollouts for a short run
    model = MaskablePPO("MultiInputPolicy", env, n_steps=n_steps, batch_size=min(args.batch_size, n_steps * envs),
                        ent_coef=args.ent_coef, seed=args.seed, device="cpu", verbose=0)
    print(f"MaskablePPO, blind seat, window {args.window}, against {args.opponent}, {args.observation} "
          f"observation: {args.steps:,} steps in {envs} {kind}", flush=True)
    model.learn(total_timesteps=args.steps, callback=Progress(args.steps, max(args.steps // 20, n_steps * envs)))
    model.save(out)
    print(f"saved {out}  (play it as ppo:model={out})", flush=True)
    if not args.no_evaluate:
        start = time.perf_counter()
        result = evaluate(PPOBot(model=out), bots.load(args.opponent), Game.make(window=args.window))
        print(f"exact value against {args.opponent}: expected return {result.expected_return:+.4f}  "
              f"(win {result.win:.4f}, draw {result.draw:.4f}, loss {result.loss:.4f}, illegal {result.illegal:.4f}; "
              f"{time.perf_counter() - start:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
