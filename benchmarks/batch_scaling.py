"""How the batched engine's cost grows with the batch and the board, beside play_game.

    python benchmarks/batch_scaling.py [--rounds 3]

Random against random (window 2x2; k = 3 on 3x3 and 4x4, 4 on 5x5 and 6x6, 5 on 7x7 and 8x8), one
process: games/s of
:func:`bots.batch.play_tables` (the outcomes in arrays) for batches of 1,024 to 65,536 games, and
of :func:`bots.play_game` (one game at a time through the env) on the same board, in turn, with
the ratio of the best batch to it. Then the numpy path (no numba) at 16,384 on each board.
"""

from __future__ import annotations

import argparse
import statistics
import time

import bots
import bots.batch
from bots.batch import play_batch, table_seats
from bots.play import play_game
from rbt_arena.rules.game import Game

BOARDS = {"3x3": Game.make(window="2x2"), "4x4": Game.make(window="2x2", board="4x4"),
          "5x5": Game.make(window="2x2", board="5x5", k=4), "6x6": Game.make(window="2x2", board="6x6", k=4),
          "7x7": Game.make(window="2x2", board="7x7", k=5), "8x8": Game.make(window="2x2", board="8x8", k=5)}
SIZES = (1024, 4096, 16384, 65536)


def batched(game: Game, n: int, first: int) -> float:
    seats = table_seats(bots.load("random"), bots.load("random"), game)
    assert seats is not None
    start = time.perf_counter()
    play_batch(seats[0], seats[1], game, list(range(first, first + n)), ("random", "random"),
               compiled=bots.batch.COMPILED)
    return n / (time.perf_counter() - start)


def scalar(game: Game, n: int) -> float:
    blind, sighted = bots.load("random"), bots.load("random")
    start = time.perf_counter()
    for seed in range(n):
        play_game(blind, sighted, game, seed)
    return n / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    print(f"{'board':6}" + "".join(f"{n:>11,}" for n in SIZES) + f"{'play_game':>11}{'ratio':>8}   (games/s)")
    for name, game in BOARDS.items():
        batched(game, 1024, 0)  # compile and warm
        rates: dict[int, list[float]] = {n: [] for n in SIZES}
        one: list[float] = []
        for r in range(args.rounds):
            for n in SIZES:
                rates[n].append(batched(game, n, (r + 1) * 100_000))
            one.append(scalar(game, 300))
        best = max(statistics.median(v) for v in rates.values())
        print(f"{name:6}" + "".join(f"{statistics.median(rates[n]):>11,.0f}" for n in SIZES)
              + f"{statistics.median(one):>11,.0f}{best / statistics.median(one):>7.0f}x")
    compiled = bots.batch.COMPILED
    bots.batch.COMPILED = False
    print("numpy path (no numba), 16,384 games: " + ", ".join(
        f"{name} {statistics.median(batched(g, 16384, 10**6 + r * 16384) for r in range(args.rounds)):,.0f}"
        for name, g in BOARDS.items()))
    bots.batch.COMPILED = compiled


if __name__ == "__main__":
    main()
