"""The exact engine against the direct implementation of ``benchmarks/direct.py``, whole commands
with a cold solver cache, side by side; and optionally ``rbt reproduce`` against an earlier
version of RBT Arena.

    python benchmarks/exact_engine.py [--rounds 3] [--windows 1x1,2x1,2x2,3x1,3x2]
    python benchmarks/exact_engine.py --reproduce 24b5531 [--rounds 2]

Each work item (solve a window; evaluate qmix or maxbelief:ties=sample against random) runs as a
fresh process on both sides, ``python benchmarks/direct.py ...`` and ``rbt ...`` (``--no-cache``
or an empty ``RBT_CACHE_DIR``), the two sides taking turns (the order flips every round), so
both meet the same machine state. Bytecode caching is on for both (unlike with
``PYTHONDONTWRITEBYTECODE``), as for an installed package. It prints the median time of each
side per item, the median of the per-round ratios (direct / ours: above 1 is faster), the totals
per kind of work over the windows, and whether both printed the same value.

With ``--reproduce REV``, it also runs ``rbt reproduce`` (1000 episodes, every paper window,
``--jobs 2``, empty solver cache) of this checkout and of ``REV`` checked out into a temporary git
worktree, taking turns, and checks that both wrote the same table.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DIRECT = ROOT / "benchmarks" / "direct.py"
WINDOWS = ["1x1", "2x1", "2x2", "3x1", "3x2"]
WORK = ["solve", "evaluate qmix", "evaluate maxbelief:ties=sample"]


def _env(cache: Path, root: Path = ROOT) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return {**env, "PYTHONPATH": str(root), "RBT_CACHE_DIR": str(cache)}


def _run(argv: list[str], env: dict[str, str], cwd: Path) -> tuple[float, str]:
    start = time.perf_counter()
    proc = subprocess.run(argv, env=env, cwd=cwd, capture_output=True, text=True, check=False)
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed:\n{proc.stderr}")
    return elapsed, proc.stdout


def direct(work: str, window: str, cwd: Path) -> tuple[float, float]:
    """Seconds and the value printed by the direct implementation."""
    seconds, out = _run([sys.executable, str(DIRECT), *work.split(), window], _env(cwd / "unused"), cwd)
    return seconds, float(out.split()[0])


def ours(work: str, window: str, cwd: Path, cache: Path) -> tuple[float, float]:
    """Seconds and the value printed by ``rbt`` (the expected return for an evaluation)."""
    cli = [sys.executable, "-m", "tournaments.cli"]
    if work == "solve":
        seconds, out = _run([*cli, "solve", "--window", window, "--no-cache"], _env(cache), cwd)
        return seconds, float(out.split("optimal blind value")[1].split()[0])
    bot = work.split()[1]
    seconds, out = _run([*cli, "evaluate", bot, "random", "--window", window, "--json"], _env(cache), cwd)
    return seconds, json.loads(out)["expected_return"]


def reproduce(root: Path, out: Path, cache: Path) -> tuple[float, str]:
    seconds, _ = _run([sys.executable, "-m", "tournaments.cli", "reproduce", "--jobs", "2", "--out", str(out)],
                      _env(cache, root), root)
    return seconds, (out / "table.csv").read_text()


def _ratio_line(label: str, base: list[float], mine: list[float], note: str = "") -> str:
    ratios = [b / o for b, o in zip(base, mine)]
    return (f"{label:<40} direct {statistics.median(base):7.2f} s  ours {statistics.median(mine):6.2f} s  "
            f"ratio {statistics.median(ratios):6.1f}  {note}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--windows", default=",".join(WINDOWS))
    parser.add_argument("--reproduce", metavar="REV", help="also time rbt reproduce against this git revision")
    args = parser.parse_args()
    windows = args.windows.split(",")
    times: dict[tuple[str, str, str], list[float]] = {}
    same: dict[tuple[str, str], bool] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work_dir = Path(tmp)
        for r in range(args.rounds):
            for work in WORK:
                for window in windows:
                    cache = work_dir / f"cache-{r}-{work.replace(' ', '_')}-{window}"
                    values = {}
                    for name in ("direct", "ours") if r % 2 == 0 else ("ours", "direct"):
                        seconds, values[name] = (direct(work, window, work_dir) if name == "direct"
                                                 else ours(work, window, work_dir, cache))
                        times.setdefault((name, work, window), []).append(seconds)
                    same[(work, window)] = abs(values["direct"] - values["ours"]) < 5e-7  # ours prints 6+ digits
            print(f"round {r + 1} of {args.rounds} done", file=sys.stderr)
        print(f"direct implementation against rbt, whole commands, cold cache, {args.rounds} rounds "
              "(medians; ratio = direct / ours, above 1: ours faster)")
        for work in WORK:
            for window in windows:
                base, mine = times[("direct", work, window)], times[("ours", work, window)]
                print(_ratio_line(f"{work} {window}", base, mine,
                                  "same value" if same[(work, window)] else "VALUES DIFFER"))
            base_total, ours_total = ([sum(times[(name, work, w)][r] for w in windows) for r in range(args.rounds)]
                                      for name in ("direct", "ours"))
            print(_ratio_line(f"{work}, the {len(windows)} windows together", base_total, ours_total))
        if args.reproduce:
            base_root = work_dir / "baseline"
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base_root), args.reproduce],
                           check=True, capture_output=True)
            try:
                runs: dict[str, list[float]] = {}
                tables = {}
                for r in range(args.rounds):
                    sides = [("baseline", base_root), ("ours", ROOT)]
                    for name, root in sides if r % 2 == 0 else sides[::-1]:
                        seconds, tables[name] = reproduce(root, work_dir / f"out-{name}-{r}",
                                                          work_dir / f"rcache-{name}-{r}")
                        runs.setdefault(name, []).append(seconds)
                    print(f"reproduce round {r + 1} of {args.rounds} done", file=sys.stderr)
            finally:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base_root)],
                               check=False, capture_output=True)
            ratios = [b / o for b, o in zip(runs["baseline"], runs["ours"])]
            print(f"rbt reproduce --jobs 2, cold cache: {args.reproduce} {statistics.median(runs['baseline']):.1f} s, "
                  f"ours {statistics.median(runs['ours']):.1f} s, ratio {statistics.median(ratios):.2f} "
                  f"[{', '.join(f'{x:.2f}' for x in ratios)}]  "
                  f"{'same table' if tables['baseline'] == tables['ours'] else 'TABLES DIFFER'}")


if __name__ == "__main__":
    main()
