"""Solved strategies as files: both seats' behaviour on a folded tree, compact, and certified again
whenever they are read.

A file holds, per seat, the behaviour probability of each sequence of the folded tree
(:mod:`rbt_arena.equilibrium.folded`) of its game, rounded to a multiple of 1/65535 and stored as
16-bit integers, with the sets the seat's own strategy never reaches left out (their behaviour is
uniform: it changes no value). The tree is not stored: it is rebuilt from the game, and the file
names the tree it was solved on (a checksum), so a file is refused on any other tree. What is read
is certified as it is read (:func:`certify`): each seat's strategy is scored by the exact best
response to it, so the bracket holds for the strategies in the file, however they were rounded.

    >>> from rbt_arena.equilibrium import folded
    >>> from rbt_arena.equilibrium.solver import Solver
    >>> from rbt_arena.rules.game import Game
    >>> tree = folded.build(Game(window=(3, 3)))
    >>> solver = Solver(tree, "dcfr"); _ = solver.run(target=1e-2)
    >>> blind, sighted = rounded(tree, *solver.averages())
    >>> lower, upper = certify(tree, blind, sighted)
    >>> lower <= 0.0 <= upper and upper - lower <= 1e-2
    True
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np

from rbt_arena.equilibrium.plans import behaviour, best_response_value, realization
from rbt_arena.equilibrium.sequence_form import GameTree, Player
from rbt_arena.errors import InvalidValue

FORMAT = "rbt-arena-strategies 1"
LEVELS = 65535
"""Behaviour probabilities are stored as multiples of ``1 / LEVELS`` (16 bits)."""


def tree_checksum(tree: GameTree) -> str:
    """A checksum of the tree's structure and payoffs (what a strategy file was solved on). The
    terminal entries count as a set (:func:`_entries_digest`): the builder's order of them is not
    part of the tree."""
    h = hashlib.sha256(tree.game.to_text().encode())
    for array in (tree.blind.first, tree.blind.parent, tree.blind.action, tree.sighted.first, tree.sighted.parent,
                  tree.sighted.action):
        h.update(np.ascontiguousarray(array, dtype=np.int64).data)
    h.update(_entries_digest(tree).to_bytes(8, "little"))
    return h.hexdigest()


_M1, _M2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)


def _mixed(z: np.ndarray) -> np.ndarray:
    """splitmix64's finaliser, elementwise (uint64 arithmetic wraps)."""
    z ^= z >> np.uint64(30)
    z *= _M1
    z ^= z >> np.uint64(27)
    z *= _M2
    z ^= z >> np.uint64(31)
    return z


def _entries_digest(tree: GameTree, part: int = 1 << 22) -> int:
    """The sum modulo 2^64 of a hash of each terminal entry (its two sequences and its payoff,
    rounded to 15 decimals): the same for the same entries in any order, a few at a time."""
    total = 0
    for lo in range(0, tree.n_leaves, part):
        z = _mixed(tree.leaf_blind[lo:lo + part].astype(np.uint64))
        z ^= tree.leaf_sighted[lo:lo + part].astype(np.uint64)
        z = _mixed(z)
        z ^= np.round(tree.leaf_value[lo:lo + part], 15).view(np.uint64)
        total += int(_mixed(z).sum(dtype=np.uint64))
    return total % (1 << 64)


def _quantised(player: Player, probs: np.ndarray) -> np.ndarray:
    """Behaviour probabilities as integers 0..LEVELS per sequence whose sets each sum to LEVELS
    (the largest remainders round up), so the rounded strategy is a strategy."""
    scaled = probs[1:] * LEVELS
    floor = np.floor(scaled).astype(np.int64)
    short = LEVELS - np.add.reduceat(floor, player.first[:-1] - 1)  # units each set still needs
    remainder = scaled - floor
    owner = player.infoset
    # Within each set, the sequences in order of their remainders, largest first: the first `short` get one more.
    order = np.lexsort((-remainder, owner))
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order)) - (player.first[owner[order]] - 1)
    floor += rank < short[owner]
    return floor


def rounded(tree: GameTree, blind_plan: np.ndarray, sighted_plan: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both seats' realization plans (a solver's averages) as the behaviour a file stores: rounded to
    multiples of ``1/LEVELS``, and uniform at the sets the seat's own plan never reaches."""
    out = []
    for player, plan in ((tree.blind, blind_plan), (tree.sighted, sighted_plan)):
        levels = _quantised(player, behaviour(player, plan))
        out.append(np.concatenate([[1.0], levels / LEVELS]))
    return out[0], out[1]


def certify(tree: GameTree, blind: np.ndarray, sighted: np.ndarray) -> tuple[float, float]:
    """The certified bracket of a pair of behaviour strategies: each one's value against its exact
    best response (``lower <= V <= upper``)."""
    return (best_response_value(tree, blind_plan=realization(tree.blind, blind)),
            best_response_value(tree, sighted_plan=realization(tree.sighted, sighted)))


def save(path: str | os.PathLike, tree: GameTree, blind: np.ndarray, sighted: np.ndarray, note: str = "") -> None:
    """Write both seats' behaviour (as :func:`rounded` gives it) to ``path``, compressed: only the
    sets each seat's own strategy reaches; and their certified bracket (:func:`certify`), which
    :func:`claimed` reads without the tree."""
    path = Path(path)
    arrays: dict[str, np.ndarray] = {"bracket": np.array(certify(tree, blind, sighted))}
    for name, player, probs in (("blind", tree.blind, blind), ("sighted", tree.sighted, sighted)):
        plan = realization(player, probs)
        reached = plan[player.parent] > 0  # per set
        levels = np.rint(probs[1:] * LEVELS).astype(np.uint16)
        arrays[f"{name}_reached"] = np.packbits(reached)
        arrays[f"{name}_levels"] = levels[np.repeat(reached, player.width)]
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            arrays.update(format=np.array(FORMAT), game=np.array(tree.game.to_text()),
                          tree=np.array(tree_checksum(tree)), note=np.array(note))
            np.savez_compressed(f, **arrays)  # type: ignore[arg-type]
        os.chmod(tmp, 0o644)  # a file to ship: readable by all, as a checkout's files are
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def claimed(path: str | os.PathLike) -> tuple[float, float, str]:
    """The bracket a file's strategies were certified with when it was written, and its note,
    without building the tree (:func:`load` and :func:`certify` check it: ``rbt value`` does)."""
    with np.load(path) as saved:
        lower, upper = (float(v) for v in saved["bracket"])
        return lower, upper, str(saved["note"])


def load(path: str | os.PathLike, tree: GameTree) -> tuple[np.ndarray, np.ndarray]:
    """Both seats' behaviour strategies from the file at ``path``, on ``tree`` (the tree it was
    solved on, or :class:`InvalidValue` naming what differs)."""
    with np.load(path) as saved:
        if str(saved["format"]) != FORMAT:
            raise InvalidValue(f"{path} is not a strategies file of this version ({FORMAT})")
        if str(saved["game"]) != tree.game.to_text() or str(saved["tree"]) != tree_checksum(tree):
            raise InvalidValue(f"{path} holds strategies of {saved['game']}'s tree, not of this tree of "
                               f"{tree.game.to_text()}")
        out = []
        for name, player in (("blind", tree.blind), ("sighted", tree.sighted)):
            reached = np.unpackbits(saved[f"{name}_reached"], count=player.n_infosets).astype(bool)
            levels = np.zeros(player.n_sequences - 1)
            levels[np.repeat(reached, player.width)] = saved[f"{name}_levels"]
            probs = levels / LEVELS
            probs[np.repeat(~reached, player.width)] = np.repeat(1.0 / player.width[~reached], player.width[~reached])
            out.append(np.concatenate([[1.0], probs]))
    return out[0], out[1]


__all__ = ["FORMAT", "LEVELS", "certify", "claimed", "load", "rounded", "save", "tree_checksum"]
