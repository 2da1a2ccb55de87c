"""What an exact best response costs: ``rbt exploit BOT`` beside ``rbt evaluate BOT minimax``
(one exact evaluation of the same bot), whole commands, per window, alternating.

    python benchmarks/best_response.py [--bot qmix] [--rounds 3] [--window 2x2 ...]

The best response walks every sighted decision point (board and distribution over the blind
bot's information states); an evaluation walks the blind bot's information states against a
fixed sighted policy. The ratio says how many evaluations a best response costs.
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bot", default="qmix")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--window", action="append", help="repeat for more (default: the five paper windows)")
    args = parser.parse_args()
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
