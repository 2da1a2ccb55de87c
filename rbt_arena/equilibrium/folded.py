"""The sequence form folded by the board's symmetries: the same game value from a tree several
times smaller.

A symmetry ``g`` of the board that maps the game's set of window placements onto itself
(:func:`rbt_arena.rules.positions.window_symmetries`: 8 for a square window on 3x3, 4 for 2x1
and 3x1) maps histories to histories, each seat's information sets to its information sets,
and keeps chance's probabilities and the payoffs. A zero-sum game has an equilibrium whose
strategies are symmetric (average any equilibrium over the group), and a symmetric strategy's
best response can be taken symmetric too (the average of the best responses' images is one). So
the game's value, and every certificate, may be computed over symmetric strategies only, which
live on the *orbits* of sequences. This module builds that folded game as an ordinary
:class:`~rbt_arena.equilibrium.sequence_form.GameTree`, so that the LP, CFR+ and the exact best
responses run on it unchanged:

- a **history** is kept once per orbit: a node expands only one action (or window placement) of
  each orbit of its stabiliser (the symmetries that fix its history), with the orbit's size as
  its weight;
- a seat's **information set** is kept once per orbit, in a canonical form: the smallest image,
  element by element, of its content (the blind seat's windows and moves, the sighted seat's
  moves). Each node carries its *frame*, a symmetry that takes its own information set to the
  canonical one, and the set's stabiliser (the symmetries that fix the canonical form), so the
  next set's canonical form is found from the last one's: the frames that keep it are the
  stabiliser times the frame, and the next element is the smallest image under those;
- an information set's **actions** are the orbits of its stabiliser on its allowed cells; a
  sequence stands for an orbit of ``m`` actions, each of which a symmetric strategy plays with a
  ``1/m`` share of the orbit's probability. With ``c(s)``, the product of those ``1/m`` along the
  sequence ``s``, a symmetric realization plan is ``c(s)`` times a realization plan of the folded
  seat, so each terminal entry carries ``c`` of its two sequences in its payoff.

A window that shows only cells whose content the blind seat knows (its own marks, the sighted
marks it has seen, and any cell of the empty board before the sighted seat's first move) tells it
nothing: which of those windows was drawn is independent of everything else, and the sighted seat
never sees it, so the blind seat could draw it itself. The folded tree makes all of them one
observation, with their chances added (``merge``). That keeps the value, and every best response
(a strategy that ignores such a window is a strategy of the game, and a best response may ignore
it), and it removes most of the tree where windows are small: the 1x1 window, blind first, has
31.8 billion terminal histories, 1.3 billion once they are merged, and about 165 million folded.

With the trivial group (a window whose placements no symmetry keeps) and ``merge=False`` this is
exactly :meth:`GameTree.build`'s tree, array for array (the tests check it).

    >>> from rbt_arena.rules.game import Game
    >>> tree = build(Game(window=(3, 3)))
    >>> tree.n_leaves, GameTree.build(Game(window=(3, 3))).n_leaves   # 8 symmetries
    (31896, 255168)
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from rbt_arena.equilibrium.sequence_form import MAX_LEAVES, GameTree, Player, _find, _groups, known_content, size
from rbt_arena.equilibrium.symmetries import Symmetries, inverse_of
from rbt_arena.errors import NotEvaluable
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.positions import (
    CHILD,
    DRAWS,
    EMPTY_CELLS,
    GOES_ON,
    ILLEGAL,
    O_MASK,
    RESULT,
    WINS,
    X_MASK,
)

_POPCOUNT = np.array([bin(m).count("1") for m in range(256)], dtype=np.int64)  # of a set of at most 8 elements


@dataclass(frozen=True)
class FoldedTree(GameTree):
    """A folded :class:`GameTree` and what maps it back to the game: the group, each sequence's
    stabiliser (a bit mask over the group's elements) and its share ``c(s)`` (the product of
    ``1/m`` along it, ``m`` the size of each action's orbit). A symmetric strategy plays a
    folded sequence ``s`` with behaviour probability ``m(s)`` times that of each of its actions,
    where ``m(s) = c(parent) / c(s)``."""

    symmetries: Symmetries
    blind_stab: np.ndarray
    sighted_stab: np.ndarray
    blind_share: np.ndarray
    sighted_share: np.ndarray
    blind_set_stab: np.ndarray
    sighted_set_stab: np.ndarray
    merged: bool = False
    """Whether the windows that tell the blind seat nothing are one observation (:func:`build`'s
    ``merge``; :func:`~rbt_arena.equilibrium.sequence_form.known_content`)."""

    # --- a game played on the folded tree: each seat's information set and its frame -----------

    def enter(self, seat: Seat, sequence: int, frame: int, seen: tuple[tuple[int, ...], int] | int | None,
              known: int = 0) -> tuple[int, int]:
        """The information set ``seat`` reaches after its sequence ``sequence`` (in ``frame``) and
        what it learnt since: the blind seat a window (its cells and the sighted marks in them;
        ``known``, the cells it knew to be occupied before it), the sighted seat the blind seat's
        move (None before there was one). Returns the set and the frame that takes the seat's own
        information set to it; (-1, 0) if the tree has none.
        (The builder's step for one history: :meth:`Symmetries.smallest` over the sequence's frames.)"""
        sym = self.symmetries
        stab = np.array([(self.blind_stab if seat is Seat.BLIND else self.sighted_stab)[sequence]])
        if seat is Seat.BLIND:
            assert isinstance(seen, tuple)
            cells = _groups(self.game)[0]
            group, marks = cells.index(tuple(seen[0])), seen[1]
            certain = known_content(known, sequence != 0 or not self.game.blind_first)
            if self.merged and not sum(1 << c for c in seen[0]) & ~certain:
                group, marks = len(cells), 0  # a window that tells nothing
            code, frames = sym.smallest(stab, np.array([frame]),
                                        lambda g: sym.group[g, group] * 512 + sym.mask[g, marks])
            found = _find(self.blind_keys, sequence * 64 * 512 + int(code[0]))
        else:
            assert not isinstance(seen, tuple)
            code, frames = sym.smallest(stab, np.array([frame]),
                                        lambda g: np.full(len(g), -1) if seen is None else sym.cell[g, seen])
            found = _find(self.sighted_keys, sequence * 10 + int(code[0]) + 1)
        return (found, int(frames[0])) if found >= 0 else (-1, 0)

    def play(self, seat: Seat, infoset: int, frame: int, cell: int) -> tuple[int, int]:
        """The sequence of ``cell`` at ``seat``'s information set ``infoset`` (in ``frame``) and its
        frame; (-1, 0) if the cell is not one of the set's actions."""
        sym, player = self.symmetries, self.blind if seat is Seat.BLIND else self.sighted
        stab = np.array([(self.blind_set_stab if seat is Seat.BLIND else self.sighted_set_stab)[infoset]])
        best, frames = sym.smallest(stab, np.array([frame]), lambda g: sym.cell[g, cell])
        sequence = player.sequence(infoset, int(best[0]))
        return (sequence, int(frames[0])) if sequence >= 0 else (-1, 0)

    def distribution(self, seat: Seat, infoset: int, frame: int, probs: np.ndarray) -> np.ndarray:
        """The behaviour ``probs`` (per folded sequence) at ``seat``'s information set ``infoset``
        in ``frame``, as a distribution over the board's cells: each cell gets its orbit's
        probability over the orbit's size."""
        sym, player = self.symmetries, self.blind if seat is Seat.BLIND else self.sighted
        share = self.blind_share if seat is Seat.BLIND else self.sighted_share
        lo, hi = int(player.first[infoset]), int(player.first[infoset + 1])
        stab = int((self.blind_set_stab if seat is Seat.BLIND else self.sighted_set_stab)[infoset])
        back = inverse_of(sym, frame)
        out = np.zeros(9)
        parent = share[player.parent[infoset]]
        for s in range(lo, hi):
            rep, m = int(player.action[s - 1]), parent / share[s]
            orbit = {int(sym.cell[t, rep]) for t in range(sym.n) if stab >> t & 1}  # canonical cells
            for canonical in orbit:  # back to the game's cells: the frame's inverse
                out[int(sym.cell[back, canonical])] = probs[s] / m
        return out

    def multiplicity(self, seat: Seat) -> np.ndarray:
        """``m(s)`` of each of ``seat``'s sequences (1 for the empty one): how many of the game's
        actions the sequence's action stands for."""
        player, share = (self.blind, self.blind_share) if seat is Seat.BLIND else (self.sighted, self.sighted_share)
        parent_share = share[player.parent[player.infoset]]
        return np.concatenate([[1.0], np.rint(parent_share / share[1:])])


CHUNK = 1 << 16
"""The most frontier nodes a turn of the builder expands at once (more when one sequence has more):
its temporaries stay a few hundred MB whatever the tree's size."""
_FRONTIER = {"pos": np.int16, "known": np.int16, "hstab": np.int16, "bseq": np.int32, "bframe": np.int8,
             "sseq": np.int32, "sframe": np.int8, "last": np.int8, "weight": np.float64}
"""How the frontier is kept between turns (25 bytes a node); a turn computes on int64."""


def _compact(node: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    assert all(len(node[k]) == 0 or node[k].max() < 2**31 for k in ("bseq", "sseq")), "sequences fit int32"
    return {name: node[name].astype(dtype) for name, dtype in _FRONTIER.items()}


def _wide(node: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {name: values if name == "weight" else values.astype(np.int64) for name, values in node.items()}


def _chunks(node: dict[str, np.ndarray], key: str, size: int) -> Iterator[dict[str, np.ndarray]]:
    """The frontier in parts of about ``size`` nodes, each a range of the sequences ``node[key]``,
    in increasing order: the information sets a turn numbers are named by those sequences first,
    so numbering the parts one after the other numbers them as the whole frontier at once would."""
    seq = node[key]
    if len(seq) <= size:
        yield node
        return
    width = max(1, (int(seq.max()) + 1) >> 16)  # a histogram of 65,536 ranges of sequences
    counts = np.cumsum(np.bincount(seq // width))
    ends = np.unique(np.searchsorted(counts, np.arange(size, counts[-1], size), side="left"))
    bounds = [0, *((ends + 1) * width).tolist(), int(seq.max()) + 1]
    for lo, hi in zip(bounds, bounds[1:]):
        if hi > lo:
            rows = np.flatnonzero((seq >= lo) & (seq < hi))
            if len(rows):
                yield {name: values[rows] for name, values in node.items()}


def _concatenate_freeing(parts: list[np.ndarray]) -> np.ndarray:
    """``np.concatenate(parts)``, emptying ``parts`` as it copies: each part is let go once it is
    copied, so a large tree's terminal entries are not all held twice."""
    out = np.empty(sum(len(p) for p in parts), dtype=parts[0].dtype if parts else np.float64)
    at = 0
    parts.reverse()
    while parts:
        part = parts.pop()
        out[at:at + len(part)] = part
        at += len(part)
    return out


def build(game: Game, max_leaves: int = MAX_LEAVES, symmetries: Symmetries | None = None,
          chunk: int = CHUNK, merge: bool = True) -> FoldedTree:
    """The folded sequence form of ``game`` (see the module docstring):
    :class:`~rbt_arena.errors.UnsupportedGame` unless the board is 3x3 with k=3 and the paper's
    observation model; :class:`NotEvaluable` if the unfolded tree (its windows that tell nothing
    made one, as here) has more than ``max_leaves`` terminal histories times the number of
    symmetries. ``symmetries``: a subgroup to fold by
    instead of the game's whole group (:meth:`Symmetries.of`). ``chunk``: the most frontier
    nodes a turn expands at once (:data:`CHUNK`; the tree is the same whatever it is, up to the
    order of its terminal entries). ``merge``: make the windows that tell the blind seat nothing
    one observation (see the module docstring); ``False`` keeps them apart, as
    :meth:`GameTree.build` does."""
    game.require_classic("the equilibrium solver")
    sym = symmetries or Symmetries.of(game)
    leaves = size(game, merge)[0]
    if leaves > max_leaves * sym.n:
        raise NotEvaluable(f"the game tree of {game.describe()} has {leaves:,} terminal histories, about "
                           f"{leaves // sym.n:,} folded by its {sym.n} symmetries: over the solver's {max_leaves:,}")
    return _Folder(game, sym, chunk, merge).run()


class _Column:
    """A 1-d array that grows by appends (amortised: its buffer grows by half), read as a view:
    the builder reads what it numbered so far many times a turn, so it must not concatenate."""

    def __init__(self, dtype: type, first: np.ndarray | None = None) -> None:
        self.data: np.ndarray = np.empty(1 << 10, dtype=dtype)
        self.n = 0
        if first is not None:
            self.extend(first)

    def extend(self, values: np.ndarray) -> None:
        end = self.n + len(values)
        if end > len(self.data):
            grown = np.empty(max(end, len(self.data) * 3 // 2), dtype=self.data.dtype)
            grown[:self.n] = self.data[:self.n]
            self.data = grown
        self.data[self.n:end] = values
        self.n = end

    @property
    def view(self) -> np.ndarray:
        return self.data[:self.n]

    def final(self) -> np.ndarray:
        return self.data[:self.n].copy()


class _Seat:
    """What the builder keeps of one seat: its information sets and sequences as they are
    numbered (in the arrays of :class:`Player`), each sequence's stabiliser and its ``c``."""

    def __init__(self, n: int) -> None:
        self.sets: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # (parent, depth, position)
        self.seqs: list[tuple[np.ndarray, np.ndarray]] = []  # (infoset, action)
        self.keys: list[np.ndarray] = []
        self.stab = _Column(np.int16, np.array([(1 << n) - 1]))  # the empty sequence: every symmetry fixes it
        self.set_stab: list[np.ndarray] = []
        self.share = _Column(np.float64, np.ones(1))  # c(s)
        self.n_set, self.n_seq = 0, 1

    def player(self) -> Player:
        parent, depth, position = (np.concatenate(a) for a in zip(*self.sets))
        infoset, action = (np.concatenate(a) for a in zip(*self.seqs))
        first = np.searchsorted(infoset, np.arange(len(parent) + 1)) + 1
        return Player(parent, first, action, infoset, depth, position)


class _Folder:
    """Builds the folded tree a turn at a time, as ``GameTree.build`` builds the whole one. A
    frontier node is one history per orbit: its position, the cells the blind seat knows to be
    occupied, its stabiliser, each seat's last sequence and frame, the blind seat's last move,
    and its weight (the chance probability of the orbit's histories)."""

    def __init__(self, game: Game, sym: Symmetries, chunk: int = CHUNK, merge: bool = True) -> None:
        self.game, self.sym, self.chunk, self.merge = game, sym, chunk, merge
        self.cells, masks, self.weights = _groups(game)
        self.masks = np.append(masks, 0)  # the merged window (the last group) shows no new cell
        self.sighted_marks = O_MASK if game.mark(Seat.BLIND) == "X" else X_MASK
        self.seats = {Seat.BLIND: _Seat(sym.n), Seat.SIGHTED: _Seat(sym.n)}
        self.leaves: tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]] = ([], [], [])  # blind, sighted, value

    def stab(self, seat: Seat, seqs: np.ndarray) -> np.ndarray:
        """The stabilisers of ``seat``'s sequences ``seqs`` (numbered so far)."""
        return self.seats[seat].stab.view[seqs].astype(np.int64)

    def run(self) -> FoldedTree:
        one, zero = np.ones(1, dtype=np.int64), np.zeros(1, dtype=np.int64)
        node = _compact({"pos": zero, "known": zero, "hstab": one * self.sym.everything, "bseq": zero,
                         "bframe": zero, "sseq": zero, "sframe": zero, "last": zero - 1, "weight": np.ones(1)})
        seat, depth = self.game.first, 0
        while len(node["pos"]):
            turn, key = (self.blind_turn, "bseq") if seat is Seat.BLIND else (self.sighted_turn, "sseq")
            parts = [_compact(turn(_wide(part), depth)) for part in _chunks(node, key, self.chunk)]
            del node
            node = {name: np.concatenate([part.pop(name) for part in parts]) for name in list(parts[0])}
            if seat is not self.game.first:
                depth += 1
            seat = seat.other
        blind, sighted = self.seats[Seat.BLIND], self.seats[Seat.SIGHTED]
        leaf_blind, leaf_sighted, leaf_value = (_concatenate_freeing(parts) for parts in self.leaves)
        share_b, share_s = blind.share.final(), sighted.share.final()
        leaf_value *= share_b[leaf_blind]
        leaf_value *= share_s[leaf_sighted]
        return FoldedTree(self.game, blind.player(), sighted.player(), leaf_blind, leaf_sighted, leaf_value,
                          np.concatenate(blind.keys), np.concatenate(sighted.keys), self.sym,
                          blind.stab.final().astype(np.int64), sighted.stab.final().astype(np.int64), share_b,
                          share_s, np.concatenate(blind.set_stab), np.concatenate(sighted.set_stab), self.merge)

    def leaf(self, bseq: np.ndarray, sseq: np.ndarray, value: np.ndarray) -> None:
        for parts, part, dtype in zip(self.leaves, (bseq, sseq, value), (np.int32, np.int32, np.float64)):
            parts.append(part.astype(dtype))

    def number(self, seat: Seat, keys: np.ndarray, parent: np.ndarray, depth: int, stab: np.ndarray,
               allowed: np.ndarray, position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Number the distinct ``keys`` (sorted) as new information sets of ``seat``, each with the
        stabiliser ``stab`` and the allowed cells ``allowed`` (canonical frame) of its first node,
        and the orbits of its allowed cells as its new sequences. Returns, per node and cell (in
        the canonical frame), the sequence of the cell's orbit (-1: not allowed), and per node the
        set's stabiliser."""
        state = self.seats[seat]
        order = np.argsort(keys, kind="stable")
        sorted_keys = keys[order]
        new = np.ones(len(keys), dtype=bool)
        new[1:] = sorted_keys[1:] != sorted_keys[:-1]
        local = np.empty(len(keys), dtype=np.int64)
        local[order] = np.cumsum(new) - 1
        firsts = order[new]
        start = state.n_set
        state.n_set += len(firsts)
        state.sets.append((parent[firsts], np.full(len(firsts), depth, dtype=np.int64), position[firsts]))
        state.keys.append(sorted_keys[new])
        set_stab = stab[firsts]
        state.set_stab.append(set_stab)
        lows = np.full((len(firsts), 9), -1, dtype=np.int64)
        sizes = np.zeros((len(firsts), 9), dtype=np.int64)
        for c in range(9):
            cell = np.where(allowed[firsts, c], c, -1)
            lows[:, c], sizes[:, c] = self.sym.orbits(set_stab, cell)
        is_rep = allowed[firsts] & (lows == np.arange(9))  # each orbit's smallest cell is its sequence
        count = is_rep.sum(axis=1)
        offset = np.concatenate([[0], np.cumsum(count)[:-1]]) + state.n_seq
        set_index, act = np.nonzero(is_rep)
        state.seqs.append((set_index + start, act.astype(np.int64)))
        seq_stab = np.zeros(len(act), dtype=np.int64)
        for k, inside in self.sym.members(set_stab[set_index]):
            seq_stab |= np.where(inside & (self.sym.cell[k, act] == act), 1 << k, 0)
        state.stab.extend(seq_stab)
        parents = parent[firsts][set_index]
        state.share.extend(state.share.view[parents] / sizes[set_index, act])
        state.n_seq += int(count.sum())
        rank = np.cumsum(is_rep, axis=1) - 1
        seq_of_rep = offset[:, None] + rank  # the sequence of each orbit's smallest cell
        seq = np.take_along_axis(seq_of_rep, np.maximum(lows, 0), axis=1)
        seq = np.where(allowed[firsts], seq, -1)
        return seq[local], set_stab[local]

    def expand(self, hstab: np.ndarray, allowed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The cells a node plays, one per orbit of its stabiliser among its ``allowed`` cells:
        (node row, cell, orbit size)."""
        keep = np.zeros(allowed.shape, dtype=bool)
        size_of = np.zeros(allowed.shape, dtype=np.int64)
        for c in range(9):
            cell = np.where(allowed[:, c], c, -1)
            low, size_ = self.sym.orbits(hstab, cell)
            keep[:, c] = allowed[:, c] & (low == c)
            size_of[:, c] = size_
        row, act = np.nonzero(keep)
        return row, act, size_of[row, act]

    def settle(self, frame: np.ndarray, stab: np.ndarray, act: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A node's cell ``act`` in the canonical frame of its information set (``frame``), moved to
        the smallest cell of its orbit under the set's stabiliser ``stab``: that cell, and the frame
        that takes the node's sequence to its canonical one."""
        sym = self.sym
        return sym.smallest(stab, frame, lambda g: sym.cell[g, act])

    def merged(self, known: np.ndarray, pick: np.ndarray, group: np.ndarray, hstab: np.ndarray, chance: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The windows of each node (rows: node ``pick``, placement group ``group``), those that show
        only cells whose content the blind seat knows (``known``, per node) made one: the last group,
        ``len(self.cells)``, with their chances added. Which of them was drawn is independent of
        everything else, so it is worth nothing to the blind seat and unseen by the other."""
        blank = (self.masks[group] & ~known[pick]) == 0
        if not blank.any():
            return pick, group, hstab, chance
        rows = np.flatnonzero(blank)
        first = rows[np.r_[True, pick[rows[1:]] != pick[rows[:-1]]]]  # rows are in node order
        total = np.bincount(pick[rows], weights=chance[rows], minlength=len(known))
        keep = ~blank
        keep[first] = True
        group, chance = group.copy(), chance.copy()
        group[first], chance[first] = len(self.cells), total[pick[first]]
        return pick[keep], group[keep], hstab[keep], chance[keep]

    def blind_turn(self, node: dict[str, np.ndarray], depth: int) -> dict[str, np.ndarray]:
        sym, g = self.sym, len(self.cells)
        n = len(node["pos"])
        pick, group = np.repeat(np.arange(n), g), np.tile(np.arange(g), n)
        # Chance: one placement group per orbit of the node's stabiliser, weighted by the orbit's size.
        hstab = node["hstab"][pick]
        low = group.copy()
        fixed = np.zeros(len(group), dtype=np.int64)
        for k, inside in sym.members(hstab):
            image = sym.group[k, group]
            low = np.where(inside, np.minimum(low, image), low)
            fixed += inside & (image == group)
        members = _POPCOUNT[hstab]
        keep = low == group
        pick, group, hstab = pick[keep], group[keep], hstab[keep]
        chance = self.weights[group] * (members // np.maximum(fixed, 1))[keep]  # the orbit's placements
        if self.merge:
            certain = known_content(node["known"], node["sseq"] != 0)
            pick, group, hstab, chance = self.merged(certain, pick, group, hstab, chance)
        child_stab = np.zeros(len(group), dtype=np.int64)
        for k, inside in sym.members(hstab):
            child_stab |= np.where(inside & (sym.group[k, group] == group), 1 << k, 0)
        pos = node["pos"][pick]
        seen = self.sighted_marks[pos] & self.masks[group]
        known = node["known"][pick] | seen
        weight = node["weight"][pick] * chance
        # The window in the canonical frame: the smallest image under the frames that keep the sequence.
        bseq, bframe = node["bseq"][pick], node["bframe"][pick]
        seq_stab = self.stab(Seat.BLIND, bseq)

        def observed(e: np.ndarray) -> np.ndarray:
            return sym.group[e, group] * 512 + sym.mask[e, seen]

        code, frame = sym.smallest(seq_stab, bframe, observed)
        set_stab = sym.fixing(seq_stab, lambda u: sym.group[u, code // 512] * 512 + sym.mask[u, code % 512] == code)
        keys = bseq * (64 * 512) + code  # sequence_form._blind_code of (sequence, window group, its marks)
        allowed = (sym.mask[frame, known][:, None] >> np.arange(9) & 1) == 0  # canonical frame
        seq, set_stab = self.number(Seat.BLIND, keys, bseq, depth, set_stab, allowed, np.full(len(keys), -1))
        # The node's own cells (not known to be occupied), one per orbit of its stabiliser.
        own_allowed = (known[:, None] >> np.arange(9) & 1) == 0
        row, act, size_ = self.expand(child_stab, own_allowed)
        _, new_frame = self.settle(frame[row], set_stab[row], act)
        bseq_new = seq[row, sym.cell[frame[row], act]]
        result = RESULT[pos[row], act]
        sseq, p = node["sseq"][pick][row], weight[row] * size_
        for code_, value in ((WINS, 1.0), (DRAWS, 0.0), (ILLEGAL, -1.0)):
            hit = result == code_
            self.leaf(bseq_new[hit], sseq[hit], p[hit] * value)
        on = result == GOES_ON
        r, a = row[on], act[on]
        stab_after = np.zeros(len(r), dtype=np.int64)
        for k, inside in sym.members(child_stab[r]):
            stab_after |= np.where(inside & (sym.cell[k, a] == a), 1 << k, 0)
        return {"pos": CHILD[pos[r], a].astype(np.int64), "known": known[r] | (1 << a), "hstab": stab_after,
                "bseq": bseq_new[on], "bframe": new_frame[on], "sseq": sseq[on],
                "sframe": node["sframe"][pick][r], "last": a, "weight": p[on]}

    def sighted_turn(self, node: dict[str, np.ndarray], depth: int) -> dict[str, np.ndarray]:
        sym = self.sym
        pos, sseq, sframe, last = node["pos"], node["sseq"], node["sframe"], node["last"]
        seq_stab = self.stab(Seat.SIGHTED, sseq)

        def moved(e: np.ndarray) -> np.ndarray:
            return np.where(last >= 0, sym.cell[e, np.maximum(last, 0)], -1)

        code, frame = sym.smallest(seq_stab, sframe, moved)
        set_stab = sym.fixing(seq_stab, lambda u: (code < 0) | (sym.cell[u, np.maximum(code, 0)] == code))
        keys = sseq * 10 + code + 1  # every move so far: its last sequence and the blind move since
        canonical_pos = sym.position[frame, pos]
        seq, set_stab = self.number(Seat.SIGHTED, keys, sseq, depth, set_stab, EMPTY_CELLS[canonical_pos],
                                    canonical_pos)
        row, act, size_ = self.expand(node["hstab"], EMPTY_CELLS[pos])
        _, new_frame = self.settle(frame[row], set_stab[row], act)
        sseq_new = seq[row, sym.cell[frame[row], act]]
        result = RESULT[pos[row], act]
        bseq, p = node["bseq"][row], node["weight"][row] * size_
        for code_, value in ((WINS, -1.0), (DRAWS, 0.0)):
            hit = result == code_
            self.leaf(bseq[hit], sseq_new[hit], p[hit] * value)
        on = result == GOES_ON
        r, a = row[on], act[on]
        stab_after = np.zeros(len(r), dtype=np.int64)
        for k, inside in sym.members(node["hstab"][r]):
            stab_after |= np.where(inside & (sym.cell[k, a] == a), 1 << k, 0)
        return {"pos": CHILD[pos[r], a].astype(np.int64), "known": node["known"][r], "hstab": stab_after,
                "bseq": bseq[on], "bframe": node["bframe"][r], "sseq": sseq_new[on], "sframe": new_frame[on],
                "last": np.full(len(r), -1, dtype=np.int64), "weight": p[on]}


__all__ = ["FoldedTree", "Symmetries", "build"]
