"""The game model of Reconnaissance Blind TicTacToe: the one place where the rules live.

A :class:`Game` is the settings of a game (board, k in a row, window, rotation, move order) as
one validated, hashable value; a :class:`State` is a game in progress, driven by two calls:
:meth:`State.sense` (the chance event that shows the blind seat a window) and
:meth:`State.move`. :meth:`Game.place` is the rule of a single move as a pure function on bit
masks, which the state, the fast runner and the position tables of the exact engines all use.

    >>> state = Game(window=(2, 2)).new_state()
    >>> state.sense(0); state.move(4); state.move(0)
    >>> state.board_text()
    'O...X....'

Cells are numbered row-major from the top left, ``r * cols + c``. A mask holds one bit per
cell. The first mover plays X. The rules, with examples, are in ``docs/rules.md``.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from enum import Enum
from functools import cache
from typing import Any, NoReturn

from rbt_arena.errors import IllegalAction, InvalidGame

MARKS = ".XO"


class Seat(str, Enum):
    """The two seats. A seat compares equal to its name (``Seat.BLIND == "blind"``).

        >>> Seat.BLIND.other, Seat.BLIND.agent
        (<Seat.SIGHTED: 'sighted'>, 'blind_0')
    """

    BLIND = "blind"
    SIGHTED = "sighted"

    @property
    def other(self) -> Seat:
        return _OTHER[self]

    @property
    def agent(self) -> str:
        """The seat's PettingZoo agent name."""
        return f"{self.value}_0"

    @classmethod
    def parse(cls, value: Any) -> Seat:
        """A seat from ``"blind"``, ``"sighted"``, an agent name or a seat."""
        if isinstance(value, Seat):
            return value
        if isinstance(value, str):
            name = value.removesuffix("_0")
            if name in ("blind", "sighted"):
                return cls(name)
        raise ValueError(f"a seat is 'blind' or 'sighted', got {value!r}")

    def __str__(self) -> str:
        return self.value


_OTHER = {Seat.BLIND: Seat.SIGHTED, Seat.SIGHTED: Seat.BLIND}
BLIND, SIGHTED = Seat.BLIND, Seat.SIGHTED  # module names: quicker than the class attributes on hot paths
SEATS = (BLIND, SIGHTED)
AGENTS: tuple[str, str] = (Seat.BLIND.agent, Seat.SIGHTED.agent)
BOTH_BLIND_AGENTS: tuple[str, str] = ("blind_0", "blind_1")
"""The agent names when both seats are blind: the blind seat's, then the second seat's."""


class Reason(str, Enum):
    """How a game ended: three in a row, a full board, a move onto an occupied cell, or a bot
    fault in a tournament (an error, a bad action or the clock)."""

    WIN = "win"
    DRAW = "draw"
    ILLEGAL = "illegal"
    FORFEIT = "forfeit"

    def __str__(self) -> str:
        return self.value


class Sensing(str, Enum):
    """How a blind seat's window is placed before each of its moves: drawn at random (the
    paper's game) or chosen by the seat itself (reconnaissance blind chess's rule). A sensing
    compares equal to its name (``Sensing.CHOSEN == "chosen"``)."""

    RANDOM = "random"
    CHOSEN = "chosen"

    @classmethod
    def parse(cls, value: Any) -> Sensing:
        if isinstance(value, Sensing):
            return value
        if isinstance(value, str) and value in ("random", "chosen"):
            return cls(value)
        raise InvalidGame(f"sensing must be 'random' or 'chosen', got {value!r}")

    def __str__(self) -> str:
        return self.value


class Outcome(Enum):
    """The end of a game: how it ended and who won.

        >>> Outcome.BLIND_ILLEGAL.winner, Outcome.BLIND_ILLEGAL.blind_return
        (<Seat.SIGHTED: 'sighted'>, -1)
    """

    BLIND_WINS = (Reason.WIN, Seat.BLIND)
    SIGHTED_WINS = (Reason.WIN, Seat.SIGHTED)
    DRAW = (Reason.DRAW, None)
    BLIND_ILLEGAL = (Reason.ILLEGAL, Seat.SIGHTED)
    """The blind seat moved onto an occupied cell: the sighted seat wins."""
    SIGHTED_ILLEGAL = (Reason.ILLEGAL, Seat.BLIND)
    BLIND_FORFEITS = (Reason.FORFEIT, Seat.SIGHTED)
    SIGHTED_FORFEITS = (Reason.FORFEIT, Seat.BLIND)

    # Plain attributes, set once per member: outcomes are read per game on the runner's hot path.
    reason: Reason
    winner: Seat | None
    blind_return: int
    """The blind seat's final reward: +1, 0 or −1."""

    def __init__(self, reason: Reason, winner: Seat | None) -> None:
        self.reason, self.winner = reason, winner
        self.blind_return = 0 if winner is None else 1 if winner == "blind" else -1

    @property
    def loser(self) -> Seat | None:
        return None if self.winner is None else self.winner.other

    def returns(self, seat: Seat) -> int:
        """The final reward of ``seat``: +1, 0 or −1."""
        return 0 if self.winner is None else 1 if self.winner == seat else -1

    @classmethod
    def of(cls, reason: Reason | str, winner: Seat | str | None) -> Outcome:
        """The outcome with this reason and winner (as stored: ``"illegal"``, ``"sighted"``)."""
        key = (Reason(reason), None if winner is None else Seat.parse(winner))
        for outcome in cls:
            if outcome.value == key:
                return outcome
        raise ValueError(f"no outcome has reason {reason!r} and winner {winner!r}")

    @classmethod
    def after_move(cls, mover: Seat, reason: Reason) -> Outcome:
        """The outcome when ``mover``'s move ends the game for ``reason`` (win, draw, illegal)."""
        return _AFTER_MOVE[mover, reason]

    @classmethod
    def forfeit(cls, seat: Seat) -> Outcome:
        """``seat`` forfeits: it loses."""
        return cls.BLIND_FORFEITS if seat == Seat.BLIND else cls.SIGHTED_FORFEITS


_AFTER_MOVE = {
    (mover, reason): Outcome.DRAW if reason is Reason.DRAW
    else Outcome.of(reason, mover if reason is Reason.WIN else mover.other)
    for mover in SEATS for reason in (Reason.WIN, Reason.DRAW, Reason.ILLEGAL)
}


# --- settings --------------------------------------------------------------------------------

SETTINGS = ("window", "rotate", "blind_first", "board", "k", "sensing", "both_blind")
"""The keys of a game's settings (:meth:`Game.to_dict`)."""

_SIZE_RE = re.compile(r"^\s*(\d+)\s*[xX×]\s*(\d+)\s*$")
BOARD_SIZES = range(3, 7)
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


@dataclass(frozen=True)
class Game:
    """The settings of a game: window, rotation, move order, board geometry.

    ``window`` is ``(rows, cols)`` (or ``"RxC"``): every placement of that rectangle fully inside
    the board is equally likely; ``rotate`` adds the ``(cols, rows)`` placements. The first mover
    plays X. The board is ``rows`` x ``cols`` (3 to 6 each), won by ``k`` marks in a row,
    column or diagonal (3 <= k <= max(rows, cols)). ``sensing`` says who places a blind seat's
    window: ``"random"`` (drawn uniformly: the paper's game) or ``"chosen"`` (the seat chooses one
    placement before each of its moves). With ``both_blind`` the second seat is blind too, with a
    window of the same shape (its agent is ``blind_1``). Invalid settings raise
    :class:`~rbt_arena.errors.InvalidGame`.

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
    placement_numbers: dict[tuple[int, ...], int] = field(init=False, repr=False, compare=False)
    """The number of each placement's cells (the first, where rotation repeats one)."""
    """The mask of each placement."""
    seat_marks: tuple[str, str] = field(init=False, repr=False, compare=False)
    """The blind seat's mark and the sighted seat's: ``("X", "O")`` when the blind seat moves first."""

    def __post_init__(self) -> None:
        for name in ("rows", "cols", "k"):
            value = getattr(self, name)
            if not _is_int(value):
                raise InvalidGame(f"{name} must be a whole number, got {value!r}")
            object.__setattr__(self, name, int(value))
        if self.rows not in BOARD_SIZES or self.cols not in BOARD_SIZES:
            raise InvalidGame(f"the board must have 3 to 6 rows and columns, got {self.rows}x{self.cols}")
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
        places = _placements(self.rows, self.cols, window, self.rotate)
        object.__setattr__(self, "placements", places)
        object.__setattr__(self, "placement_masks", tuple(mask_of(p) for p in places))
        object.__setattr__(self, "placement_numbers", {cells: i for i, cells in reversed(list(enumerate(places)))})
        object.__setattr__(self, "seat_marks", ("X", "O") if self.blind_first else ("O", "X"))

    # --- text forms ----------------------------------------------------------------------

    @classmethod
    def make(cls, window: Any = (2, 2), rotate: Any = False, blind_first: Any = True, board: Any = (3, 3),
             k: Any = 3, sensing: Any = Sensing.RANDOM, both_blind: Any = False) -> Game:
        """A game from user-facing options: ``board`` as ``"RxC"``, as the env takes them.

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
    def from_dict(cls, data: dict[str, Any]) -> Game:
        unknown = sorted(set(data) - set(SETTINGS))
        if unknown:
            raise InvalidGame(f"unknown game setting(s): {', '.join(unknown)}")
        return cls.make(**data)

    def to_text(self) -> str:
        """``"window=2x2 rotate=false blind_first=true board=3x3 k=3"`` (see :meth:`from_text`)."""
        return " ".join(f"{key}={str(value).lower()}" for key, value in self.to_dict().items())

    @classmethod
    def from_text(cls, text: str) -> Game:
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

            >>> Game().shown(0b10000, 0b1, (0, 1, 3, 4))
            'O..X'
        """
        first, second = self.seat_marks
        return "".join(first if blind >> c & 1 else second if sighted >> c & 1 else "." for c in cells)

    def place(self, own: int, other: int, cell: int) -> tuple[int, Reason | None]:
        """The rule of one move: the mover's marks after it plays ``cell`` against ``other``'s,
        and how that ends the game (an occupied cell is ``ILLEGAL``: the mover loses; k in a row
        is ``WIN``; a full board ``DRAW``), or None. (On boards of play, where neither side
        already holds a line.)

            >>> Game().place(0b011, 0b11000, 2)
            (7, <Reason.WIN: 'win'>)
        """
        return self.geometry.place(own, other, cell)

    def new_state(self) -> State:
        return State(self)

    def __deepcopy__(self, memo: dict) -> Game:
        return self  # immutable (and its tables are shared): a copied state keeps its game


class Geometry:
    """A board's cells and lines, shared by every game on it (see :func:`geometry`)."""

    def __init__(self, rows: int, cols: int, k: int) -> None:
        self.rows, self.cols, self.k = rows, cols, k
        self.cells = rows * cols
        self.full = (1 << self.cells) - 1
        lines = []
        for r in range(rows):
            for c in range(cols):
                for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
                    end_r, end_c = r + dr * (k - 1), c + dc * (k - 1)
                    if 0 <= end_r < rows and 0 <= end_c < cols:
                        lines.append(sum(1 << ((r + dr * i) * cols + c + dc * i) for i in range(k)))
        self.lines = tuple(sorted(lines))
        self.lines_through = tuple(tuple(line for line in self.lines if line >> cell & 1) for cell in range(self.cells))
        # On the 3x3 board a table of every mask is quicker than testing lines (the fast runner's hot path).
        self._has_line = None if self.cells != 9 else tuple(
            any(m & line == line for line in self.lines) for m in range(512))
        if self._has_line is not None:
            self.place = self._place_by_table  # type: ignore[method-assign]

    def __deepcopy__(self, memo: dict) -> Geometry:
        return self  # immutable tables

    def __reduce__(self) -> tuple:
        # Unpickled (a game sent to a worker) as the process's own shared geometry, so that what
        # is cached per board (the engines' tables) is found again rather than built anew.
        return geometry, (self.rows, self.cols, self.k)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Geometry) and (self.rows, self.cols, self.k) == (other.rows, other.cols, other.k)

    def __hash__(self) -> int:
        return hash((self.rows, self.cols, self.k))

    def has_line(self, mask: int) -> bool:
        """Whether ``mask`` holds k in a row."""
        if self._has_line is not None:
            return self._has_line[mask]
        return any(mask & line == line for line in self.lines)

    def place(self, own: int, other: int, cell: int) -> tuple[int, Reason | None]:
        """The rule of one move (see :meth:`Game.place`)."""
        bit = 1 << cell
        if (own | other) & bit:
            return own, Reason.ILLEGAL
        own |= bit
        if any(own & line == line for line in self.lines_through[cell]):
            return own, Reason.WIN
        return own, Reason.DRAW if own | other == self.full else None

    def _place_by_table(self, own: int, other: int, cell: int) -> tuple[int, Reason | None]:
        """:meth:`place` on the 3x3 board: a table of every mask says whether it holds a line."""
        bit = 1 << cell
        if (own | other) & bit:
            return own, _ILLEGAL
        own |= bit
        if self._has_line[own]:  # type: ignore[index]
            return own, _WIN
        return own, _DRAW if own | other == 511 else None

    def place_many(self, own: Any, other: Any, cell: Any) -> tuple[Any, Any]:
        """:meth:`place` on numpy arrays of masks and cells (broadcast together): the marks
        after each move and what it does, as a code of :data:`MOVE_RESULTS` (the position tables
        of the exact engines are built with it)."""
        import numpy as np

        own, other = np.asarray(own, dtype=np.int64), np.asarray(other, dtype=np.int64)
        bit = np.left_shift(np.int64(1), np.asarray(cell, dtype=np.int64))
        occupied = ((own | other) & bit) != 0
        after = np.where(occupied, own, own | bit)
        if self._has_line is not None:
            table = self.__dict__.get("_has_line_array")
            if table is None:
                table = self.__dict__["_has_line_array"] = np.array(self._has_line)
            won = table[after]
        else:
            won = np.zeros(after.shape, dtype=bool)
            for line in self.lines:
                won |= (after & line) == line
        full = (after | other) == self.full
        code = np.where(occupied, ILLEGAL_CODE, np.where(won, WIN_CODE, np.where(full, DRAW_CODE, GOES_ON_CODE)))
        return after, code

    def cells_of(self, mask: int) -> list[int]:
        """The cells set in ``mask``, in increasing order."""
        return [c for c in range(self.cells) if mask >> c & 1]


_WIN, _DRAW, _ILLEGAL = Reason.WIN, Reason.DRAW, Reason.ILLEGAL
MOVE_RESULTS: tuple[Reason | None, ...] = (None, Reason.WIN, Reason.DRAW, Reason.ILLEGAL)
"""What a move does, by code (:meth:`Geometry.place_many`): the game goes on, the mover wins, the
board is full, the cell was occupied."""
GOES_ON_CODE, WIN_CODE, DRAW_CODE, ILLEGAL_CODE = range(4)
MOVER_RETURN = {Reason.WIN: 1.0, Reason.DRAW: 0.0, Reason.ILLEGAL: -1.0}
"""The mover's return when its move ends the game: a line wins, a full board draws, an occupied
cell loses at once."""


@cache
def geometry(rows: int = 3, cols: int = 3, k: int = 3) -> Geometry:
    """The shared :class:`Geometry` of a board."""
    return Geometry(rows, cols, k)


@cache
def _placements(rows: int, cols: int, window: tuple[int, int], rotate: bool) -> tuple[tuple[int, ...], ...]:
    def rectangles(h: int, w: int) -> list[tuple[int, ...]]:
        spots = [(top, left) for top in range(rows - h + 1) for left in range(cols - w + 1)]
        if h == 0 or w == 0:  # a window that shows nothing still has its number of placements
            return [()] * len(spots)
        return [tuple((top + r) * cols + left + c for r in range(h) for c in range(w)) for top, left in spots]

    h, w = window
    found = rectangles(h, w)
    if rotate and h != w:
        found += rectangles(w, h)
    return tuple(found)


def mask_of(cells: Iterable[int]) -> int:
    """The mask of ``cells``."""
    mask = 0
    for c in cells:
        mask |= 1 << c
    return mask


# --- a game in progress ----------------------------------------------------------------------


class State:
    """A game in progress. Two calls drive it: :meth:`sense` before each blind turn (which window
    placement the seat to move is shown: a chance event, or the seat's own choice under chosen
    sensing) and :meth:`move`.

    Attributes (read them; change them only through the two calls): ``blind`` and ``sighted``
    (each seat's marks as a mask), ``to_move`` (a :class:`Seat`, None once over),
    ``needs_window`` (a blind seat is to move and has not been shown this turn's window),
    ``window`` (the cells of the last window shown), ``visible`` (the opponent marks it showed),
    ``seen`` (every sighted mark the blind seat has been shown), ``sighted_seen`` (in a both-blind
    game, every blind mark the second seat has been shown), ``moves`` and ``windows`` (the
    history, in order: every window shown, to either seat) and ``outcome``.

        >>> state = State.from_text(Game(), "w0,1,3,4 4 0 w1,2,4,5")
        >>> state.to_text(), state.blind_history()
        ('w0,1,3,4 4 0 w1,2,4,5', (((0, 1, 3, 4), '....'), 4, ((1, 2, 4, 5), '..X.')))
    """

    __slots__ = ("game", "blind", "sighted", "to_move", "needs_window", "window", "visible", "seen",
                 "sighted_seen", "moves", "windows", "outcome", "_place", "_cells")

    def __init__(self, game: Game) -> None:
        self.game = game
        self._place, self._cells = game.geometry.place, game.geometry.cells  # a move is every engine's hot path
        self.blind = self.sighted = 0
        self.to_move: Seat | None = game.first
        self.needs_window = game.blind_first or game.both_blind
        self.window: tuple[int, ...] = ()
        self.visible = self.seen = self.sighted_seen = 0
        self.moves: list[int] = []
        self.windows: list[tuple[int, ...]] = []
        self.outcome: Outcome | None = None

    # --- the two steps -------------------------------------------------------------------

    def sense(self, placement: int) -> None:
        """Show the seat to move window placement number ``placement`` of ``game.placements``."""
        game = self.game
        if not self.needs_window or type(placement) is not int or not 0 <= placement < len(game.placements):
            self._refuse_sense(placement)
        cells = self.window = game.placements[placement]
        self.windows.append(cells)
        # Kept, not recomputed: a later opponent move inside the old window stays hidden.
        if self.to_move is BLIND:
            self.visible = visible = self.sighted & game.placement_masks[placement]
            self.seen |= visible
        else:
            self.visible = visible = self.blind & game.placement_masks[placement]
            self.sighted_seen |= visible
        self.needs_window = False

    def _refuse_sense(self, placement: Any) -> NoReturn:
        if not self.needs_window:
            raise IllegalAction("no window is due: no blind seat is about to move")
        raise IllegalAction(f"placement must be 0..{len(self.game.placements) - 1}, got {placement!r}")

    def move(self, cell: int) -> Outcome | None:
        """The seat to move plays ``cell`` (any cell: an occupied one loses). Returns the outcome
        if the move ends the game."""
        mover = self.to_move
        if mover is None or self.needs_window or type(cell) is not int or not 0 <= cell < self._cells:
            self._refuse(cell)
        self.moves.append(cell)
        if mover is BLIND:
            self.blind, reason = self._place(self.blind, self.sighted, cell)
            self.to_move, self.needs_window = SIGHTED, self.game.both_blind
        else:
            self.sighted, reason = self._place(self.sighted, self.blind, cell)
            self.to_move, self.needs_window = BLIND, True
        if reason is not None:
            self.to_move, self.needs_window = None, False
            self.outcome = _AFTER_MOVE[mover, reason]
        return self.outcome

    def _refuse(self, cell: Any) -> NoReturn:
        """Raise the error a move of ``cell`` meets now."""
        if self.to_move is None:
            raise IllegalAction("the game is over")
        if self.needs_window:
            raise IllegalAction(f"the {self.to_move} seat must be shown its window (sense) before it moves")
        raise IllegalAction(f"a move is a cell 0..{self.game.geometry.cells - 1}, got {cell!r}")

    def misplay(self) -> Outcome:
        """Under chosen sensing, the seat to move plays an action of the wrong phase (a move when
        its window is due, a window when its move is): it loses at once, as for a move onto a
        mark (the env's masks allow only the current phase's actions)."""
        mover = self.to_move
        if mover is None:
            raise IllegalAction("the game is over")
        self.to_move, self.needs_window = None, False
        self.outcome = _AFTER_MOVE[mover, Reason.ILLEGAL]
        return self.outcome

    def forfeit(self, seat: Seat) -> Outcome:
        """End the game: ``seat`` forfeits (a bot fault in a tournament)."""
        if self.outcome is not None:
            raise IllegalAction("the game is over")
        self.to_move, self.outcome = None, Outcome.forfeit(Seat.parse(seat))
        return self.outcome

    # --- what the seats know -------------------------------------------------------------

    @property
    def over(self) -> bool:
        return self.outcome is not None

    def is_chance(self) -> bool:
        """Whether the next step is :meth:`sense` drawn at random (OpenSpiel's chance node)."""
        return self.needs_window and self.outcome is None and not self.game.chosen

    @property
    def to_sense(self) -> Seat | None:
        """The seat that is to choose its window now (chosen sensing), else None."""
        return self.to_move if self.needs_window and self.game.chosen and self.outcome is None else None

    def seen_of(self, seat: Seat) -> int:
        """The opponent marks ``seat`` has been shown (all of them, for a sighted seat)."""
        if seat == BLIND:
            return self.seen
        return self.sighted_seen if self.game.both_blind else self.blind

    def chance_outcomes(self) -> list[tuple[int, float]]:
        """``(placement, probability)`` for every placement: they are equally likely."""
        n = len(self.game.placements)
        return [(p, 1.0 / n) for p in range(n)]

    def marks(self, seat: Seat) -> int:
        return self.blind if seat == BLIND else self.sighted

    def allowed(self, seat: Seat) -> int:
        """The cells ``seat`` may choose without knowingly moving onto a mark (its action mask):
        the empty cells for a sighted seat; for a blind seat, every cell that is neither its own
        nor an opponent mark it has been shown."""
        full = self.game.geometry.full
        if seat == BLIND:
            return full & ~(self.blind | self.seen)
        if self.game.both_blind:
            return full & ~(self.sighted | self.sighted_seen)
        return full & ~(self.blind | self.sighted)

    def window_contents(self) -> str:
        """What the last window showed its seat, over ``.XO`` in the order of its cells."""
        # The opponent's marks as they were when the window was shown; the seat's own as they are.
        if self.window_seat is BLIND:
            return self.game.shown(self.blind, self.visible, self.window)
        return self.game.shown(self.visible, self.sighted, self.window)

    @property
    def window_seat(self) -> Seat:
        """The seat the last window was shown to (the blind seat, unless both are blind)."""
        if not self.game.both_blind:
            return BLIND
        if self.to_move is not None and not self.needs_window:
            return self.to_move  # shown this turn
        if not self.moves:
            return self.game.first
        return self.game.first if len(self.moves) % 2 == 1 else self.game.first.other  # the last mover

    def board_text(self) -> str:
        """The true board, one character per cell over ``.XO``, row by row."""
        x, o = (self.blind, self.sighted) if self.game.blind_first else (self.sighted, self.blind)
        return "".join("X" if x >> c & 1 else "O" if o >> c & 1 else "." for c in range(self.game.geometry.cells))

    def blind_history(self) -> tuple:
        """What the blind seat has observed and done: ``(obs_0, a_0, obs_1, ..., )``, each
        observation ``(cells, contents)`` as the window showed it."""
        return blind_history(self.game, self.moves, self.windows)

    def history_of(self, seat: Seat) -> tuple:
        """:meth:`blind_history` of either blind seat (in a both-blind game, the second seat's
        too, with its own marks as its own)."""
        return blind_history(self.game, self.moves, self.windows, seat)

    # --- text form -----------------------------------------------------------------------

    def to_text(self) -> str:
        """The history as text: each window as ``w`` and its cells (``w-`` if empty), each move
        as its cell, in order."""
        return " ".join(_events_text(self.game, self.moves, self.windows))

    @classmethod
    def from_text(cls, game: Game, text: str) -> State:
        """Replay a :meth:`to_text` history (every step is checked by the rules)."""
        state = cls(game)
        for _ in _steps(state, text.split()):
            pass
        return state

    @classmethod
    def replay(cls, game: Game, moves: Sequence[int], windows: Sequence[Sequence[int]]) -> State:
        """The state after ``moves``, with ``windows[i]`` shown before the blind seat's i-th
        move (and, if the game goes on, before its next turn)."""
        state = cls(game)
        for _ in _steps(state, _events_text(game, moves, [tuple(w) for w in windows])):
            pass
        return state

    def clone(self) -> State:
        other = State.__new__(State)
        for name in State.__slots__:
            setattr(other, name, getattr(self, name))
        other.moves, other.windows = list(self.moves), list(self.windows)
        return other

    def __repr__(self) -> str:
        return f"<State {self.game.describe()}: {self.to_text() or '(start)'}>"

    def __getstate__(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in State.__slots__ if name not in ("_place", "_cells")}

    def __setstate__(self, data: dict[str, Any]) -> None:
        for name, value in data.items():
            setattr(self, name, value)
        self._place, self._cells = self.game.geometry.place, self.game.geometry.cells


def replay(game: Game, moves: Sequence[int], windows: Sequence[Sequence[int]]) -> Iterator[State]:
    """Every state of a recorded game: after each window shown and each move, in order (each a
    copy; see :meth:`State.replay`)."""
    state = State(game)
    for _ in _steps(state, _events_text(game, moves, [tuple(w) for w in windows])):
        yield state.clone()


def _steps(state: State, tokens: Iterable[str]) -> Iterator[None]:
    """Apply history tokens to ``state`` one by one (see :meth:`State.to_text`)."""
    index = state.game.placement_numbers
    for token in tokens:
        if token.startswith("w"):
            cells = () if token == "w-" else tuple(_cell(t, token) for t in token[1:].split(","))
            if cells not in index:
                raise IllegalAction(f"{token!r} is not a window placement of this game")
            state.sense(index[cells])
        else:
            state.move(_cell(token, token))
        yield


def _cell(text: str, token: str) -> int:
    if not text.isdigit():
        raise IllegalAction(f"bad token {token!r} in a game history: expected a cell number or w<cells>")
    return int(text)


def _events_text(game: Game, moves: Sequence[int], windows: Sequence[tuple[int, ...]]) -> Iterator[str]:
    """Moves and windows interleaved as the game interleaves them."""
    pending = iter(windows)
    blind_turn = game.blind_first
    for move in moves:
        if blind_turn or game.both_blind:
            yield _window_token(next(pending, None))
        yield str(move)
        blind_turn = not blind_turn
    rest = list(pending)  # the window of a blind turn that has not been played
    for cells in rest[:1]:
        yield _window_token(cells)
    if len(rest) > 1:
        raise IllegalAction(f"{len(windows)} windows for {len(moves)} moves")


def _window_token(cells: tuple[int, ...] | None) -> str:
    if cells is None:
        raise IllegalAction("a blind move without the window shown before it")
    return "w" + (",".join(map(str, cells)) if cells else "-")


def windows_of(game: Game, seat: Seat, windows: Sequence[Sequence[int]]) -> list[Sequence[int]]:
    """The windows ``seat`` was shown, of a game's ``windows`` (every window, in order)."""
    if not game.both_blind:
        return list(windows) if seat is BLIND else []
    return list(windows[0 if seat is game.first else 1::2])


def blind_history(game: Game, moves: Sequence[int], windows: Sequence[Sequence[int]], seat: Seat = BLIND) -> tuple:
    """The blind seat's history ``(obs_0, a_0, obs_1, ...)`` of a game's moves and windows (or,
    in a both-blind game, ``seat``'s)."""
    if seat is not BLIND and not game.both_blind:
        raise ValueError("the sighted seat has no windows: it sees the board")
    own_mark, other_mark = game.mark(seat), game.mark(seat.other)
    board = ["."] * game.geometry.cells
    history: tuple = ()
    pending = iter(windows_of(game, seat, windows))
    mover = game.first
    for move in [*moves, None]:
        if mover is seat:
            cells = next(pending, None)
            if cells is None:
                break
            cells = tuple(cells)
            history += ((cells, "".join(board[c] for c in cells)),)
            if move is None:
                break
            history += (move,)
        if move is None or board[move] != ".":
            break
        board[move] = own_mark if mover is seat else other_mark
        mover = mover.other
    return history
