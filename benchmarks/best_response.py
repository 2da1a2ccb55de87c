"""What an exact best response costs: ``rbt exploit BOT`` beside ``rbt evaluate BOT minimax``
(one exact evaluation of the same bot), whole commands, per window, alternating.

    python benchmarks/best_response.py [--bot qmix] [--rounds 3] [--window 2x2 ...]
    python benchmarks/best_response.py --recursion --bot maxbelief:ties=sample

The best response walks every sighted decision point (board and distribution over the blind
bot's information states); an evaluation walks the blind bot's information states against a
fixed sighted policy. The ratio says how many evaluations a best response costs.

``--recursion`` times, in fresh processes, the layered best response of a belief bot
(``rbt_arena.exact.layered_best_response``) beside the recursion over decision points that it
replaced for ``rbt exploit`` and ``rbt value`` (``evaluation(layered=False)``), alternating, and
checks that both give the same value (to 1e-12; the sums run in another order) and the same
decision points.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

WINDOWS = ["1x1", "2x1", "2x2", "3x1", "3x2"]


def seconds(*args: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "tournaments.cli", *args], check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


_ONE = """
import sys, time, bots
from rbt_arena.exact.best_response import best_response
from rbt_arena.rules.game import Game, parse_size
start = time.perf_counter()
ev = best_response(bots.load(sys.argv[1]), Game(parse_size(sys.argv[2]))).evaluation(layered=sys.argv[3] == "1")
print(time.perf_counter() - start, repr(ev.expected_return), ev.nodes)
"""


def one(bot: str, window: str, layered: bool) -> tuple[float, str]:
    out = subprocess.run([sys.executable, "-c", _ONE, bot, window, "1" if layered else "0"], check=True,
                         capture_output=True, text=True).stdout.split()
    return float(out[0]), " ".join(out[1:])


def against_recursion(bot: str, windows: list[str], rounds: int) -> None:
    print(f"{'window':8s} {'layered':>9s} {'recursion':>10s} {'ratio':>7s}   ({bot}, in process, medians of {rounds})")
    for window in windows:
        times: dict[bool, list[float]] = {True: [], False: []}
        found: dict[bool, str] = {}
        for r in range(rounds):
            for layered in (True, False) if r % 2 == 0 else (False, True):
                seconds_, found[layered] = one(bot, window, layered)
                times[layered].append(seconds_)
        fast, slow = statistics.median(times[True]), statistics.median(times[False])
        (v1, n1), (v2, n2) = (found[k].split() for k in (True, False))
        same = "same value and points" if abs(float(v1) - float(v2)) < 1e-12 and n1 == n2 else f"DIFFER {found}"
        print(f"{window:8s} {fast:8.2f}s {slow:9.2f}s {slow / fast:6.1f}x   {same}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bot", default="qmix")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--window", action="append", help="repeat for more (default: the five paper windows)")
    parser.add_argument("--recursion", action="store_true", help="layered best response vs the recursion")
    args = parser.parse_args()
    if args.recursion:
        against_recursion(args.bot, args.window or WINDOWS, args.rounds)
        return
    print(f"{'window':8s} {'exploit':>9s} {'evaluate':>9s} {'ratio':>7s}   ({args.bot}, medians of {args.rounds})")
    for window in args.window or WINDOWS:
        br: list[float] = []
        ev: list[float] = []
        for r in range(args.rounds):
            sides = [(br, ["exploit", args.bot]), (ev, ["evaluate", args.bot, "minimax"])]
            for times, command in sides if r % 2 == 0 else reversed(sides):
                times.append(seconds(*command, "--window", window))
        b, e = statistics.median(br), statistics.median(ev)
        print(f"{window:8s} {b:8.2f}s {e:8.2f}s {b / e:6.1f}x")


if __name__ == "__main__":
    main()
