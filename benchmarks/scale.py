"""What a blind move costs on boards beyond 3x3, beside the paper's board, in one run on one core.

    python benchmarks/scale.py [--games 40] [--rounds 3] [--pomcp-games 6]

For each setting it times only the blind bot's ``act`` (belief update and decision) against
``random``: ``qmix`` (the default belief: the exact set, then particles), ``pomcp`` and
``pomcp:leaf=q`` at their default budget, round after round with the settings alternating, in this
one process (one core), after a warm-up game per setting (tables solved, kernels loaded). It prints
the median of the rounds' medians per move (and the mean and 95th percentile over every move), the
targets (qmix: at most 10 ms at 4x4 k=3 window 2x2, 50 ms at 5x5 k=4 window 3x3; pomcp:leaf=q: 100
ms on 5x5), the ratio to ``qmix`` on the paper's 3x3 board, and the process's peak memory (the
target: 2 GB a worker).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

import bots
from bots.play import play_game
from rbt_arena.rules.game import Game

SETTINGS = [("3x3", 3, "2x2", None), ("4x4", 3, "2x2", 10.0), ("4x4", 4, "2x2", None), ("5x5", 4, "3x3", 50.0),
            ("5x5", 4, "2x2", None), ("6x6", 5, "3x3", None), ("6x6", 5, "2x2", None), ("7x7", 5, "3x3", None),
            ("8x8", 5, "3x3", None), ("8x8", 5, "2x2", None)]

LEAF_Q_TARGETS = {("5x5", 4, "3x3"): 100.0, ("5x5", 4, "2x2"): 100.0}
"""``pomcp:leaf=q``'s target at its default 1,000 simulations (median ms a move)."""


def ms_per_move(spec: str, game: Game, seeds: range) -> list[float]:
    """The blind bot's time of each of its moves over the games of ``seeds`` (milliseconds)."""
    blind, sighted = bots.load(spec), bots.load("random")
    times: list[float] = []
    act = blind.act

    def timed_act(observation: dict, info: dict) -> int:
        start = time.perf_counter()
        cell = act(observation, info)
        times.append(1000 * (time.perf_counter() - start))
        return cell

    blind.act = timed_act  # type: ignore[method-assign]
    for seed in seeds:
        play_game(blind, sighted, game, seed)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=40, help="qmix's games per setting and round")
    parser.add_argument("--pomcp-games", type=int, default=6, help="pomcp's games per setting and round")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    games = {s: Game.make(window=s[2], board=s[0], k=s[1]) for s in SETTINGS}
    bots_of = {"qmix": args.games, "pomcp": args.pomcp_games, "pomcp:leaf=q": args.pomcp_games}
    for game in games.values():  # warm-up: tables solved, kernels compiled or loaded
        for spec in bots_of:
            ms_per_move(spec, game, range(10_000, 10_001))
    medians: dict[tuple, list[float]] = {}
    every: dict[tuple, list[float]] = {}
    for r in range(args.rounds):
        order = list(games.items()) if r % 2 == 0 else list(games.items())[::-1]
        for setting, game in order:
            for spec, n in bots_of.items():
                seeds = range(r * 1000, r * 1000 + n)
                times = ms_per_move(spec, game, seeds)
                medians.setdefault((spec, setting), []).append(statistics.median(times))
                every.setdefault((spec, setting), []).extend(times)
    base = statistics.median(medians[("qmix", SETTINGS[0])])
    print(f"blind move, one core: median over {args.rounds} rounds of the per-move median "
          f"(qmix {args.games} games, pomcp and pomcp:leaf=q {args.pomcp_games} games a round), against random; "
          "mean and 95th percentile over every move")
    print(f"{'board':8} {'window':6} {'bot':12} {'median':>8} {'mean':>8} {'p95':>8} {'vs 3x3 qmix':>12}  "
          "target (median)")
    for spec in bots_of:
        for setting in SETTINGS:
            ms = statistics.median(medians[(spec, setting)])
            times = sorted(every[(spec, setting)])
            mean, p95 = statistics.fmean(times), times[int(0.95 * (len(times) - 1))]
            target = setting[3] if spec == "qmix" else LEAF_Q_TARGETS.get(setting[:3]) if "leaf=q" in spec else None
            verdict = "" if target is None else f"<= {target:g} ms: {'met' if ms <= target else 'MISSED'}"
            print(f"{setting[0]} k={setting[1]} {setting[2]:6} {spec:12} {ms:8.2f} {mean:8.2f} {p95:8.2f} "
                  f"{ms / base:11.1f}x  {verdict}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak memory of this process (every table above): {peak:,.0f} MB (target: 2 GB a worker)")


if __name__ == "__main__":
    main()
