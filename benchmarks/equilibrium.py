"""The two equilibrium solvers side by side: HiGHS's LP on the sequence form and CFR+ to a target
exploitability, each in a fresh process (time and peak memory), alternating rounds.

    python benchmarks/equilibrium.py [--games 3x3,0x0,3x2s] [--rounds 3] [--target 1e-3]

A game is a window, ``s`` for the sighted seat first. Each solve builds the tree and certifies its
result by both best responses (``rbt_arena.equilibrium.plans``); the LP's bracket is exact (its gap is
rounding), CFR+'s is at most ``--target`` wide. The ratio is CFR+'s time over the LP's.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys

_ONE = """
import resource, sys, time
from rbt_arena.equilibrium.cfr import cfr_plus
from rbt_arena.equilibrium.solve import solve
from rbt_arena.rules.game import Game, parse_size
from rbt_arena.equilibrium.sequence_form import GameTree
text, how, target = sys.argv[1], sys.argv[2], float(sys.argv[3])
game = Game(parse_size(text.rstrip("s")), blind_first=not text.endswith("s"))
start = time.perf_counter()
if how == "lp":
    eq = solve(game)
    lower, upper, steps = eq.lower, eq.upper, 0
else:
    run = cfr_plus(GameTree.build(game), target=target)
    lower, upper, steps = run.lower, run.upper, run.iterations
seconds = time.perf_counter() - start
print(seconds, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20, lower, upper, steps)
"""


def one(game: str, how: str, target: float) -> list[float]:
    out = subprocess.run([sys.executable, "-c", _ONE, game, how, str(target)], check=True, capture_output=True,
                         text=True).stdout.split()
    return [float(v) for v in out]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", default="3x3,0x0,3x2s")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--target", type=float, default=1e-3)
    args = parser.parse_args()
    print(f"{'game':6s} {'LP s':>8s} {'LP GB':>6s} {'CFR+ s':>8s} {'CFR+ GB':>8s} {'iterations':>10s} {'ratio':>6s}"
          f"  bracket (LP; CFR+)   medians of {args.rounds}, alternating")
    for game in args.games.split(","):
        runs: dict[str, list[list[float]]] = {"lp": [], "cfr": []}
        for r in range(args.rounds):
            for how in ("lp", "cfr") if r % 2 == 0 else ("cfr", "lp"):
                runs[how].append(one(game, how, args.target))
        med = {how: [statistics.median(col) for col in zip(*rows)] for how, rows in runs.items()}
        lp, cfr = med["lp"], med["cfr"]
        print(f"{game:6s} {lp[0]:8.1f} {lp[1]:6.2f} {cfr[0]:8.1f} {cfr[1]:8.2f} {cfr[4]:10.0f} {cfr[0] / lp[0]:5.2f}x"
              f"  [{lp[2]:+.6f}, {lp[3]:+.6f}]; [{cfr[2]:+.6f}, {cfr[3]:+.6f}]")


if __name__ == "__main__":
    main()
