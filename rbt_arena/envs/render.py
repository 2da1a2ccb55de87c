"""Text and image renderings of a game: the true board, this turn's window, what the blind seat
knows. Pure numpy, no pygame; both read a :class:`~rbt_arena.rules.game.State` and change nothing.

    >>> from rbt_arena.rules.game import Game
    >>> print(ansi(Game().new_state()).splitlines()[0])
    board   window  blind_0 knows
"""

from __future__ import annotations

import numpy as np

from rbt_arena.rules.game import Seat, State, size_text


def grids(state: State) -> tuple[str, ...]:
    """Text grids, a character per cell: the true board, the last window as it was shown (``#``
    outside it) and what each blind seat knows (``?`` where it knows nothing)."""
    game = state.game
    board = state.board_text()
    window = _window_grid(state)  # as it was shown: later moves inside it stay hidden
    knows = tuple(_knows(state, seat) for seat in (Seat.BLIND, Seat.SIGHTED) if game.is_blind(seat))
    return (board, window, *knows)


def _window_grid(state: State) -> str:
    """The last window: the seat's own marks and the opponent marks it showed, ``#`` outside."""
    game, seat = state.game, state.window_seat
    own_marks = state.marks(seat)
    own, opp = game.mark(seat), game.mark(seat.other)
    return "".join("#" if c not in state.window else own if own_marks >> c & 1 else
                   opp if state.visible >> c & 1 else "." for c in range(game.geometry.cells))


def _knows(state: State, seat: Seat) -> str:
    game = state.game
    own_marks, seen = state.marks(seat), state.seen_of(seat)
    own, opp = game.mark(seat), game.mark(seat.other)
    return "".join(own if own_marks >> c & 1 else opp if seen >> c & 1 else "?" for c in range(game.geometry.cells))


def status(state: State) -> str:
    """``"blind_0 (X) to move"`` or ``"game over: sighted_0 wins (illegal)"``."""
    game = state.game
    if state.outcome is None:
        seat = state.to_move
        assert seat is not None
        doing = "to choose its window" if state.to_sense is seat else "to move"
        return f"{game.agent(seat)} ({game.mark(seat)}) {doing}"
    if state.outcome.winner is None:
        return f"game over: {state.outcome.reason.value}"
    return f"game over: {game.agent(state.outcome.winner)} wins ({state.outcome.reason.value})"


def ansi(state: State) -> str:
    """The three grids side by side, then one status line::

        board   window  blind_0 knows
        X . .   X . #   X ? ?
        . O .   . O #   ? O ?
        . . .   # # #   ? ? ?
        blind_0 (X) to move | window 2x2 at 0,1,3,4
    """
    game = state.game
    cols = game.cols
    width = 2 * cols - 1
    heads = ("board", "window", *(f"{game.agent(seat)} knows" for seat in (Seat.BLIND, Seat.SIGHTED)
                                  if game.is_blind(seat)))
    widths = [max(width, len(h) - 1) for h in heads[:-1]] + [width]  # room for a heading and two spaces
    lines = ["".join(h.ljust(w + 3) for h, w in zip(heads[:-1], widths)) + heads[-1]]
    shown = grids(state)
    for row in range(game.rows):
        parts = [" ".join(g[cols * row: cols * row + cols]) for g in shown]
        lines.append("   ".join([*(p.ljust(w) for p, w in zip(parts[:-1], widths)), parts[-1]]))
    cells = ",".join(map(str, state.window)) or "-"
    lines.append(f"{status(state)} | window {size_text(state.game.window)} at {cells}")
    return "\n".join(lines)


CELL, GAP = 32, 8
_WHITE, _LINE = (255, 255, 255), (160, 160, 160)
_COLOURS = {"X": (40, 80, 200), "O": (200, 50, 50)}
_WINDOW, _UNKNOWN = (255, 240, 170), (215, 215, 215)


def _glyph(kind: str) -> np.ndarray:
    """A CELL×CELL boolean stencil of an X or an O."""
    yy, xx = np.mgrid[0:CELL, 0:CELL]
    c = (CELL - 1) / 2
    if kind == "X":
        inside = (np.abs(yy - c) < CELL * 0.35) & (np.abs(xx - c) < CELL * 0.35)
        return inside & ((np.abs(yy - xx) <= 1.5) | (np.abs(yy + xx - (CELL - 1)) <= 1.5))
    r = np.hypot(yy - c, xx - c)
    return (r > CELL * 0.25) & (r < CELL * 0.36)


_GLYPHS = {"X": _glyph("X"), "O": _glyph("O")}


def rgb(state: State) -> np.ndarray:
    """A uint8 H×W×3 picture of the three grids (window cells tinted, unknown cells grey)."""
    rows, cols = state.game.rows, state.game.cols
    height, width = rows * CELL, cols * CELL
    shown = grids(state)
    img = np.full((height + 2 * GAP, len(shown) * width + (len(shown) + 1) * GAP, 3), 255, dtype=np.uint8)
    for panel, grid in enumerate(shown):
        left = GAP + panel * (width + GAP)
        for c, ch in enumerate(grid):
            top, x0 = GAP + (c // cols) * CELL, left + (c % cols) * CELL
            tile = img[top: top + CELL, x0: x0 + CELL]
            if panel > 0 and c in state.window:
                tile[:] = _WINDOW
            elif panel == 1 or ch == "?":
                tile[:] = _UNKNOWN if ch in "#?" else _WHITE
            if ch in _GLYPHS:
                tile[_GLYPHS[ch]] = _COLOURS[ch]
            tile[0, :] = tile[-1, :] = tile[:, 0] = tile[:, -1] = _LINE
    return img
