"""Games/s of the default tournament (four built-in bots, window 2x2) with 1 and 2 workers.

    python benchmarks/tournament_throughput.py [--games 1000]

Each run plays every pairing into a fresh SQLite store in a temporary directory, exactly as
``rbt tournament --jobs J`` does; the clock covers playing and storing (worker start-up
included), not Python's own start-up.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from tournaments import config, runner, schedule
from tournaments.cli import seats_of
from tournaments.store import Store


def games_per_second(games: int, jobs: int) -> tuple[int, float]:
    cfg = config.TournamentConfig(games=games)
    seats = seats_of(cfg.bots)
    tasks = list(schedule.tasks(cfg.bots, seats, cfg.games, cfg.seed))
    settings = runner.Settings(cfg.window, cfg.rotate, cfg.blind_first, cfg.move_timeout)
    with tempfile.TemporaryDirectory() as tmp:
        store = Store.open(Path(tmp) / "bench.sqlite", cfg.identity())
        start = time.perf_counter()
        runner.run(tasks, settings, jobs, store.add)
        elapsed = time.perf_counter() - start
        assert len(store.done()) == len(tasks)
        store.close()
    return len(tasks), len(tasks) / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=1000, help="games per pairing")
    args = parser.parse_args()
    n, one = games_per_second(args.games, 1)
    _, two = games_per_second(args.games, 2)
    print(f"default tournament, {n} games")
    print(f"--jobs 1   {one:10,.0f} games/s")
    print(f"--jobs 2   {two:10,.0f} games/s")
    print(f"speed-up   {two / one:10.2f}")


if __name__ == "__main__":
    main()
