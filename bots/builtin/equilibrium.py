"""``equilibrium``: both seats' optimal strategies, from the sequence-form solver.

In the blind seat it plays the blind half of the game's equilibrium (:mod:`rbt_arena.equilibrium.solve`)
at its information set: its own moves and every window it saw. In the sighted seat it plays the
sighted half at the sequence of all moves so far (it learns the blind seat's moves from how the
board changed; it never sees a window). Whatever the opponent does, the blind ``equilibrium``
expects at least the game's value V, and the sighted one holds any blind bot to at most V, up to
the solution's certified exploitability (``rbt value`` prints both bounds).

    >>> import bots
    >>> bot = bots.load("equilibrium")

It plays the games whose tree the solvers hold (``rbt value`` says which): the strategies shipped
with RBT Arena at the paper's windows in both orders (certified, and checked again when they
are read; docs/reproduction.md has their gaps), the LP's exact equilibrium up to 5 million
terminal histories (the 3x3 and 0x0 windows, the 3x2 window with the sighted seat first), PCFR+'s
on the tree folded by the board's symmetries up to 250 million folded terminal histories (the
first use of such a game solves it for up to 10 minutes and keeps the strategies in the solver
cache). On a folded tree it finds its information sets through frames
(:mod:`rbt_arena.equilibrium.folded`), and it makes the windows that tell it nothing one, as the
tree does. The blind seat can be evaluated exactly (``rbt evaluate``, ``rbt exploit``); the sighted seat
plays by move sequence, not by board, so it has no board policy for the exact engines.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from bots.base import PolicyBot, board_of, marks_in, position
from rbt_arena.errors import UnsupportedGame
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.positions import CHILD, changed_cell

if TYPE_CHECKING:
    from rbt_arena.equilibrium.solve import Equilibrium


class EquilibriumBot(PolicyBot):
    """The game's equilibrium strategy, in either seat."""

    seats = ("blind", "sighted")

    def check(self, game: Game) -> None:
        from rbt_arena.equilibrium.solve import unfit  # the solvers load with the bot's first game

        game.require_classic("the equilibrium bot (the 3x3 board, where its game tree fits)")
        why = unfit(game, cfr=True)
        if why is not None:
            raise UnsupportedGame(f"the equilibrium bot cannot play {game.describe()}: {why}")

    def prepare(self, game: Game) -> None:
        from rbt_arena.equilibrium.solve import equilibrium_for

        self.check(game)
        equilibrium_for(game)  # solved (or read from the cache) before workers fork

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        from rbt_arena.equilibrium.solve import equilibrium_for

        self.check(game)
        self.eq: Equilibrium = equilibrium_for(game)
        super().reset(seat, rng, game)
        self.sequence, self.frame = 0, 0  # the sighted seat's last sequence (0: the empty one) and its frame
        self.after = 0  # the position after the sighted seat's last move (the empty board first)

    # --- blind: the information state is the tree's information set and its frame --------------

    def info_start(self) -> Any:
        return None  # before the first window: no information set yet

    def info_next(self, state: Any, action: int | None, obs: Any) -> Any:
        tree = self.eq.tree
        if action is None:
            sequence, frame, known = 0, 0, 0
        else:
            sequence, frame = tree.play(Seat.BLIND, state[0], state[1], action)
            known = state[2] | 1 << action
        marks = marks_in(obs, self.game.mark(Seat.SIGHTED))
        found = tree.enter(Seat.BLIND, sequence, frame, (tuple(obs[0]), marks), known)
        if found[0] < 0:
            raise RuntimeError(f"equilibrium: no information set after move {action} and window {obs}")
        return (*found, known | marks)  # and the cells it knows to be occupied, for the next window

    def info_policy(self, state: Any) -> np.ndarray:
        infoset, frame, _ = state
        return self._spread(self.eq.tree.distribution(Seat.BLIND, infoset, frame, self.eq.blind))

    def blind_policy(self, history: Any) -> np.ndarray:
        return self.info_policy(self.info_of(history))

    # --- sighted: the information set is the sequence of moves ---------------------------------

    def act(self, observation: dict, info: dict) -> int:
        if self.seat is Seat.BLIND:
            return super().act(observation, info)
        board = position(board_of(observation, self.game))
        moved = None if board == self.after else changed_cell(self.after, board)  # the blind seat's move since
        tree = self.eq.tree
        infoset, frame = tree.enter(Seat.SIGHTED, self.sequence, self.frame, moved)
        cell = self._draw(self._spread(tree.distribution(Seat.SIGHTED, infoset, frame, self.eq.sighted)), board)
        self.sequence, self.frame = tree.play(Seat.SIGHTED, infoset, frame, cell)
        self.after = int(CHILD[board, cell])
        return cell

    @staticmethod
    def _spread(cells: np.ndarray) -> np.ndarray:
        """A set's behaviour over the cells, normalised (its probabilities are rounded or averaged)."""
        return cells / cells.sum()
