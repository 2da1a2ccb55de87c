"""The game's equilibrium: both seats' optimal strategies and the value V, from the sequence form.

RBT is a finite two-player zero-sum game with perfect recall, so its value V and a pair of
optimal (equilibrium) strategies are the solution of one linear program over realization plans
(Koller, Megiddo and von Stengel): the blind seat maximises ``min over sighted y of x @ A @ y``,

    maximise q[0]  subject to  F.T @ q <= A.T @ x,  E @ x = e,  x >= 0,

and the sighted seat's plan is that program's dual. :func:`solve` builds the tree
(:class:`~rbt_arena.equilibrium.sequence_form.GameTree`), solves the program with HiGHS (scipy; ``pip install -e
".[equilibrium]"``) and *certifies* the result: it computes each seat's exact best response to the
other's strategy by backward induction over the tree, so

    lower = the blind strategy's value against its best response  <=  V  <=  upper = the
            sighted strategy's value against its best response,

and ``upper - lower`` is the pair's exploitability, whatever the solver's tolerances were.

    >>> eq = solve(Game(window=(3, 3)))            # the whole board in view: tic-tac-toe
    >>> eq.lower, eq.upper
    (0.0, 0.0)
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rbt_arena import memo
from rbt_arena.equilibrium import general_tree
from rbt_arena.equilibrium.plans import behaviour, best_response_value, constraints, realization
from rbt_arena.equilibrium.sequence_form import MAX_LEAVES, GameTree, size
from rbt_arena.errors import InvalidValue, NotEvaluable
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import window_symmetries

INSTALL = 'pip install -e ".[equilibrium]"'
FITS = 5_000_000
"""The most terminal histories the LP solves in about 10 minutes and 8 GB on 2 cores (measured:
4,706,262 at the 3x2 window, sighted first, take 110–145 s and 5.1 GB; 9,105,120 at 3x2, blind
first, 470 s and 11.1 GB)."""
CFR_FITS = 250_000_000
"""The most terminal histories :func:`solve_cfr` takes, after folding by the board's symmetries
(:mod:`rbt_arena.equilibrium.folded`: the tree's terminal histories, its windows that tell
nothing made one, over the number of symmetries). Every window of the paper fits: the largest,
1x1 with the sighted seat first, has about 247 million. PCFR+ needs the folded tree and a few
arrays over its sequences (8.0 GB at the peak for the 142,639,586 of the 2x1 window, sighted
first, before its windows were merged)."""
SOLVED = Path(__file__).with_name("solved")
"""The shipped strategies (:mod:`rbt_arena.equilibrium.strategies`), one file per game."""
METHOD = "highs-ipm"
"""scipy's linprog method: the interior-point method, twice as fast as dual simplex on the 0x0 window (45 s
vs 89 s) and 107 s on the 3x2 window, sighted first."""


@dataclass(frozen=True)
class Equilibrium:
    """Both seats' strategies as behaviour probabilities per sequence (``blind[s]`` is the
    probability of sequence ``s``'s action at its information set), with the certified bracket
    ``lower <= V <= upper``, the seconds the solve took and how it was solved."""

    tree: GameTree
    blind: np.ndarray
    sighted: np.ndarray
    lower: float
    upper: float
    seconds: float
    method: str = "sequence-form LP"

    @property
    def exploitability(self) -> float:
        """``upper - lower``: what the two best responses gain over the pair, together."""
        return self.upper - self.lower


def leaves(game: Game) -> int:
    """The terminal histories of ``game``'s tree, any observation model."""
    game.require_classic("the equilibrium solver", chosen=True, both_blind=True)
    return size(game)[0] if game.paper_model else general_tree.general_size(game)[0]


def tree_of(game: Game, max_leaves: int = MAX_LEAVES) -> GameTree:
    """``game``'s sequence form: the paper's game on arrays, the other observation models by the
    general builder (:mod:`rbt_arena.equilibrium.general_tree`, up to its own limit)."""
    if game.paper_model:
        return GameTree.build(game, max_leaves)
    return general_tree.build(game, min(max_leaves, general_tree.MAX_LEAVES))


@memo.function("equilibrium fits")
def unfit(game: Game, cfr: bool = False) -> str | None:
    """Why ``game``'s tree is too large for the LP (for PCFR+ on the folded tree if ``cfr``); None
    if it fits. Beyond the paper's observation model, the general builder's limit caps both."""
    n, limit = leaves(game), CFR_FITS if cfr else FITS
    what = "PCFR+ on the folded tree" if cfr else "the LP"
    if not game.paper_model and general_tree.MAX_LEAVES < limit:
        limit, what = general_tree.MAX_LEAVES, "the general tree builder"
    if cfr and game.paper_model:
        symmetries, merged = len(window_symmetries(game)), size(game, merge=True)[0]
        if merged // symmetries <= limit:
            return None
        return (f"its game tree has {n:,} terminal histories, about {merged // symmetries:,} folded by its "
                f"{symmetries} symmetries: over the {limit:,} {what} holds")
    if n <= limit:
        return None
    return f"its game tree has {n:,} terminal histories, over the {limit:,} {what} holds"


def shipped_name(game: Game) -> str:
    """The file name of ``game``'s shipped strategies in :data:`SOLVED`."""
    return (f"{game.window[0]}x{game.window[1]}{'-rotate' if game.rotate else ''}"
            f"-{'blind' if game.blind_first else 'sighted'}first.npz")


def shipped_path(game: Game) -> Path | None:
    """The file of ``game``'s shipped strategies, if there is one."""
    path = SOLVED / shipped_name(game)
    return path if game.paper_model and path.exists() else None


def known_value(game: Game) -> tuple[float, float, str] | None:
    """The certified bracket of ``game``'s value without solving: the shipped strategies' (as
    written with them; ``rbt value`` certifies them again) or the solver cache's (an equilibrium
    this machine solved before); None if neither has it."""
    path = shipped_path(game)
    if path is not None:
        from rbt_arena.equilibrium import strategies

        lower, upper, note = strategies.claimed(path)
        return lower, upper, f"certified: the shipped strategies, {note}"
    found = _SOLVED.get(game)
    if found is not None:
        return found.lower, found.upper, found.method
    from rbt_arena import cache

    arrays = cache.load(_cache_name(game), f"{_CACHE_META} {game.to_text()}")
    if arrays is not None:
        lower, upper = (float(v) for v in arrays["bracket"])
        return lower, upper, f"{arrays['method']}, from the cache"
    return None


def shipped(game: Game) -> Equilibrium | None:
    """The shipped strategies of ``game`` on its folded tree, certified again now by the exact
    best responses to them (:func:`rbt_arena.equilibrium.strategies.certify`); None if there are none."""
    path = shipped_path(game)
    if path is None:
        return None
    from rbt_arena.equilibrium import folded, strategies

    start = time.perf_counter()
    tree = folded.build(game, max_leaves=CFR_FITS)
    blind, sighted = strategies.load(path, tree)
    lower, upper = strategies.certify(tree, blind, sighted)
    with np.load(path) as saved:
        note = str(saved["note"])
    return Equilibrium(tree, blind, sighted, lower, upper, time.perf_counter() - start, f"{note}, shipped")


_SOLVED: dict[Game, Equilibrium] = memo.table("equilibria")
_CACHE_META = "equilibrium v2"


def _cache_name(game: Game) -> str:
    return (f"equilibrium-{game.window[0]}x{game.window[1]}{'-rotate' if game.rotate else ''}"
            f"-{'blind' if game.blind_first else 'sighted'}first{'-chosen' if game.chosen else ''}"
            f"{'-bothblind' if game.both_blind else ''}.npz")


CFR_SECONDS = 600.0
"""How long :func:`equilibrium_for` runs CFR+ on a tree too large for the LP (at most; it stops at
an exploitability of 1e-3: 460 s at the 3x1 window, sighted first)."""


def equilibrium_for(game: Game, use_cache: bool = True) -> Equilibrium:
    """The process's equilibrium of ``game``: the LP's where the tree fits it, else CFR+'s for up
    to :data:`CFR_SECONDS` (:class:`NotEvaluable` if the tree fits neither). Solved once, and kept
    in the solver's disk cache (:mod:`rbt_arena.cache`), so later processes only rebuild the tree
    (0.3–14 s)."""
    found = _SOLVED.get(game)
    if found is not None:
        return found
    found = shipped(game)
    if found is not None:
        _SOLVED[game] = found
        return found
    why = unfit(game, cfr=True)
    if why is not None:
        raise NotEvaluable(f"no equilibrium of {game.describe()}: {why}")
    from rbt_arena import cache

    name = _cache_name(game)
    meta = f"{_CACHE_META} {game.to_text()}"
    arrays = cache.load(name, meta) if use_cache else None
    if arrays is not None:
        start = time.perf_counter()
        tree = tree_of(game)
        if len(arrays["blind"]) == tree.blind.n_sequences and len(arrays["sighted"]) == tree.sighted.n_sequences:
            lower, upper = (float(v) for v in arrays["bracket"])
            found = Equilibrium(tree, arrays["blind"], arrays["sighted"], lower, upper, time.perf_counter() - start,
                                f"{arrays['method']}, from the cache")
    if found is None:
        if use_cache:
            cache.check_writable()  # before the work, not after it
        found = solve(game) if unfit(game) is None else solve_cfr(game, CFR_SECONDS)
        if use_cache:
            cache.save(name, meta, {"blind": found.blind, "sighted": found.sighted, "method": np.array(found.method),
                                    "bracket": np.array([found.lower, found.upper])})
    _SOLVED[game] = found
    return found


def solve(game: Game, max_leaves: int = MAX_LEAVES) -> Equilibrium:
    """Solve ``game``'s sequence-form program and certify it (see the module docstring).
    :class:`NotEvaluable` if the tree is too large or scipy is missing."""
    start = time.perf_counter()
    tree = tree_of(game, max_leaves)
    found = solve_tree(tree)
    return Equilibrium(tree, found.blind, found.sighted, found.lower, found.upper, time.perf_counter() - start)


def solve_tree(tree: GameTree) -> Equilibrium:
    """:func:`solve` on a tree already built (the whole one or a folded one,
    :mod:`rbt_arena.equilibrium.folded`)."""
    try:
        from scipy import sparse
        from scipy.optimize import linprog
    except ImportError:
        raise NotEvaluable(f"the equilibrium solver needs scipy: {INSTALL}") from None
    start = time.perf_counter()
    game = tree.game
    blind, sighted = tree.blind, tree.sighted
    E, F = constraints(blind), constraints(sighted)
    nb, nq = blind.n_sequences, F.shape[0]
    objective = np.zeros(nb + nq)
    objective[nb] = -1.0  # linprog minimises: -q[0]
    upper_rows = sparse.hstack([-tree.payoff().T, F.T], format="csr")
    equal_rows = sparse.hstack([E, sparse.csr_array((E.shape[0], nq))], format="csr")
    e = np.zeros(E.shape[0])
    e[0] = 1.0
    result = linprog(objective, A_ub=upper_rows, b_ub=np.zeros(upper_rows.shape[0]), A_eq=equal_rows, b_eq=e,
                     bounds=[(0, None)] * nb + [(None, None)] * nq, method=METHOD)
    if result.status != 0:
        raise NotEvaluable(f"the equilibrium solver failed on {game.describe()}: {result.message}")
    x = behaviour(blind, result.x[:nb])
    y = behaviour(sighted, -result.ineqlin.marginals)  # the dual of F.T q <= A.T x is the sighted plan
    lower = best_response_value(tree, blind_plan=realization(blind, x))
    upper = best_response_value(tree, sighted_plan=realization(sighted, y))
    return Equilibrium(tree, x, y, lower, upper, time.perf_counter() - start)


def solve_cfr(game: Game, seconds: float | None = None, target: float = 1e-3,
              on_check: Callable[[int, float, float], None] | None = None, method: str = "pcfr+",
              checkpoint: str | os.PathLike | None = None, resume: bool = False) -> Equilibrium:
    """PCFR+ (:mod:`rbt_arena.equilibrium.solver`; or another ``method``) on ``game``'s folded tree
    (the general tree beyond the paper's observation model) until the certified gap is at most
    ``target`` (or for at most about ``seconds``), certified like the LP; for trees of up to
    :data:`CFR_FITS` folded terminal histories, which need no scipy. The strategies are rounded as
    a file stores them (:func:`rbt_arena.equilibrium.strategies.rounded`) and the bracket is
    theirs. With a ``checkpoint`` path the solve is saved there as it goes; ``resume`` continues
    the solve saved there (else an existing checkpoint is an error, never overwritten)."""
    from rbt_arena import jit
    from rbt_arena.equilibrium import folded, strategies
    from rbt_arena.equilibrium.solver import Solver

    jit.require(f"solving {game.describe()} (PCFR+ on compiled passes)")  # as Python, hours where numba takes minutes
    if checkpoint is not None and Path(checkpoint).exists() and not resume:
        raise InvalidValue(f"{checkpoint} holds a solve already: --resume continues it, or remove it to start again")
    if checkpoint is not None and resume and not Path(checkpoint).exists():
        raise InvalidValue(f"nothing to resume: {checkpoint} does not exist")
    start = time.perf_counter()
    tree = folded.build(game, max_leaves=CFR_FITS) if game.paper_model else tree_of(game, CFR_FITS)
    solver = Solver.load(tree, checkpoint, method) if resume and checkpoint is not None else Solver(tree, method)
    left = None if seconds is None else max(0.0, seconds - (time.perf_counter() - start))
    solver.run(target=target, check_every=25, max_seconds=left, checkpoint=checkpoint,
               on_check=None if on_check is None else lambda s, lo, hi: on_check(s.iterations, lo, hi))
    blind, sighted = strategies.rounded(tree, *solver.averages())
    lower, upper = strategies.certify(tree, blind, sighted)
    return Equilibrium(tree, blind, sighted, lower, upper, time.perf_counter() - start,
                       f"{solver.method.label}, {solver.iterations:,} iterations")


__all__ = ["CFR_FITS", "CFR_SECONDS", "FITS", "INSTALL", "METHOD", "SOLVED", "Equilibrium", "equilibrium_for",
           "known_value", "leaves", "shipped", "shipped_name",
           "shipped_path", "solve", "solve_cfr", "solve_tree", "tree_of", "unfit"]
