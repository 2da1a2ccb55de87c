"""The fully observable engine per board: what a solve costs, and a Q row, beside the 3x3 table.

    python benchmarks/fully_observable.py [--rounds 3]

For the boards solved exactly (up to 16 cells) it times the retrograde solve in a fresh process
(the numba kernels loaded from their cache, the tables built: layers, perfect-play scores, the
uniform model's reply values) and its peak memory (VmHWM: a forked child's ru_maxrss starts at its
parent's). For every board it times Q rows of positions
met in random play, in batches (the exact tables' look-ups, or the depth-2 search beyond 16 cells,
whose nodes per second it prints), beside the 3x3 Q table's row look-up, the baseline. Rounds
alternate the boards; medians.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np

from rbt_arena.fully_observable import retrograde, search
from rbt_arena.fully_observable.engine import engine_for
from rbt_arena.fully_observable.qvalues import q_table
from rbt_arena.rules.game import geometry
from rbt_arena.rules.positions import INDEX

BOARDS = [(3, 3, 3), (3, 4, 3), (4, 4, 3), (4, 4, 4), (5, 5, 4), (6, 6, 5)]
SOLVE = """
import json, time
from rbt_arena.rules.game import geometry
from rbt_arena.fully_observable import retrograde
g = geometry({r}, {c}, {k})
start = time.perf_counter()
retrograde.layers(g); retrograde.scores(g); retrograde.reply_values(g, "uniform", "expectimax")
print(json.dumps({{"seconds": time.perf_counter() - start,
                  "mb": int(next(l for l in open("/proc/self/status") if l.startswith("VmHWM")).split()[1]) / 1024}}))
"""


def positions(board: tuple[int, int, int], count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Positions the blind seat is to move in, from random play (mover's and other's masks)."""
    g = geometry(*board)
    rng = np.random.default_rng(seed)
    movers: list[int] = []
    others: list[int] = []
    while len(movers) < count:
        mover = other = 0
        for _ in range(int(rng.integers(0, g.cells // 2))):
            empty = [c for c in range(g.cells) if not (mover | other) >> c & 1]
            mover |= 1 << int(rng.choice(empty))
            if g.has_line(mover):
                break
            mover, other = other, mover
        if not (g.has_line(mover) or g.has_line(other)) and bin(mover).count("1") == bin(other).count("1"):
            movers.append(mover)
            others.append(other)
    return np.array(movers, dtype=np.int64), np.array(others, dtype=np.int64)


def us_per_row(board: tuple[int, int, int], batch: tuple[np.ndarray, np.ndarray]) -> tuple[float, float | None]:
    """Microseconds per Q row, and nodes per second where the rows are searched."""
    g = geometry(*board)
    engine = engine_for(g)
    start = time.perf_counter()
    if engine.exact:
        engine.q_rows(*batch)
        return 1e6 * (time.perf_counter() - start) / len(batch[0]), None
    nodes = np.zeros(1, dtype=np.int64)
    search.searched_q_rows(g, "uniform", "expectimax", search.DEPTH, *batch, nodes=nodes)
    seconds = time.perf_counter() - start
    return 1e6 * seconds / len(batch[0]), float(nodes[0]) / seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--rows", type=int, default=2000, help="positions per Q-row batch")
    args = parser.parse_args()
    solves: dict[tuple, list[dict]] = {}
    rows: dict[tuple, list[float]] = {}
    rates: dict[tuple, list[float]] = {}
    batches = {b: positions(b, args.rows, 1) for b in BOARDS}
    table = q_table("uniform")
    numbers = np.array([INDEX[(int(m), int(o))] for m, o in zip(*batches[(3, 3, 3)])])  # the same 3x3 positions
    for b in BOARDS:  # warm-up: the tables, the kernels
        us_per_row(b, batches[b])
    baseline = []
    for r in range(args.rounds):
        for b in BOARDS if r % 2 == 0 else BOARDS[::-1]:
            if retrograde.fits(geometry(*b)):
                out = subprocess.run([sys.executable, "-c", SOLVE.format(r=b[0], c=b[1], k=b[2])], capture_output=True,
                                     text=True, check=True).stdout
                solves.setdefault(b, []).append(json.loads(out))
            us, rate = us_per_row(b, batches[b])
            rows.setdefault(b, []).append(us)
            if rate is not None:
                rates.setdefault(b, []).append(rate)
        start = time.perf_counter()
        table[numbers]  # noqa: B018 - the 3x3 table's rows: the baseline
        baseline.append(1e6 * (time.perf_counter() - start) / len(numbers))
    base = statistics.median(baseline)
    print(f"{args.rounds} rounds, medians; Q rows of {args.rows} positions from random play, one process")
    print(f"3x3 table look-up (baseline): {base:.3f} µs a row")
    print(f"{'board':9} {'solve':>9} {'peak MB':>8} {'µs/Q row':>10} {'vs table':>9} {'nodes/s':>12}")
    for b in BOARDS:
        solve = solves.get(b)
        solve_text = f"{statistics.median(s['seconds'] for s in solve):8.2f}s" if solve else "   search"
        mb = f"{statistics.median(s['mb'] for s in solve):8.0f}" if solve else "       -"
        us = statistics.median(rows[b])
        rate_text = f"{statistics.median(rates[b]):12,.0f}" if b in rates else "           -"
        print(f"{b[0]}x{b[1]} k={b[2]} {solve_text} {mb} {us:10.2f} {us / base:8.0f}x {rate_text}")


if __name__ == "__main__":
    main()
