"""What a particle belief costs per move, next to the exact tracker, side by side in one run.

    python benchmarks/particles.py [--games 200] [--rounds 5] [--window 2x2] [--n 16 64 256 1024]

Times only the blind bot's ``act`` (belief update and decision) of ``qmix`` (exact: the
tracker's interned beliefs, warmed by a first round as in any long run) and
``qmix:belief=particles:n=N``, against ``random``, the sides alternating round by round; prints
medians over rounds, the ratio to exact, and the cost per particle per move (the slope between
the smallest and the largest n).
"""

from __future__ import annotations

import argparse
import statistics
import time

import bots
from bots.play import play_game
from rbt_arena.rules.game import Game, parse_size


def us_per_move(spec: str, game: Game, games: int, first_seed: int) -> float:
    blind, sighted = bots.load(spec), bots.load("random")
    spent, moves = 0.0, 0
    act = blind.act

    def timed_act(observation: dict, info: dict) -> int:
        nonlocal spent, moves
        start = time.perf_counter()
        cell = act(observation, info)
        spent += time.perf_counter() - start
        moves += 1
        return cell

    blind.act = timed_act  # type: ignore[method-assign]
    for seed in range(first_seed, first_seed + games):
        play_game(blind, sighted, game, seed)
    return 1e6 * spent / moves


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--window", default="2x2")
    parser.add_argument("--n", type=int, nargs="+", default=[16, 64, 256, 1024])
    args = parser.parse_args()
    game = Game(parse_size(args.window))
    specs = ["qmix"] + [f"qmix:belief=particles:n={n}" for n in args.n]
    us_per_move("qmix", game, args.games, 0)  # warm-up: the exact tracker's beliefs of these games
    times: dict[str, list[float]] = {s: [] for s in specs}
    for r in range(args.rounds):
        for spec in specs if r % 2 == 0 else reversed(specs):
            times[spec].append(us_per_move(spec, game, args.games, 0))
    exact = statistics.median(times["qmix"])
    print(f"window {args.window}, {args.games} games x {args.rounds} rounds, medians")
    print(f"{'qmix (exact)':32s} {exact:9.1f} µs/move")
    for spec in specs[1:]:
        t = statistics.median(times[spec])
        print(f"{spec:32s} {t:9.1f} µs/move   {t / exact:6.1f}x exact")
    lo, hi = (statistics.median(times[f"qmix:belief=particles:n={n}"]) for n in (min(args.n), max(args.n)))
    print(f"per particle per move: {(hi - lo) / (max(args.n) - min(args.n)):.2f} µs")


if __name__ == "__main__":
    main()
