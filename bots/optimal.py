"""``optimal``: the Bayes-optimal blind bot for an opponent model (beyond the paper).

At every turn it takes a move that maximises the exact expected final return under its belief,
assuming it keeps playing optimally — the solution of the belief-MDP (:mod:`rbt_arena.solver`).
Ties are broken uniformly with the bot's generator. Solved tables are cached on disk.

    >>> import bots
    >>> bot = bots.load("optimal:opponent_model=uniform")
"""

from __future__ import annotations

import numpy as np

from bots.base import GameInfo, uniform_over
from bots.belief_bots import BeliefBot
from rbt_arena.belief import tracker
from rbt_arena.qvalues import maximisers
from rbt_arena.solver import Solver

_SOLVERS: dict[tuple, Solver] = {}


def solver_for(game: GameInfo, opponent_model: str, on_node=None) -> Solver:
    """The process's solver for a game and model, solved (from the disk cache when valid)."""
    key = (tuple(game.window), game.rotate, opponent_model, game.blind_first)
    found = _SOLVERS.get(key)
    if found is None:
        found = Solver(game.window, game.rotate, opponent_model, game.blind_first,
                       tracker=tracker(opponent_model, game.blind_first), on_node=on_node)
        found.solve()
        _SOLVERS[key] = found
    return found


class OptimalBot(BeliefBot):
    """Optimal blind play against ``opponent_model`` (default ``uniform``)."""

    symmetric = True

    def __init__(self, opponent_model: str = "uniform") -> None:
        super().__init__(opponent_model)

    def prepare(self, game: GameInfo) -> None:
        solver_for(game, self.opponent_model)

    def reset(self, seat: str, rng: np.random.Generator, game: GameInfo) -> None:
        super().reset(seat, rng, game)
        self.solver = solver_for(game, self.opponent_model)
        self._key += (tuple(game.window), game.rotate)

    def decide_node(self, node: int, allowed: np.ndarray) -> np.ndarray:
        return uniform_over(maximisers(self.solver.values(node), allowed))


def run_solve(args) -> int:
    """``rbt solve``: solve (or load) the optimal policy and print its value."""
    import time

    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from rbt_arena.cache import cache_dir
    from rbt_arena.errors import UserError
    from rbt_arena.opponents import canonical
    from rbt_arena.rules import window_text

    try:
        model = canonical(args.opponent_model)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    start = time.perf_counter()
    with Progress(SpinnerColumn(), TextColumn("solving: {task.completed:,} beliefs"), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as progress:
        task = progress.add_task("solve", total=None)
        solver = Solver(args.window, args.rotate, model, True, tracker=tracker(model, True),
                        on_node=lambda n: progress.update(task, completed=n) if n % 200 == 0 else None)
        value = solver.solve(use_cache=not args.no_cache)
    source = "from the cache" if solver.loaded else "solved"
    print(f"window {window_text(args.window)}{' rotate' if args.rotate else ''}, opponent model {model}: "
          f"optimal blind value {value:+.6f}")
    print(f"{solver.beliefs_solved:,} distinct beliefs (up to symmetry), {source} in {time.perf_counter() - start:.1f} s "
          f"(cache: {cache_dir()})")
    return 0
