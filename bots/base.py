"""The bot interface: everything that sits at an RBT table implements :class:`Bot`.

    >>> import bots
    >>> bot = bots.load("qmix")

Life cycle, once per game (the runner calls these; a bot never calls the env):

1. ``reset(seat, rng, game)`` — before the game. ``seat`` is ``"blind"`` or ``"sighted"``, ``rng``
   a seeded ``numpy.random.Generator`` that is the bot's only source of randomness, ``game`` the
   public :class:`GameInfo` (window, rotate, who moves first).
2. ``act(observation, info)`` — each time the bot is to move, with exactly what its PettingZoo agent
   sees then: the observation dict (``"observation"`` planes and ``"action_mask"``) and its infos
   (for the blind seat, ``info["window"]`` lists the cells sensed this turn). Return a cell 0–8.

A sighted bot may also implement ``policy(board)`` (a probability vector over the 9 cells for a
full text board) so that it can be an opponent model and be evaluated exactly.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from itertools import accumulate
from typing import ClassVar, Hashable

import numpy as np

from rbt_arena.belief import History, Observation
from rbt_arena.rules import INDEX, board_from_text, mask_permutation

SEATS = ("blind", "sighted")


@dataclass(frozen=True)
class GameInfo:
    """What every bot may know before a game starts."""

    window: tuple[int, int] = (2, 2)
    rotate: bool = False
    blind_first: bool = True

    def mark(self, seat: str) -> str:
        """``"X"`` or ``"O"``: the first mover plays X."""
        return "X" if (seat == "blind") == self.blind_first else "O"


class Bot:
    """Base class of all bots. Subclasses set ``seats`` and implement :meth:`act`.

    ``spec`` is the spec string the bot was loaded from (set by :func:`bots.load`).
    """

    seats: ClassVar[tuple[str, ...]] = SEATS
    spec: str = ""

    def prepare(self, game: GameInfo) -> None:
        """Called once per process before games of ``game`` (optional): precompute what games
        reuse.

        Tournaments call it in the parent process before starting workers, so forked workers
        share the result."""

    def cache_group(self) -> Hashable:
        """Called once per tournament, in the parent process, before the workers start. Bots
        that return the same value share what they compute in a process (a belief tracker, say),
        so tournament workers keep their games together and compute it once. By default the
        bot's spec: a bot shares with no other.

            >>> import bots
            >>> bots.load("qmix").cache_group() == bots.load("maxbelief").cache_group()
            True
        """
        return self.spec

    def reset(self, seat: str, rng: np.random.Generator, game: GameInfo) -> None:
        """Called before each game; keep the arguments (subclasses call ``super().reset``)."""
        if seat not in self.seats:
            raise ValueError(f"{type(self).__name__} cannot sit {seat!r}; it plays {self.seats}")
        self.seat, self.rng, self.game = seat, rng, game

    def act(self, observation: dict, info: dict) -> int:
        """Called when it is this bot's turn: return a cell 0–8."""
        raise NotImplementedError

    def policy(self, board: str) -> np.ndarray | None:
        """Sighted bots: probabilities over the 9 cells on the full ``board``, or None."""
        return None


def sample(probs: np.ndarray, rng: np.random.Generator) -> int:
    """Draw a cell from ``probs`` with one uniform number from ``rng``: the first cell whose
    cumulative probability exceeds it."""
    return draw(cdf_of(probs), rng.random())


def cdf_of(probs: np.ndarray) -> list[float]:
    """Cumulative sums of a move distribution (plain floats: the same sums as ``np.cumsum``,
    faster for 9)."""
    return list(accumulate(probs.tolist() if isinstance(probs, np.ndarray) else probs))


def draw(cdf: list[float], u: float) -> int:
    """The cell that the uniform number ``u`` in [0, 1) picks from ``cdf`` (see :func:`sample`)."""
    cell = bisect_right(cdf, u * cdf[-1])
    return cell if cell < 9 else 8  # u * total can round up to the total


def uniform_over(cells) -> np.ndarray:
    """The uniform distribution over ``cells`` as a 9-vector."""
    cells = list(cells)
    probs, share = [0.0] * 9, 1.0 / len(cells)
    for c in cells:  # a list, then one array: several times quicker than numpy on 9 cells
        probs[c] = share
    return np.array(probs)


def board_of(observation: dict, game: GameInfo) -> str:
    """The sighted seat's full board, in text form, from its observation planes."""
    planes = observation["observation"].reshape(9, 2)
    own, opp = game.mark("sighted"), game.mark("blind")
    return "".join(own if p[0] else opp if p[1] else "." for p in planes)


def window_of(observation: dict, info: dict, game: GameInfo) -> Observation:
    """The blind seat's window this turn as ``(cells, contents over .XO)``."""
    planes = observation["observation"].reshape(9, 4)
    cells = tuple(int(c) for c in info.get("window", ()))
    own, opp = game.mark("blind"), game.mark("sighted")
    return cells, "".join(own if planes[c, 0] else opp if planes[c, 1] else "." for c in cells)


class PolicyBot(Bot):
    """A bot whose move is drawn from an explicit distribution, so it can be evaluated exactly.

    Blind subclasses implement ``blind_policy(history)``: probabilities over the cells given the
    blind history ``(obs_0, a_0, ..., obs_k)`` (see :mod:`rbt_arena.belief`). Sighted subclasses
    implement ``policy(board)``. ``act`` samples from them with the bot's generator.

    Exact evaluation and the optimal solver walk the bot's *information states*: by default the
    history itself. A bot whose play depends on less (a belief, the board it knows) can override
    ``info_start``/``info_next``/``info_policy`` with a compact state, so that histories that
    lead to the same state are evaluated once.
    """

    def reset(self, seat: str, rng: np.random.Generator, game: GameInfo) -> None:
        super().reset(seat, rng, game)
        self.history: History = ()
        self.info = self.info_start()

    def blind_policy(self, history: History) -> np.ndarray:
        raise NotImplementedError

    def info_start(self) -> Hashable:
        """The information state before the first window."""
        return ()

    def info_next(self, state: Hashable, action: int | None, obs: Observation) -> Hashable:
        """The state after the bot's ``action`` (None before its first turn) and the next window."""
        return state + ((obs,) if action is None else (action, obs))

    def info_policy(self, state: Hashable) -> np.ndarray:
        """The move distribution in an information state."""
        return self.blind_policy(state)

    symmetric = False
    """Set to True in a class (subclasses must set it again: overriding a method can break it)
    whose play is unchanged by the board's symmetries: in the information state moved by a
    symmetry it plays the moved distribution. :meth:`info_image` must then map states."""

    def info_image(self, state: Hashable, g: tuple[int, ...]) -> Hashable:
        """The information state with every cell moved by the board symmetry ``g`` (cell c to
        g[c]); used by exact evaluation to evaluate symmetric states once (see ``symmetric``)."""
        raise NotImplementedError

    def info_of(self, history: History) -> Hashable:
        """Fold a history into its information state."""
        state, last = self.info_start(), None
        for item in history:
            if isinstance(item, tuple):
                state = self.info_next(state, last, item)
            else:
                last = item
        return state

    def act(self, observation: dict, info: dict) -> int:
        if self.seat == "sighted":
            return sample(self.policy(board_of(observation, self.game)), self.rng)
        obs = window_of(observation, info, self.game)
        self.info = self.info_next(self.info, self.history[-1] if self.history else None, obs)
        self.history += (obs,)
        cell = sample(self.info_policy(self.info), self.rng)
        self.history += (cell,)
        return cell


def marks_in(obs: Observation, mark: str) -> int:
    """The cells of a window observation that show ``mark``, as a bit mask."""
    cells, contents = obs
    return sum(1 << c for c, ch in zip(cells, contents) if ch == mark)


def next_known(own: int, seen: int, action: int | None, obs: Observation, game: GameInfo) -> tuple[int, int]:
    """``(own, seen)`` after the blind seat's ``action`` (None before its first) and a window."""
    if action is not None:
        own |= 1 << action
    return own, seen | marks_in(obs, game.mark("sighted"))


def allowed_cells(own: int, seen: int) -> np.ndarray:
    """The cells not known to be occupied, as a boolean 9-vector (read-only)."""
    return _ALLOWED[own | seen]


_ALLOWED = (np.arange(512)[:, None] >> np.arange(9) & 1) == 0  # per mask of known-occupied cells
_ALLOWED.flags.writeable = False


def known_image(own: int, seen: int, g: tuple[int, ...]) -> tuple[int, int]:
    """``(own, seen)`` with every cell moved by the board symmetry ``g``."""
    perm = mask_permutation(g)
    return perm[own], perm[seen]


def known_board(history: History, game: GameInfo) -> tuple[int, int]:
    """``(own, seen)`` masks of the blind seat: its marks and the opponent marks it has seen."""
    own = sum(1 << a for a in history[1::2])
    opp = game.mark("sighted")
    seen = 0
    for obs in history[0::2]:
        seen |= marks_in(obs, opp)
    return own, seen


def position(board: str) -> int:
    """The position number of a legal text board (raises ValueError for an illegal one)."""
    try:
        return INDEX[board_from_text(board)]
    except KeyError:
        raise ValueError(f"{board!r} is not a reachable tic-tac-toe position") from None
