"""Random games/s, one process: the batched engine beside OpenSpiel's ``phantom_ttt`` and pgx.

    python benchmarks/batch_throughput.py [--games 500000] [--rounds 5] [--pgx-python /tmp/pgxenv/bin/python]

Every side plays random against random on 3x3 to the end of each game, in one process:

- **rbt, arrays**: :func:`bots.batch.play_batch` with two ``random`` bots, window 2x2, the
  games of seeds ``0 .. games-1`` in batches of :data:`bots.batch.CHUNK`, the outcomes left in
  the engine's arrays (what ``rbt match`` counts), on the compiled kernels and on numpy;
- **rbt, records**: :func:`bots.batch.play_games`, the same games as ``GameRecord`` objects
  (what tournaments store);
- **OpenSpiel** ``phantom_ttt`` (C++, through pyspiel; ``pip install open_spiel``), one game at
  a time, ``state.apply_action(rng.choice(state.legal_actions()))``;
- **rbt match**: the whole command ``rbt match random random --games 1000000`` in a fresh
  process (start-up, seeding and counting included), timed from outside (``--match-games``);
- **pgx** ``tic_tac_toe`` (JAX on the CPU, vmapped, one jitted call per batch): run by
  ``benchmarks/pgx_side/random_games.py`` in pgx's own environment, given with ``--pgx-python``
  (pgx and JAX are never dependencies of rbt-arena); its best batch size is taken. XLA runs a
  batch on a pool of threads, so pgx uses every core: it is timed so, and again pinned to one
  core (``taskset -c 0``, where taskset exists), as our side runs.

The sides run in turn, ``--rounds`` times, because this machine's speed drifts; medians and the
medians of the per-round ratios are printed. A side that is not installed is skipped with a note.
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

from tournament_throughput import openspiel_random_games_per_second as openspiel  # the same playout loop

import bots
from bots.batch import CHUNK, COMPILED, play_batch, play_games, table_seats
from rbt_arena.rules.game import Game

GAME = Game((2, 2))


def rbt_arrays(games: int, compiled: bool) -> float:
    seats = table_seats(bots.load("random"), bots.load("random"), GAME)
    assert seats is not None
    start = time.perf_counter()
    for first in range(0, games, CHUNK):
        play_batch(seats[0], seats[1], GAME, list(range(first, min(first + CHUNK, games))), ("random", "random"),
                   compiled=compiled)
    return games / (time.perf_counter() - start)


def rbt_records(games: int) -> float:
    start = time.perf_counter()
    play_games(bots.load("random"), bots.load("random"), GAME, range(games))
    return games / (time.perf_counter() - start)


def rbt_match(games: int) -> float:
    """Games/s of the whole ``rbt match random random --games N`` command."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "tournaments.cli", "match", "random", "random", "--games", str(games)],
                   check=True, capture_output=True)
    return games / (time.perf_counter() - start)


def pgx(python: str | None, games: int, one_core: bool = False) -> tuple[int, float] | None:
    """pgx's best (batch size, games/s), from its own environment's interpreter (pinned to one
    core with ``one_core``); None if not given, or if pinning is asked for and taskset is missing."""
    if python is None or (one_core and shutil.which("taskset") is None):
        return None
    script = Path(__file__).with_name("pgx_side") / "random_games.py"
    pin = ["taskset", "-c", "0"] if one_core else []
    out = subprocess.run([*pin, python, str(script), "--games", str(games)], capture_output=True, text=True,
                         check=True)
    rates = {int(k): v for k, v in json.loads(out.stdout.strip().splitlines()[-1]).items()}
    best = max(rates, key=rates.__getitem__)
    return best, rates[best]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=500_000, help="games per side per round (default 500,000)")
    parser.add_argument("--openspiel-games", type=int, default=50_000, help="OpenSpiel's games per round")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--match-games", type=int, default=1_000_000, help="games of the rbt match command")
    parser.add_argument("--pgx-python", default=None, help="an interpreter with pgx and jax installed")
    args = parser.parse_args()
    rbt_arrays(20_000, COMPILED)  # warm: the bots' tables, the kernels loaded
    arrays, plain, records, matches, spiel, jax, jax_one = [], [], [], [], [], [], []
    for _ in range(args.rounds):
        arrays.append(rbt_arrays(args.games, COMPILED))
        plain.append(rbt_arrays(args.games, False))
        records.append(rbt_records(args.games // 5))
        matches.append(rbt_match(args.match_games))
        spiel.append(openspiel(args.openspiel_games))
        jax.append(pgx(args.pgx_python, args.games))
        jax_one.append(pgx(args.pgx_python, args.games, one_core=True))
    print(f"random vs random, 3x3, one process, {args.rounds} rounds (median games/s)")
    kind = "compiled" if COMPILED else "numpy, no numba"
    print(f"rbt, arrays ({kind:8})        {statistics.median(arrays):12,.0f}")
    print(f"rbt, arrays (numpy)           {statistics.median(plain):12,.0f}")
    print(f"rbt, records (tournaments)    {statistics.median(records):12,.0f}")
    print(f"rbt match, whole command      {statistics.median(matches):12,.0f}   ({args.match_games:,} games)")
    measured = [s for s in spiel if s is not None]
    if measured:
        print(f"OpenSpiel phantom_ttt         {statistics.median(measured):12,.0f}")
        print(f"ratio arrays/OpenSpiel        {statistics.median(a / s for a, s in zip(arrays, measured)):12.1f}x"
              "   (target: at least 10x)")
        print(f"ratio records/OpenSpiel       {statistics.median(r / s for r, s in zip(records, measured)):12.1f}x")
        print(f"ratio rbt match/OpenSpiel     {statistics.median(m / s for m, s in zip(matches, measured)):12.1f}x"
              "   (target: at least 5x)")
    else:
        print("OpenSpiel phantom_ttt         not installed (pip install open_spiel): no comparison")
    for label, runs in (("all cores", jax), ("one core", jax_one)):
        found = [j for j in runs if j is not None]
        if not found:
            print(f"pgx tic_tac_toe, {label:9}    not run (--pgx-python PATH: an interpreter with pgx and jax;"
                  " taskset for one core)")
            continue
        sizes = sorted({b for b, _ in found})
        print(f"pgx tic_tac_toe, {label:9}    {statistics.median(r for _, r in found):12,.0f}"
              f"   (best batch size: {', '.join(f'{b:,}' for b in sizes)})")
        print(f"ratio arrays/pgx, {label:9}   {statistics.median(a / r for a, (_, r) in zip(arrays, found)):12.2f}x"
              "   (target: at least 1x)")


if __name__ == "__main__":
    main()
