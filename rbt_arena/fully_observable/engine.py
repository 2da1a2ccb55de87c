"""The fully observable game of any board, as the bots ask for it: Q rows, the opponent model's
moves, and perfect play, exact where the board can be solved and searched beyond.

An :class:`Engine` is one board, one opponent model, one kind of Q and a search depth. On boards
of up to 16 cells (3x3 to 4x4) it reads the exact tables of
:mod:`rbt_arena.fully_observable.retrograde` (solved once per process, in seconds); beyond, it
searches ``depth`` plies (:mod:`rbt_arena.fully_observable.search`) and keeps the rows it has
searched. Boards are bit masks (cell ``r * cols + c``); the blind seat is the one to move in
:meth:`Engine.q_rows`, the opponent model's seat in :meth:`Engine.model_rows`.

    >>> from rbt_arena.rules.game import Game
    >>> engine = engine_for(Game.make(board="3x4").geometry)
    >>> engine.exact, engine.q_rows([0], [0]).shape
    (True, (1, 12))

On the 3x3 board the values are today's tables to the last bit; the 3x3 bots read the tables of
:mod:`rbt_arena.fully_observable.qvalues` directly, by position number. Every engine beyond the
3x3 board needs compiled kernels (:mod:`rbt_arena.jit`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from rbt_arena import jit, memo
from rbt_arena.errors import InvalidValue, UnsupportedGame
from rbt_arena.fully_observable import network, retrograde, search
from rbt_arena.fully_observable.models import OpponentModel
from rbt_arena.fully_observable.opponents import canonical
from rbt_arena.fully_observable.qvalues import check_q
from rbt_arena.rules.game import MASK, Geometry
from rbt_arena.rules.settings import Settings

TABLE_MODELS = ("a sighted bot as the opponent model (bot:<spec>) needs the 3x3 board; beyond it the models are "
                "uniform, minimax and epsilon:<e>")
MAX_KEPT = 1_000_000
"""Searched rows an engine keeps (then it starts afresh: a long tournament must not grow without end)."""


def scale_model(name: str) -> str:
    """An opponent model's canonical name, if the engines beyond the 3x3 board take it: ``uniform``,
    ``minimax`` or ``epsilon:<e>`` (a table model, ``bot:<spec>``, is defined on 3x3 positions)."""
    if isinstance(name, str) and name.startswith(("table:", "bot:")):
        raise UnsupportedGame(TABLE_MODELS)
    return canonical(name)


@dataclass(eq=False)
class Engine:
    """The fully observable game of one board, for one opponent model and Q kind (see the module)."""

    geometry: Geometry
    opponent_model: str = "uniform"
    q: str = "expectimax"
    depth: int = search.DEPTH
    _rows: dict[tuple[int, int], np.ndarray] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.opponent_model = scale_model(self.opponent_model)
        self.model = OpponentModel.parse(self.opponent_model)  # once: every call below takes it parsed
        self.q = check_q(self.q)
        if network.parse_q(self.q) is not None:
            raise InvalidValue(f"q={self.q} is a learned Q, not an engine's: ask q_source for it")
        if not isinstance(self.depth, int) or isinstance(self.depth, bool) or self.depth < 1:
            raise InvalidValue(f"depth is a whole number of plies of at least 1, got {self.depth!r}")
        g = self.geometry
        if (g.rows, g.cols, g.k) != (3, 3, 3):
            jit.require(f"the fully observable engine of the {g.rows}x{g.cols} board")

    @property
    def exact(self) -> bool:
        """Whether the board is solved exactly (else searched ``depth`` plies)."""
        return retrograde.fits(self.geometry)

    def q_rows(self, blind: np.ndarray | list[int], sighted: np.ndarray | list[int]) -> np.ndarray:
        """The blind seat's action values at each board, the blind seat to move (−1 on an occupied
        cell); one row per board."""
        blind, sighted = np.asarray(blind, dtype=MASK), np.asarray(sighted, dtype=MASK)
        if self.exact:
            reply = retrograde.reply_values(self.geometry, self.model, self.q)
            return retrograde.exact_q_rows(self.geometry, reply, blind, sighted)
        keys = list(zip(blind.tolist(), sighted.tolist()))
        missing = [i for i, key in enumerate(keys) if key not in self._rows]
        if missing:
            if len(self._rows) + len(missing) > MAX_KEPT:
                self._rows.clear()
                missing = list(range(len(keys)))  # the rows this call found kept are gone too
            found = search.searched_q_rows(self.geometry, self.model, self.q, self.depth, blind[missing],
                                           sighted[missing])
            for i, row in zip(missing, found):
                self._rows[keys[i]] = row
        return np.array([self._rows[key] for key in keys]).reshape(len(keys), self.geometry.cells)

    def model_rows(self, mover: np.ndarray | list[int], other: np.ndarray | list[int]) -> np.ndarray:
        """The opponent model's move distribution at each board, its seat to move holding ``mover``."""
        if self.exact:
            return retrograde.model_rows(self.geometry, self.model, mover, other)
        return search.model_rows(self.geometry, self.model, mover, other)

    def best_moves(self, mover: int, other: int) -> tuple[int, ...]:
        """:func:`best_moves` of the mover, searched at least as deep as this engine's Q."""
        return best_moves(self.geometry, mover, other, max(self.depth, search.MINIMAX_DEPTH))


def best_moves(geometry: Geometry, mover: int, other: int, depth: int = search.MINIMAX_DEPTH) -> tuple[int, ...]:
    """The mover's best cells, in increasing order: perfect play where the board is solved
    (quicker wins, slower losses: the ``minimax`` bot and model), else negamax ``depth`` plies deep."""
    if not retrograde.fits(geometry):
        return search.best_moves(geometry, mover, other, depth)
    row = retrograde.model_rows(geometry, "minimax", [mover], [other])[0]
    return tuple(int(c) for c in np.flatnonzero(row > 0))


@memo.function("fully observable engines")
def engine_for(geometry: Geometry, opponent_model: str = "uniform", q: str = "expectimax",
               depth: int = search.DEPTH) -> Engine:
    """The process's :class:`Engine` of these settings (its tables made on first use)."""
    return Engine(geometry, opponent_model, q, depth)


class QSource(Protocol):
    """What gives a bot its Q rows beyond 3x3: an :class:`Engine` or a learned
    :class:`~rbt_arena.fully_observable.network.QNetwork`."""

    def q_rows(self, blind: np.ndarray | list[int], sighted: np.ndarray | list[int]) -> np.ndarray:
        """The blind seat's Q row at each board (the blind seat to move)."""


def q_source(game: Settings, opponent_model: str = "uniform", q: str = "expectimax",
             depth: int = search.DEPTH) -> QSource:
    """The Q a bot names with ``q``: the engine of ``game``'s board (``expectimax``, ``minimax``) or
    the learned model of ``net:model=PATH``, checked to fit the game."""
    path = network.parse_q(q)
    if path is not None:
        return network.fitted(path, game)
    return engine_for(game.geometry, opponent_model, q, depth)


__all__ = ["MAX_KEPT", "TABLE_MODELS", "Engine", "QSource", "best_moves", "engine_for", "q_source", "scale_model"]
