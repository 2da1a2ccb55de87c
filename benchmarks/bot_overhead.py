"""What a belief bot costs: full games/s of qmix vs random through rbt_arena.env(), divided by
random vs random through the same env, side by side in one run.

    python benchmarks/bot_overhead.py [--games 3000] [--window 2x2]

Bots are driven with the PettingZoo loop a user writes (``agent_iter``/``last``/``step``).
The first round warms qmix's per-information-state caches, as any long run would.
"""

from __future__ import annotations

import argparse
import time

import bots
import rbt_arena
from rbt_arena.rules.game import Game, parse_size
from rbt_arena.rules.streams import Rng, bot_key


def games_per_second(blind_spec: str, games: int, window: tuple[int, int]) -> float:
    env = rbt_arena.env(window=window)
    game = Game(window)
    blind, sighted = bots.load(blind_spec), bots.load("random")
    start = time.perf_counter()
    for i in range(games):
        env.reset(seed=i)
        blind.reset("blind", Rng(bot_key(i, "blind", blind_spec)), game)
        sighted.reset("sighted", Rng(bot_key(i, "sighted", "random")), game)
        players = {"blind_0": blind, "sighted_0": sighted}
        for agent in env.agent_iter():
            obs, _, term, trunc, info = env.last()
            env.step(None if term or trunc else players[agent].act(obs, info))
    return games / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=3000)
    parser.add_argument("--window", default="2x2")
    args = parser.parse_args()
    window = parse_size(args.window)
    games_per_second("qmix", args.games, window)  # warm-up round
    qmix = games_per_second("qmix", args.games, window)
    rand = games_per_second("random", args.games, window)
    print(f"qmix vs random     {qmix:9,.0f} games/s")
    print(f"random vs random   {rand:9,.0f} games/s")
    print(f"ratio              {qmix / rand:9.2f}")


if __name__ == "__main__":
    main()
