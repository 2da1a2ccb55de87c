"""Games/s of the Ray backend beside the local backend, on this machine, in one run.

    python benchmarks/ray_backend.py [--games 100] [--rounds 3] [--move-ms 5]

Two workloads, each a tournament into a fresh store in a temporary directory:

- *a slow bot*: ``slow.py`` (``random`` that thinks ``--move-ms`` ms a move, a busy wait, as a
  search would) against ``random``, both seats: the bots users write. The bot file runs isolated
  in its own process, as external bots do in both backends.
- *the built-in bots*: the default tournament's four (about 20 µs a game), where the scheduling
  of any task costs more than its games.

The local side is ``--jobs 2`` (``tournaments.running.runner``); the Ray side is a local Ray instance of
2 CPUs, started once before the rounds (its start-up is printed apart: a cluster is started once
and serves many tournaments). The clock is the library call's (playing and storing, worker and
bot start-up included). The sides alternate within each round; medians over the rounds and the
median of the per-round ratios are printed. Needs ``pip install -e ".[ray]"``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from tournaments.config import TournamentConfig
from tournaments.running.ray_backend import RaySession
from tournaments.tournament import run_tournament

SLOW = '''
import time
from bots import RandomBot


class Slow(RandomBot):
    def act(self, observation, info):
        end = time.perf_counter() + {seconds}
        while time.perf_counter() < end:
            pass
        return super().act(observation, info)
'''


def rate(bots: list[str], games: int, backend: str, where: Path) -> float:
    """Games/s of one tournament of ``bots`` on ``backend``."""
    with tempfile.TemporaryDirectory(dir=where) as tmp:
        cfg = TournamentConfig(bots=bots, games=games, jobs=2, db=str(Path(tmp) / "b.sqlite"), out=tmp,
                               backend=backend)
        run = run_tournament(cfg)
        assert run.played == run.results["games"]
        return run.played / run.seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=100, help="games per pairing of the slow bot (default 100)")
    parser.add_argument("--builtin-games", type=int, default=2000, help="games per pairing of the built-ins")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--move-ms", type=float, default=5.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as home:
        where = Path(home)
        os.chdir(where)
        (where / "slow.py").write_text(SLOW.format(seconds=args.move_ms / 1000))
        start = time.perf_counter()
        session = RaySession(None, 2)  # the tournaments below find it initialised and use it
        print(f"Ray start-up (a local instance of {session.cpus} CPUs): {time.perf_counter() - start:.1f} s")
        workloads = {f"slow bot ({args.move_ms:g} ms a move)": (["slow.py", "random"], args.games),
                     "built-in bots": (["random", "minimax", "qmix", "maxbelief"], args.builtin_games)}
        try:
            for name, (bots, games) in workloads.items():
                local, ray, ratios = [], [], []
                for r in range(args.rounds):
                    order = ("local", "ray") if r % 2 == 0 else ("ray", "local")
                    got = {backend: rate(bots, games, backend, where) for backend in order}
                    local.append(got["local"])
                    ray.append(got["ray"])
                    ratios.append(got["ray"] / got["local"])
                print(f"{name}: local --jobs 2 {statistics.median(local):,.0f} games/s, Ray 2 CPUs "
                      f"{statistics.median(ray):,.0f} games/s, Ray / local {statistics.median(ratios):.2f}x "
                      f"(medians of {args.rounds} rounds)", flush=True)
        finally:
            session.close()


if __name__ == "__main__":
    main()
