"""The full game tree of RBT in sequence form: what an equilibrium solver works on.

Every history is followed: each window placement the chance player draws, each move of the blind
seat onto a cell it does not know to be occupied (a move onto its own mark or onto a sighted mark
it has seen loses at once, so it is dominated), each move of the sighted seat onto an empty cell. A
player's *sequence* is the list of its (information set, action) pairs along a history; the tree
is stored as those sequences and one payoff entry per terminal history:

- the blind seat's information set is its own moves and every window it saw (placement and the
  marks in it); placements showing the same cells are one observation;
- the sighted seat's information set is the sequence of all moves (it sees the board and every
  move, never a window).

The tree is built a turn at a time on arrays, from the position tables of
:mod:`rbt_arena.rules.positions` (the rules live there). :meth:`GameTree.payoff` is the sequence-form
payoff matrix ``A``: the blind seat's expected return is ``x @ A @ y`` for realization plans
``x`` and ``y``.

    >>> tree = GameTree.build(Game(window=(3, 3)))
    >>> tree.blind.n_sequences, tree.sighted.n_sequences, tree.n_leaves
    (291682, 258265, 255168)
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from functools import cache, cached_property
from typing import overload

import numpy as np

from rbt_arena import memo
from rbt_arena.errors import NotEvaluable
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.positions import (
    CHILD,
    DRAWS,
    EMPTY_CELLS,
    FULL,
    GOES_ON,
    ILLEGAL,
    O_MASK,
    RESULT,
    WINS,
    X_MASK,
)

MAX_LEAVES = 40_000_000
"""The largest tree :meth:`GameTree.build` makes (31 million leaves take 3.8 GB at the peak)."""


@dataclass(frozen=True)
class Player:
    """One seat's sequences. Sequence 0 is the empty one; sequence ``s > 0`` is action
    ``action[s - 1]`` at information set ``infoset[s - 1]``. Information set ``i`` is reached by
    the seat's sequence ``parent[i]`` and has its actions' sequences at ``first[i]`` to
    ``first[i + 1] - 1``; ``depth[i]`` is the number of the seat's moves before it. The sighted
    seat knows the position at each of its information sets: ``position[i]`` (-1 for the blind
    seat, which does not)."""

    parent: np.ndarray
    first: np.ndarray
    action: np.ndarray
    infoset: np.ndarray
    depth: np.ndarray
    position: np.ndarray

    @property
    def n_infosets(self) -> int:
        return len(self.parent)

    @property
    def n_sequences(self) -> int:
        return len(self.action) + 1

    @cached_property
    def width(self) -> np.ndarray:
        """The number of actions (sequences) of each information set."""
        return np.diff(self.first)

    @cached_property
    def blocks(self) -> list[tuple[int, int, int, int]]:
        """Per depth: (first set, end set, first sequence, end sequence). The sets of a depth are
        numbered together (one turn of the builder), and so are their sequences."""
        found = []
        for d in range(int(self.depth.max()) + 1 if self.n_infosets else 0):
            sets = np.flatnonzero(self.depth == d)
            lo, hi = int(sets[0]), int(sets[-1]) + 1
            assert hi - lo == len(sets), "the sets of a depth are numbered together"
            found.append((lo, hi, int(self.first[lo]), int(self.first[hi])))
        return found

    def add_to_parents(self, i: int, value: np.ndarray, per_set: np.ndarray) -> None:
        """``value[parent of set] += per_set`` for the sets of depth block ``i``: their parents are
        the sequences of block ``i - 1`` (the empty sequence for block 0), so one bincount."""
        lo, hi = self.blocks[i][:2]
        if i == 0:
            value[0] += per_set.sum()
            return
        s, e = self.blocks[i - 1][2:]
        value[s:e] += np.bincount(self.parent[lo:hi] - s, weights=per_set, minlength=e - s)

    def sequence(self, infoset: int, action: int) -> int:
        """The sequence of ``action`` at ``infoset`` (-1 if it is not one of its actions)."""
        lo, hi = int(self.first[infoset]), int(self.first[infoset + 1])
        hits = np.flatnonzero(self.action[lo - 1:hi - 1] == action)
        return lo + int(hits[0]) if len(hits) else -1


@dataclass(frozen=True)
class GameTree:
    """The sequence form of ``game``: both seats' sequences and the payoff entries ``(blind
    sequence, sighted sequence, chance probability x blind seat's return)``, one per terminal
    history. ``blind_keys`` and ``sighted_keys`` name the information sets in order (see
    :meth:`blind_infoset` and :meth:`sighted_infoset`)."""

    game: Game
    blind: Player
    sighted: Player
    leaf_blind: np.ndarray
    leaf_sighted: np.ndarray
    leaf_value: np.ndarray
    blind_keys: np.ndarray
    sighted_keys: np.ndarray

    @property
    def n_leaves(self) -> int:
        return len(self.leaf_value)

    @classmethod
    def build(cls, game: Game, max_leaves: int = MAX_LEAVES) -> GameTree:
        """The tree of ``game``: :class:`~rbt_arena.errors.UnsupportedGame` unless the board is
        3x3 with k=3, :class:`NotEvaluable` if it has more than ``max_leaves`` terminal histories
        (counted first, by :func:`size`)."""
        game.require_classic("the equilibrium solver")
        leaves = size(game)[0]
        if leaves > max_leaves:
            raise NotEvaluable(f"the game tree of {game.describe()} has {leaves:,} terminal histories, over the "
                               f"equilibrium solver's {max_leaves:,}")
        return _Builder(game).run()

    def payoff(self):  # -> scipy.sparse.csr_array
        """The payoff matrix ``A`` (blind sequences x sighted sequences) as a scipy sparse array."""
        from scipy import sparse

        shape = (self.blind.n_sequences, self.sighted.n_sequences)
        return sparse.csr_array((self.leaf_value, (self.leaf_blind, self.leaf_sighted)), shape=shape)

    def blind_infoset(self, sequence: int, cells: tuple[int, ...], seen: int) -> int:
        """The blind information set after its sequence ``sequence`` and a window on ``cells``
        that shows the sighted marks ``seen`` (a cell mask); -1 if the tree has none."""
        group = _groups(self.game)[0].index(tuple(cells))
        return _find(self.blind_keys, int(_blind_code(np.int64(sequence), np.int64(group), np.int64(seen))))

    def sighted_infoset(self, sequence: int, blind_move: int | None) -> int:
        """The sighted information set after its sequence ``sequence`` and the blind seat's move
        since (None if there was none: the sighted seat's first turn); -1 if the tree has none."""
        return _find(self.sighted_keys, sequence * 10 + (-1 if blind_move is None else blind_move) + 1)

    # --- a game played on the tree (a folded tree adds frames: rbt_arena.equilibrium.folded) -------

    def enter(self, seat: Seat, sequence: int, frame: int, seen: tuple[tuple[int, ...], int] | int | None,
              known: int = 0) -> tuple[int, int]:
        """The information set ``seat`` reaches after its sequence ``sequence`` and what it learnt
        since (the blind seat: a window's cells and the sighted marks in them; the sighted seat:
        the blind seat's move, None before there was one), with its frame (here always 0, the
        identity); (-1, 0) if the tree has none. ``known`` (the cells the blind seat knew to be
        occupied) matters on a folded tree only."""
        if seat is Seat.BLIND:
            assert isinstance(seen, tuple)
            return self.blind_infoset(sequence, *seen), 0
        assert not isinstance(seen, tuple)
        return self.sighted_infoset(sequence, seen), 0

    def play(self, seat: Seat, infoset: int, frame: int, cell: int) -> tuple[int, int]:
        """The sequence of ``cell`` at ``seat``'s ``infoset`` and its frame; (-1, 0) if the cell is
        not one of the set's actions."""
        return (self.blind if seat is Seat.BLIND else self.sighted).sequence(infoset, cell), 0

    def distribution(self, seat: Seat, infoset: int, frame: int, probs: np.ndarray) -> np.ndarray:
        """The behaviour ``probs`` at ``seat``'s ``infoset`` as a distribution over the cells."""
        player = self.blind if seat is Seat.BLIND else self.sighted
        lo, hi = int(player.first[infoset]), int(player.first[infoset + 1])
        cells = np.zeros(9)
        cells[player.action[lo - 1:hi - 1]] = probs[lo:hi]
        return cells


def _find(keys: np.ndarray, key: int) -> int:
    at = int(np.searchsorted(keys, key))
    return at if at < len(keys) and keys[at] == key else -1


@overload
def known_content(known: int, sighted_moved: bool) -> int: ...
@overload
def known_content(known: np.ndarray, sighted_moved: np.ndarray) -> np.ndarray: ...
def known_content(known: int | np.ndarray, sighted_moved: bool | np.ndarray) -> int | np.ndarray:
    """The cells whose content the blind seat knows: those it knows to be occupied (``known``),
    and, before the sighted seat's first move, every cell (the board is empty). A window that shows
    only these tells it nothing (:func:`rbt_arena.equilibrium.folded.build` merges such windows).
    Elementwise on arrays; on a scalar without numpy (:func:`size` asks it at every node)."""
    if isinstance(sighted_moved, np.ndarray):
        return np.where(sighted_moved, known, FULL)
    return known if sighted_moved else FULL


@memo.function("game tree sizes")  # the bots' checks and rbt value ask for it often; 0.2-1 s a game
def size(game: Game, merge: bool = False) -> tuple[int, int, int]:
    """``(terminal histories, blind decision nodes, sighted decision nodes)`` of ``game``'s tree,
    counted without building it (a memoised recursion on the position and the cells the blind seat
    knows to be occupied, which is all the rest of a history depends on for counting). Placements
    that show the same cells are one chance outcome, as in the tree; with ``merge``, so are all
    those that show only cells the blind seat knows to be occupied, as in the folded tree
    (:func:`rbt_arena.equilibrium.folded.build`).

        >>> size(Game(window=(3, 3)))
        (255168, 180361, 114417)
    """
    masks = [sum(1 << c for c in cells) for cells in _groups(game)[0]]
    theirs = (O_MASK if game.mark(Seat.BLIND) == "X" else X_MASK).tolist()  # the sighted marks, per position
    result, child, empty = RESULT.tolist(), CHILD.tolist(), EMPTY_CELLS.tolist()

    def add(a: tuple[int, int, int], b: tuple[int, int, int]) -> tuple[int, int, int]:
        return a[0] + b[0], a[1] + b[1], a[2] + b[2]

    @cache
    def moves(position: int, seen: int) -> tuple[int, int, int]:
        """The blind seat's decision node after a window: ``seen``, the cells it knows occupied."""
        found = (0, 1, 0)
        for a in range(9):
            if seen >> a & 1:
                continue  # known to be occupied: it never plays there
            if result[position][a] != GOES_ON:
                found = add(found, (1, 0, 0))  # illegal, a win or a full board
                continue
            found = add(found, sighted(child[position][a], seen | 1 << a))
        return found

    @cache
    def blind(position: int, known: int) -> tuple[int, int, int]:
        found, blank = (0, 0, 0), False
        certain = known_content(known, position != 0)  # the empty board: no sighted move yet
        for mask in masks:  # a window is drawn, then the blind seat moves
            if merge and not mask & ~certain:  # it tells nothing
                if blank:
                    continue  # the same observation as the first such window
                blank = True
            found = add(found, moves(position, known | theirs[position] & mask))
        return found

    @cache
    def sighted(position: int, known: int) -> tuple[int, int, int]:
        found = (0, 0, 1)
        for c in range(9):
            if not empty[position][c]:
                continue
            found = add(found, (1, 0, 0) if result[position][c] != GOES_ON else blind(child[position][c], known))
        return found

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10_000))
    try:
        return blind(0, 0) if game.blind_first else sighted(0, 0)
    finally:
        sys.setrecursionlimit(limit)


@memo.function("placement groups")  # the equilibrium bot asks at every window
def _groups(game: Game) -> tuple[list[tuple[int, ...]], np.ndarray, np.ndarray]:
    """The distinct placements' cells, each one's cell mask and its chance probability."""
    cells: list[tuple[int, ...]] = []
    weight: list[float] = []
    for place in game.placements:
        if tuple(place) in cells:
            weight[cells.index(tuple(place))] += 1
        else:
            cells.append(tuple(place))
            weight.append(1)
    masks = np.array([sum(1 << c for c in place) for place in cells], dtype=np.int64)
    masks.flags.writeable = False
    return cells, masks, np.array(weight) / len(game.placements)


def _blind_code(parent: np.ndarray, group: np.ndarray, o_mask: np.ndarray) -> np.ndarray:
    """One int64 per (parent sequence, observation): the sort key of the blind information sets."""
    return (parent * 64 + group) * 512 + o_mask


class _Builder:
    """Builds a :class:`GameTree` a turn at a time. A frontier node holds its position, the cells
    the blind seat knows to be occupied, both seats' last sequences and its chance probability."""

    def __init__(self, game: Game) -> None:
        self.game = game
        self.cells, self.masks, self.weights = _groups(game)
        self.sighted_marks = O_MASK if game.mark(Seat.BLIND) == "X" else X_MASK
        self.seqs: dict[Seat, list[tuple[np.ndarray, np.ndarray]]] = {Seat.BLIND: [], Seat.SIGHTED: []}
        self.sets: dict[Seat, list[tuple[np.ndarray, ...]]] = {Seat.BLIND: [], Seat.SIGHTED: []}
        self.n_seq = {Seat.BLIND: 1, Seat.SIGHTED: 1}
        self.n_set = {Seat.BLIND: 0, Seat.SIGHTED: 0}
        self.leaves: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.keys: dict[Seat, list[np.ndarray]] = {Seat.BLIND: [], Seat.SIGHTED: []}

    def run(self) -> GameTree:
        one = np.zeros(1, dtype=np.int64)
        node = {"pos": one, "known": one, "bseq": one, "sseq": one, "last": one - 1, "chance": np.ones(1)}
        seat = self.game.first
        depth = 0
        while len(node["pos"]):
            node = self.blind_turn(node, depth) if seat is Seat.BLIND else self.sighted_turn(node, depth)
            if seat is not self.game.first:
                depth += 1
            seat = seat.other
        leaf_blind, leaf_sighted, leaf_value = (np.concatenate(parts) for parts in zip(*self.leaves))
        return GameTree(self.game, self.player(Seat.BLIND), self.player(Seat.SIGHTED), leaf_blind, leaf_sighted,
                        leaf_value, np.concatenate(self.keys[Seat.BLIND]), np.concatenate(self.keys[Seat.SIGHTED]))

    def player(self, seat: Seat) -> Player:
        parent, depth, position = (np.concatenate(a) for a in zip(*self.sets[seat]))
        infoset, action = (np.concatenate(a) for a in zip(*self.seqs[seat]))
        first = np.searchsorted(infoset, np.arange(len(parent) + 1)) + 1
        return Player(parent, first, action, infoset, depth, position)

    def number(self, seat: Seat, keys: np.ndarray, parent: np.ndarray, depth: int, allowed: np.ndarray,
               pos: np.ndarray) -> np.ndarray:
        """Number the distinct ``keys`` (in sorted order) as new information sets of ``seat`` and
        their allowed actions as its new sequences; returns ``seq[node, action]`` (-1: not allowed)."""
        order = np.argsort(keys, kind="stable")
        sorted_keys = keys[order]
        new = np.ones(len(keys), dtype=bool)
        new[1:] = sorted_keys[1:] != sorted_keys[:-1]
        local = np.empty(len(keys), dtype=np.int64)
        local[order] = np.cumsum(new) - 1
        firsts = order[new]
        start = self.n_set[seat]
        self.n_set[seat] += len(firsts)
        known = pos[firsts] if seat is Seat.SIGHTED else np.full(len(firsts), -1, dtype=np.int64)
        self.sets[seat].append((parent[firsts], np.full(len(firsts), depth, dtype=np.int64), known))
        self.keys[seat].append(sorted_keys[new])  # increasing across turns too: parents grow
        # every node of an information set allows the same actions, so its first node says which
        per_set = allowed[firsts]
        count = per_set.sum(axis=1)
        offset = np.concatenate([[0], np.cumsum(count)[:-1]]) + self.n_seq[seat]
        set_index, act = np.nonzero(per_set)
        self.seqs[seat].append((set_index + start, act.astype(np.int64)))
        self.n_seq[seat] += int(count.sum())
        rank = np.cumsum(per_set, axis=1) - 1
        return np.where(allowed, offset[local][:, None] + rank[local], -1)

    def leaf(self, bseq: np.ndarray, sseq: np.ndarray, value: np.ndarray) -> None:
        self.leaves.append((bseq, sseq, value))

    def blind_turn(self, node: dict[str, np.ndarray], depth: int) -> dict[str, np.ndarray]:
        n, g = len(node["pos"]), len(self.cells)
        pick = np.repeat(np.arange(n), g)
        group = np.tile(np.arange(g), n)
        pos = node["pos"][pick]
        seen = self.sighted_marks[pos] & self.masks[group]
        known = node["known"][pick] | seen
        keys = _blind_code(node["bseq"][pick], group, seen)
        allowed = (known[:, None] >> np.arange(9) & 1) == 0
        seq = self.number(Seat.BLIND, keys, node["bseq"][pick], depth, allowed, pos)
        chance = node["chance"][pick] * self.weights[group]
        row, act = np.nonzero(allowed)
        result = RESULT[pos[row], act]
        bseq, sseq, p = seq[row, act], node["sseq"][pick][row], chance[row]
        for code, value in ((WINS, 1.0), (DRAWS, 0.0), (ILLEGAL, -1.0)):
            hit = result == code
            self.leaf(bseq[hit], sseq[hit], p[hit] * value)
        on = result == GOES_ON
        r = row[on]
        return {"pos": CHILD[pos[r], act[on]].astype(np.int64), "known": known[r] | (1 << act[on]),
                "bseq": bseq[on], "sseq": sseq[on], "last": act[on], "chance": p[on]}

    def sighted_turn(self, node: dict[str, np.ndarray], depth: int) -> dict[str, np.ndarray]:
        pos = node["pos"]
        keys = node["sseq"] * 10 + node["last"] + 1  # every move so far: its last sequence and the blind move since
        seq = self.number(Seat.SIGHTED, keys, node["sseq"], depth, EMPTY_CELLS[pos], pos)
        row, act = np.nonzero(seq >= 0)
        result = RESULT[pos[row], act]
        bseq, sseq, p = node["bseq"][row], seq[row, act], node["chance"][row]
        for code, value in ((WINS, -1.0), (DRAWS, 0.0)):
            hit = result == code
            self.leaf(bseq[hit], sseq[hit], p[hit] * value)
        on = result == GOES_ON
        r = row[on]
        return {"pos": CHILD[pos[r], act[on]].astype(np.int64), "known": node["known"][r], "bseq": bseq[on],
                "sseq": sseq[on], "last": np.full(int(on.sum()), -1, dtype=np.int64), "chance": p[on]}


__all__ = ["MAX_LEAVES", "GameTree", "Player", "known_content", "size"]
