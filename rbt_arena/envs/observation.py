"""The observations of the env, as functions of what a seat has seen: two modes.

``observation="planes"`` (the default) is the env's documented planes: for the blind seat its
own marks, the opponent marks in this turn's window, this turn's window and every opponent mark
it has been shown. It forgets which cells were seen empty and when anything was seen, so two
histories can give the same planes and yet call for different moves.

``observation="history"`` encodes the whole action-observation history, so that distinct
histories give distinct observations (enough for optimal play). For the blind seat it is a flat
int8 vector of ``turns × 3 × cells``: for each of its turns so far, the window's cells, the
opponent marks that window showed, and the move it then made (zeros for the turns to come and
for the move not yet made). For the sighted seat it is ``cells × cells``: row ``m`` one-hot at
the cell of the game's ``m``-th move. The action masks are the same in both modes.

    >>> from rbt_arena.rules.game import Game
    >>> obs = blind_observation((((0, 1, 3, 4), "...."),), Game(), "history")
    >>> obs["observation"].shape, int(obs["observation"][:9].sum()), int(obs["action_mask"].sum())
    ((135,), 4, 9)

:func:`blind_observation` maps a blind history ``(obs_0, a_0, ..., obs_k)`` (see
:mod:`rbt_arena.belief.exact`) to the observation the env gives at that turn, so a policy trained on
the env can be evaluated exactly (``bots.ObservationBot``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from rbt_arena.errors import InvalidValue
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.kernels import bits

MODES = ("planes", "history")


def check_mode(mode: Any) -> str:
    if mode not in MODES:
        raise InvalidValue(f"unknown observation {mode!r}; choose one of: {', '.join(MODES)}")
    return mode


def blind_turns(game: Game, seat: Seat = Seat.BLIND) -> int:
    """The most turns the blind seat (or ``seat``) can have in ``game``."""
    cells = game.geometry.cells
    return (cells + 1) // 2 if game.first is seat else cells // 2


def shape(game: Game, seat: Seat, mode: str) -> tuple[int, ...]:
    """The shape of a seat's ``"observation"`` array."""
    n = game.geometry.cells
    blind = game.is_blind(seat)
    if mode == "planes":
        return (game.rows, game.cols, 4 if blind else 2)
    return (blind_turns(game, seat) * 3 * n,) if blind else (n * n,)


def action_mask(game: Game, allowed: int, phase: str = "move") -> np.ndarray:
    """The action mask of the seat to move: the cells of ``allowed`` in the move phase, every
    window placement in the sense phase (chosen sensing: actions ``cells + placement``)."""
    n = game.geometry.cells
    size = n + len(game.placements) if game.chosen else n
    mask = np.zeros(size, dtype=np.int8)
    if phase == "sense":
        mask[n:] = 1
    else:
        mask[:n] = cells_of(allowed, n)
    return mask


# _PLANE[mask] is the 9-cell 0/1 row of a 3x3 mask: there an encoding is a table look-up.
_PLANE = np.array([[m >> c & 1 for c in range(9)] for m in range(512)], dtype=np.int8)
_PLANE.flags.writeable = False


def cells_of(masks: Any, cells: int) -> np.ndarray:
    """The 0/1 cells of each mask, int8, of shape ``masks.shape + (cells,)`` (the encoders below,
    the env's and the vector env's, are made of it)."""
    if cells == 9:
        return _PLANE[masks]
    return bits(masks, cells).astype(np.int8)


def planes(masks: Any, game: Game) -> np.ndarray:
    """The planes observation of masks ``(..., k)``: shape ``(..., rows, cols, k)``, plane ``j``
    the cells of mask ``j``."""
    bits = cells_of(masks, game.geometry.cells)  # (..., k, cells)
    return np.swapaxes(bits, -1, -2).reshape(*bits.shape[:-2], game.rows, game.cols, bits.shape[-2])


def blind_history_rows(windows: np.ndarray, shown: np.ndarray, moves: np.ndarray, game: Game) -> np.ndarray:
    """The history observation of blind seats, one row per game: each turn's window mask
    ``windows[g, t]`` (0 for the turns to come), the opponent marks it showed ``shown[g, t]`` and
    the move then made ``moves[g, t]`` (-1 for none), as ``(games, turns * 3 * cells)``."""
    n = game.geometry.cells
    g, turns = windows.shape
    out = np.zeros((g, turns, 3, n), dtype=np.int8)
    out[:, :, 0], out[:, :, 1] = cells_of(windows, n), cells_of(shown, n)
    rows, ts = np.nonzero(moves >= 0)
    out[rows, ts, 2, moves[rows, ts]] = 1
    return out.reshape(g, -1)


def sighted_history_rows(moves: np.ndarray, game: Game) -> np.ndarray:
    """The history observation of sighted seats, one row per game: row ``m`` one-hot at the
    cell of the game's ``m``-th move ``moves[g, m]`` (-1 for none), as ``(games, cells * cells)``."""
    n = game.geometry.cells
    out = np.zeros((len(moves), n, n), dtype=np.int8)
    rows, ms = np.nonzero(moves >= 0)
    out[rows, ms, moves[rows, ms]] = 1
    return out.reshape(len(moves), -1)


def _padded(values: Sequence[int], length: int, fill: int) -> np.ndarray:
    out = np.full((1, length), fill, dtype=np.int64)
    out[0, :len(values)] = values[:length]
    return out


def blind_observation(history: Sequence[Any], game: Game, mode: str = "planes", to_move: bool = True,
                      seat: Seat = Seat.BLIND, phase: str = "move") -> dict[str, np.ndarray]:
    """The blind seat's (or, both blind, ``seat``'s) observation dict after ``history`` (ending in
    this turn's window; in the ``"sense"`` phase of chosen sensing, in the seat's last move), as
    the env gives it (``to_move=False``: the all-zero mask of a seat not to move)."""
    check_mode(mode)
    n = game.geometry.cells
    opp = game.mark(seat.other)
    own = seen = 0
    for a in history[1::2]:
        own |= 1 << a
    per_turn = []
    for cells, contents in history[0::2]:
        shown = sum(1 << c for c, ch in zip(cells, contents) if ch == opp)
        seen |= shown
        per_turn.append((sum(1 << c for c in cells), shown))
    window, visible = per_turn[-1] if per_turn else (0, 0)
    mask = action_mask(game, ((1 << n) - 1) & ~(own | seen), phase)
    if not to_move:
        mask[:] = 0
    if mode == "planes":
        return {"observation": planes([own, visible, window, seen], game), "action_mask": mask}
    turns = blind_turns(game, seat)
    rows = blind_history_rows(_padded([w for w, _ in per_turn], turns, 0), _padded([s for _, s in per_turn], turns, 0),
                              _padded(list(history[1::2]), turns, -1), game)
    return {"observation": rows[0], "action_mask": mask}


def sighted_observation(moves: Sequence[int], game: Game, mode: str = "planes", to_move: bool = True
                        ) -> dict[str, np.ndarray]:
    """The sighted seat's observation dict after the game's ``moves`` (legal ones, in order)."""
    check_mode(mode)
    n = game.geometry.cells
    first = 0 if game.blind_first else 1  # the index parity of the sighted seat's moves
    own = sum(1 << c for i, c in enumerate(moves) if i % 2 == (1 - first))
    other = sum(1 << c for i, c in enumerate(moves) if i % 2 == first)
    mask = action_mask(game, ((1 << n) - 1) & ~(own | other))
    if not to_move:
        mask[:] = 0
    if mode == "planes":
        return {"observation": planes([own, other], game), "action_mask": mask}
    return {"observation": sighted_history_rows(_padded(list(moves), n, -1), game)[0], "action_mask": mask}


__all__ = ["MODES", "action_mask", "blind_history_rows", "blind_observation", "blind_turns", "cells_of", "check_mode",
           "planes", "shape", "sighted_history_rows", "sighted_observation"]
