"""The particle study's cells (``rbt samples``): in batches vs game by game, side by side.

    python benchmarks/samples_study.py [--episodes 300] [--rounds 3] [--windows 1x1 2x2 3x2] [--ns 1 64 1024]

Each cell is ``tournaments.studies.samples.study_cell`` (``qmix`` with n particles against
``random``, the exact posterior and the checks at every move, exact ``qmix`` on the same games),
once with its particle games in batches and once with ``batched=False``, the study's code before
batches: every game by ``play_game``. The two give the same row (checked here each round, timing
aside). Rounds alternate the sides; the medians of the summed cells and their ratio are printed,
and the ratio per cell.
"""

from __future__ import annotations

import argparse
import statistics
import time

from rbt_arena.rules.game import parse_size
from tournaments.studies.samples import study_cell


def timed_cell(window: tuple[int, int], n: int, episodes: int, batched: bool) -> tuple[float, dict]:
    start = time.perf_counter()
    row = study_cell(window, n, episodes, 0, batched=batched)
    return time.perf_counter() - start, {k: v for k, v in row.items() if k != "us_per_move"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--windows", nargs="+", default=["1x1", "2x2", "3x2"])
    parser.add_argument("--ns", nargs="+", type=int, default=[1, 64, 1024])
    args = parser.parse_args()
    cells = [(parse_size(w), n) for w in args.windows for n in args.ns]
    for w, n in cells:  # warm: exact qmix's decisions, the engine and the compiled loop, on both sides
        study_cell(w, n, 20, 0)
        study_cell(w, n, 20, 0, batched=False)
    ours: dict = {c: [] for c in cells}
    theirs: dict = {c: [] for c in cells}
    for _ in range(args.rounds):
        for c in cells:
            a, row_a = timed_cell(*c, args.episodes, True)
            b, row_b = timed_cell(*c, args.episodes, False)
            if row_a != row_b:
                raise SystemExit(f"cell {c}: the batched row differs from game by game's")
            ours[c].append(a)
            theirs[c].append(b)
    print(f"{'window':>6} {'n':>5} {'batched s':>10} {'one by one s':>13} {'ratio':>7}")
    for (w, n) in cells:
        a, b = statistics.median(ours[(w, n)]), statistics.median(theirs[(w, n)])
        print(f"{w[0]}x{w[1]:<4} {n:>5} {a:10.2f} {b:13.2f} {b / a:6.1f}x")
    total_a = statistics.median([sum(ours[c][r] for c in cells) for r in range(args.rounds)])
    total_b = statistics.median([sum(theirs[c][r] for c in cells) for r in range(args.rounds)])
    print(f"all cells, {args.episodes} episodes each: batched {total_a:.1f} s, one by one {total_b:.1f} s, "
          f"ratio {total_b / total_a:.1f}x (median of {args.rounds} rounds; the same rows)")


if __name__ == "__main__":
    main()
