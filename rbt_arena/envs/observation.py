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
        mask[:n] = _bits(allowed, n)
    return mask


def _bits(mask: int, n: int) -> np.ndarray:
    return ((mask >> np.arange(n)) & 1).astype(np.int8)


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
        planes = np.stack([_bits(m, n) for m in (own, visible, window, seen)], axis=1)
        return {"observation": planes.reshape(game.rows, game.cols, 4), "action_mask": mask}
    out = np.zeros((blind_turns(game, seat), 3, n), dtype=np.int8)
    moves = list(history[1::2])
    for t, (window_t, shown_t) in enumerate(per_turn):
        out[t, 0], out[t, 1] = _bits(window_t, n), _bits(shown_t, n)
        if t < len(moves):
            out[t, 2, moves[t]] = 1
    return {"observation": out.reshape(-1), "action_mask": mask}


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
        planes = np.stack([_bits(own, n), _bits(other, n)], axis=1)
        return {"observation": planes.reshape(game.rows, game.cols, 2), "action_mask": mask}
    out = np.zeros((n, n), dtype=np.int8)
    for i, c in enumerate(moves):
        out[i, c] = 1
    return {"observation": out.reshape(-1), "action_mask": mask}


__all__ = ["MODES", "action_mask", "blind_observation", "blind_turns", "check_mode", "shape", "sighted_observation"]
