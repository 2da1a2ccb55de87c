"""This checkout against an earlier version of RBT Arena, side by side: tournament games/s at
``--jobs 1`` and ``--jobs 2``, and the whole-command time of exact evaluation and solving.

    python benchmarks/versions.py [--baseline 195d324] [--rounds 5]

The baseline (by default 195d324, RBT Arena 0.1) is checked out into a temporary git worktree
and run with the same interpreter through ``PYTHONPATH``; the two versions take turns, round
after round, in fresh processes, each with an empty solver cache, so both meet the same machine
state. Tournament rates are the games/s each version prints for its own play (the default four
bots, window 2x2, ``--games`` per pairing, into a fresh store); command times are wall-clock
times of the whole command, start-up included. Medians over the rounds, and the median of the
per-round ratios (ours / baseline for games/s, baseline / ours for seconds: above 1 is faster).
Exact numbers are compared too: both versions must print the same values.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# (label, arguments after the subcommand) for whole-command timing
COMMANDS = [
    ("evaluate qmix 1x1", ["evaluate", "qmix", "random", "--window", "1x1", "--json"]),
    ("evaluate qmix 2x2", ["evaluate", "qmix", "random", "--window", "2x2", "--json"]),
    ("evaluate maxbelief:ties=sample 3x1",
     ["evaluate", "maxbelief:ties=sample", "random", "--window", "3x1", "--json"]),
    ("solve 2x2", ["solve", "--window", "2x2", "--no-cache"]),
    ("solve 3x2", ["solve", "--window", "3x2", "--no-cache"]),
]


class Version:
    """A checkout of RBT Arena and how to run its command line."""

    def __init__(self, name: str, root: Path, module: str) -> None:
        self.name, self.root, self.module = name, root, module

    def run(self, args: list[str], cwd: Path, cache: Path) -> tuple[float, subprocess.CompletedProcess]:
        env = {**os.environ, "PYTHONPATH": str(self.root), "RBT_CACHE_DIR": str(cache)}
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", self.module, *args], cwd=cwd, env=env, capture_output=True,
                              text=True, check=False)
        elapsed = time.perf_counter() - start
        if proc.returncode != 0:
            raise RuntimeError(f"{self.name}: {' '.join(args)} failed:\n{proc.stderr}")
        return elapsed, proc


def _cli_module(root: Path) -> str:
    return "tournaments.cli" if (root / "tournaments" / "cli").is_dir() else "rbt_arena.cli"


def tournament_rate(version: Version, jobs: int, games: int, work: Path) -> float:
    out = work / f"t-{version.name}-{jobs}-{time.monotonic_ns()}"
    _, proc = version.run(["tournament", "--games", str(games), "--jobs", str(jobs), "--db", f"{out}.sqlite",
                           "--out", str(out)], work, work / "cache")
    found = re.search(r"played \d+ games in [\d.]+ s \(([\d,]+) games/s\)", proc.stderr)
    if not found:
        raise RuntimeError(f"{version.name}: no rate in\n{proc.stderr}")
    return float(found.group(1).replace(",", ""))


def _numbers(text: str) -> list[str]:
    """The values a command printed (for the same-numbers check), without timings."""
    text = re.sub(r"in [\d.]+ s", "", text)
    text = re.sub(r"\(cache: [^)]*\)", "", text)
    return re.findall(r"[-+]?\d+\.\d{4,}", text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="195d324", help="git revision to compare with (default: 0.1)")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--games", type=int, default=1000, help="games per pairing of the tournament")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        base_root = work / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base_root), args.baseline],
                       check=True, capture_output=True)
        try:
            versions = [Version("baseline", base_root, _cli_module(base_root)),
                        Version("ours", ROOT, _cli_module(ROOT))]
            rates: dict[tuple[str, int], list[float]] = {}
            times: dict[tuple[str, str], list[float]] = {}
            printed: dict[tuple[str, str], list[str]] = {}
            for r in range(args.rounds):
                order = versions if r % 2 == 0 else versions[::-1]
                for jobs in (1, 2):
                    for v in order:
                        rates.setdefault((v.name, jobs), []).append(tournament_rate(v, jobs, args.games, work))
                for label, command in COMMANDS:
                    for v in order:
                        cache = work / f"cache-{v.name}-{r}-{label.replace(' ', '_')}"
                        seconds, proc = v.run(command, work, cache)
                        times.setdefault((v.name, label), []).append(seconds)
                        printed[(v.name, label)] = _numbers(proc.stdout)
                print(f"round {r + 1} of {args.rounds} done", file=sys.stderr)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base_root)], check=False,
                           capture_output=True)
    print(f"baseline {args.baseline} against this checkout, {args.rounds} rounds (median; ratio > 1: ours faster)")
    for jobs in (1, 2):
        base, ours = rates[("baseline", jobs)], rates[("ours", jobs)]
        ratios = [o / b for o, b in zip(ours, base)]
        print(f"tournament --jobs {jobs}  baseline {statistics.median(base):9,.0f}  "
              f"ours {statistics.median(ours):9,.0f}"
              f" games/s   ratio {statistics.median(ratios):5.2f}   [{', '.join(f'{r:.2f}' for r in ratios)}]")
    for label, _ in COMMANDS:
        base, ours = times[("baseline", label)], times[("ours", label)]
        ratios = [b / o for o, b in zip(ours, base)]
        same = "same numbers" if printed[("baseline", label)] == printed[("ours", label)] else "NUMBERS DIFFER"
        print(f"{label:<36} baseline {statistics.median(base):6.2f} s  ours {statistics.median(ours):6.2f} s"
              f"   ratio {statistics.median(ratios):5.2f}   {same}   [{', '.join(f'{r:.2f}' for r in ratios)}]")


if __name__ == "__main__":
    main()
