"""A game in progress: :class:`State`, driven by :meth:`State.sense` and :meth:`State.move`.

    >>> from rbt_arena.rules.game import Game
    >>> state = Game(window=(2, 2)).new_state()
    >>> state.sense(0); state.move(4); state.move(0)
    >>> state.board_text()
    'O...X....'
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from typing import Any, NoReturn

from rbt_arena.errors import IllegalAction
from rbt_arena.rules.enums import _AFTER_MOVE, BLIND, SIGHTED, Outcome, Reason, Seat
from rbt_arena.rules.history import _events_text, blind_history
from rbt_arena.rules.settings import Settings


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

        >>> from rbt_arena.rules.game import Game
        >>> state = State.from_text(Game(), "w0,1,3,4 4 0 w1,2,4,5")
        >>> state.to_text(), state.blind_history()
        ('w0,1,3,4 4 0 w1,2,4,5', (((0, 1, 3, 4), '....'), 4, ((1, 2, 4, 5), '..X.')))
    """

    __slots__ = ("game", "blind", "sighted", "to_move", "needs_window", "window", "visible", "seen",
                 "sighted_seen", "moves", "windows", "outcome", "_place", "_cells")

    def __init__(self, game: Settings) -> None:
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
    def from_text(cls, game: Settings, text: str) -> State:
        """Replay a :meth:`to_text` history (every step is checked by the rules)."""
        state = cls(game)
        for _ in _steps(state, text.split()):
            pass
        return state

    @classmethod
    def replay(cls, game: Settings, moves: Sequence[int], windows: Sequence[Sequence[int]]) -> State:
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


def replay(game: Settings, moves: Sequence[int], windows: Sequence[Sequence[int]]) -> Iterator[State]:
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
