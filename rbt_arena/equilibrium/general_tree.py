"""The sequence form of every observation model: chosen sensing and both seats blind.

:class:`~rbt_arena.equilibrium.sequence_form.GameTree` builds the paper's game a turn at a time on
arrays. This module builds the same structure for any 3x3 :class:`~rbt_arena.rules.game.Game`
by walking its histories through :class:`~rbt_arena.rules.game.State` (the rules live there), so
the LP, CFR+ and their certificates (:mod:`rbt_arena.equilibrium.solve`) apply unchanged:

- a blind seat's information set is what it knows (:meth:`State.history_of`: its windows, what
  they showed and its own moves) and the phase: under chosen sensing its window is an action,
  ``cells + placement``, at an information set of its own before its move;
- the sighted seat's (in the paper's model) is the sequence of all moves;
- a blind seat plays only cells it does not know to be occupied (its other moves lose at once,
  so they are dominated), a sighted seat only empty cells, as in the paper's tree;
- random windows are chance outcomes, each placement equally likely (placements that show the
  same cells, as a 0x0 window's do, are one outcome).

Player 0 is the first seat (``Seat.BLIND``), player 1 the second, as in the paper's tree ("blind"
and "sighted" name the two :class:`Player` halves whatever they play). It is a recursion in
Python, so it is for small trees: :func:`general_size` counts them first, and :func:`build`
refuses above ``max_leaves``.

    >>> general_size(Game(window=(0, 0), both_blind=True))   # both seats blind, no windows at all
    (1363905, 180361, 114417)
"""

from __future__ import annotations

import sys
from functools import cache
from typing import Any

import numpy as np

from rbt_arena import memo
from rbt_arena.equilibrium.sequence_form import GameTree, Player
from rbt_arena.errors import NotEvaluable
from rbt_arena.rules.game import Game, Seat, State

MAX_LEAVES = 3_000_000
"""The most terminal histories :func:`build` walks (about a minute a million)."""


def _actions(state: State, seat: Seat) -> list[int]:
    """The undominated actions of ``seat`` to act now (senses as ``cells + placement``)."""
    game = state.game
    n = game.geometry.cells
    if state.to_sense is not None:
        return list(range(n, n + len(game.placements)))
    return game.geometry.cells_of(state.allowed(seat))


def _apply(state: State, action: int) -> None:
    n = state.game.geometry.cells
    if state.to_sense is not None:
        state.sense(action - n)
    else:
        state.move(action)


@memo.function("general game tree sizes")
def general_size(game: Game) -> tuple[int, int, int]:
    """``(terminal histories, first seat's decision nodes, second seat's decision nodes)`` of
    ``game``'s tree (any observation model on 3x3), counted without building it: a memoised
    recursion on the board, each seat's cells known to be occupied, the mover and the phase.

        >>> general_size(Game(window=(3, 3)))      # the paper's count, by another walk
        (255168, 180361, 114417)
    """
    game.require_classic("the equilibrium solver", chosen=True, both_blind=True)
    full = game.geometry.full
    place = game.geometry.place
    masks = game.placement_masks
    chosen = game.chosen
    blind = (True, game.both_blind)  # which seats (0: Seat.BLIND, 1: Seat.SIGHTED) are blind

    @cache
    def turn(marks: tuple[int, int], known: tuple[int, int], s: int, windowed: bool) -> tuple[int, int, int]:
        leaves, nodes = 0, [0, 0]
        own, other = marks[s], marks[1 - s]
        if blind[s] and not windowed:  # its window: chance, or its own sense action
            if chosen:
                nodes[s] += 1
            for mask in dict.fromkeys(masks) if not chosen else masks:
                seen = known[s] | (other & mask)
                k = (seen, known[1]) if s == 0 else (known[0], seen)
                lv, n0, n1 = turn(marks, k, s, True)
                leaves, nodes[0], nodes[1] = leaves + lv, nodes[0] + n0, nodes[1] + n1
            return leaves, nodes[0], nodes[1]
        nodes[s] += 1
        allowed = full & ~(own | known[s]) if blind[s] else full & ~(own | other)
        for a in game.geometry.cells_of(allowed):
            placed, reason = place(own, other, a)
            if reason is not None:
                leaves += 1
                continue
            m = (placed, other) if s == 0 else (other, placed)
            k = (known[0] | 1 << a, known[1]) if s == 0 else (known[0], known[1] | 1 << a)
            lv, n0, n1 = turn(m, k, 1 - s, False)
            leaves, nodes[0], nodes[1] = leaves + lv, nodes[0] + n0, nodes[1] + n1
        return leaves, nodes[0], nodes[1]

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10_000))
    try:
        return turn((0, 0), (0, 0), 0 if game.first is Seat.BLIND else 1, False)
    finally:
        sys.setrecursionlimit(limit)


class _Seat:
    """One player's information sets and sequences as the walk meets them."""

    def __init__(self) -> None:
        self.ids: dict[Any, int] = {}
        self.parent: list[int] = []  # per set: the parent sequence, as (set, action index) or -1
        self.depth: list[int] = []
        self.actions: list[list[int]] = []

    def infoset(self, key: Any, parent: tuple[int, int] | None, depth: int, actions: list[int]) -> int:
        found = self.ids.get(key)
        if found is None:
            found = self.ids[key] = len(self.actions)
            self.parent.append(-1 if parent is None else parent[0] * 64 + parent[1])
            self.depth.append(depth)
            self.actions.append(actions)
        return found


def build(game: Game, max_leaves: int = MAX_LEAVES) -> GameTree:
    """``game``'s sequence form (any observation model on 3x3): :class:`NotEvaluable` above
    ``max_leaves`` terminal histories."""
    leaves = general_size(game)[0]
    if leaves > max_leaves:
        raise NotEvaluable(f"the game tree of {game.describe()} has {leaves:,} terminal histories, over the "
                           f"general tree builder's {max_leaves:,}")
    seats = (_Seat(), _Seat())
    ends: tuple[list[tuple[int, int] | None], list[tuple[int, int] | None]] = ([], [])  # each seat's last
    values: list[float] = []  # chance probability x the first seat's return
    # Placements that show the same cells are one chance outcome (a 0x0 window's nine, say), as in
    # the paper's tree and in general_size.
    outcomes: list[tuple[int, float]] = []
    for p, cells in enumerate(game.placements):
        if cells not in game.placements[:p]:
            outcomes.append((p, game.placements.count(cells) / len(game.placements)))

    def key_of(state: State, s: int) -> Any:
        seat = Seat.BLIND if s == 0 else Seat.SIGHTED
        if game.is_blind(seat):
            return (state.history_of(seat), state.to_sense is not None)
        return tuple(state.moves)

    def walk(state: State, last: list[tuple[int, int] | None], depth: list[int], chance: float) -> None:
        if state.outcome is not None:
            ends[0].append(last[0])
            ends[1].append(last[1])
            values.append(chance * float(state.outcome.returns(Seat.BLIND)))
            return
        if state.is_chance():
            for p, weight in outcomes:
                child = state.clone()
                child.sense(p)
                walk(child, last, depth, chance * weight)
            return
        assert state.to_move is not None
        s = 0 if state.to_move is Seat.BLIND else 1
        actions = _actions(state, state.to_move)
        i = seats[s].infoset(key_of(state, s), last[s], depth[s], actions)
        for j, a in enumerate(actions):
            child = state.clone()
            _apply(child, a)
            new_last, new_depth = list(last), list(depth)
            new_last[s], new_depth[s] = (i, j), depth[s] + 1
            walk(child, new_last, new_depth, chance)

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10_000))
    try:
        walk(game.new_state(), [None, None], [0, 0], 1.0)
    finally:
        sys.setrecursionlimit(limit)
    players, numbering = [], []
    for seat in seats:
        player, sequence_of = _player(seat)
        players.append(player)
        numbering.append(sequence_of)
    leaf = [np.array([0 if e is None else numbering[s][e[0]] + e[1] for e in ends[s]], dtype=np.int64)
            for s in (0, 1)]
    return GameTree(game, players[0], players[1], leaf[0], leaf[1], np.array(values),
                    np.arange(players[0].n_infosets, dtype=np.int64),
                    np.arange(players[1].n_infosets, dtype=np.int64))


def _player(seat: _Seat) -> tuple[Player, np.ndarray]:
    """The seat's :class:`Player`, its sets numbered by depth (a depth's sets and sequences
    together, as :attr:`Player.blocks` needs), and each walk-order set's first sequence."""
    n = len(seat.actions)
    order = sorted(range(n), key=lambda i: (seat.depth[i], i))
    new_id = np.empty(n, dtype=np.int64)
    new_id[order] = np.arange(n)
    widths = np.array([len(seat.actions[i]) for i in order], dtype=np.int64)
    first = np.concatenate([[1], 1 + np.cumsum(widths)]).astype(np.int64)
    sequence_of = first[:-1][new_id]  # walk-order set -> its first sequence
    parent = np.array([0 if seat.parent[i] < 0 else sequence_of[seat.parent[i] // 64] + seat.parent[i] % 64
                       for i in order], dtype=np.int64)
    action = np.array([a for i in order for a in seat.actions[i]], dtype=np.int64)
    infoset = np.repeat(np.arange(n, dtype=np.int64), widths)
    depth = np.array([seat.depth[i] for i in order], dtype=np.int64)
    return Player(parent, first, action, infoset, depth, np.full(n, -1, dtype=np.int64)), sequence_of


__all__ = ["MAX_LEAVES", "build", "general_size"]
