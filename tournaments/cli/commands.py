"""The handlers of ``rbt``'s commands: arguments in, library calls, tables and files out."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bots.loading import split_specs
from rbt_arena.errors import InvalidGame
from rbt_arena.rules.game import Game
from tournaments.cli import args as types
from tournaments.storage.paths import check_writable_dir

if TYPE_CHECKING:
    from rich.console import Console
    from rich.progress import Progress

# rich is imported by the commands that draw with it: a command starts in less time without it.


def _stderr() -> Console:
    from rich.console import Console

    return Console(stderr=True, soft_wrap=True)


def _spinner(text: str, console: Console) -> Progress:
    """A transient spinner showing ``text`` (fields of the task in braces) and the time so far."""
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    return Progress(SpinnerColumn(), TextColumn(text), TimeElapsedColumn(), console=console, transient=True)


def _bar(label: str, console: Console) -> Progress:
    """A transient progress bar: ``label``, done of total, time so far and time left."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn(),
                    console=console, transient=True)


def _stdout(width: int | None = None) -> Console:
    """The tables' console: a reader that goes away (``rbt ... | head``) raises BrokenPipeError,
    which the command line ends quietly (rich would exit with status 1)."""
    from rich.console import Console

    class Stdout(Console):
        def on_broken_pipe(self) -> None:
            raise BrokenPipeError

    return Stdout(file=sys.stdout, width=width)


def _game_options(p: argparse.ArgumentParser, defaults: bool = True) -> None:
    """``--window``, ``--rotate``, ``--sighted-first``, ``--board``, ``--k``."""
    p.add_argument("--window", type=types.size, default=(2, 2) if defaults else None,
                   help="sensing window RxC (default 2x2)")
    p.add_argument("--rotate", action="store_true", default=False if defaults else None,
                   help="also draw the rotated (cols x rows) window placements")
    p.add_argument("--sighted-first", action="store_true", default=False if defaults else None,
                   help="the sighted seat moves first (and plays X)")
    p.add_argument("--board", type=types.size, default=(3, 3) if defaults else None,
                   help="board RxC, 3 to 6 each (default 3x3)")
    p.add_argument("--k", type=types.whole, default=3 if defaults else None, help="marks in a row that win (default 3)")


def _game(args: argparse.Namespace) -> Game:
    try:
        return Game.make(args.window, args.rotate, not args.sighted_first, args.board, args.k)
    except InvalidGame as exc:
        from tournaments.config import ConfigError

        raise ConfigError(str(exc)) from None


# --- rbt tournament ------------------------------------------------------------------------


def _referee_options(p: argparse.ArgumentParser, defaults: bool = True) -> None:
    """``--move-timeout``, ``--load-timeout``, ``--isolate``."""
    p.add_argument("--move-timeout", type=types.seconds, default=5.0 if defaults else None,
                   help="seconds per move (and reset) before forfeit (default 5)")
    p.add_argument("--load-timeout", type=types.seconds, default=60.0 if defaults else None,
                   help="seconds an isolated bot may take to start and load (default 60)")
    p.add_argument("--isolate", choices=["all", "external", "none"], default="external" if defaults else None,
                   help="which bots run in processes of their own (default external: all but the built-in bots)")


def _add_tournament(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", nargs="?", help="TOML config file (flags override it)")
    p.add_argument("--bots", type=types.nonempty, nargs="+",
                   help="bot specs, separated by commas or spaces: qmix,maxbelief,random,minimax; a key=value "
                        "item continues the bot before it (qmix:opponent_model=minimax,q=minimax,random is two bots)")
    p.add_argument("--games", type=types.positive, help="games per ordered pairing (default 100)")
    _game_options(p, defaults=False)
    p.add_argument("--seed", type=types.whole, help="tournament seed (default 0)")
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count; with --backend ray "
                                                       "and no --address, the local Ray instance's CPUs)")
    p.add_argument("--backend", choices=["local", "ray"], help="who plays the games: local worker processes "
                   "(default) or a Ray cluster (the extra rbt-arena[ray]); the results are the same")
    p.add_argument("--address", type=types.nonempty, help="with --backend ray: the Ray cluster to join, auto or "
                   "HOST:PORT (default: start a local Ray instance)")
    p.add_argument("--db", type=types.nonempty, help="SQLite store (default results/<name>.sqlite)")
    p.add_argument("--out", type=types.nonempty, help="directory for results.json, CSVs, report.md and plots")
    _referee_options(p, defaults=False)
    p.add_argument("--name", type=types.nonempty, help="tournament name (default: the config's, or 'default')")
    p.add_argument("--gauntlet", type=types.nonempty, metavar="NEW",
                   help="NEW plays every other bot in every seat it can take; the others do not meet each other")


def _tournament(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from tournaments import config as config_mod
    from tournaments.reports import report, tables
    from tournaments.tournament import run_tournament

    overrides = {
        "bots": [spec for text in args.bots for spec in split_specs(text)] if args.bots else None,
        "games": args.games, "window": args.window, "rotate": args.rotate,
        "blind_first": False if args.sighted_first else None, "board": args.board, "k": args.k, "seed": args.seed,
        "jobs": args.jobs, "db": args.db, "out": args.out, "move_timeout": args.move_timeout,
        "load_timeout": args.load_timeout, "isolate": args.isolate, "name": args.name, "gauntlet": args.gauntlet,
        "backend": args.backend, "address": args.address,
    }
    cfg = config_mod.load(args.config, overrides)
    err = _stderr()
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
    tables.print_tables(run.results, _stdout(max(120, Console().width)))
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


# --- rbt match -----------------------------------------------------------------------------


def _add_match(p: argparse.ArgumentParser) -> None:
    p.add_argument("blind", help="bot spec for the blind seat")
    p.add_argument("sighted", help="bot spec for the sighted seat")
    p.add_argument("--games", type=types.positive, default=100)
    _game_options(p)
    p.add_argument("--seed", type=types.whole, default=0)
    _referee_options(p)
    p.add_argument("--logs", type=types.nonempty, default="rbt-logs", help="directory for isolated bots' output")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def _match(args: argparse.Namespace) -> int:
    from tournaments.running.match import match
    from tournaments.running.players import Isolation, Referee

    game = _game(args)
    referee = Referee(args.move_timeout, args.load_timeout, Isolation.parse(args.isolate), args.logs)
    result = match(args.blind, args.sighted, game, args.games, args.seed, referee)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"{args.blind} (blind) vs {args.sighted} (sighted), {game.describe()}, {args.games} games, seed {args.seed}")
    print(f"win {result.win}  draw {result.draw}  loss {result.loss}  illegal {result.illegal}  "
          f"forfeit {result.forfeit}   (blind's view)")
    print(f"mean blind return {result.expected_return:+.3f} ± {result.ci95:.3f} (95% CI)")
    return 0


# --- rbt evaluate --------------------------------------------------------------------------


def _add_evaluate(p: argparse.ArgumentParser) -> None:
    p.add_argument("blind")
    p.add_argument("sighted")
    _game_options(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def _evaluate(args: argparse.Namespace) -> int:
    from rbt_arena.exact.evaluation import evaluate
    from tournaments.running.match import load_for_seat

    game = _game(args)
    blind, sighted = load_for_seat(args.blind, "blind", game), load_for_seat(args.sighted, "sighted", game)
    result = evaluate(blind, sighted, game)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"{args.blind} (blind) vs {args.sighted} (sighted), {game.describe()}: exact, "
          f"{result.nodes:,} information states (up to symmetry)")
    _print_outcome(result)
    return 0


def _print_outcome(result: Any) -> None:
    """An exact :class:`~rbt_arena.exact.evaluation.Evaluation`, as ``rbt evaluate`` and ``rbt exploit`` print it."""
    print(f"expected blind return {result.expected_return:+.6f}")
    print(f"win {result.win:.6f}  draw {result.draw:.6f}  loss {result.loss:.6f}  illegal {result.illegal:.6f}")


# --- rbt exploit ---------------------------------------------------------------------------


def _add_exploit(p: argparse.ArgumentParser) -> None:
    p.add_argument("blind", help="a blind PolicyBot spec (qmix, maxbelief, optimal, random, minimax, yours)")
    _game_options(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON (the rbt evaluate format)")


def _exploit(args: argparse.Namespace) -> int:
    from rbt_arena.exact.best_response import best_response
    from tournaments.running.match import load_for_seat

    game = _game(args)
    start = time.perf_counter()
    blind = load_for_seat(args.blind, "blind", game)
    response = best_response(blind, game)
    result = response.evaluation()
    seconds = time.perf_counter() - start
    if args.json:
        print(json.dumps({**result.to_dict(), "seconds": round(seconds, 3)}))
        return 0
    print(f"{args.blind} (blind) vs its best response (sighted), {game.describe()}: exact, "
          f"{result.nodes:,} sighted decision points, {seconds:.1f} s")
    _print_outcome(result)
    return 0


# --- rbt value -----------------------------------------------------------------------------


def _add_value(p: argparse.ArgumentParser) -> None:
    _game_options(p)
    p.add_argument("--json", action="store_true", help="print the bracket and every row as one JSON object")
    p.add_argument("--cfr", type=types.seconds, metavar="SECONDS",
                   help="where the game tree is too large for the LP but fits CFR+, run CFR+ for about this long")


def _value(args: argparse.Namespace) -> int:
    from rich.table import Table

    from tournaments.studies.value import bracket

    game = _game(args)
    start = time.perf_counter()
    with _spinner("{task.description}", _stderr()) as progress:
        task = progress.add_task("value", total=None)
        result = bracket(game, lambda step: progress.update(task, description=step), cfr_seconds=args.cfr)
    seconds = time.perf_counter() - start
    if args.json:
        print(json.dumps({**result.to_dict(), "seconds": round(seconds, 3)}))
        return 0
    console = _stdout(120)
    table = Table(title=f"{game.describe()}: blind bots, exact expected return", title_justify="left")
    for name in ("blind bot", "vs random", "vs minimax", "vs its best response"):
        table.add_column(name, justify="left" if name == "blind bot" else "right")
    for row in result.blind:
        table.add_row(row.bot, f"{row.random:+.4f}", f"{row.minimax:+.4f}", f"{row.best_response:+.4f}")
    console.print(table)
    for col in result.sighted:
        console.print(f"blind best response (optimal) against sighted {col.bot}: {col.blind_best_response:+.4f}")
    eq = result.equilibrium
    if eq is None:
        console.print(result.equilibrium_note)
    else:
        console.print(f"equilibrium ({eq.method}; certified): {eq.lower:+.4f} <= V <= {eq.upper:+.4f}, "
                      f"exploitability {eq.exploitability:.2g}, {eq.seconds:.1f} s")
    console.print(f"game value: {result.lower:+.4f} <= V <= {result.upper:+.4f}  (lower: {result.lower_by}; "
                  f"upper: {result.upper_by}; {seconds:.1f} s)")
    return 0


# --- rbt sprt ------------------------------------------------------------------------------


def _add_sprt(p: argparse.ArgumentParser) -> None:
    p.add_argument("new", help="the bot under test")
    p.add_argument("base", help="the bot it is compared with")
    p.add_argument("--seat", choices=["blind", "sighted"], default="blind", help="the seat NEW and BASE sit")
    p.add_argument("--against", type=types.nonempty,
                   help="opponents, comma separated, taken in turn pair by pair (default: random for --seat "
                        "blind, qmix for --seat sighted)")
    p.add_argument("--head-to-head", action="store_true",
                   help="pair NEW against BASE with seats swapped instead (both must sit both seats)")
    _game_options(p)
    p.add_argument("--elo0", type=types.number, default=0.0, help="H0: normalized Elo at most this (default 0)")
    p.add_argument("--elo1", type=types.number, default=5.0, help="H1: normalized Elo at least this (default 5)")
    p.add_argument("--alpha", type=types.number, default=0.05, help="false-positive rate (default 0.05)")
    p.add_argument("--beta", type=types.number, default=0.05, help="false-negative rate (default 0.05)")
    p.add_argument("--max-pairs", type=types.positive, default=20000, help="stop after this many pairs (default 20000)")
    p.add_argument("--seed", type=types.whole, default=0)
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count)")
    p.add_argument("--db", type=types.nonempty, default="results/sprt.sqlite",
                   help="SQLite store of the games (default results/sprt.sqlite); the test resumes from it")
    _referee_options(p)
    p.add_argument("--logs", type=types.nonempty, default="rbt-logs", help="directory for isolated bots' output")
    p.add_argument("--json", action="store_true", help="print the final state as one JSON object")


def _sprt(args: argparse.Namespace) -> int:
    from bots.loading import BotLoadError
    from rbt_arena.rules.game import Seat
    from tournaments.config import store_identity
    from tournaments.running import runner
    from tournaments.running.paired import PAIRED, PairPlan, exact_difference, run_sprt
    from tournaments.running.players import Isolation, Referee
    from tournaments.statistics.sprt import Sprt
    from tournaments.storage.store import Store
    from tournaments.tournament import seats_of

    sprt = Sprt(args.elo0, args.elo1, args.alpha, args.beta)
    game = _game(args)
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


# --- rbt replay, rbt playback --------------------------------------------------------------


def _game_choice(p: argparse.ArgumentParser) -> None:
    p.add_argument("source", help="a tournament store (.sqlite) or a game-history file (.json)")
    p.add_argument("--game", type=types.whole, metavar="ID", help="the game's id in the store")
    p.add_argument("--pairing", type=types.nonempty, metavar="BLIND,SIGHTED", help="the game's bots ...")
    p.add_argument("--index", type=types.whole, metavar="I", help="... and its index in that pairing")


def _chosen(args: argparse.Namespace) -> Any:
    from bots.loading import BotLoadError
    from tournaments.storage.history import read

    pairing = None
    if args.pairing is not None:
        specs = split_specs(args.pairing)
        if len(specs) != 2:
            raise BotLoadError(f"--pairing takes two bot specs, BLIND,SIGHTED; got {args.pairing!r}")
        pairing = (specs[0], specs[1])
    return read(args.source, args.game, pairing, args.index)


def _add_replay(p: argparse.ArgumentParser) -> None:
    _game_choice(p)
    p.add_argument("--json", action="store_true", help="print the game in the game-history format")
    p.add_argument("--png", type=types.nonempty, metavar="FILE", help="draw a Fig. 1-style belief strip")
    p.add_argument("--ply", type=types.positive, help="the blind ply --png draws (default: the last)")


def _replay(args: argparse.Namespace) -> int:
    from tournaments.reports.replay import belief_png, text

    history = _chosen(args)
    if args.png:
        check_writable_dir(Path(args.png).resolve().parent, "the picture's")
        print(f"wrote {belief_png(history, Path(args.png), args.ply)}", file=sys.stderr)
    if args.json:
        print(json.dumps(history.to_dict()))
    elif not args.png:
        print(text(history))
    return 0


def _add_playback(p: argparse.ArgumentParser) -> None:
    _game_choice(p)
    p.add_argument("--bot", type=types.nonempty, required=True, help="the bot to feed the game to")
    p.add_argument("--seat", choices=["blind", "sighted"], default="blind", help="its seat (default blind)")


def _playback(args: argparse.Namespace) -> int:
    from rbt_arena.rules.game import Seat
    from tournaments.running.match import load_for_seat
    from tournaments.running.playback import playback

    history = _chosen(args)
    seat = Seat.parse(args.seat)
    bot = load_for_seat(args.bot, seat.value, history.game)
    differences = playback(history, bot, seat)
    recorded = history.blind if seat is Seat.BLIND else history.sighted
    print(f"game {history.id if history.id is not None else '-'} ({history.blind} vs {history.sighted}), "
          f"{args.bot} as {seat.value} (recorded: {recorded}): "
          + (f"{len(differences)} ply(s) differ" if differences else "no ply differs"))
    for d in differences:
        print(f"  {d}")
    return 1 if differences else 0


# --- rbt play ------------------------------------------------------------------------------


def _add_play(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seat", choices=["blind", "sighted"], default="blind", help="your seat (default blind)")
    p.add_argument("--vs", type=types.nonempty, default="random", help="the bot you play (default random)")
    _game_options(p)
    p.add_argument("--seed", type=types.whole,
                   help="game seeds come from it as in a tournament (default: 0 with --db, else fresh)")
    p.add_argument("--db", type=types.nonempty, help="store the game here, like any game (as bot 'human')")
    p.add_argument("--move-timeout", type=types.seconds, default=5.0,
                   help="the --move-timeout of the store's tournament (part of its identity; default 5)")


def _play(args: argparse.Namespace) -> int:
    from rbt_arena.rules.game import Seat
    from rbt_arena.rules.streams import fresh_seed, game_seed
    from tournaments.config import store_identity
    from tournaments.running.human import HUMAN, play
    from tournaments.running.match import load_for_seat
    from tournaments.storage.store import Store, insert

    game = _game(args)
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


# --- rbt solve -----------------------------------------------------------------------------


def _add_solve(p: argparse.ArgumentParser) -> None:
    _game_options(p)
    p.add_argument("--opponent-model", default="uniform", help="uniform, minimax or epsilon:<e>")
    p.add_argument("--no-cache", action="store_true", help="solve afresh; neither read nor write the cache")


def _solve(args: argparse.Namespace) -> int:
    from rbt_arena.belief.exact import tracker
    from rbt_arena.cache import cache_dir
    from rbt_arena.exact.belief_mdp import Solver
    from rbt_arena.fully_observable.opponents import canonical

    game = _game(args)
    model = canonical(args.opponent_model)
    start = time.perf_counter()
    with _spinner("solving: {task.completed:,} beliefs", _stderr()) as progress:
        task = progress.add_task("solve", total=None)
        solver = Solver(game, model, tracker=tracker(model, game.blind_first),
                        on_node=lambda n: progress.update(task, completed=n))  # per layer solved
        value = solver.solve(use_cache=not args.no_cache)
    source = "from the cache" if solver.loaded else "solved"
    print(f"{game.describe()}, opponent model {model}: optimal blind value {value:+.6f}")
    print(f"{solver.beliefs_solved:,} distinct beliefs (up to symmetry), {source} in "
          f"{time.perf_counter() - start:.1f} s (cache: {cache_dir()})")
    return 0


# --- rbt reproduce -------------------------------------------------------------------------


def _add_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument("--episodes", type=types.positive, default=1000)
    p.add_argument("--seed", type=types.whole, default=0)
    p.add_argument("--out", type=types.nonempty, default="results/reproduce")
    p.add_argument("--rotate", action="store_true")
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
    err = _stderr()
    jobs = args.jobs or runner.default_jobs()
    start = time.perf_counter()
    policies = reproduce.POLICIES + ([] if args.no_optimal else reproduce.BEYOND)
    with _bar("reproduce", err) as progress:
        bar = progress.add_task("reproduce", total=reproduce.steps(args.episodes, policies))
        rows, games = reproduce.run_experiments(args.episodes, args.seed, args.rotate, jobs, policies,
                                                lambda n: progress.advance(bar, n))
    written = reproduce.write_table(rows, out)
    reproduce.print_table(rows, _stdout(120))
    try:
        figures, metrics = reproduce.write_figures(rows, games, out)
        written += figures
        print("per-step metrics, qmix vs random, window 2x2: "
              + "; ".join(f"t={m.t}: IoU {m.iou:.3f}, M_alt {m.m_alt:.3f}" for m in metrics))
    except ImportError:
        err.print("figures need matplotlib: pip install 'rbt-arena[plots]'")
    err.print(f"done in {time.perf_counter() - start:.1f} s; wrote " + ", ".join(str(p) for p in written))
    return 0


# --- rbt samples ---------------------------------------------------------------------------


def _add_samples(p: argparse.ArgumentParser) -> None:
    p.add_argument("--window", type=types.size, action="append",
                   help="a window to study (repeat for more; default: the five paper windows)")
    p.add_argument("--n", type=types.positive, action="append",
                   help="a number of particles (repeat for more; default 1, 2, 4, ..., 1024)")
    p.add_argument("--episodes", type=types.positive, default=1000, help="games per window and n (default 1000)")
    p.add_argument("--seed", type=types.whole, default=0)
    p.add_argument("--out", type=types.nonempty, default="results/samples")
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
    err = _stderr()
    start = time.perf_counter()
    with _bar("samples", err) as progress:
        bar = progress.add_task("samples", total=len(windows) * len(ns))
        rows = samples.study(windows, ns, args.episodes, args.seed, args.jobs or runner.default_jobs(),
                             lambda: progress.advance(bar))
    written = samples.write(rows, out)
    console = _stdout(140)
    for line in samples.answer_lines(rows):
        console.print(line)
    err.print(f"done in {time.perf_counter() - start:.1f} s; wrote " + ", ".join(str(p) for p in written))
    return 0


Handler = Callable[[argparse.Namespace], int]
COMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None], Handler]] = {
    "tournament": ("round-robin tournament of bots (resumable)", _add_tournament, _tournament),
    "match": ("play one pairing and print a summary", _add_match, _match),
    "evaluate": ("exact evaluation of a blind bot against a sighted bot", _add_evaluate, _evaluate),
    "exploit": ("exact value of a blind bot against the sighted seat that knows it", _add_exploit, _exploit),
    "value": ("the game's value: exact best responses, then the equilibrium where it fits", _add_value, _value),
    "sprt": ("is NEW better than BASE? a sequential test on paired games", _add_sprt, _sprt),
    "replay": ("show a recorded game ply by ply, with the blind seat's exact belief", _add_replay, _replay),
    "playback": ("feed a recorded game to a bot: where would it now play differently?", _add_playback, _playback),
    "play": ("play a bot yourself, in the terminal", _add_play, _play),
    "reproduce": ("reproduce the paper's table and figures", _add_reproduce, _reproduce),
    "solve": ("solve the belief-MDP: the optimal blind value", _add_solve, _solve),
    "samples": ("how many particles does the Q-mixture need? (a study)", _add_samples, _samples),
}
