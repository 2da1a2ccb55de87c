"""The studies: ``reproduce`` (the paper) and ``samples`` (the particle count)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from rbt_arena.rules.game import Game
from tournaments.cli import args as types
from tournaments.cli.args import Command
from tournaments.cli.console import progress_bar, stderr, stdout
from tournaments.storage.paths import check_writable_dir

# --- rbt reproduce -----------------------------------------------------------------------


def _add_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument("--episodes", type=types.positive, default=1000,
                   help="Monte Carlo games per window and policy (default 1000, as the paper)")
    p.add_argument("--seed", type=types.whole, default=0, help="episode i has seed game_seed(SEED, i) (default 0)")
    p.add_argument("--out", type=types.nonempty, default="results/reproduce",
                   help="directory for the table and figures (default results/reproduce)")
    p.add_argument("--rotate", action="store_true", help="also draw the rotated window placements")
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count)")
    p.add_argument("--no-optimal", action="store_true",
                   help="leave out the optimal bot's rows (the paper's policies only; skips the solves)")


def _reproduce(args: argparse.Namespace) -> int:
    from tournaments.running import runner
    from tournaments.studies import reproduce

    out = Path(args.out)
    check_writable_dir(out, "the output")  # before minutes of work
    if not args.no_optimal:
        from rbt_arena.cache import check_writable

        check_writable()
    err = stderr()
    jobs = args.jobs or runner.default_jobs()
    start = time.perf_counter()
    policies = reproduce.POLICIES + ([] if args.no_optimal else reproduce.BEYOND)
    with progress_bar("reproduce", err) as progress:
        bar = progress.add_task("reproduce", total=reproduce.steps(args.episodes, policies))
        rows, games = reproduce.run_experiments(args.episodes, args.seed, args.rotate, jobs, policies,
                                                lambda n: progress.advance(bar, n))
    written = reproduce.write_table(rows, out)
    reproduce.print_table(rows, stdout(120))
    try:
        figures, metrics = reproduce.write_figures(rows, games, out)
        written += figures
        print("per-step metrics, qmix vs random, window 2x2: "
              + "; ".join(f"t={m.t}: IoU {m.iou:.3f}, M_alt {m.m_alt:.3f}" for m in metrics))
    except ImportError:
        err.print("figures need matplotlib: pip install 'rbt-arena[plots]'")
    err.print(f"done in {time.perf_counter() - start:.1f} s; wrote " + ", ".join(str(p) for p in written))
    return 0



# --- rbt samples -------------------------------------------------------------------------


def _add_samples(p: argparse.ArgumentParser) -> None:
    p.add_argument("--window", type=types.size, action="append",
                   help="a window to study (repeat for more; default: the five paper windows)")
    p.add_argument("--n", type=types.positive, action="append",
                   help="a number of particles (repeat for more; default 1, 2, 4, ..., 1024)")
    p.add_argument("--episodes", type=types.positive, default=1000, help="games per window and n (default 1000)")
    p.add_argument("--seed", type=types.whole, default=0, help="episode i has seed game_seed(SEED, i) (default 0)")
    p.add_argument("--out", type=types.nonempty, default="results/samples",
                   help="directory for samples.csv, samples.md and the plots (default results/samples)")
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count)")


def _samples(args: argparse.Namespace) -> int:
    from tournaments.running import runner
    from tournaments.studies import samples

    out = Path(args.out)
    check_writable_dir(out, "the output")
    windows = args.window or samples.WINDOWS
    for window in windows:
        Game(window)  # a window that does not fit is an error before any game
    ns = sorted(set(args.n or samples.NS))
    err = stderr()
    start = time.perf_counter()
    with progress_bar("samples", err) as progress:
        bar = progress.add_task("samples", total=len(windows) * len(ns))
        rows = samples.study(windows, ns, args.episodes, args.seed, args.jobs or runner.default_jobs(),
                             lambda: progress.advance(bar))
    written = samples.write(rows, out)
    console = stdout(140)
    for line in samples.answer_lines(rows):
        console.print(line)
    err.print(f"done in {time.perf_counter() - start:.1f} s; wrote " + ", ".join(str(p) for p in written))
    return 0


COMMANDS: dict[str, Command] = {
    "reproduce": ("reproduce the paper's table and figures", _add_reproduce, _reproduce),
    "samples": ("how many particles does the Q-mixture need? (a study)", _add_samples, _samples),
}
