"""The folded tree's builder, a turn in parts against a turn at once: seconds and peak memory.

    python benchmarks/folded_build.py --window 2x2 --rounds 3
    python benchmarks/folded_build.py --window 3x1 --sighted-first

:func:`rbt_arena.equilibrium.folded.build` expands each turn's frontier a range of sequences at a
time (:data:`~rbt_arena.equilibrium.folded.CHUNK` nodes); the baseline expands it all at once
(``chunk`` larger than any frontier), as the builder did before. Both build the same tree (the
tests check it). Each build is a process of its own, so its peak resident memory is its own; the
two sides alternate, and the table gives every round, the medians and their ratios.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

WORKER = r"""
import json, resource, sys, time
from rbt_arena.rules.game import Game
from rbt_arena.equilibrium import folded
args = json.loads(sys.argv[1])
game = Game(window=tuple(args["window"]), blind_first=args["blind_first"])
start = time.perf_counter()
tree = folded.build(game, max_leaves=10**10, chunk=args["chunk"] or folded.CHUNK)
print(json.dumps({"seconds": time.perf_counter() - start, "leaves": tree.n_leaves,
                  "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20}))
"""

SIDES = {"in parts (default)": 0, "a turn at once (baseline)": 10**12}


def run_one(window: tuple[int, int], blind_first: bool, chunk: int) -> dict:
    args = {"window": window, "blind_first": blind_first, "chunk": chunk}
    out = subprocess.run([sys.executable, "-c", WORKER, json.dumps(args)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--window", default="2x2", help="ROWSxCOLS (default 2x2)")
    p.add_argument("--sighted-first", action="store_true")
    p.add_argument("--rounds", type=int, default=3)
    args = p.parse_args()
    window = tuple(int(v) for v in args.window.split("x"))
    assert len(window) == 2
    found: dict[str, list[dict]] = {side: [] for side in SIDES}
    print(f"window {args.window}, {'sighted' if args.sighted_first else 'blind'} first: the folded tree's build")
    print(f"{'round':>5} {'side':<26} {'leaves':>13} {'seconds':>8} {'peak GB':>8}")
    for r in range(1, args.rounds + 1):
        for side, chunk in (SIDES.items() if r % 2 else reversed(SIDES.items())):
            row = run_one(window, not args.sighted_first, chunk)
            found[side].append(row)
            print(f"{r:>5} {side:<26} {row['leaves']:>13,} {row['seconds']:>8.1f} {row['rss']:>8.2f}", flush=True)
    med = {side: (statistics.median(r["seconds"] for r in rows), statistics.median(r["rss"] for r in rows))
           for side, rows in found.items()}
    (parts, base) = med["in parts (default)"], med["a turn at once (baseline)"]
    print(f"medians: in parts {parts[0]:.1f} s, {parts[1]:.2f} GB; at once {base[0]:.1f} s, {base[1]:.2f} GB; "
          f"ratio (baseline / parts): time {base[0] / parts[0]:.2f}x, memory {base[1] / parts[1]:.2f}x")


if __name__ == "__main__":
    main()
