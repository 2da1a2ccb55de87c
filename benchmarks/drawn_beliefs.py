"""Sampled and board-set beliefs in batches (bots.batch.DrawnSeat) vs game by game, side by side.

    python benchmarks/drawn_beliefs.py [--games 400] [--rounds 3]

Each case plays ``--games`` games of a belief bot against ``random``: by ``bots.play_games``,
which plays a ply of every game at once (the particle filter over the batch,
ParticleFilter.update_many; exact board sets game by game inside the batch), and by
``bots.play_game`` one game at a time. The records are checked equal each round. Rounds alternate
the sides; medians (games/s) and their ratio are printed.
"""

from __future__ import annotations

import argparse
import statistics
import time

import bots
from rbt_arena.rules.game import Game
from rbt_arena.rules.streams import game_seed

CASES = [
    ("qmix:belief=particles:n=64", "3x3", 3, "2x2"),
    ("qmix:belief=particles:n=1024", "3x3", 3, "1x1"),
    ("qmix:belief=particles:n=64", "4x4", 3, "2x2"),
    ("qmix", "4x4", 3, "2x2"),
    ("maxbelief:belief=exact", "4x4", 4, "2x2"),
]


def timed(spec: str, game: Game, seeds: list[int], batched: bool) -> tuple[float, list]:
    blind, sighted = bots.load(spec), bots.load("random")
    start = time.perf_counter()
    if batched:
        records = bots.play_games(blind, sighted, game, seeds)
    else:
        records = [bots.play_game(blind, sighted, game, s) for s in seeds]
    return len(seeds) / (time.perf_counter() - start), [(r.moves, r.windows, r.outcome) for r in records]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=400)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    print(f"{'bot':<30} {'board':>7} {'window':>6} {'batched games/s':>16} {'one by one':>11} {'ratio':>7}")
    for spec, board, k, window in CASES:
        game = Game.make(window=window, board=board, k=k)
        timed(spec, game, [game_seed(99, i) for i in range(20)], True)  # warm: engines and kernels
        timed(spec, game, [game_seed(99, i) for i in range(20)], False)
        ours, theirs = [], []
        for r in range(args.rounds):
            seeds = [game_seed(r, i) for i in range(args.games)]
            a, games_a = timed(spec, game, seeds, True)
            b, games_b = timed(spec, game, seeds, False)
            if games_a != games_b:
                raise SystemExit(f"{spec} on {board}: the batched games differ from play_game's")
            ours.append(a)
            theirs.append(b)
        a, b = statistics.median(ours), statistics.median(theirs)
        print(f"{spec:<30} {board + ' k=' + str(k):>7} {window:>6} {a:16,.0f} {b:11,.0f} {a / b:6.1f}x")


if __name__ == "__main__":
    main()
