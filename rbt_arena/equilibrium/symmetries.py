"""The symmetries of the board that keep a game's windows, as tables: what the folded sequence
form (:mod:`rbt_arena.equilibrium.folded`) maps histories, information sets and actions with.

    >>> from rbt_arena.rules.game import Game
    >>> group = Symmetries.of(Game(window=(2, 2)))
    >>> group.n, int(group.cell[1, 0]) != 0, inverse_of(group, 0)
    (8, True, 0)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from rbt_arena.equilibrium.sequence_form import _groups
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import mask_permutation, position_permutation, window_symmetries

_BIG = np.int64(1) << 62  # larger than any code: a symmetry outside the coset never wins a minimum


@dataclass(frozen=True)
class Symmetries:
    """A group of board symmetries as tables (element 0 is the identity): ``cell[k, c]`` is the
    image of cell ``c`` under element ``k``, ``mask[k, m]`` of a cell mask, ``group[k, p]`` of
    window placement group ``p`` (the last column: the window that tells nothing, kept by all),
    ``position[k, i]`` of position ``i``; ``compose[a, b]`` is the
    element "``b``, then ``a``". A set of elements is a bit mask over their indices."""

    perms: tuple[tuple[int, ...], ...]
    cell: np.ndarray
    mask: np.ndarray
    group: np.ndarray
    position: np.ndarray
    compose: np.ndarray

    @classmethod
    def of(cls, game: Game, perms: tuple[tuple[int, ...], ...] | None = None) -> Symmetries:
        """The group of ``game`` (:func:`window_symmetries`), or the subgroup ``perms`` of it."""
        perms = window_symmetries(game) if perms is None else perms
        assert perms[0] == tuple(range(9)), "the identity comes first"
        cells = _groups(game)[0]
        index = {frozenset(c): i for i, c in enumerate(cells)}
        group = np.array([[index[frozenset(g[c] for c in place)] for place in cells] for g in perms], dtype=np.int64)
        group = np.c_[group, np.full(len(perms), len(cells))]  # the window that tells nothing stays itself
        at = {g: k for k, g in enumerate(perms)}
        compose = np.array([[at[tuple(a[b[c]] for c in range(9))] for b in perms] for a in perms], dtype=np.int64)
        return cls(perms, np.array(perms, dtype=np.int64),
                   np.array([mask_permutation(g) for g in perms], dtype=np.int64), group,
                   np.stack([position_permutation(g) for g in perms]).astype(np.int64), compose)

    @property
    def n(self) -> int:
        return len(self.perms)

    @cached_property
    def everything(self) -> int:
        return (1 << self.n) - 1

    def members(self, sets: np.ndarray) -> list[tuple[int, np.ndarray]]:
        """For each element ``k``: whether it is in each of the sets ``sets`` (bit masks)."""
        return [(k, (sets >> k & 1).astype(bool)) for k in range(self.n)]

    def smallest(self, sets: np.ndarray, frames: np.ndarray, image) -> tuple[np.ndarray, np.ndarray]:
        """For each row: over the elements ``t ∘ frame`` with ``t`` in its set, the smallest
        ``image(element)`` (an int64 code per row) and the first element that gives it."""
        best = np.full(len(sets), _BIG, dtype=np.int64)
        arg = np.zeros(len(sets), dtype=np.int64)
        for t, inside in self.members(sets):
            g = self.compose[t, frames]
            code = np.where(inside, image(g), _BIG)
            better = code < best
            best, arg = np.where(better, code, best), np.where(better, g, arg)
        return best, arg

    def fixing(self, sets: np.ndarray, image) -> np.ndarray:
        """For each row, the elements ``u`` of its set with ``image(u)`` true: with ``sets`` the
        stabilisers of canonical forms and ``image(u)`` whether ``u`` keeps the element they are
        extended by, the stabilisers of the extended forms."""
        out = np.zeros(len(sets), dtype=np.int64)
        for u, inside in self.members(sets):
            out |= np.where(inside & image(u), 1 << u, 0)
        return out

    def orbits(self, sets: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each row's cell ``actions[i]`` (-1: none): the smallest cell of its orbit under the
        row's set of elements, and the orbit's size."""
        low = actions.copy()
        fixed = np.zeros(len(sets), dtype=np.int64)
        count = np.zeros(len(sets), dtype=np.int64)
        for k, inside in self.members(sets):
            image = np.where(actions >= 0, self.cell[k, np.maximum(actions, 0)], -1)
            low = np.where(inside, np.minimum(low, image), low)
            fixed += inside & (image == actions)
            count += inside
        return low, count // np.maximum(fixed, 1)


def inverse_of(sym: Symmetries, k: int) -> int:
    """The element that undoes element ``k``."""
    return int(np.flatnonzero(sym.compose[:, k] == 0)[0])


__all__ = ["Symmetries", "inverse_of"]
