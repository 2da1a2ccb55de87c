"""The game's value, bracketed by exact best responses of and to the built-in bots.

For a window, V = max over blind policies of min over sighted policies of the blind seat's
expected return (a finite two-player zero-sum game with imperfect information, so the max-min
equals the min-max). Every blind policy's value against its best response is a lower bound; every
sighted policy's value against the blind seat's best response (``optimal`` with that policy as
its opponent model) is an upper bound:

    lower = max over blind bots B of exploit(B)  ≤  V  ≤  min over sighted bots S of optimal-vs-S = upper

The bracket is then tightened by the game's equilibrium, each seat's strategy certified by the
exact best response to it: the strategies shipped with RBT Arena where there are some
(:data:`~rbt_arena.equilibrium.solve.SOLVED`: the paper's windows in both orders, but 3x2 sighted first), else the
sequence-form LP's where the tree fits it (:data:`~rbt_arena.equilibrium.solve.FITS` terminal
histories), else, given ``cfr_seconds``, PCFR+'s on the tree folded by the board's symmetries
(up to :data:`~rbt_arena.equilibrium.solve.CFR_FITS` folded terminal histories). ``solve``
(:class:`Solve`) solves it again, to a certified gap. A bound names what gave it (``lower_by``,
``upper_by``).

    >>> b = bracket(Game(window=(3, 3)), blind=("minimax",), sighted=("minimax",))
    >>> b.lower, b.upper                        # the whole board in view: tic-tac-toe, a draw
    (0.0, 0.0)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace

import bots
from bots.builtin.belief_options import model_for
from bots.builtin.optimal import solver_for
from rbt_arena.equilibrium.solve import Equilibrium, equilibrium_for, leaves, shipped_path, solve_cfr, unfit
from rbt_arena.errors import NotEvaluable
from rbt_arena.exact.best_response import best_response
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.policies import BlindPolicy, as_blind_policy, reset_for_engine
from rbt_arena.rules.game import Game, Seat

BLIND = ("random", "minimax", "qmix", "qmix:q=minimax", "maxbelief", "maxbelief:ties=sample",
         "optimal", "optimal:opponent_model=minimax", "optimal:opponent_model=epsilon:0.01")
"""The built-in blind bots whose best responses give the lower bound."""
SIGHTED = ("random", "minimax")
"""The built-in sighted bots whose blind best responses give the upper bound."""


@dataclass(frozen=True)
class BlindRow:
    """A blind bot's exact value against ``random``, ``minimax`` and its best response, and, once
    the game's value is certified, its exploitability: V minus its best-response value, as the
    bracket of V allows (lowest, highest)."""

    bot: str
    random: float
    minimax: float
    best_response: float
    exploitability: tuple[float, float] | None = None


@dataclass(frozen=True)
class SightedRow:
    """A sighted bot and the blind seat's best-response value against it (``optimal`` with the
    bot as its opponent model)."""

    bot: str
    blind_best_response: float


@dataclass(frozen=True)
class EquilibriumRow:
    """The equilibrium solver's certified bounds (the value of each seat's strategy against the
    other seat's best response to it), their difference, the solve's seconds and its method."""

    lower: float
    upper: float
    exploitability: float
    seconds: float
    method: str


@dataclass(frozen=True)
class Bracket:
    """``lower ≤ V ≤ upper``, with the bots that gave each bound."""

    window: str
    lower: float
    upper: float
    lower_by: str
    upper_by: str
    blind: list[BlindRow] = field(default_factory=list)
    sighted: list[SightedRow] = field(default_factory=list)
    method: str = "best responses of and to the built-in bots"
    equilibrium: EquilibriumRow | None = None
    equilibrium_note: str = ""
    """Why there is no equilibrium row (the tree is too large, scipy is missing)."""

    def to_dict(self) -> dict:
        return asdict(self)


def blind_row(spec: str, game: Game) -> BlindRow:
    """One blind bot's exact values (its best response is computed here)."""
    def blind() -> BlindPolicy:
        return as_blind_policy(bots.load(spec))

    random, minimax = (evaluate(blind(), bots.load(s), game).expected_return for s in ("random", "minimax"))
    return BlindRow(spec, random, minimax, best_response(blind(), game).evaluation().expected_return)


def sighted_row(spec: str, game: Game) -> SightedRow:
    """The blind seat's optimal value against one sighted bot."""
    sighted = bots.load(spec)
    reset_for_engine(sighted, Seat.SIGHTED, game)
    return SightedRow(spec, solver_for(game, model_for(sighted, game)).value())


def bracket(game: Game, on_step: Callable[[str], None] | None = None,
            blind: tuple[str, ...] = BLIND, sighted: tuple[str, ...] = SIGHTED, equilibrium: bool = True,
            cfr_seconds: float | None = None, solve: Solve | None = None) -> Bracket:
    """The bracket of the game's value from the best responses of and to ``blind`` and ``sighted``,
    tightened by the equilibrium (if ``equilibrium``; see :func:`tightened`). Both seats blind,
    no engine gives a best response to the second blind seat, so the bracket is the equilibrium's
    alone (from −1 ≤ V ≤ 1)."""
    game.require_classic("the game's value", chosen=True, both_blind=True)
    if game.both_blind:
        found = Bracket(f"{game.window[0]}x{game.window[1]}", -1.0, 1.0, "no bound (both seats blind)",
                        "no bound (both seats blind)", method="both seats blind: the equilibrium only")
        return tightened(found, game, on_step, cfr_seconds, solve) if equilibrium else found
    rows, columns = [], []
    for spec in blind:
        if on_step:
            on_step(f"best response to {spec}")
        rows.append(blind_row(spec, game))
    for spec in sighted:
        if on_step:
            on_step(f"blind best response to {spec}")
        columns.append(sighted_row(spec, game))
    low = max(rows, key=lambda r: r.best_response)
    high = min(columns, key=lambda c: c.blind_best_response)
    found = Bracket(f"{game.window[0]}x{game.window[1]}", low.best_response, high.blind_best_response,
                    f"best response to {low.bot}", f"optimal against {high.bot}", rows, columns)
    return tightened(found, game, on_step, cfr_seconds, solve) if equilibrium else found


@dataclass(frozen=True)
class Solve:
    """How ``rbt value --solve`` solves the game again: the solver's method, the certified gap
    it stops at, its checkpoint (and whether to continue it) and where to write the strategies."""

    method: str = "pcfr+"
    target: float = 1e-3
    checkpoint: str | None = None
    resume: bool = False
    save: str | None = None


def _equilibrium(game: Game, on_step: Callable[[str], None] | None, cfr_seconds: float | None,
                 solve: Solve | None = None) -> Equilibrium | str:
    """The game's equilibrium, or why there is none: the shipped strategies where there are some
    (certified again now), else the LP's where the tree fits it, else PCFR+'s on the folded tree
    for ``cfr_seconds``; with ``solve``, the solver's from scratch (or from its checkpoint)."""
    n = leaves(game)
    try:
        if solve is not None:
            why = unfit(game, cfr=True)
            if why is not None:
                return why
            if on_step:
                on_step(f"the equilibrium: {solve.method} on the folded tree of {n:,} terminal histories")
            eq = solve_cfr(game, target=solve.target, method=solve.method, checkpoint=solve.checkpoint,
                           resume=solve.resume,
                           on_check=None if on_step is None else
                           lambda it, lo, hi: on_step(f"{solve.method}: {it:,} iterations, gap {hi - lo:.2e}"))
            if solve.save is not None:
                from rbt_arena.equilibrium import strategies

                strategies.save(solve.save, eq.tree, eq.blind, eq.sighted, note=eq.method)
            return eq
        if shipped_path(game) is not None:
            if on_step:
                on_step("the equilibrium: the shipped strategies, certified by exact best responses")
            return equilibrium_for(game)
        if unfit(game) is None:
            if on_step:
                on_step(f"the equilibrium: the LP on {n:,} terminal histories")
            return equilibrium_for(game)
        why = unfit(game, cfr=True)
        if why is not None:
            return why
        if cfr_seconds is None:
            return f"{unfit(game)}; --cfr SECONDS runs PCFR+ on its folded tree for that long, --solve to a gap"
        if on_step:
            on_step(f"the equilibrium: PCFR+ on the folded tree of {n:,} terminal histories for {cfr_seconds:g} s")
        return solve_cfr(game, cfr_seconds)
    except NotEvaluable as exc:  # scipy is missing
        return str(exc)


def tightened(found: Bracket, game: Game, on_step: Callable[[str], None] | None = None,
              cfr_seconds: float | None = None, solve: Solve | None = None) -> Bracket:
    """``found`` tightened by the game's equilibrium (see :func:`_equilibrium`)."""
    eq = _equilibrium(game, on_step, cfr_seconds, solve)
    if isinstance(eq, str):
        return replace(found, equilibrium_note=f"no equilibrium: {eq}")
    row = EquilibriumRow(eq.lower, eq.upper, eq.exploitability, round(eq.seconds, 3), eq.method)
    # a bound the bots already reached keeps their name
    first, second = ("blind_0", "blind_1") if game.both_blind else ("blind", "sighted")
    lower, lower_by = (eq.lower, f"equilibrium ({first})") if eq.lower > found.lower + 1e-12 else \
        (found.lower, found.lower_by)
    upper, upper_by = (eq.upper, f"equilibrium ({second})") if eq.upper < found.upper - 1e-12 else \
        (found.upper, found.upper_by)
    rows = [replace(r, exploitability=(max(0.0, lower - r.best_response), max(0.0, upper - r.best_response)))
            for r in found.blind]
    return replace(found, lower=lower, upper=upper, lower_by=lower_by, upper_by=upper_by, equilibrium=row,
                   blind=rows, method=found.method + ", then the sequence-form equilibrium")


__all__ = ["BLIND", "SIGHTED", "BlindRow", "Bracket", "EquilibriumRow", "SightedRow", "Solve", "bracket", "tightened"]
