"""Random-play steps/s through rbt_arena.env() vs PettingZoo's tictactoe_v3 env(), side by side.

    pip install -e ".[bench]"      # pygame, which tictactoe_v3 imports
    python benchmarks/env_throughput.py [--steps 200000] [--rounds 5]

Both envs play uniformly random moves from their action masks with the same kind of loop
(``agent_iter``/``last``/``step``); rounds alternate so both see the same machine state.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")


def steps_per_second(make_env, steps: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    env = make_env()
    done_steps, game = 0, 0
    start = time.perf_counter()
    while done_steps < steps:
        env.reset(seed=game)
        game += 1
        for _ in env.agent_iter():
            obs, reward, term, trunc, info = env.last()
            if term or trunc:
                env.step(None)
            else:
                legal = np.flatnonzero(obs["action_mask"])
                env.step(int(legal[int(rng.integers(len(legal)))]))
            done_steps += 1
    return done_steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()

    from pettingzoo.classic import tictactoe_v3

    import rbt_arena

    ours, theirs = [], []
    for r in range(args.rounds):
        ours.append(steps_per_second(lambda: rbt_arena.env(window="2x2"), args.steps // args.rounds, r))
        theirs.append(steps_per_second(tictactoe_v3.env, args.steps // args.rounds, r))
    a, b = float(np.median(ours)), float(np.median(theirs))
    print(f"rbt_arena.env()       {a:12,.0f} steps/s  (median of {args.rounds} rounds)")
    print(f"tictactoe_v3.env()    {b:12,.0f} steps/s")
    print(f"ratio rbt/tictactoe   {a / b:12.2f}")


if __name__ == "__main__":
    main()
