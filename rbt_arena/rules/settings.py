"""A game's settings: window, rotation, move order, board and sensing, as one validated value.

:class:`Settings` is everything :class:`~rbt_arena.rules.game.Game` is but the start of a game's
states (``Game.new_state``), so that a state and a history can name the settings they are of.

    >>> Settings.from_text("window=3x2 rotate=true") == Settings(window=(3, 2), rotate=True)
    True
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

from rbt_arena.errors import InvalidGame
from rbt_arena.rules.board import Geometry, geometry, mask_of, placements
from rbt_arena.rules.enums import AGENTS, BOTH_BLIND_AGENTS, Reason, Seat, Sensing

SETTINGS = ("window", "rotate", "blind_first", "board", "k", "sensing", "both_blind")
"""The keys of a game's settings (:meth:`Settings.to_dict`)."""

_SIZE_RE = re.compile(r"^\s*(\d+)\s*[xX×]\s*(\d+)\s*$")
BOARD_SIZES = range(3, 9)
"""Rows and columns a board may have."""


def parse_size(value: Any, what: str = "window") -> tuple[int, int]:
    """``"RxC"`` or a ``(rows, cols)`` pair of non-negative integers as ``(rows, cols)``.

        >>> parse_size("3x2")
        (3, 2)
    """
    if isinstance(value, str):
        m = _SIZE_RE.match(value)
        if not m:
            raise InvalidGame(f"{what} must look like 'RxC' (for example '2x2'), got {value!r}")
        return int(m.group(1)), int(m.group(2))
    if isinstance(value, (tuple, list)) and len(value) == 2 and all(_is_int(v) for v in value):
        rows, cols = int(value[0]), int(value[1])
        if rows >= 0 and cols >= 0:
            return rows, cols
    raise InvalidGame(f"{what} must be 'RxC' or a (rows, cols) pair of whole numbers >= 0, got {value!r}")


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) or type(value).__module__ == "numpy" and (
        hasattr(value, "dtype") and value.dtype.kind in "iu" and getattr(value, "shape", None) == ())


def size_text(size: tuple[int, int]) -> str:
    """``(2, 1)`` → ``"2x1"``."""
    return f"{size[0]}x{size[1]}"


def _flag(value: Any, name: str) -> bool:
    if isinstance(value, bool):
        return value
    if type(value).__name__ == "bool_":  # numpy's
        return bool(value)
    raise InvalidGame(f"{name} must be True or False, got {value!r}")


_S = TypeVar("_S", bound="Settings")


@dataclass(frozen=True)
class Settings:
    """The settings of a game: window, rotation, move order, board geometry.

    ``window`` is ``(rows, cols)`` (or ``"RxC"``): every placement of that rectangle fully inside
    the board is equally likely; ``rotate`` adds the ``(cols, rows)`` placements. The first mover
    plays X. The board is ``rows`` x ``cols`` (3 to 8 each), won by ``k`` marks in a row,
    column or diagonal (3 <= k <= max(rows, cols)). ``sensing`` says who places a blind seat's
    window: ``"random"`` (drawn uniformly: the paper's game) or ``"chosen"`` (the seat chooses one
    placement before each of its moves). With ``both_blind`` the second seat is blind too, with a
    window of the same shape (its agent is ``blind_1``). Invalid settings raise
    :class:`~rbt_arena.errors.InvalidGame`.

        >>> from rbt_arena.rules.game import Game
        >>> game = Game(window="3x2", rotate=True, sensing="chosen")
        >>> Game.from_text(game.to_text()) == game, game.describe()
        (True, 'window 3x2 rotate, chosen sensing')
    """

    window: tuple[int, int] = (2, 2)
    rotate: bool = False
    blind_first: bool = True
    rows: int = 3
    cols: int = 3
    k: int = 3
    sensing: Sensing = Sensing.RANDOM
    both_blind: bool = False
    geometry: Geometry = field(init=False, repr=False, compare=False)
    placements: tuple[tuple[int, ...], ...] = field(init=False, repr=False, compare=False)
    """Every placement of the window, each as a sorted tuple of cells, in drawing order."""
    placement_masks: tuple[int, ...] = field(init=False, repr=False, compare=False)
    """The mask of each placement."""
    placement_numbers: dict[tuple[int, ...], int] = field(init=False, repr=False, compare=False)
    """The number of each placement's cells (the first, where rotation repeats one)."""
    seat_marks: tuple[str, str] = field(init=False, repr=False, compare=False)
    """The blind seat's mark and the sighted seat's: ``("X", "O")`` when the blind seat moves first."""

    def __post_init__(self) -> None:
        for name in ("rows", "cols", "k"):
            value = getattr(self, name)
            if not _is_int(value):
                raise InvalidGame(f"{name} must be a whole number, got {value!r}")
            object.__setattr__(self, name, int(value))
        if self.rows not in BOARD_SIZES or self.cols not in BOARD_SIZES:
            raise InvalidGame(f"the board must have 3 to 8 rows and columns, got {self.rows}x{self.cols}")
        if not 3 <= self.k <= max(self.rows, self.cols):
            most = max(self.rows, self.cols)
            allowed = "3" if most == 3 else f"3 to {most}"
            raise InvalidGame(f"k must be {allowed} on a {self.rows}x{self.cols} board, got {self.k}")
        window = parse_size(self.window)
        object.__setattr__(self, "window", window)
        object.__setattr__(self, "rotate", _flag(self.rotate, "rotate"))
        object.__setattr__(self, "blind_first", _flag(self.blind_first, "blind_first"))
        object.__setattr__(self, "sensing", Sensing.parse(self.sensing))
        object.__setattr__(self, "both_blind", _flag(self.both_blind, "both_blind"))
        for r, c in (window, window[::-1]) if self.rotate else (window,):
            if r > self.rows or c > self.cols:
                turned = " (rotated)" if (r, c) != window else ""
                raise InvalidGame(f"window {r}x{c}{turned} does not fit the {self.rows}x{self.cols} board "
                                  f"(at most {self.rows}x{self.cols})")
        object.__setattr__(self, "geometry", geometry(self.rows, self.cols, self.k))
        places = placements(self.rows, self.cols, window, self.rotate)
        object.__setattr__(self, "placements", places)
        object.__setattr__(self, "placement_masks", tuple(mask_of(p) for p in places))
        object.__setattr__(self, "placement_numbers", {cells: i for i, cells in reversed(list(enumerate(places)))})
        object.__setattr__(self, "seat_marks", ("X", "O") if self.blind_first else ("O", "X"))

    # --- text forms ----------------------------------------------------------------------

    @classmethod
    def make(cls: type[_S], window: Any = (2, 2), rotate: Any = False, blind_first: Any = True, board: Any = (3, 3),
             k: Any = 3, sensing: Any = Sensing.RANDOM, both_blind: Any = False) -> _S:
        """A game from user-facing options: ``board`` as ``"RxC"``, as the env takes them.

            >>> from rbt_arena.rules.game import Game
            >>> Game.make(window="2x2", board="4x4").geometry.cells
            16
        """
        rows, cols = parse_size(board, "board")
        return cls(window, rotate, blind_first, rows, cols, k, sensing, both_blind)

    def to_dict(self, full: bool = False) -> dict[str, Any]:
        """The settings as JSON-ready values (``Game(**...)`` is not the inverse: use
        :meth:`from_dict`). ``sensing`` and ``both_blind`` appear only when they are not the
        paper's (so the settings of a paper game read as they always have), or with ``full``."""
        out: dict[str, Any] = {"window": size_text(self.window), "rotate": self.rotate,
                               "blind_first": self.blind_first, "board": size_text((self.rows, self.cols)),
                               "k": self.k}
        if full or self.sensing is not Sensing.RANDOM:
            out["sensing"] = self.sensing.value
        if full or self.both_blind:
            out["both_blind"] = self.both_blind
        return out

    @classmethod
    def from_dict(cls: type[_S], data: dict[str, Any]) -> _S:
        unknown = sorted(set(data) - set(SETTINGS))
        if unknown:
            raise InvalidGame(f"unknown game setting(s): {', '.join(unknown)}")
        return cls.make(**data)

    def to_text(self) -> str:
        """``"window=2x2 rotate=false blind_first=true board=3x3 k=3"`` (see :meth:`from_text`)."""
        return " ".join(f"{key}={str(value).lower()}" for key, value in self.to_dict().items())

    @classmethod
    def from_text(cls: type[_S], text: str) -> _S:
        """The game of a :meth:`to_text` string (any subset of its keys, in any order)."""
        data: dict[str, Any] = {}
        for item in text.split():
            key, eq, value = item.partition("=")
            if not eq:
                raise InvalidGame(f"expected key=value in game text, got {item!r}")
            if key in ("rotate", "blind_first", "both_blind"):
                if value not in ("true", "false"):
                    raise InvalidGame(f"{key} must be true or false, got {value!r}")
                data[key] = value == "true"
            elif key == "k":
                if not value.isdigit():
                    raise InvalidGame(f"k must be a whole number, got {value!r}")
                data[key] = int(value)
            else:
                data[key] = value
        return cls.from_dict(data)

    def describe(self) -> str:
        """A short human form: ``"window 2x2"``, ``"window 2x1 rotate, sighted first, board 4x4 k=3"``."""
        parts = [f"window {size_text(self.window)}{' rotate' if self.rotate else ''}"]
        if not self.blind_first:
            parts.append("sighted first")
        if not self.is_classic:
            parts.append(f"board {self.rows}x{self.cols} k={self.k}")
        if self.sensing is Sensing.CHOSEN:
            parts.append("chosen sensing")
        if self.both_blind:
            parts.append("both blind")
        return ", ".join(parts)

    # --- the rules -----------------------------------------------------------------------

    @property
    def is_classic(self) -> bool:
        """The 3x3 board with three in a row, which the exact engines are written for."""
        return (self.rows, self.cols, self.k) == (3, 3, 3)

    def require_classic(self, what: str, chosen: bool = False, both_blind: bool = False) -> None:
        """Raise :class:`~rbt_arena.errors.UnsupportedGame` unless the board is 3x3 with k=3, and
        unless the game's sensing and seats are ones ``what`` supports (``chosen``: chosen
        sensing too; ``both_blind``: two blind seats too; see :meth:`require_observation`)."""
        if not self.is_classic:
            from rbt_arena.errors import UnsupportedGame

            raise UnsupportedGame(f"{what} supports only the 3x3 board with k=3, "
                                  f"got board {self.rows}x{self.cols} k={self.k}")
        self.require_observation(what, chosen, both_blind)

    def require_observation(self, what: str, chosen: bool = False, both_blind: bool = False) -> None:
        """Raise :class:`~rbt_arena.errors.UnsupportedGame` if the game has chosen sensing (unless
        ``chosen``) or two blind seats (unless ``both_blind``), naming what ``what`` supports."""
        from rbt_arena.errors import UnsupportedGame

        if self.sensing is Sensing.CHOSEN and not chosen:
            raise UnsupportedGame(f"{what} supports only random sensing (the window drawn), got chosen sensing")
        if self.both_blind and not both_blind:
            raise UnsupportedGame(f"{what} supports only a sighted second seat, got both seats blind")

    @property
    def chosen(self) -> bool:
        """Whether blind seats choose their windows (``sensing="chosen"``)."""
        return self.sensing is Sensing.CHOSEN

    @property
    def paper_model(self) -> bool:
        """Random sensing and one blind seat: the paper's observation function (any board)."""
        return self.sensing is Sensing.RANDOM and not self.both_blind

    def is_blind(self, seat: Seat | str) -> bool:
        """Whether ``seat`` sees only its windows: the blind seat, and the other one too in a
        both-blind game."""
        return self.both_blind or Seat.parse(seat) is Seat.BLIND

    @property
    def agents(self) -> tuple[str, str]:
        """The PettingZoo agent names of the blind and the sighted seat: ``("blind_0",
        "sighted_0")``, or ``("blind_0", "blind_1")`` when both are blind."""
        return BOTH_BLIND_AGENTS if self.both_blind else AGENTS

    def agent(self, seat: Seat | str) -> str:
        """The agent name of ``seat`` in this game."""
        return self.agents[0 if Seat.parse(seat) is Seat.BLIND else 1]

    def seat_of(self, agent: str) -> Seat:
        """The seat of an agent name of this game."""
        if agent not in self.agents:
            raise ValueError(f"no agent {agent!r} in this game; its agents are {', '.join(self.agents)}")
        return Seat.BLIND if agent == self.agents[0] else Seat.SIGHTED

    @property
    def first(self) -> Seat:
        """The seat that moves first (and plays X)."""
        return Seat.BLIND if self.blind_first else Seat.SIGHTED

    def mark(self, seat: Seat | str) -> str:
        """``"X"`` for the first mover, ``"O"`` for the other."""
        return self.seat_marks[0] if Seat.parse(seat) is Seat.BLIND else self.seat_marks[1]

    def shown(self, blind: int, sighted: int, cells: Sequence[int]) -> str:
        """What a window on ``cells`` shows of the board with the seats' marks ``blind`` and
        ``sighted`` (bit masks): the marks over ``.XO``, in the order of the cells.

            >>> Settings().shown(0b10000, 0b1, (0, 1, 3, 4))
            'O..X'
        """
        first, second = self.seat_marks
        return "".join(first if blind >> c & 1 else second if sighted >> c & 1 else "." for c in cells)

    def place(self, own: int, other: int, cell: int) -> tuple[int, Reason | None]:
        """The rule of one move: the mover's marks after it plays ``cell`` against ``other``'s,
        and how that ends the game (an occupied cell is ``ILLEGAL``: the mover loses; k in a row
        is ``WIN``; a full board ``DRAW``), or None. (On boards of play, where neither side
        already holds a line.)

            >>> Settings().place(0b011, 0b11000, 2)
            (7, <Reason.WIN: 'win'>)
        """
        return self.geometry.place(own, other, cell)

    def __deepcopy__(self: _S, memo: dict) -> _S:
        return self  # immutable (and its tables are shared): a copied state keeps its game

