"""Wall time of ``rbt reproduce`` (1000 episodes, every paper window, exact values, optimal rows)
with ``--jobs 1`` and ``--jobs 2``.

    python benchmarks/reproduce.py [--episodes 1000]

Runs the real command as a subprocess into temporary directories, with a temporary solver cache:
first ``--jobs 2`` on the empty cache (the optimal tables are solved), then ``--jobs 1`` and
``--jobs 2`` with the tables cached, the way a user's second run goes. It also checks that the
three tables are identical (same seed, same numbers, whatever the number of workers).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def reproduce(out: Path, cache: Path, jobs: int, episodes: int) -> tuple[float, str]:
    env = dict(os.environ, RBT_CACHE_DIR=str(cache))
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "tournaments.cli", "reproduce", "--episodes", str(episodes),
                    "--jobs", str(jobs), "--out", str(out)], env=env, check=True, capture_output=True)
    return time.perf_counter() - start, (out / "table.csv").read_text()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=1000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        cold, first = reproduce(root / "cold", root / "cache", 2, args.episodes)
        one, table1 = reproduce(root / "one", root / "cache", 1, args.episodes)
        two, table2 = reproduce(root / "two", root / "cache", 2, args.episodes)
    assert first == table1 == table2, "the tables differ between runs"
    print(f"rbt reproduce --episodes {args.episodes} (identical tables in all three runs)")
    print(f"--jobs 2, empty solver cache   {cold:7.1f} s")
    print(f"--jobs 1, cached               {one:7.1f} s")
    print(f"--jobs 2, cached               {two:7.1f} s")
    print(f"speed-up (cached)              {one / two:7.2f}")


if __name__ == "__main__":
    main()
