"""The commands that play games: ``tournament``, ``match``, ``sprt`` and ``play``."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from tournaments.cli import args as types
from tournaments.cli.args import Command, game_of, game_options, referee_options
from tournaments.cli.console import stderr, stdout
from tournaments.storage.paths import check_writable_dir

LOGS = "results/logs"
"""Where ``rbt match`` and ``rbt sprt`` put isolated bots' output (``rbt tournament``: ``<out>/logs``)."""


# --- rbt tournament ----------------------------------------------------------------------


def _add_tournament(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", nargs="?", help="TOML config file (flags override it)")
    p.add_argument("--bots", type=types.nonempty, nargs="+",
                   help="bot specs, separated by commas or spaces: qmix,maxbelief,random,minimax; a key=value "
                        "item continues the bot before it (qmix:opponent_model=minimax,q=minimax,random is two bots)")
    p.add_argument("--games", type=types.positive, help="games per ordered pairing (default 100)")
    game_options(p, defaults=False)
    p.add_argument("--seed", type=types.whole, help="tournament seed (default 0)")
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count; with --backend ray "
                                                       "and no --address, the local Ray instance's CPUs)")
    p.add_argument("--backend", choices=["local", "ray"], help="who plays the games: local worker processes "
                   "(default) or a Ray cluster (the extra rbt-arena[ray]); the results are the same")
    p.add_argument("--address", type=types.nonempty, help="with --backend ray: the Ray cluster to join, auto or "
                   "HOST:PORT (default: start a local Ray instance)")
    p.add_argument("--db", type=types.nonempty, help="SQLite store (default results/<name>.sqlite)")
    p.add_argument("--out", type=types.nonempty, help="directory for results.json, CSVs, report.md and plots")
    referee_options(p, defaults=False)
    p.add_argument("--name", type=types.nonempty,
                   help="tournament name, which names its store and output (default: the config file's, "
                   "else 'default' for the default settings, else the settings changed, e.g. board5x5-k4)")
    p.add_argument("--gauntlet", type=types.nonempty, metavar="NEW",
                   help="NEW plays every other bot in every seat it can take; the others do not meet each other")


def tournament_config(args: argparse.Namespace) -> Any:
    """The :class:`tournaments.config.TournamentConfig` of parsed ``rbt tournament`` arguments."""
    from bots.loading import split_specs
    from tournaments import config as config_mod

    overrides = {
        "bots": [spec for text in args.bots for spec in split_specs(text)] if args.bots else None,
        "games": args.games, "window": args.window, "rotate": args.rotate,
        "blind_first": False if args.sighted_first else None, "board": args.board, "k": args.k,
        "sensing": args.sensing, "both_blind": True if args.both_blind else None, "seed": args.seed,
        "jobs": args.jobs, "db": args.db, "out": args.out, "move_timeout": args.move_timeout,
        "load_timeout": args.load_timeout, "isolate": args.isolate, "name": args.name, "gauntlet": args.gauntlet,
        "backend": args.backend, "address": args.address,
    }
    return config_mod.load(args.config, overrides)


def _tournament(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from tournaments.reports import report, tables
    from tournaments.tournament import run_tournament

    cfg = tournament_config(args)
    err = stderr()
    progress = Progress(TextColumn("games"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[rate]}"),
                        TimeRemainingColumn(), console=err, transient=True, disable=not err.is_terminal)
    state: dict[str, Any] = {}

    def on_start(stored: int, to_play: int, jobs: int) -> None:
        who = f"with {jobs} worker(s)" if cfg.backend == "local" else f"on {jobs} Ray CPU(s)"
        err.print(f"store {cfg.db_path}: {stored} of {stored + to_play} games stored, {to_play} to play {who}")
        if to_play:
            progress.start()
            state.update(bar=progress.add_task("games", total=to_play, rate=""), start=time.perf_counter(), done=0)

    def on_played(n: int) -> None:
        state["done"] += n
        rate = state["done"] / max(time.perf_counter() - state["start"], 1e-9)
        progress.update(state["bar"], advance=n, rate=f"{rate:,.0f} games/s")

    try:
        run = run_tournament(cfg, on_start, on_played)
    finally:
        progress.stop()
    if run.played:
        rate = run.played / max(run.seconds, 1e-9)
        err.print(f"played {run.played} games in {run.seconds:.1f} s ({rate:,.0f} games/s)")
    written = report.write_outputs(run.results, cfg.out_dir, _stored_games(cfg.db_path, run.results))
    # (before the tables: a reader may go away)
    err.print("wrote " + ", ".join(str(p) for p in written))
    tables.print_tables(run.results, stdout(max(120, Console().width)))
    return 0


def _stored_games(db: Path, results: dict[str, Any]) -> list[dict[str, Any]]:
    """The games report.html holds: the first of each of the tournament's pairings."""
    from tournaments.reports.html import PER_PAIRING
    from tournaments.storage.store import Store

    store = Store.read(db)
    try:
        return store.games([(p["blind"], p["sighted"]) for p in results["pairings"]],
                           min(PER_PAIRING, results["config"]["games"]))
    finally:
        store.close()



# --- rbt match ---------------------------------------------------------------------------


def _add_match(p: argparse.ArgumentParser) -> None:
    p.add_argument("blind", help="bot spec for the blind seat")
    p.add_argument("sighted", help="bot spec for the sighted seat")
    p.add_argument("--games", type=types.positive, default=100, help="games to play (default 100)")
    game_options(p)
    p.add_argument("--seed", type=types.whole, default=0,
                   help="game i is played on seed game_seed(SEED, i), as in a tournament (default 0)")
    referee_options(p)
    p.add_argument("--logs", type=types.nonempty, default=LOGS,
                   help=f"directory for isolated bots' output (default {LOGS}; made only if a bot runs isolated)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def _match(args: argparse.Namespace) -> int:
    from tournaments.running.match import match
    from tournaments.running.players import Isolation, Referee

    game = game_of(args)
    referee = Referee(args.move_timeout, args.load_timeout, Isolation.parse(args.isolate), args.logs)
    result = match(args.blind, args.sighted, game, args.games, args.seed, referee)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    seats = game.agents if game.both_blind else ("blind", "sighted")  # both blind: blind_0 and blind_1
    print(f"{args.blind} ({seats[0]}) vs {args.sighted} ({seats[1]}), {game.describe()}, {args.games} games, "
          f"seed {args.seed}")
    print(f"win {result.win}  draw {result.draw}  loss {result.loss}  illegal {result.illegal}  "
          f"forfeit {result.forfeit}   ({seats[0]}'s view)")
    print(f"mean {seats[0]} return {result.expected_return:+.3f} ± {result.ci95:.3f} (95% CI)")
    for error, n in result.errors:  # why games were forfeited: a new user's first question
        print(f"forfeited {n} game{'s' if n > 1 else ''}: {error}")
    return 0



# --- rbt sprt ----------------------------------------------------------------------------


def _add_sprt(p: argparse.ArgumentParser) -> None:
    p.add_argument("new", help="the bot under test")
    p.add_argument("base", help="the bot it is compared with")
    p.add_argument("--seat", choices=["blind", "sighted"], default="blind",
                   help="the seat NEW and BASE sit (default blind)")
    p.add_argument("--against", type=types.nonempty,
                   help="opponents, comma separated, taken in turn pair by pair (default: random for --seat "
                        "blind, qmix for --seat sighted)")
    p.add_argument("--head-to-head", action="store_true",
                   help="pair NEW against BASE with seats swapped instead (both must sit both seats)")
    game_options(p)
    p.add_argument("--elo0", type=types.number, default=0.0, help="H0: normalized Elo at most this (default 0)")
    p.add_argument("--elo1", type=types.number, default=5.0, help="H1: normalized Elo at least this (default 5)")
    p.add_argument("--alpha", type=types.number, default=0.05, help="false-positive rate (default 0.05)")
    p.add_argument("--beta", type=types.number, default=0.05, help="false-negative rate (default 0.05)")
    p.add_argument("--max-pairs", type=types.positive, default=20000, help="stop after this many pairs (default 20000)")
    p.add_argument("--seed", type=types.whole, default=0,
                   help="game i is played on seed game_seed(SEED, i), as in a tournament (default 0)")
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count)")
    p.add_argument("--db", type=types.nonempty, default="results/sprt.sqlite",
                   help="SQLite store of the games (default results/sprt.sqlite); the test resumes from it")
    referee_options(p)
    p.add_argument("--logs", type=types.nonempty, default=LOGS,
                   help=f"directory for isolated bots' output (default {LOGS}; made only if a bot runs isolated)")
    p.add_argument("--json", action="store_true", help="print the final state as one JSON object")


def _sprt(args: argparse.Namespace) -> int:
    from bots.loading import BotLoadError, split_specs
    from rbt_arena.rules.game import Seat
    from tournaments.running import runner
    from tournaments.running.paired import PAIRED, PairPlan, exact_difference, run_sprt
    from tournaments.running.players import Isolation, Referee
    from tournaments.statistics.sprt import Sprt
    from tournaments.storage.store import Store, store_identity
    from tournaments.tournament import seats_of

    sprt = Sprt(args.elo0, args.elo1, args.alpha, args.beta)
    game = game_of(args)
    seat = Seat.parse(args.seat)
    default = "random" if seat is Seat.BLIND else "qmix"
    against = () if args.head_to_head else tuple(split_specs(args.against or default))
    plan = PairPlan(args.new, args.base, seat, against, args.head_to_head)
    referee = Referee(args.move_timeout, args.load_timeout, Isolation.parse(args.isolate), args.logs, PAIRED)
    seats = seats_of(list(dict.fromkeys([args.new, args.base, *against])), game, referee)
    for spec in (args.new, args.base):
        needed = ("blind", "sighted") if args.head_to_head else (seat.value,)
        for s in needed:
            if s not in seats[spec]:
                raise BotLoadError(f"bot {spec!r} cannot sit {s}; it plays {', '.join(seats[spec])}")
    for spec in against:
        if seat.other.value not in seats[spec]:
            raise BotLoadError(f"opponent {spec!r} cannot sit {seat.other.value}; it plays {', '.join(seats[spec])}")
    db = Path(args.db)
    check_writable_dir(db.parent, "the store's directory")
    store = Store.open(db, {**store_identity(game, args.seed, args.move_timeout), "streams": PAIRED})
    out = sys.stderr if args.json else sys.stdout
    try:
        state = run_sprt(plan, sprt, game, args.seed, store, referee, args.jobs or runner.default_jobs(),
                         args.max_pairs, lambda st: print(st.line(), file=out, flush=True))
    finally:
        store.close()
    exact = exact_difference(plan, game)
    if args.json:
        print(json.dumps({**state.to_dict(), "exact_score_difference": exact}))
        return 0
    if exact is not None:
        print(f"exact: score difference {exact:+.4f} per game (rbt evaluate; the expected return differs by "
              f"{2 * exact:+.4f}): no games were needed")
    print(f"games in {db}")
    return 0



# --- rbt play ----------------------------------------------------------------------------


def _add_play(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seat", choices=["blind", "sighted"], default="blind", help="your seat (default blind)")
    p.add_argument("--vs", type=types.nonempty, default="random", help="the bot you play (default random)")
    game_options(p)
    p.add_argument("--seed", type=types.whole,
                   help="game seeds come from it as in a tournament (default: 0 with --db, else fresh)")
    p.add_argument("--db", type=types.nonempty, help="store the game here, like any game (as bot 'human')")
    p.add_argument("--move-timeout", type=types.seconds, default=5.0,
                   help="the --move-timeout of the store's tournament (part of its identity; default 5)")


def _play(args: argparse.Namespace) -> int:
    from rbt_arena.rules.game import Seat
    from rbt_arena.rules.streams import fresh_seed, game_seed
    from tournaments.running.human import HUMAN, play
    from tournaments.running.match import load_for_seat
    from tournaments.storage.store import Store, insert, store_identity

    game = game_of(args)
    seat = Seat.parse(args.seat)
    bot = load_for_seat(args.vs, seat.other.value, game)
    store, index = None, 0
    seed = args.seed if args.seed is not None else 0 if args.db else fresh_seed()
    if args.db:
        store = Store.open(args.db, store_identity(game, seed, args.move_timeout))
        blind, sighted = (HUMAN, args.vs) if seat is Seat.BLIND else (args.vs, HUMAN)
        index = store.missing(blind, sighted, 2**62)[0].start  # the first free index of this pairing
    try:
        def ask(prompt: str) -> str | None:
            try:
                return input(prompt)
            except EOFError:
                print()
                return None

        state = play(seat, bot, game, game_seed(seed, index), ask, print)
        if state is None or store is None:
            return 0
        outcome = state.outcome
        assert outcome is not None
        insert(store.conn, [{"blind": blind, "sighted": sighted, "game_index": index, "seed": game_seed(seed, index),
                             "moves": list(state.moves), "windows": [list(w) for w in state.windows],
                             "reason": outcome.reason.value,
                             "winner": None if outcome.winner is None else outcome.winner.value,
                             "blind_return": outcome.blind_return, "error": None, "duration": 0.0}])
        game_id = store.conn.execute("SELECT id FROM games WHERE blind = ? AND sighted = ? AND game_index = ?",
                                     (blind, sighted, index)).fetchone()[0]
        print(f"stored in {args.db} as game {game_id} (rbt replay {args.db} --game {game_id})")
    finally:
        if store is not None:
            store.close()
    return 0


COMMANDS: dict[str, Command] = {
    "tournament": ("round-robin tournament of bots (resumable)", _add_tournament, _tournament),
    "match": ("play one pairing and print a summary", _add_match, _match),
    "sprt": ("is NEW better than BASE? a sequential test on paired games", _add_sprt, _sprt),
    "play": ("play a bot yourself, in the terminal", _add_play, _play),
}
