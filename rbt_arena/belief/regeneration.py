"""The particle filter's regeneration: boards drawn afresh so as to agree with every window a
blind seat saw, for a batch of games at the same blind turn (see :mod:`rbt_arena.belief.particles`).

A history's :class:`Plans` are its plies in order, each sighted ply with the masks of the cells
no sighted mark may take then and of those the next window shows holding one. :func:`regenerate`
samples the sighted moves ply by ply from the opponent model within those constraints (sequential
importance sampling, all samples of all games in one array); :func:`search` finds a consistent
board by depth-first search when sampling finds none, and tells whether a given board is
reachable (the filter's check).

    >>> from rbt_arena.rules.game import Game
    >>> history = (((0, 1, 3, 4), "...."), 4, ((1, 2, 4, 5), ".OX."))
    >>> search(Game(), Plans(Game(), [history]))   # the sighted reply the window showed, in cell 2
    4
    >>> search(Game(), Plans(Game(), [(((0, 1, 3, 4), "...."), 4, ((1, 2, 4, 5), "..X."))]))  # cell 0 or 3
    1

The model is given as ``model_rows(model, own, sighted) -> (table, rows)``: its reply
distribution at board i is ``table[rows[i]]``. The steps of a sighted ply run as one compiled
loop where numba is installed (:mod:`rbt_arena.belief.particle_kernels`), as numpy otherwise,
with the same numbers (the loop sums a row the way numpy's pairwise sum does, and the logarithms
are numpy's).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from itertools import accumulate
from typing import Any

import numpy as np

from rbt_arena import jit
from rbt_arena.rules.game import GOES_ON_CODE, MASK, Game, Seat
from rbt_arena.rules.kernels import bit, bits, board_arrays

ModelRows = Callable[[str, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""``(model, own, sighted) -> (table, rows)``: the reply distribution of ``model`` at board i
(the blind marks ``own[i]``, the sighted ``sighted[i]``) is ``table[rows[i]]``."""

COMPILED = jit.AVAILABLE
"""Whether the filter's inner loops run compiled: wherever numba is installed, one game's filter
too (loading numba and the cached loops costs 0.7 s once a process; a particle bot's moves are
then 1.2-1.7x as fast as on numpy, ``benchmarks/particles.py``). The numpy path gives the same
particles; tests compare the two."""


class Plans:
    """The plies of histories of one shape (games at the same blind turn), as arrays: per ply,
    the blind move of each game (a blind ply) or the masks of the cells no sighted mark may take
    (every cell a window from then on shows empty, or the blind seat plays from then on) and of
    those the next window shows holding one (a sighted ply); and the last window's cells and the
    sighted marks it showed, which the final board must show."""

    def __init__(self, game: Game, histories: Sequence[tuple]) -> None:
        g = len(histories)
        t_obs = len(histories[0][0::2])
        empty = np.zeros((g, t_obs), dtype=MASK)
        marks = np.zeros((g, t_obs), dtype=MASK)
        window = np.zeros((g, t_obs), dtype=MASK)
        moves = np.array([h[1::2] for h in histories], dtype=np.int64).reshape(g, t_obs - 1)
        sighted_mark = game.mark(Seat.SIGHTED)
        for i, h in enumerate(histories):
            for t, (cells, contents) in enumerate(h[0::2]):
                for c, ch in zip(cells, contents):
                    window[i, t] |= 1 << c
                    if ch == ".":
                        empty[i, t] |= 1 << c
                    elif ch == sighted_mark:
                        marks[i, t] |= 1 << c
        self.last_window = window[:, -1].copy()
        self.last_shown = marks[:, -1].copy()
        later = np.zeros((g, t_obs + 1), dtype=MASK)
        for t in range(t_obs - 1, -1, -1):
            played = bit(moves[:, t]) if t < t_obs - 1 else 0
            later[:, t] = later[:, t + 1] | empty[:, t] | played
        self.steps: list[tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]] = []
        plies = [("s", 0)] if not game.blind_first else []
        for t in range(t_obs - 1):
            plies += [("b", t), ("s", t + 1)]
        for kind, t in plies:
            if kind == "b":
                self.steps.append((moves[:, t], None, None))
            else:
                self.steps.append((None, later[:, t].copy(), marks[:, t].copy()))
        self.sighted = sum(1 for s in self.steps if s[0] is None)

    def consistent(self, boards: np.ndarray, games: np.ndarray | int = 0) -> np.ndarray:
        """Whether each final board (of game ``games[i]``) shows the last window's sighted marks and
        nothing in a cell it showed empty: the boards a valid history of these plies can end on."""
        boards = np.asarray(boards, dtype=MASK)
        return (boards & self.last_window[games]) == self.last_shown[games]


def regenerate(game: Game, model_rows: ModelRows, opponent_model: str, rngs: Sequence[np.random.Generator],
               histories: list[tuple], games: np.ndarray, counts: np.ndarray, fast: bool = False
               ) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """``counts[j]`` boards for each game ``games[j]`` (history ``histories[games[j]]``, generator
    ``rngs[games[j]]``) drawn afresh so as to agree with every window of its history, and their
    importance weights (summing to 1): under ``opponent_model``, then under the uniform model for
    the games it rules out, then (the true history exists) a board found by :func:`search`.
    ``fast``: on the compiled loops (:data:`COMPILED`)."""
    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    todo, want = games, counts
    for model in (opponent_model, "uniform"):
        if not len(todo):
            break
        found = _sample(game, model_rows, rngs, [histories[g] for g in todo.tolist()], todo, want, model, fast)
        missed = []
        for j, g in enumerate(todo.tolist()):
            b, w = found[j]
            if len(b):
                out[g] = b, w / w.sum()
            else:
                missed.append(j)
        todo, want = todo[missed], want[missed]
    for g, count in zip(todo.tolist(), want.tolist()):
        board = search(game, Plans(game, [histories[g]]))
        if board is None:
            raise ValueError("no board agrees with this history: it cannot have happened")
        out[g] = np.full(count, board, dtype=MASK), np.full(count, 1.0 / count)
    return out


def search(game: Game, plans: Plans, target: int | None = None) -> int | None:
    """A board that a history of sighted moves through ``plans`` (of one game) ends on, found by
    depth-first search (moves in increasing cell order); with ``target``, only ``target`` itself,
    its sighted marks placed in the plies the windows allow. None if there is no such board."""
    geometry = game.geometry
    cells = geometry.cells

    def walk(own: int, board: int, at: int) -> int | None:
        if at == len(plans.steps):
            ok = bool(plans.consistent(np.array([board]))[0]) and (target is None or board == target)
            return board if ok else None
        blind, forbidden, required = plans.steps[at]
        if blind is not None:
            move = int(blind[0])
            if geometry.place(own, board, move)[1] is not None:
                return None
            return walk(own | 1 << move, board, at + 1)
        assert forbidden is not None and required is not None
        banned, shown = int(forbidden[0]), int(required[0])
        empty = [c for c in range(cells) if not (own | board) >> c & 1]
        forced = [c for c in empty if shown >> c & 1]
        if len(forced) > 1:
            return None
        for c in forced or empty:
            if banned >> c & 1 or (target is not None and not target >> c & 1):
                continue
            if geometry.place(board, own, c)[1] is None:
                found = walk(own, board | 1 << c, at + 1)
                if found is not None:
                    return found
        return None

    return walk(0, 0, 0)


def _sample(game: Game, model_rows: ModelRows, rngs: Sequence[np.random.Generator], histories: list[tuple],
            games: np.ndarray, counts: np.ndarray, model: str, fast: bool) -> list[tuple[np.ndarray, np.ndarray]]:
    """Constrained sequential sampling of each game ``games[j]`` (history ``histories[j]``), all
    samples of a round in one array; dead ends drawn again, up to ``100 counts[j]`` tries."""
    k = len(games)
    plans = Plans(game, histories)
    got: list[list[np.ndarray]] = [[] for _ in range(k)]
    got_w: list[list[np.ndarray]] = [[] for _ in range(k)]
    want = counts.tolist()
    tries, have = [0] * k, [0] * k  # (the bookkeeping in Python: a batch is often one game)
    step = _kernel_step if fast else _numpy_step
    while True:
        active = [j for j in range(k) if have[j] < want[j] and tries[j] < 100 * want[j]]
        if not active:
            break
        sizes = [max(2 * (want[j] - have[j]), 8) for j in active]
        for j, size in zip(active, sizes):
            tries[j] += size
        act = np.array(active, dtype=np.int64)
        seg = np.repeat(np.arange(len(active)), sizes)
        total_m = len(seg)
        # a round's draws: one rng.random(m) per sighted ply, back to back (one call, reshaped)
        rows = [rngs[int(games[j])].random(size * plans.sighted).reshape(plans.sighted, size)
                for j, size in zip(active, sizes)]
        uniforms = (rows[0] if len(rows) == 1 else np.concatenate(rows, axis=1)) if plans.sighted else np.zeros(
            (0, total_m))
        boards = np.zeros(total_m, dtype=MASK)
        logw = np.zeros(total_m)
        alive = np.ones(total_m, dtype=bool)
        own_g = np.zeros(len(active), dtype=MASK)
        s = 0
        for blind, forbidden, required in plans.steps:
            own = own_g[seg]
            if blind is not None:
                alive &= goes_on(game, own, boards, blind[act][seg], fast)
                own_g |= bit(blind[act])
                boards = np.where(alive, boards, 0)
                continue
            assert forbidden is not None and required is not None
            boards, weighed, alive, arg = step(game, model_rows, model, boards, own, alive, seg, forbidden[act],
                                               required[act], uniforms[s])
            # importance weight of this ply: model probability over sampler probability
            logw += np.where(weighed, np.log(np.where(weighed, arg, 1.0)), 0.0)
            s += 1
        ok = alive & plans.consistent(boards, act[seg])
        weights = np.exp(logw)
        off = list(accumulate(sizes, initial=0))
        for j, a in enumerate(active):
            mine = ok[off[j]:off[j + 1]]
            got[a].append(boards[off[j]:off[j + 1]][mine])
            got_w[a].append(weights[off[j]:off[j + 1]][mine])
            have[a] += int(mine.sum())
    out = []
    for j in range(k):
        if not have[j]:
            out.append((np.zeros(0, dtype=MASK), np.zeros(0)))
        else:
            c = want[j]
            out.append((np.concatenate(got[j])[:c], np.concatenate(got_w[j])[:c]))
    return out


def _numpy_step(game: Game, model_rows: ModelRows, model: str, boards: np.ndarray, own: np.ndarray,
                alive: np.ndarray, seg: np.ndarray, forbidden: np.ndarray, required: np.ndarray, u: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One sighted ply of the sampler for samples of the games ``seg`` (whose masks of forbidden
    and required cells are ``forbidden``, ``required``): the boards after it, which samples its
    weight counts for, which live on, and the probability in its weight."""
    m, cells = len(boards), game.geometry.cells
    pi = np.zeros((m, cells))  # dead samples keep zero rows: nothing of theirs is used
    table, rows = model_rows(model, own[alive], boards[alive])
    pi[alive] = table[rows]
    free = bits(boards | own, cells) == 0
    goes = game.geometry.place_many(boards[:, None], own[:, None], np.arange(cells)[None, :])[1] == GOES_ON_CODE
    # each game's cells as booleans first, then gathered per sample
    allowed = (pi > 0) & goes & ~(bits(forbidden, cells) == 1)[seg]
    forced = (bits(required, cells) == 1)[seg] & free
    n_forced = forced.sum(axis=1)
    alive = alive & (n_forced <= 1)
    choice_mask = np.where((n_forced == 1)[:, None], forced & allowed, allowed)
    weights = np.where(choice_mask, pi, 0.0)
    total = weights.sum(axis=1)
    alive &= total > 0
    cdf = np.cumsum(weights, axis=1)
    chosen_cells = np.minimum((cdf <= (u * total)[:, None]).sum(axis=1), cells - 1)
    chosen = pi[np.arange(m), chosen_cells]
    arg = np.where(n_forced == 1, chosen, total)
    after = alive & free[np.arange(m), chosen_cells]
    return np.where(after, boards | bit(chosen_cells), 0), alive, after, arg


def _kernel_step(game: Game, model_rows: ModelRows, model: str, boards: np.ndarray, own: np.ndarray,
                 alive: np.ndarray, seg: np.ndarray, forbidden: np.ndarray, required: np.ndarray, u: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_numpy_step` as one compiled loop."""
    live = np.flatnonzero(alive)
    rows = np.zeros(len(boards), dtype=np.int64)
    table, rows[live] = model_rows(model, own[live], boards[live])
    arrays = board_arrays(game.geometry)
    return particle_kernels().sighted_step(boards, own, alive, table, rows, seg, forbidden, required, u,
                                           arrays.full, arrays.through_start, arrays.through_lines)


def goes_on(game: Game, mover: np.ndarray, other: np.ndarray, cell: np.ndarray, fast: bool) -> np.ndarray:
    """Whether each move leaves its game going on (the rule: :func:`rbt_arena.rules.kernels.place`
    compiled (``fast``), :meth:`~rbt_arena.rules.game.Geometry.place_many` otherwise)."""
    if fast:
        arrays = board_arrays(game.geometry)
        return particle_kernels().goes_on(mover, other, cell, arrays.full, arrays.through_start, arrays.through_lines)
    return game.geometry.place_many(mover, other, cell)[1] == GOES_ON_CODE


def particle_kernels() -> Any:
    """The compiled loops' module, imported when first used (numba's import is 0.4 s)."""
    from rbt_arena.belief import particle_kernels as kernels

    return kernels


__all__ = ["COMPILED", "ModelRows", "Plans", "goes_on", "regenerate", "search"]
