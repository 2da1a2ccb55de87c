"""Games/s of the default tournament (four built-in bots, window 2x2) with 1 and 2 workers, and
random-vs-random games/s of our game runner beside OpenSpiel's ``phantom_ttt`` (C++).

    python benchmarks/tournament_throughput.py [--games 1000] [--rounds 7] [--target 1000,20000]

First, the target: the default tournament, stored, ``--jobs 2``, at 1,000 and 20,000 games a
pairing, side by side with OpenSpiel's random games/s (the two in turn each round).

Each run plays every pairing into a fresh SQLite store in a temporary directory, exactly as
``rbt tournament --jobs J`` does; the clock covers playing and storing (worker start-up
included), not Python's own start-up. A round runs ``--jobs 1``, ``--jobs 2`` and then the
*ceiling*: two independent ``--jobs 1`` tournaments at once, each playing every game. Nothing is
shared or split between those two, so ``2 x`` (``--jobs 1`` alone) / (the slower of the two) is
the speed-up two cores give this work on this machine at that moment — busy cores here do not
each keep the speed of one alone (shared caches and memory, the host's other guests). Medians
over the rounds are printed, because a shared machine's speed drifts between runs; the speed-up,
the ceiling and their ratio are medians of the per-round figures. Then the same games in one
process, twice with the same bots: the difference is the cost of the bots' first visits (each
information state's exact belief and decision, computed when a game first meets it), and the
rate a tournament of this size could reach if nothing else cost anything.

The OpenSpiel line needs ``pip install open_spiel`` (never a dependency of rbt-arena); it is
skipped with a note when pyspiel is not installed. Both sides play uniformly random moves among
the cells the mover does not know to be occupied, to the end of the game, in one process: ours
through the fast runner :func:`bots.batch.play_games` (two ``random`` bots, window 2x2, every
game seeded from its own seed exactly as in tournaments — the records equal ``play_game``'s),
in one batch as ``rbt match`` plays and in batches of 256 as a tournament worker plays a chunk;
OpenSpiel's by ``state.apply_action(rng.choice(state.legal_actions()))`` until
``state.is_terminal()`` (in phantom tic-tac-toe a move onto a hidden mark is retried). The three
are run in turn five times and the ratios are medians of the per-round ratios.
"""

from __future__ import annotations

import argparse
import multiprocessing
import random
import statistics
import tempfile
import time
from pathlib import Path

import bots
from bots.batch import play_games
from rbt_arena import memo
from rbt_arena.rules.game import Game
from rbt_arena.rules.streams import game_seed
from tournaments.config import TournamentConfig
from tournaments.tournament import run_tournament


def games_per_second(games: int, jobs: int, barrier=None) -> tuple[int, float]:
    """(games, games/s) of one default tournament; the clock starts when ``barrier`` opens (the
    library call's own clock: playing and storing, worker start-up included)."""
    with tempfile.TemporaryDirectory() as tmp:
        cfg = TournamentConfig(games=games, jobs=jobs, db=str(Path(tmp) / "bench.sqlite"))
        if barrier is not None:
            barrier.wait()
        run = run_tournament(cfg)
        assert run.played == run.results["games"]
    return run.played, run.played / run.seconds


def _timed_alone(games: int, barrier, results) -> None:
    results.put(games_per_second(games, 1, barrier)[1])


def ceiling(games: int, rate_alone: float) -> float:
    """The speed-up two cores give this work when nothing is shared: two independent ``--jobs 1``
    tournaments at once, each playing every game, against ``rate_alone`` of one alone."""
    ctx = multiprocessing.get_context("fork")
    barrier, results = ctx.Barrier(2), ctx.Queue()
    procs = [ctx.Process(target=_timed_alone, args=(games, barrier, results)) for _ in range(2)]
    for p in procs:
        p.start()
    slowest = min(results.get() for _ in procs)
    for p in procs:
        p.join()
    return 2 * slowest / rate_alone


def runner_random_games_per_second(games: int, batch: int) -> float:
    """The fast runner: ``random`` blind against ``random`` sighted, window 2x2, one process,
    ``batch`` seeds per call (fresh bots: their memos start empty)."""
    game, blind, sighted = Game((2, 2)), bots.load("random"), bots.load("random")
    start = time.perf_counter()
    for first in range(0, games, batch):
        play_games(blind, sighted, game, range(first, min(first + batch, games)))
    return games / (time.perf_counter() - start)


def first_visits(games: int) -> tuple[float, float]:
    """The default tournament's games played in one process (no store) with fresh bots, then
    again with the same bots: (cold seconds, warm seconds). The same games; the difference is what
    the bots' first visits cost (each new information state's belief update and decision)."""
    game = Game((2, 2))
    seeds = [game_seed(0, i) for i in range(games)]
    memo.clear()  # nothing of an earlier run: the belief trackers' nodes and decisions are memos
    pairs = [(bots.load(b), bots.load(s)) for b in ("random", "minimax", "qmix", "maxbelief")
             for s in ("random", "minimax")]
    for bot in {id(b): b for pair in pairs for b in pair}.values():
        bot.prepare(game)  # what a tournament's parent builds before its workers fork
    times = []
    for _ in range(2):
        start = time.perf_counter()
        for blind, sighted in pairs:
            play_games(blind, sighted, game, seeds)
        times.append(time.perf_counter() - start)
    return times[0], times[1]


def openspiel_random_games_per_second(games: int) -> float | None:
    """OpenSpiel's phantom tic-tac-toe, random playouts through pyspiel; None if not installed."""
    try:
        import pyspiel
    except ImportError:
        return None
    game, rng = pyspiel.load_game("phantom_ttt"), random.Random(0)
    start = time.perf_counter()
    for _ in range(games):
        state = game.new_initial_state()
        while not state.is_terminal():
            state.apply_action(rng.choice(state.legal_actions()))
    return games / (time.perf_counter() - start)


def against_openspiel(per_pairing: list[int], rounds: int, playouts: int) -> None:
    """The target of issue 37: the default tournament, stored, ``--jobs 2``, against OpenSpiel's
    random games/s, the two taking turns; the ratio is the median of the per-round ratios."""
    for games in per_pairing:
        ours, theirs = [], []
        for _ in range(rounds):
            ours.append(games_per_second(games, 2)[1])
            theirs.append(openspiel_random_games_per_second(playouts))
        if any(t is None for t in theirs):
            print(f"{games:,} a pairing: --jobs 2 {statistics.median(ours):,.0f} games/s; pyspiel not installed")
            continue
        ratios = [a / b for a, b in zip(ours, theirs) if b is not None]
        print(f"{games:>6,} a pairing, --jobs 2, stored {statistics.median(ours):10,.0f} games/s   "
              f"pyspiel random {statistics.median(t for t in theirs if t is not None):10,.0f}   ratio "
              f"{statistics.median(ratios):.2f} [{', '.join(f'{r:.2f}' for r in ratios)}]")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=1000, help="games per pairing")
    parser.add_argument("--rounds", type=int, default=7, help="runs of each setting, in turn")
    parser.add_argument("--playouts", type=int, default=20000, help="random games for the OpenSpiel comparison")
    parser.add_argument("--target", type=str, default="1000,20000",
                        help="games per pairing of the side-by-side with OpenSpiel (comma-separated; '' skips it)")
    args = parser.parse_args()
    if args.target:
        print("default tournament against OpenSpiel's random games, taking turns (median of the per-round ratios)")
        against_openspiel([int(g) for g in args.target.split(",")], args.rounds, args.playouts)
    one, two, ceilings = [], [], []
    for _ in range(args.rounds):
        n, rate = games_per_second(args.games, 1)
        one.append(rate)
        two.append(games_per_second(args.games, 2)[1])
        ceilings.append(ceiling(args.games, rate))
    ratios = [b / a for a, b in zip(one, two)]
    shares = [r / c for r, c in zip(ratios, ceilings)]
    print(f"default tournament, {n} games, {args.rounds} rounds (median; all rounds in brackets)")
    print(f"--jobs 1   {statistics.median(one):10,.0f} games/s   [{', '.join(f'{r:,.0f}' for r in one)}]")
    print(f"--jobs 2   {statistics.median(two):10,.0f} games/s   [{', '.join(f'{r:,.0f}' for r in two)}]")
    print(f"speed-up   {statistics.median(ratios):10.2f}           [{', '.join(f'{r:.2f}' for r in ratios)}]")
    print(f"ceiling    {statistics.median(ceilings):10.2f}           [{', '.join(f'{r:.2f}' for r in ceilings)}]"
          "   (two --jobs 1 runs at once vs one alone)")
    print(f"of ceiling {statistics.median(shares):10.0%}           [{', '.join(f'{r:.0%}' for r in shares)}]")
    visits = [first_visits(args.games) for _ in range(args.rounds)]
    cold, warm = statistics.median(v[0] for v in visits), statistics.median(v[1] for v in visits)
    print(f"one process, no store: cold {cold:.3f} s, warm {warm:.3f} s (the bots' tables filled): the first "
          f"visits cost {cold - warm:.3f} s, {(cold - warm) / cold:.0%} of the cold run")
    print(f"  with nothing but them, split over two workers: at most {2 * n / (cold - warm):,.0f} games/s")
    # Ours and theirs in turn, five times: the machine's speed drifts between the runs.
    whole: list[float] = []
    chunked: list[float] = []
    theirs: list[float | None] = []
    for _ in range(5):
        whole.append(runner_random_games_per_second(args.playouts, args.playouts))
        chunked.append(runner_random_games_per_second(args.playouts, 256))
        theirs.append(openspiel_random_games_per_second(args.playouts))
    print(f"random vs random, one process, {args.playouts} games, {len(whole)} rounds (median)")
    print(f"rbt play_games, one batch   {statistics.median(whole):10,.0f} games/s")
    print(f"rbt play_games, batches of 256 {statistics.median(chunked):7,.0f} games/s")
    measured = [t for t in theirs if t is not None]
    if not measured:
        print("pyspiel                     not installed (pip install open_spiel): no comparison")
    else:
        print(f"pyspiel phantom_ttt         {statistics.median(measured):10,.0f} games/s")
        print(f"ratio, one batch            {statistics.median(a / b for a, b in zip(whole, measured)):10.2f}")
        print(f"ratio, batches of 256       {statistics.median(a / b for a, b in zip(chunked, measured)):10.2f}")

if __name__ == "__main__":
    main()
