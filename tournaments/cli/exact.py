"""The exact commands: ``evaluate``, ``exploit``, ``value`` and ``solve`` (no game is played)."""

from __future__ import annotations

import argparse
import json
import time
from contextlib import nullcontext
from typing import Any

from tournaments.cli import args as types
from tournaments.cli.args import Command, game_of, game_options
from tournaments.cli.console import spinner, stderr, stdout, walk_progress

# --- rbt evaluate ------------------------------------------------------------------------


def _add_evaluate(p: argparse.ArgumentParser) -> None:
    p.add_argument("blind", help="a blind PolicyBot spec (qmix, maxbelief, optimal, random, minimax, yours)")
    p.add_argument("sighted", help="a PolicyBot spec for the second seat: sighted (random, minimax, "
                   "bestresponse:to=..., yours), or blind with --both-blind")
    game_options(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def _evaluate(args: argparse.Namespace) -> int:
    from rbt_arena.exact.both_blind import LIMIT
    from rbt_arena.exact.evaluation import evaluate
    from rbt_arena.policies import as_blind_policy
    from tournaments.running.match import load_for_seat

    game = game_of(args)
    blind, sighted = load_for_seat(args.blind, "blind", game), load_for_seat(args.sighted, "sighted", game)
    # the both-blind walk can take minutes and GBs: it shows both; the others take a second at most
    shown = walk_progress("exact walk", LIMIT, stderr()) if game.both_blind else nullcontext(None)
    with shown as progress:
        result = evaluate(as_blind_policy(blind), sighted, game, progress=progress)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    if game.both_blind:
        print(f"{args.blind} (blind_0) vs {args.sighted} (blind_1), {game.describe()}: exact, "
              f"{result.nodes:,} joint information states")
    else:
        print(f"{args.blind} (blind) vs {args.sighted} (sighted), {game.describe()}: exact, "
              f"{result.nodes:,} information states (up to symmetry)")
    _print_outcome(result, "blind_0" if game.both_blind else "blind")
    return 0


def _print_outcome(result: Any, seat: str = "blind") -> None:
    """An exact :class:`~rbt_arena.exact.evaluation.Evaluation`, as ``rbt evaluate`` and ``rbt exploit`` print it."""
    print(f"expected {seat} return {result.expected_return:+.6f}")
    print(f"win {result.win:.6f}  draw {result.draw:.6f}  loss {result.loss:.6f}  illegal {result.illegal:.6f}")



# --- rbt exploit -------------------------------------------------------------------------


def _add_exploit(p: argparse.ArgumentParser) -> None:
    p.add_argument("blind", help="a blind PolicyBot spec (qmix, maxbelief, optimal, random, minimax, yours)")
    game_options(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON (the rbt evaluate format)")


def _exploit(args: argparse.Namespace) -> int:
    from rbt_arena.exact.best_response import best_response
    from rbt_arena.policies import as_blind_policy
    from tournaments.running.match import load_for_seat

    game = game_of(args)
    start = time.perf_counter()
    blind = load_for_seat(args.blind, "blind", game)
    response = best_response(as_blind_policy(blind), game)
    result = response.evaluation()
    seconds = time.perf_counter() - start
    distance = _distance(game, result.expected_return)
    if args.json:
        print(json.dumps({**result.to_dict(), "seconds": round(seconds, 3), "exploitability": distance}))
        return 0
    print(f"{args.blind} (blind) vs its best response (sighted), {game.describe()}: exact, "
          f"{result.nodes:,} sighted decision points, {seconds:.1f} s")
    _print_outcome(result)
    if distance is None:
        print("exploitability: the game's value is not known here (rbt value computes it)")
    else:
        low, high = distance["lower"], distance["upper"]
        shown = f"{low:.4f}" if f"{low:.4f}" == f"{high:.4f}" else f"{low:.4f} to {high:.4f}"
        print(f"exploitability (V minus its worst case): {shown}, with {distance['value'][0]:+.5f} <= V <= "
              f"{distance['value'][1]:+.5f} ({distance['by']})")
    return 0


def _distance(game: Any, worst: float) -> dict[str, Any] | None:
    """A blind bot's exploitability, V minus its value against its best response, as the bracket
    of V that is known without solving allows (see :func:`rbt_arena.equilibrium.solve.known_value`)."""
    from rbt_arena.equilibrium.solve import known_value

    if not game.is_classic:
        return None
    known = known_value(game)
    if known is None:
        return None
    lower, upper, by = known
    return {"lower": max(0.0, lower - worst), "upper": max(0.0, upper - worst), "value": [lower, upper], "by": by}



# --- rbt nashconv ------------------------------------------------------------------------


def _add_nashconv(p: argparse.ArgumentParser) -> None:
    p.add_argument("blind", help="a blind PolicyBot spec (qmix, ppo:model=..., yours)")
    p.add_argument("sighted", help="a sighted bot spec with a board policy (random, minimax, ppo:..., yours)")
    game_options(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def _nashconv(args: argparse.Namespace) -> int:
    from tournaments.running.match import load_for_seat
    from tournaments.studies.nashconv import nashconv

    game = game_of(args)
    load_for_seat(args.blind, "blind", game)  # a bot that cannot sit its seat is named before any work
    load_for_seat(args.sighted, "sighted", game)
    start = time.perf_counter()
    result = nashconv(args.blind, args.sighted, game)
    seconds = time.perf_counter() - start
    if args.json:
        print(json.dumps({**result.to_dict(), "seconds": round(seconds, 3)}))
        return 0
    print(f"{args.blind} (blind) and {args.sighted} (sighted), {game.describe()}: exact, {seconds:.1f} s")
    print(f"value of the pair                  {result.value:+.6f}")
    print(f"blind best response (optimal)      {result.blind_best_response:+.6f}   gain {result.blind_gain:.6f}")
    print(f"sighted best response              {result.sighted_best_response:+.6f}   gain {result.sighted_gain:.6f}")
    print(f"NashConv                           {result.nashconv:.6f}")
    return 0


# --- rbt value ---------------------------------------------------------------------------


def _add_value(p: argparse.ArgumentParser) -> None:
    game_options(p)
    p.add_argument("--json", action="store_true", help="print the bracket and every row as one JSON object")
    p.add_argument("--cfr", type=types.seconds, metavar="SECONDS",
                   help="where there are no shipped strategies and the tree is too large for the LP, run PCFR+ "
                        "on the folded tree for about this long")
    p.add_argument("--solve", action="store_true",
                   help="solve the game again (PCFR+ on the folded tree), to --target, instead of reading its "
                        "shipped strategies")
    p.add_argument("--method", choices=("pcfr+", "dcfr", "cfr+"), default="pcfr+",
                   help="--solve's method (default pcfr+)")
    p.add_argument("--target", type=types.gap, default=1e-3, metavar="GAP",
                   help="--solve stops once the certified gap is at most this (default 1e-3)")
    p.add_argument("--checkpoint", metavar="PATH", help="--solve saves its state here every few minutes")
    p.add_argument("--resume", action="store_true", help="--solve continues the solve saved at --checkpoint")
    p.add_argument("--save", metavar="PATH", help="--solve writes the certified strategies here (.npz)")


def _value(args: argparse.Namespace) -> int:
    from rich.table import Table

    from tournaments.config import ConfigError
    from tournaments.studies.value import Solve, bracket

    game = game_of(args)
    if not args.solve and (args.resume or args.checkpoint or args.save):
        raise ConfigError("--checkpoint, --resume and --save go with --solve")
    if args.resume and not args.checkpoint:
        raise ConfigError("--resume continues the solve saved at --checkpoint PATH: give the path")
    solve = Solve(args.method, args.target, args.checkpoint, args.resume, args.save) if args.solve else None
    start = time.perf_counter()
    with spinner("{task.description}", stderr()) as progress:
        task = progress.add_task("value", total=None)
        result = bracket(game, lambda step: progress.update(task, description=step), cfr_seconds=args.cfr,
                         solve=solve)
    seconds = time.perf_counter() - start
    if args.json:
        print(json.dumps({**result.to_dict(), "seconds": round(seconds, 3)}))
        return 0
    console = stdout(120)
    table = Table(title=f"{game.describe()}: blind bots, exact expected return", title_justify="left")
    names = ["blind bot", "vs random", "vs minimax", "vs its best response"]
    if result.equilibrium is not None:
        names.append("exploitability")
    for name in names:
        table.add_column(name, justify="left" if name == "blind bot" else "right")
    for row in result.blind:
        cells = [row.bot, f"{row.random:+.4f}", f"{row.minimax:+.4f}", f"{row.best_response:+.4f}"]
        if row.exploitability is not None:
            low, high = (f"{v:.4f}" for v in row.exploitability)
            cells.append(low if low == high else f"{low}–{high}")
        table.add_row(*cells)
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



# --- rbt solve ---------------------------------------------------------------------------


def _add_solve(p: argparse.ArgumentParser) -> None:
    game_options(p)
    p.add_argument("--opponent-model", default="uniform", help="uniform, minimax or epsilon:<e> (default uniform)")
    p.add_argument("--no-cache", action="store_true", help="solve afresh; neither read nor write the cache")


def _solve(args: argparse.Namespace) -> int:
    from rbt_arena.belief.nodes import tracker
    from rbt_arena.cache import cache_dir
    from rbt_arena.exact.belief_mdp import Solver
    from rbt_arena.fully_observable.opponents import canonical

    game = game_of(args)
    model = canonical(args.opponent_model)
    start = time.perf_counter()
    with spinner("solving: {task.completed:,} beliefs", stderr()) as progress:
        task = progress.add_task("solve", total=None)
        solver = Solver(game, model, tracker=tracker(model, game.blind_first),
                        on_node=lambda n: progress.update(task, completed=n))  # per layer solved
        value = solver.solve(use_cache=not args.no_cache)
    source = "from the cache" if solver.loaded else "solved"
    print(f"{game.describe()}, opponent model {model}: optimal blind value {value:+.6f}")
    print(f"{solver.beliefs_solved:,} distinct beliefs (up to symmetry), {source} in "
          f"{time.perf_counter() - start:.1f} s (cache: {cache_dir()})")
    return 0


COMMANDS: dict[str, Command] = {
    "evaluate": ("exact evaluation of a blind bot against a sighted bot", _add_evaluate, _evaluate),
    "exploit": ("exact value of a blind bot against the sighted seat that knows it", _add_exploit, _exploit),
    "nashconv": ("exact NashConv of a blind and a sighted bot: each seat's best-response gain", _add_nashconv,
                 _nashconv),
    "value": ("the game's value: exact best responses, then the equilibrium where it fits", _add_value, _value),
    "solve": ("solve the belief-MDP: the optimal blind value", _add_solve, _solve),
}
