"""Text and image renderings of a game: the true board, this turn's window, what blind knows.

Pure numpy, no pygame. Both functions read a ``raw_env``; neither changes it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from rbt_arena.rules import O, X, window_text

if TYPE_CHECKING:
    from rbt_arena.env import raw_env


def _grids(env: raw_env) -> tuple[str, str, str]:
    """Three 9-character grids: true board, window contents ('#' outside), blind's knowledge."""
    board = env.board
    blind_mark = "X" if env.marks["blind_0"] == X else "O"
    opp_mark = "O" if blind_mark == "X" else "X"
    own = env.masks[env.marks["blind_0"]]
    # What was revealed when the window was drawn; later sighted moves inside it stay hidden.
    window = "".join(
        "#" if c not in env.window_cells
        else blind_mark if own >> c & 1
        else opp_mark if env.visible >> c & 1
        else "."
        for c in range(9)
    )
    knows = "".join(
        blind_mark if own >> c & 1 else opp_mark if env.seen >> c & 1 else "?" for c in range(9)
    )
    return board, window, knows


def _status(env: raw_env) -> str:
    mark = {X: "X", O: "O"}
    if env.reason is None:
        agent = env.agent_selection
        return f"{agent} ({mark[env.marks[agent]]}) to move"
    if env.winner is None:
        return f"game over: {env.reason}"
    return f"game over: {env.winner} wins ({env.reason})"


def ansi(env: raw_env) -> str:
    """The three grids side by side, then one status line.

    ::

        board   window  blind_0 knows
        X . .    X . #    X ? ?
        . O .    . O #    ? O ?
        . . .    # # #    ? ? ?
        blind_0 (X) to move | window 2x2 at 0,1,3,4
    """
    grids = _grids(env)
    lines = ["board   window  blind_0 knows"]
    for row in range(3):
        lines.append("   ".join(" ".join(g[3 * row : 3 * row + 3]) for g in grids))
    cells = ",".join(map(str, env.window_cells)) or "-"
    lines.append(f"{_status(env)} | window {window_text(env.window)} at {cells}")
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


def rgb(env: raw_env) -> np.ndarray:
    """A uint8 H×W×3 picture of the three grids (window cells tinted, unknown cells grey)."""
    grids = _grids(env)
    size = 3 * CELL
    img = np.full((size + 2 * GAP, 3 * size + 4 * GAP, 3), 255, dtype=np.uint8)
    for panel, grid in enumerate(grids):
        left = GAP + panel * (size + GAP)
        for c, ch in enumerate(grid):
            top, x0 = GAP + (c // 3) * CELL, left + (c % 3) * CELL
            tile = img[top : top + CELL, x0 : x0 + CELL]
            if panel > 0 and c in env.window_cells:
                tile[:] = _WINDOW
            elif panel == 1 or ch == "?":
                tile[:] = _UNKNOWN if ch in "#?" else _WHITE
            if ch in _GLYPHS:
                tile[_GLYPHS[ch]] = _COLOURS[ch]
            tile[0, :] = tile[-1, :] = tile[:, 0] = tile[:, -1] = _LINE
    return img
