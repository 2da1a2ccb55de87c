"""The scalable solver's methods side by side with today's CFR+: time per iteration, memory and the
certified gap over time, on one game.

    python benchmarks/equilibrium_solver.py --window 3x2 --sighted-first --seconds 60
    python benchmarks/equilibrium_solver.py --window 3x1 --sighted-first --seconds 300

Each run is a process of its own (so its peak memory is its own), in turn: the baseline
(:func:`rbt_arena.equilibrium.cfr.cfr_plus`, numpy, on the whole tree) and each method of
:class:`rbt_arena.equilibrium.solver.Solver` on the folded tree, each for ``--seconds`` of solving
after its tree is built; the gap is checked every ``--check`` iterations (the checks' time counts).
The table gives the build's seconds, the seconds per iteration, the peak resident memory, the gap
at a few moments and when each gap was first reached. ``--rounds N`` runs the set N times (in turn)
and prints every round: this machine's speed drifts.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

WORKER = r"""
import json, resource, sys, time
from rbt_arena.rules.game import Game
args = json.loads(sys.argv[1])
game = Game(window=tuple(args["window"]), blind_first=args["blind_first"])
start = time.perf_counter()
trace = []
if args["method"] == "baseline":
    from rbt_arena.equilibrium.cfr import cfr_plus
    from rbt_arena.equilibrium.sequence_form import GameTree
    tree = GameTree.build(game, max_leaves=10**9)
    built = time.perf_counter() - start
    t0 = time.perf_counter()
    run = cfr_plus(tree, target=0.0, check_every=args["check"], max_seconds=args["seconds"],
                   on_check=lambda it, lo, hi: trace.append((time.perf_counter() - t0, it, lo, hi)))
    iterations = run.iterations
else:
    from rbt_arena.equilibrium import folded
    from rbt_arena.equilibrium.solver import Solver
    tree = folded.build(game, max_leaves=10**9)
    built = time.perf_counter() - start
    solver = Solver(tree, args["method"])
    t0 = time.perf_counter()
    solver.run(target=0.0, check_every=args["check"], max_seconds=args["seconds"],
               on_check=lambda s, lo, hi: trace.append((time.perf_counter() - t0, s.iterations, lo, hi)))
    iterations = solver.iterations
seconds = trace[-1][0] if trace else 0.0
print(json.dumps({"built": built, "leaves": tree.n_leaves, "iterations": iterations, "seconds": seconds,
                  "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20, "trace": trace}))
"""

MARKS = (10, 30, 60, 120, 300, 600, 1800)
GAPS = (1e-1, 1e-2, 3e-3, 1e-3)


def run_one(method: str, window: tuple[int, int], blind_first: bool, seconds: float, check: int) -> dict:
    args = {"method": method, "window": window, "blind_first": blind_first, "seconds": seconds, "check": check}
    proc = subprocess.run([sys.executable, "-c", WORKER, json.dumps(args)], capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.splitlines()[-1])


def gap_at(trace: list, moment: float) -> str:
    before = [hi - lo for t, _, lo, hi in trace if t <= moment]
    return f"{min(before):.1e}" if before else "-"


def reached(trace: list, gap: float) -> str:
    for t, _, lo, hi in trace:
        if hi - lo <= gap:
            return f"{t:.0f} s"
    return "-"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--window", default="3x2")
    parser.add_argument("--sighted-first", action="store_true")
    parser.add_argument("--seconds", type=float, default=60.0, help="seconds of solving per method")
    parser.add_argument("--check", type=int, default=25, help="iterations between certificates")
    parser.add_argument("--methods", default="baseline,cfr+,dcfr,pcfr+")
    parser.add_argument("--rounds", type=int, default=1)
    args = parser.parse_args()
    rows, cols = (int(x) for x in args.window.split("x"))
    window = (rows, cols)
    blind_first = not args.sighted_first
    marks = [m for m in MARKS if m <= args.seconds]
    order = "blind first" if blind_first else "sighted first"
    print(f"window {args.window}, {order}: {args.seconds:.0f} s of solving each, a certificate every {args.check} "
          "iterations (baseline: today's numpy CFR+ on the whole tree; the methods on the folded tree)")
    header = (f"{'round':>5} {'method':>8} {'leaves':>11} {'build s':>7} {'s/iter':>7} {'GB':>5} "
              + " ".join(f"{f'gap@{m}s':>9}" for m in marks) + " " + " ".join(f"{f'<={g:g}':>8}" for g in GAPS))
    print(header)
    for r in range(args.rounds):
        for method in args.methods.split(","):
            start = time.perf_counter()
            out = run_one(method, window, blind_first, args.seconds, args.check)
            per = out["seconds"] / max(out["iterations"], 1)
            last = out["trace"][-1] if out["trace"] else (0, 0, float("nan"), float("nan"))
            print(f"{r + 1:>5} {method:>8} {out['leaves']:>11,} {out['built']:>7.1f} {per:>7.3f} {out['rss']:>5.1f} "
                  + " ".join(f"{gap_at(out['trace'], m):>9}" for m in marks) + " "
                  + " ".join(f"{reached(out['trace'], g):>8}" for g in GAPS)
                  + f"   [{last[2]:.6f}, {last[3]:.6f}] ({time.perf_counter() - start:.0f} s in all)", flush=True)


if __name__ == "__main__":
    main()
