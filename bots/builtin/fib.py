"""``fib``: the fast informed bound's policy (Hauskrecht, 2000), the classical successor of QMDP.

The paper's Q-mixture (``qmix``) mixes fully observable Q-values, as if the board were seen after
the move. ``fib`` mixes the fast informed bound of :mod:`rbt_arena.exact.fib` instead, in which
the next move must serve every board the next window cannot tell apart: argmax_a Σ_s β(s) α_a(s)
over the exact belief, ties uniform, cells known to be occupied never chosen.

    >>> import bots
    >>> from rbt_arena.exact.evaluation import evaluate
    >>> from rbt_arena.policies import as_blind_policy
    >>> from rbt_arena.rules.game import Game
    >>> fib = as_blind_policy(bots.load("fib"))
    >>> round(evaluate(fib, bots.load("random"), Game(window=(1, 1))).expected_return, 4)   # qmix: 0.2242
    0.3636

It is a :class:`bots.PolicyBot` on the 3x3 board, so ``rbt evaluate`` and the exact best responses
evaluate it exactly; its bound depends on the window, and is made once per process for each. Under
chosen sensing ``sense=voi`` or ``sense=entropy`` choose the window as for ``qmix`` (the value of a
sub-belief is its bound's mixture), on the bound of a window placed at random (the bound of a
chosen window is not built: :func:`rbt_arena.exact.fib.fib_table`). Beyond 3x3 the bound would need
a table of every position and move (3^16 codes on 4x4): ``fib`` plays the 3x3 board only and says
so. Parameters: ``opponent_model`` (any 3x3 model, ``bot:<spec>`` too), ``q``, ``belief``
(``auto``, ``exact`` or ``particles:n=N``), ``sense``.

``q=expectimax`` (the default) is the bound itself, computed to the end of the game. With a
learned Q, ``q=net:model=PATH``, the bound's rule is applied once over it
(:func:`rbt_arena.exact.fib.informed_backup`): the next move must serve every board the next
window cannot tell apart, and the learned Q values what follows.
"""

from __future__ import annotations

import numpy as np

from bots.builtin.belief_bots import QMixBot
from rbt_arena.errors import UnsupportedGame
from rbt_arena.exact.fib import fib_table, informed_backup
from rbt_arena.fully_observable import network
from rbt_arena.rules.game import Game, Seat


class FIBBot(QMixBot):
    """The Q-mixture's rule on the fast informed bound (see the module docstring)."""

    def __init__(self, opponent_model: str = "uniform", q: str = "expectimax", belief: str = "auto",
                 sense: str = "random") -> None:
        self._learned = network.parse_q(q) is not None  # once: the bound's table is asked for at every move
        if not self._learned and q != "expectimax":
            raise ValueError(f"fib takes q=expectimax (the bound) or q=net:model=PATH (a learned Q), got q={q!r}")
        super().__init__(opponent_model=opponent_model, q=q, belief=belief, sense=sense)
        self._windows: tuple | None = None

    def check(self, game: Game) -> None:
        if not game.is_classic or game.both_blind:
            raise UnsupportedGame(f"the {self.spec or 'fib'} bot plays the 3x3 board with one blind seat only: its "
                                  f"bound is a table of every 3x3 position and move, got {game.describe()}")
        super().check(game)

    def _settle(self, game: Game) -> None:
        self._windows = (game.window, game.rotate)

    def prepare(self, game: Game) -> None:
        self.check(game)
        self._settle(game)
        super().prepare(game)

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        self.check(game)
        self._settle(game)
        super().reset(seat, rng, game)

    @property
    def Q(self) -> np.ndarray:
        """The bound ``α[position, move]`` of the bot's game (its window and sensing)."""
        if self._windows is None:
            raise RuntimeError("the fib bot's bound depends on the game: reset or prepare it first")
        window, rotate = self._windows
        if self._learned:
            return informed_backup(self.q, self.q_model, window, rotate)
        return fib_table(self.q_model, window, rotate)

    def extra_key(self) -> tuple:
        return ("fib", self._windows)


__all__ = ["FIBBot"]
