"""A game's history as text and as what a blind seat observed: the pure functions over a
game's moves and windows, which :class:`~rbt_arena.rules.state.State` replays and reports.

    >>> from rbt_arena.rules.game import Game
    >>> blind_history(Game(), [4, 0], [(0, 1, 3, 4), (1, 2, 4, 5)])
    (((0, 1, 3, 4), '....'), 4, ((1, 2, 4, 5), '..X.'))
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

from rbt_arena.errors import IllegalAction, InvalidValue
from rbt_arena.rules.enums import BLIND, Seat
from rbt_arena.rules.settings import Settings

Observation = tuple[tuple[int, ...], str]
"""What a window shows a blind seat: its cells and their contents over ``.XO``, in the order of the cells."""


def _events_text(game: Settings, moves: Sequence[int], windows: Sequence[tuple[int, ...]]) -> Iterator[str]:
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


def windows_of(game: Settings, seat: Seat, windows: Sequence[Sequence[int]]) -> list[Sequence[int]]:
    """The windows ``seat`` was shown, of a game's ``windows`` (every window, in order)."""
    if not game.both_blind:
        return list(windows) if seat is BLIND else []
    return list(windows[0 if seat is game.first else 1::2])


def blind_history(game: Settings, moves: Sequence[int], windows: Sequence[Sequence[int]], seat: Seat = BLIND) -> tuple:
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


_CONTENTS = frozenset(".XO")


def window_masks(game: Settings, obs: Observation) -> tuple[int, int, int]:
    """A window's cells, the blind marks it shows and the sighted marks it shows, as masks.

        >>> from rbt_arena.rules.game import Game
        >>> window_masks(Game(), ((0, 1, 3, 4), "X..O"))
        (27, 1, 16)
    """
    cells, contents = obs
    n = game.geometry.cells
    if len(contents) != len(cells) or not _CONTENTS.issuperset(contents) or not all(
            type(c) is int and 0 <= c < n for c in cells):
        raise InvalidValue(f"a window is cells of the board and as many characters over '.XO', got {obs!r}")
    blind, sighted = game.seat_marks  # (a filter's hot path: once per update)
    window = own = other = 0
    for c, ch in zip(cells, contents):
        bit = 1 << c
        window |= bit
        if ch == blind:
            own |= bit
        elif ch == sighted:
            other |= bit
    return window, own, other
