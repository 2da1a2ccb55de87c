"""``rbt tournament``: load the configuration, play what is missing, print and write the tables.

Tables go to stdout; progress and status go to stderr, so a re-run prints the same stdout.
"""

from __future__ import annotations

import argparse
import sys
import time

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

import bots
from rbt_arena.errors import UserError
from tournaments import config as config_mod
from tournaments import report, runner, schedule
from tournaments.store import Store, StoreError


def _config(args: argparse.Namespace) -> config_mod.TournamentConfig:
    overrides = {
        "bots": args.bots.split(",") if args.bots else None,
        "games": args.games, "window": args.window, "rotate": args.rotate, "seed": args.seed,
        "jobs": args.jobs, "db": args.db, "out": args.out, "move_timeout": args.move_timeout,
        "name": args.name,
    }
    try:
        return config_mod.load(args.config, overrides)
    except config_mod.ConfigError as exc:
        raise UserError(str(exc)) from None


def seats_of(specs: list[str]) -> dict[str, tuple[str, ...]]:
    """Load every bot once, before any game, so that a bad spec is reported up front."""
    seats = {}
    for spec in specs:
        try:
            seats[spec] = tuple(bots.load(spec).seats)
        except bots.BotLoadError:
            raise
        except Exception as exc:
            raise UserError(f"bot {spec!r} failed to load: {type(exc).__name__}: {exc}") from None
    return seats


def run_tournament(args: argparse.Namespace) -> int:
    cfg = _config(args)
    err = Console(stderr=True, soft_wrap=True)
    seats = seats_of(cfg.bots)
    pairs = schedule.pairings(cfg.bots, seats)
    if not pairs:
        raise UserError(f"no pairing: bots {cfg.bots} include no blind-seat bot or no sighted-seat bot")
    try:
        store = Store.open(cfg.db_path, cfg.identity())
    except StoreError as exc:
        raise UserError(str(exc)) from None
    try:
        done = store.done()
        pending = [t for t in schedule.tasks(cfg.bots, seats, cfg.games, cfg.seed)
                   if (t.blind, t.sighted, t.index) not in done]
        total = len(pairs) * cfg.games
        jobs = cfg.jobs or runner.default_jobs()
        err.print(f"store {cfg.db_path}: {total - len(pending)} of {total} games stored, "
                  f"{len(pending)} to play with {jobs} worker(s)")
        settings = runner.Settings(cfg.window, cfg.rotate, cfg.blind_first, cfg.move_timeout)
        start = time.perf_counter()
        with Progress(TextColumn("games"), BarColumn(), MofNCompleteColumn(),
                      TextColumn("{task.fields[rate]}"), TimeRemainingColumn(), console=err,
                      transient=True, disable=not pending) as progress:
            bar = progress.add_task("games", total=len(pending), rate="")

            def on_done(keys):  # the workers have stored these games
                done_now = progress.tasks[0].completed + len(keys)
                rate = done_now / max(time.perf_counter() - start, 1e-9)
                progress.update(bar, advance=len(keys), rate=f"{rate:,.0f} games/s")

            runner.run(pending, settings, jobs, on_done, store=cfg.db_path)
        if pending:
            elapsed = time.perf_counter() - start
            err.print(f"played {len(pending)} games in {elapsed:.1f} s ({len(pending) / elapsed:,.0f} games/s)")
        results = report.summarize(store.games(pairs, cfg.games), pairs, cfg.describe())
    finally:
        store.close()
    report.print_tables(results, Console(file=sys.stdout, width=max(120, Console().width)))
    written = report.write_outputs(results, cfg.out_dir)
    err.print("wrote " + ", ".join(str(p) for p in written))
    return 0
