"""What isolation costs: the same bot in the referee's process and in a process of its own,
side by side, per move and per game.

    python benchmarks/isolation.py [--games 300] [--rounds 5]

The blind bot is ``random`` (so the bot's own work is negligible: what is left is the cost of
the pipe, the JSON and the clock), against the in-process ``random`` sighted bot, played game by
game through ``play_game`` in both cases (the fast runner plays only in-process bots). Rounds
alternate the two; the bot process is started once (its start-up is printed on its own line).
"""

from __future__ import annotations

import argparse
import statistics
import time

import bots
from bots.isolation.isolated import IsolatedBot
from bots.play import play_game
from rbt_arena.rules.game import Game


def per_move(bot: bots.Bot, games: int, first_seed: int) -> tuple[float, float]:
    """(mean µs of a blind move, as play_game times the bot's act; µs per game) of ``games``
    games of ``bot`` blind against random."""
    game, sighted = Game(), bots.load("random")
    blind_times: list[float] = []
    start = time.perf_counter()
    for seed in range(first_seed, first_seed + games):
        record = play_game(bot, sighted, game, seed, move_timeout=5.0)
        blind_times += (record.move_times or [])[0::2]  # the blind seat moves first
    elapsed = time.perf_counter() - start
    return 1e6 * statistics.fmean(blind_times), 1e6 * elapsed / games


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    start = time.perf_counter()
    isolated = IsolatedBot("random", logs=None, move_timeout=5.0)
    isolated.load(Game())
    startup = time.perf_counter() - start
    here = bots.load("random")
    rows: dict[str, list[tuple[float, float]]] = {"in-process": [], "isolated": []}
    for r in range(args.rounds):
        for name, bot in (("in-process", here), ("isolated", isolated)) if r % 2 == 0 else (
                ("isolated", isolated), ("in-process", here)):
            rows[name].append(per_move(bot, args.games, 1000 * r))
    isolated.close()
    print(f"random blind vs random, {args.games} games a round, {args.rounds} rounds (median)")
    print(f"bot process start and load          {1e3 * startup:8.0f} ms (once per bot and seat per worker)")
    for name, values in rows.items():
        print(f"{name:<12} {statistics.median(v[0] for v in values):8.0f} µs a blind move   "
              f"{statistics.median(v[1] for v in values):8.0f} µs a game")
    extra = [b[0] - a[0] for a, b in zip(rows["in-process"], rows["isolated"])]
    print(f"isolation costs {statistics.median(extra):8.0f} µs a move (median of the rounds' differences)")


if __name__ == "__main__":
    main()
