"""What pairing buys: the 95 % CI of a score difference from paired games (common random numbers,
as ``rbt sprt`` plays them), from games on the same seeds where each bot keeps its own draws (a
tournament's games), and from games on independent seeds.

    python benchmarks/pairing.py [--pairs 2000] [--window 2x2]

For each bot pair, NEW and BASE play ``random`` (blind seat) and the script prints the mean score
difference per game with its CI both ways and the ratio of the widths (how many times more pairs
the unpaired test would need is its square).
"""

from __future__ import annotations

import argparse
import math
import statistics

from bots import load
from bots.batch import play_games
from rbt_arena.rules.game import Game, Seat, parse_size
from rbt_arena.rules.streams import game_seed
from tournaments.running.paired import PairPlan, play_pairs

PAIRS = [("qmix", "maxbelief"), ("qmix", "optimal"), ("qmix", "qmix:q=minimax"),
         ("qmix", "maxbelief:ties=sample"), ("minimax", "random")]


def half_width(values: list[float]) -> float:
    return 1.959963984540054 * statistics.stdev(values) / math.sqrt(len(values))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=2000)
    parser.add_argument("--window", default="2x2")
    args = parser.parse_args()
    game, n = Game(parse_size(args.window)), args.pairs
    print(f"window {args.window}, {n} pairs against random; score difference per game, 95 % CI")
    for new, base in PAIRS:
        paired = [b / 2 - 1 for b in play_pairs(PairPlan(new, base, Seat.BLIND, ("random",)), game, 0, range(n))]

        def scores(spec: str, seed: int, streams: str | None = None) -> list[float]:
            records = play_games(load(spec), load("random"), game, [game_seed(seed, i) for i in range(n)],
                                 streams=streams)
            return [(r.blind_return + 1) / 2 for r in records]

        own = [a - b for a, b in zip(scores(new, 0), scores(base, 0))]
        unpaired = [a - b for a, b in zip(scores(new, 0), scores(base, 1))]
        p, o, u = half_width(paired), half_width(own), half_width(unpaired)
        print(f"{new:7s} - {base:22s} paired {statistics.mean(paired):+.4f} ± {p:.4f}   own draws ± {o:.4f}   "
              f"independent ± {u:.4f}   independent/paired width {u / p:.2f}")


if __name__ == "__main__":
    main()
