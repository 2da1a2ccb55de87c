"""The particle filter of :mod:`rbt_arena.belief.particles` over a batch of games at once: the
same particles, game by game, as :meth:`~rbt_arena.belief.particles.ParticleFilter.start` and
:meth:`~rbt_arena.belief.particles.ParticleFilter.update`, with numpy's cost per call paid once
per batch instead of once per game.

    >>> import numpy as np
    >>> from rbt_arena.belief.particles import ParticleFilter
    >>> from rbt_arena.rules.game import Game
    >>> f = ParticleFilter(Game(window=(2, 2)), n=16)
    >>> obs = [((0, 1, 3, 4), "...."), ((4, 5, 7, 8), "....")]
    >>> batch = start_many(f, [np.random.default_rng(1), np.random.default_rng(2)], obs)
    >>> one = f.start(np.random.default_rng(2), obs[1])
    >>> bool((batch[1].boards == one.boards).all())
    True

Each game draws from its own generator, in the order the one-game filter draws (the replies, then
each regeneration round, then the resampling), so a batch is the games played one by one; tests
compare the two particle by particle. The games of a batch are at the same blind turn, so their
histories have the same shape: the regeneration sampler walks their plies together, its samples
of all games in one array. The steps of a sighted ply run as one compiled loop where numba is
installed (:mod:`rbt_arena.belief.particle_kernels`), and as numpy otherwise: the same numbers
(the loop sums a row the way numpy's pairwise sum does, and the logarithms are numpy's).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from rbt_arena import jit
from rbt_arena.belief.particles import Observation, ParticleBelief, ParticleFilter, systematic
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.rules.game import GOES_ON_CODE
from rbt_arena.rules.history import window_masks
from rbt_arena.rules.kernels import board_arrays
from rbt_arena.rules.positions import position_numbers

__all__ = ["start_many", "update_many"]

COMPILED = jit.AVAILABLE
"""Whether the sampler's sighted plies run on the compiled loop (the numpy path gives the same
particles; tests compare the two)."""


def start_many(f: ParticleFilter, rngs: Sequence[np.random.Generator],
               observations: Sequence[Observation]) -> list[ParticleBelief]:
    """:meth:`ParticleFilter.start` of each game: ``rngs[i]`` is game i's own generator, and
    ``observations[i]`` its first window."""
    g = _check(rngs, len(observations))
    owns = np.zeros(g, dtype=np.int64)
    counts = np.full(g, f.n, dtype=np.int64)
    boards = np.zeros(int(counts.sum()), dtype=np.int64)
    seg = np.repeat(np.arange(g), counts)
    if not f.game.blind_first:
        boards, alive = _replies(f, rngs, owns, boards, seg, counts, f.opponent_model)
        boards, seg = boards[alive], seg[alive]
    histories = [(o,) for o in observations]
    zero = [0] * g
    return _settle(f, rngs, owns, boards, seg, histories, list(observations), zero, zero)


def update_many(f: ParticleFilter, beliefs: Sequence[ParticleBelief], rngs: Sequence[np.random.Generator],
                actions: Sequence[int], observations: Sequence[Observation]) -> list[ParticleBelief]:
    """:meth:`ParticleFilter.update` of each game: its belief, generator, the blind move and the
    next window. The beliefs must be at the same turn (histories of one length)."""
    g = _check(rngs, len(beliefs), len(actions), len(observations))
    if len({len(b.history) for b in beliefs}) > 1:
        raise ValueError("update_many takes games at the same blind turn: their histories differ in length")
    counts = np.array([len(b.boards) for b in beliefs], dtype=np.int64)
    boards = np.concatenate([b.boards for b in beliefs]) if g else np.zeros(0, dtype=np.int64)
    seg = np.repeat(np.arange(g), counts)
    moves = np.asarray(actions, dtype=np.int64)
    owns = np.array([b.own for b in beliefs], dtype=np.int64)
    moved = _goes_on(f, owns[seg], boards, moves[seg])
    owns = owns | np.left_shift(np.int64(1), moves)
    boards, seg = boards[moved], seg[moved]
    replies, alive = _replies(f, rngs, owns, boards, seg, np.bincount(seg, minlength=g), f.opponent_model)
    histories = [b.history + (a, o) for b, a, o in zip(beliefs, actions, observations)]
    return _settle(f, rngs, owns, replies[alive], seg[alive], histories, list(observations),
                   [b.regenerations for b in beliefs], [b.regenerated for b in beliefs])


def _check(rngs: Sequence[np.random.Generator], *lengths: int) -> int:
    if any(n != len(rngs) for n in lengths):
        raise ValueError(f"one generator, belief, move and window per game: got {len(rngs)} generators "
                         f"for {max(lengths)} games")
    if len({id(r) for r in rngs}) != len(rngs):
        raise ValueError("each game needs its own generator: one object given for two games would draw "
                         "their numbers in another order than game by game")
    return len(rngs)


def _uniforms(rngs: Sequence[np.random.Generator], counts: np.ndarray) -> np.ndarray:
    """``rngs[j].random(counts[j])`` of each game j, concatenated."""
    parts = [rngs[j].random(int(c)) for j, c in enumerate(counts.tolist()) if c]
    return np.concatenate(parts) if parts else np.zeros(0)


def _offsets(seg: np.ndarray, g: int) -> np.ndarray:
    return np.concatenate([[0], np.cumsum(np.bincount(seg, minlength=g))])


def _pi(f: ParticleFilter, model: str, own: np.ndarray, sighted: np.ndarray) -> np.ndarray:
    if not len(sighted):
        return np.zeros((0, f._cells))
    return f._pi_rows(model, own, sighted)


def _replies(f: ParticleFilter, rngs: Sequence[np.random.Generator], owns: np.ndarray, boards: np.ndarray,
             seg: np.ndarray, counts: np.ndarray, model: str) -> tuple[np.ndarray, np.ndarray]:
    """``ParticleFilter._replies`` of every game's boards (``seg``: each board's game)."""
    if not len(boards):
        return boards, np.zeros(0, dtype=bool)
    own = owns[seg]
    if COMPILED:
        table, rows = _model_rows(f, model, own, boards)
        arrays = board_arrays(f._geometry)
        return particle_kernels().replies(boards, own, table, rows, _uniforms(rngs, counts), arrays.full,
                                          arrays.through_start, arrays.through_lines)
    cdf = np.cumsum(_pi(f, model, own, boards), axis=1)
    u = _uniforms(rngs, counts) * cdf[:, -1]
    cells = np.minimum((cdf <= u[:, None]).sum(axis=1), f._cells - 1)
    result = f._geometry.place_many(boards, own, cells)[1]
    return boards | np.left_shift(np.int64(1), cells), (result == GOES_ON_CODE) & (cdf[:, -1] > 0)


def _settle(f: ParticleFilter, rngs: Sequence[np.random.Generator], owns: np.ndarray, boards: np.ndarray,
            seg: np.ndarray, histories: list[tuple], observations: list[Observation], regenerations: list[int],
            regenerated: list[int]) -> list[ParticleBelief]:
    """``ParticleFilter._settle`` of every game."""
    g, n = len(rngs), f.n
    masks = np.array([window_masks(f.game, o) for o in observations], dtype=np.int64)
    window, own_shown, shown = masks.reshape(g, 3).T
    looked = np.array([bool(o[0]) for o in observations], dtype=bool)
    fits = (owns & window) == own_shown
    keep = ~looked[seg] | (fits[seg] & ((boards & window[seg]) == shown[seg]))
    boards, seg = boards[keep], seg[keep]
    off = _offsets(seg, g)
    kept = np.diff(off)
    need = np.flatnonzero(kept < n)
    fresh = _regenerate(f, rngs, histories, need, n - kept[need])
    # A game that kept all n particles resamples equal weights: one cdf for all of them, and
    # one uniform each (systematic's), in one search.
    whole = np.flatnonzero(kept == n)
    equal = np.full(n, 1.0 / n)
    picked = np.minimum(np.searchsorted(np.cumsum(equal / equal.sum()), (
        np.array([rngs[i].random() for i in whole.tolist()])[:, None] + np.arange(n)) / n, side="right"), n - 1)
    picks_of = dict(zip(whole.tolist(), picked.reshape(len(whole), n)))
    out = []
    for i in range(g):
        b, k = boards[off[i]:off[i + 1]], int(kept[i])
        if k == n:
            out.append(ParticleBelief(b[picks_of[i]], np.full(n, 1.0 / n), histories[i], regenerations[i],
                                      regenerated[i], int(owns[i]), f.game))
            continue
        weights = np.full(k, 1.0 / n) if k else np.zeros(0)
        regens, drawn = regenerations[i], regenerated[i]
        if k < n:
            fb, fw = fresh[i]
            weights = np.concatenate([weights, fw * ((n - k) / n)])
            b = np.concatenate([b, fb])
            regens, drawn = regens + 1, drawn + len(fb)
        weights = weights / weights.sum()
        picks = systematic(rngs[i], weights, n)
        out.append(ParticleBelief(b[picks].astype(np.int64), np.full(n, 1.0 / n), histories[i], regens, drawn,
                                  int(owns[i]), f.game))
    if f.game.is_classic and out:
        _distributions(f, owns, out)
    return out


def _distributions(f: ParticleFilter, owns: np.ndarray, beliefs: list[ParticleBelief]) -> None:
    """Each belief's :meth:`~rbt_arena.belief.particles.ParticleBelief.distribution`, all in one
    sort: the distinct (game, position number) pairs, each one's weights summed particle by
    particle in the game's order, as ``np.bincount`` sums one game's."""
    n = f.n
    mine = np.repeat(owns, n)
    sighted = np.concatenate([b.boards for b in beliefs])
    numbers = position_numbers(*((mine, sighted) if f.game.blind_first else (sighted, mine)))
    keys = np.repeat(np.arange(len(beliefs), dtype=np.int64), n) << 32 | numbers
    distinct, inverse = np.unique(keys, return_inverse=True)
    totals = np.bincount(inverse.reshape(-1), weights=np.concatenate([b.weights for b in beliefs]))
    bounds = np.searchsorted(distinct >> 32, np.arange(len(beliefs) + 1))
    states = (distinct & 0xFFFFFFFF).astype(np.int32)
    for i, b in enumerate(beliefs):
        b.__dict__["_distribution"] = states[bounds[i]:bounds[i + 1]], totals[bounds[i]:bounds[i + 1]]


def _regenerate(f: ParticleFilter, rngs: Sequence[np.random.Generator], histories: list[tuple], games: np.ndarray,
                counts: np.ndarray) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """``ParticleFilter.regenerate`` of the games ``games``, ``counts[j]`` boards for game ``games[j]``."""
    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    todo, want = games, counts
    for model in (f.opponent_model, "uniform"):
        if not len(todo):
            break
        found = _sample(f, rngs, [histories[g] for g in todo.tolist()], todo, want, model)
        missed = []
        for j, g in enumerate(todo.tolist()):
            b, w = found[j]
            if len(b):
                out[g] = b, w / w.sum()
            else:
                missed.append(j)
        todo, want = todo[missed], want[missed]
    for g, count in zip(todo.tolist(), want.tolist()):  # the true history exists: some board is consistent
        out[g] = np.full(count, f._search(histories[g]), dtype=np.int64), np.full(count, 1.0 / count)
    return out


class _Plans:
    """``particles._Plan`` of histories of one shape, as arrays: per ply, the blind move of each
    game (a blind ply) or the masks of the cells no sighted mark may take and of those the next
    window shows holding one (a sighted ply)."""

    def __init__(self, f: ParticleFilter, histories: list[tuple]) -> None:
        g = len(histories)
        t_obs = len(histories[0][0::2])
        empty = np.zeros((g, t_obs), dtype=np.int64)
        marks = np.zeros((g, t_obs), dtype=np.int64)
        moves = np.array([h[1::2] for h in histories], dtype=np.int64).reshape(g, t_obs - 1)
        sighted_mark = f._sighted_mark
        for i, h in enumerate(histories):
            for t, (window, contents) in enumerate(h[0::2]):
                for c, ch in zip(window, contents):
                    if ch == ".":
                        empty[i, t] |= 1 << c
                    elif ch == sighted_mark:
                        marks[i, t] |= 1 << c
        self.last_window = np.array([window_masks(f.game, h[-1])[0] for h in histories], dtype=np.int64)
        self.last_shown = marks[:, -1].copy()
        # what windows t.. showed empty and what the blind seat plays from move t on
        later = np.zeros((g, t_obs + 1), dtype=np.int64)
        for t in range(t_obs - 1, -1, -1):
            played = np.left_shift(np.int64(1), moves[:, t]) if t < t_obs - 1 else 0
            later[:, t] = later[:, t + 1] | empty[:, t] | played
        self.steps: list[tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]] = []
        plies = [("s", 0)] if not f.game.blind_first else []
        for t in range(t_obs - 1):
            plies += [("b", t), ("s", t + 1)]
        for kind, t in plies:
            if kind == "b":
                self.steps.append((moves[:, t], None, None))
            else:
                self.steps.append((None, later[:, t].copy(), marks[:, t].copy()))
        self.sighted = sum(1 for s in self.steps if s[0] is None)


def _sample(f: ParticleFilter, rngs: Sequence[np.random.Generator], histories: list[tuple], games: np.ndarray,
            counts: np.ndarray, model: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """``ParticleFilter._sample`` of each game ``games[j]`` (history ``histories[j]``), all
    samples of a round in one array."""
    k = len(games)
    plans = _Plans(f, histories)
    got: list[list[np.ndarray]] = [[] for _ in range(k)]
    got_w: list[list[np.ndarray]] = [[] for _ in range(k)]
    tries, have = np.zeros(k, dtype=np.int64), np.zeros(k, dtype=np.int64)
    step = _kernel_step if COMPILED else _numpy_step
    while True:
        act = np.flatnonzero((have < counts) & (tries < 100 * counts))
        if not len(act):
            break
        m = np.maximum(2 * (counts[act] - have[act]), 8)
        tries[act] += m
        seg = np.repeat(np.arange(len(act)), m)
        total_m = int(m.sum())
        # a round's draws: one rng.random(m) per sighted ply, back to back (one call, reshaped)
        rows = [rngs[int(games[a])].random(int(mm) * plans.sighted).reshape(plans.sighted, int(mm))
                for a, mm in zip(act.tolist(), m.tolist())]
        uniforms = np.concatenate(rows, axis=1) if plans.sighted else np.zeros((0, total_m))
        boards = np.zeros(total_m, dtype=np.int64)
        logw = np.zeros(total_m)
        alive = np.ones(total_m, dtype=bool)
        own_g = np.zeros(len(act), dtype=np.int64)
        s = 0
        for blind, forbidden, required in plans.steps:
            own = own_g[seg]
            if blind is not None:
                cell = blind[act][seg]
                alive &= _goes_on(f, own, boards, cell)
                own_g |= np.left_shift(np.int64(1), blind[act])
                boards = np.where(alive, boards, 0)
                continue
            assert forbidden is not None and required is not None
            boards, weighed, alive, arg = step(f, model, boards, own, alive, seg, forbidden[act], required[act],
                                               uniforms[s])
            # importance weight of this ply: model probability over sampler probability
            logw += np.where(weighed, np.log(np.where(weighed, arg, 1.0)), 0.0)
            s += 1
        ok = alive & ((boards & plans.last_window[act][seg]) == plans.last_shown[act][seg])
        weights = np.exp(logw)
        off = np.concatenate([[0], np.cumsum(m)])
        for j, a in enumerate(act.tolist()):
            mine = ok[off[j]:off[j + 1]]
            got[a].append(boards[off[j]:off[j + 1]][mine])
            got_w[a].append(weights[off[j]:off[j + 1]][mine])
            have[a] += int(mine.sum())
    out = []
    for j in range(k):
        if not have[j]:
            out.append((np.zeros(0, dtype=np.int64), np.zeros(0)))
        else:
            c = int(counts[j])
            out.append((np.concatenate(got[j])[:c], np.concatenate(got_w[j])[:c]))
    return out


def _numpy_step(f: ParticleFilter, model: str, boards: np.ndarray, own: np.ndarray, alive: np.ndarray,
                seg: np.ndarray, forbidden: np.ndarray, required: np.ndarray, u: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One sighted ply of the sampler, as ``ParticleFilter._sample`` takes it, for samples of the
    games ``seg`` (whose masks of forbidden and required cells are ``forbidden``, ``required``):
    the boards after it, which samples its weight counts for, which live on, and the
    probability in its weight."""
    m, cells = len(boards), f._cells
    bits = np.arange(cells)
    pi = np.zeros((m, cells))  # dead samples keep zero rows: nothing of theirs is used
    pi[alive] = _pi(f, model, own[alive], boards[alive])
    free = (boards | own)[:, None] >> bits & 1 == 0
    goes_on = f._geometry.place_many(boards[:, None], own[:, None], bits[None, :])[1] == GOES_ON_CODE
    allowed = (pi > 0) & goes_on & ~((forbidden[seg][:, None] >> bits & 1) == 1)
    forced = ((required[seg][:, None] >> bits & 1) == 1) & free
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
    return np.where(after, boards | np.left_shift(np.int64(1), chosen_cells), 0), alive, after, arg


def _kernel_step(f: ParticleFilter, model: str, boards: np.ndarray, own: np.ndarray, alive: np.ndarray,
                 seg: np.ndarray, forbidden: np.ndarray, required: np.ndarray, u: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_numpy_step` as one compiled loop."""
    live = np.flatnonzero(alive)
    rows = np.zeros(len(boards), dtype=np.int64)
    table, rows[live] = _model_rows(f, model, own[live], boards[live])
    arrays = board_arrays(f._geometry)
    return particle_kernels().sighted_step(boards, own, alive, table, rows, seg, forbidden, required, u,
                                           arrays.full, arrays.through_start, arrays.through_lines)


def _goes_on(f: ParticleFilter, mover: np.ndarray, other: np.ndarray, cell: np.ndarray) -> np.ndarray:
    """Whether each move leaves its game going on (:meth:`~rbt_arena.rules.game.Geometry.place_many`)."""
    if COMPILED:
        arrays = board_arrays(f._geometry)
        return particle_kernels().goes_on(mover, other, cell, arrays.full, arrays.through_start, arrays.through_lines)
    return f._geometry.place_many(mover, other, cell)[1] == GOES_ON_CODE


def _model_rows(f: ParticleFilter, model: str, own: np.ndarray, sighted: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The model's reply distributions at the boards as a table and each board's row in it: on
    3x3 the model's whole table by position number, beyond the boards' own rows."""
    if f.game.is_classic:
        x, o = (own, sighted) if f.game.blind_first else (sighted, own)
        return policy_table(model), position_numbers(x, o) if len(sighted) else np.zeros(0, dtype=np.int64)
    table = _pi(f, model, own, sighted)
    return (table if len(table) else np.zeros((1, f._cells))), np.arange(len(sighted))


def particle_kernels() -> Any:
    """The compiled loops' module, imported when first used (numba's import is 0.4 s)."""
    from rbt_arena.belief import particle_kernels as kernels

    return kernels
