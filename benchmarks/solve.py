"""Solve time and number of distinct beliefs of the optimal blind policy, per paper window.

    python benchmarks/solve.py [--windows 1x1,2x1,2x2,3x1,3x2]

Solves from scratch (the disk cache is neither read nor written), so the times are the cost a
first ``rbt solve`` pays; later runs load the table in well under a second.
"""

from __future__ import annotations

import argparse
import time

from rbt_arena.exact.belief_mdp import Solver
from rbt_arena.rules.game import Game, parse_size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--windows", default="1x1,2x1,2x2,3x1,3x2")
    args = parser.parse_args()
    print(f"{'window':>6}  {'value':>9}  {'beliefs':>9}  {'seconds':>8}  {'µs/belief':>9}")
    for text in args.windows.split(","):
        solver = Solver(Game(parse_size(text)))
        start = time.perf_counter()
        value = solver.solve(use_cache=False)
        elapsed = time.perf_counter() - start
        n = solver.beliefs_solved
        print(f"{text:>6}  {value:+9.6f}  {n:9,}  {elapsed:8.1f}  {1e6 * elapsed / n:9.0f}")


if __name__ == "__main__":
    main()
