"""A blind seat's exact belief about a *blind* opponent (both seats blind, the 3x3 board).

When both seats are blind, the opponent's move depends on what it has seen of this seat's marks,
so the hidden state is more than the board: it is the opponent's marks, its information state
and its last move, ``(marks, state, last)``. The opponent is a model, any blind policy
(:class:`~rbt_arena.policies.BlindPolicy`: ``info_start``/``info_next``/``info_policy``, and
``info_sense`` under chosen sensing): the ``random`` bot is "uniform over the cells it does not
know to be taken", and its state is just ``(own marks, seen marks)``.

A belief is a :class:`JointBelief`, a hashable distribution over hidden states. Three steps
move it, as the game does:

- :meth:`BlindOpponentTracker.observe`: this seat's window shows the opponent's marks in it, so
  the states that disagree go;
- :meth:`BlindOpponentTracker.moved`: this seat's move did not end the game (it was not onto an
  opponent mark), then the opponent's turn: its window (drawn, or by its sense distribution), its
  move by its policy, keeping only the continuations where the game goes on (its move was not
  onto this seat's marks, and did not win or fill the board);
- :meth:`BlindOpponentTracker.start`: the first belief (the opponent's opening turn included if
  it moves first).

When the opponent does what its model rules out (a ``minimax`` model meeting a random player),
the belief has no board left; as the 3x3 tracker of one blind seat does
(:class:`rbt_arena.belief.nodes.Tracker`), it then falls back to the posterior under the uniform
model (the ``random`` bot, which gives every legal history positive probability), tracked
alongside, and goes on with that model for the rest of the game.

    >>> import bots
    >>> from rbt_arena.rules.game import Game, Seat
    >>> game = Game(window=(2, 2), both_blind=True)
    >>> t = BlindOpponentTracker(game, Seat.BLIND, bots.load("random"))
    >>> b = t.moved(t.observe(t.start(), ((0, 1, 3, 4), "....")), 0, 4)   # X at the centre
    >>> boards, probs = b.boards()       # O on one of the 8 other cells (onto the X, it would have lost)
    >>> len(boards), round(float(probs.sum()), 6)
    (8, 1.0)
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable
from typing import Any

import numpy as np

from rbt_arena.policies import BlindPolicy, check_distribution, name_of, reset_for_engine, sense_weights
from rbt_arena.rules.game import MASK, Game, Reason, Seat
from rbt_arena.rules.positions import INDEX

Hidden = tuple[int, Hashable, Any]
"""The opponent's marks (a bit mask), its information state and its last move (None at first)."""


class JointBelief:
    """A normalised distribution over hidden states. Equal beliefs (to 15 decimals) are equal and
    hash alike, however they were reached."""

    __slots__ = ("items", "fallback", "fallen", "_set", "_hash")

    def __init__(self, items: Iterable[tuple[Hidden, float]], fallback: JointBelief | None = None,
                 fallen: bool = False) -> None:
        self.fallback = fallback  # the same belief under the uniform model (None: the model is uniform)
        self.fallen = fallen  # the model was contradicted: this belief is the uniform model's
        merged: dict[Hidden, float] = {}
        for h, p in items:
            if p > 0:
                merged[h] = merged.get(h, 0.0) + p
        total = sum(merged.values())
        # Rounded, so that equal beliefs reached by different paths are one key.
        self.items = tuple((h, round(p / total, 15)) for h, p in merged.items()) if total else ()
        self._set = frozenset(self.items)
        self._hash = hash((self._set, fallback, fallen))

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, JointBelief) and self._hash == other._hash and self._set == other._set
                and self.fallen == other.fallen and self.fallback == other.fallback)

    def __len__(self) -> int:
        return len(self.items)

    def __repr__(self) -> str:
        return f"JointBelief({len(self.items)} hidden states)"

    def boards(self) -> tuple[np.ndarray, np.ndarray]:
        """The opponent's marks on each board (bit masks, one per distinct board) and their
        probabilities (the opponent's information states summed out)."""
        out: dict[int, float] = {}
        for (marks, _, _), p in self.items:
            out[marks] = out.get(marks, 0.0) + p
        keys = sorted(out)
        return np.array(keys, dtype=MASK), np.array([out[k] for k in keys])


class BlindOpponentTracker:
    """Beliefs of the blind ``seat`` of a both-blind 3x3 ``game`` about its blind opponent,
    played by ``model`` (reset here for the opponent's seat). ``uniform``: the ``random`` bot, the
    model to fall back on (None when ``model`` is that one); ``fallen``: this tracker is a
    fallback (its beliefs say so)."""

    def __init__(self, game: Game, seat: Seat, model: BlindPolicy, uniform: BlindPolicy | None = None,
                 fallen: bool = False) -> None:
        if not game.both_blind or not game.is_classic:
            raise ValueError("a blind opponent's belief is for both-blind games on the 3x3 board")
        self.game, self.seat, self.model = game, seat, model
        reset_for_engine(model, seat.other, game)
        self.place = game.geometry.place
        self.full = game.geometry.full
        self.theirs = game.mark(seat.other)
        self._turns: dict[tuple, list[tuple[Hidden, float]]] = {}
        self.fallen = fallen
        self.fallback = None if uniform is None else BlindOpponentTracker(game, seat, uniform, fallen=True)

    def _seats(self, own: int, theirs: int) -> tuple[int, int]:
        """The marks of ``Seat.BLIND`` and ``Seat.SIGHTED`` when this seat has ``own``."""
        return (own, theirs) if self.seat is Seat.BLIND else (theirs, own)

    def position(self, own: int, theirs: int) -> int:
        """The 3x3 position number of the board with this seat's marks ``own``."""
        x, o = (own, theirs) if self.game.first is self.seat else (theirs, own)
        return INDEX[(x, o)]

    def _belief(self, items: list[tuple[Hidden, float]], fallback: JointBelief | None) -> JointBelief:
        if not any(p > 0 for _, p in items):
            if fallback is None:
                raise ValueError("what this seat saw contradicts every board of its belief, under the uniform "
                                 "model too")
            return fallback  # the model is contradicted: the uniform model's belief from here on
        return JointBelief(items, fallback, self.fallen)

    def start(self) -> JointBelief:
        start: Hidden = (0, self.model.info_start(), None)
        fallback = None if self.fallback is None else self.fallback.start()
        if self.game.first is self.seat:
            return self._belief([(start, 1.0)], fallback)
        return self._belief(self._turn(0, start), fallback)

    def observe(self, belief: JointBelief, obs: tuple[tuple[int, ...], str]) -> JointBelief:
        if belief.fallen and not self.fallen:
            assert self.fallback is not None
            return self.fallback.observe(belief, obs)
        cells, contents = obs
        mask = sum(1 << c for c in cells)
        shown = sum(1 << c for c, ch in zip(cells, contents) if ch == self.theirs)
        kept = [(h, p) for h, p in belief.items if h[0] & mask == shown]
        fallback = None if self.fallback is None or belief.fallback is None else self.fallback.observe(
            belief.fallback, obs)
        return self._belief(kept, fallback)

    def moved(self, belief: JointBelief, own: int, action: int) -> JointBelief:
        """After this seat (with marks ``own`` before) played ``action`` and the game went on, and
        then the opponent's turn, the game still going on."""
        if belief.fallen and not self.fallen:
            assert self.fallback is not None
            return self.fallback.moved(belief, own, action)
        after = own | 1 << action
        out: list[tuple[Hidden, float]] = []
        for h, p in belief.items:
            if h[0] >> action & 1:
                continue  # onto an opponent mark: that game ended
            out += [(child, p * q) for child, q in self._turn(after, h)]
        fallback = None if self.fallback is None or belief.fallback is None else self.fallback.moved(
            belief.fallback, own, action)
        return self._belief(out, fallback)

    def _turn(self, own: int, hidden: Hidden) -> list[tuple[Hidden, float]]:
        """The opponent's turn from ``hidden`` against this seat's marks ``own``: the hidden states
        after it, with their probabilities, where the game goes on."""
        key = (own, hidden)
        found = self._turns.get(key)
        if found is not None:
            return found
        marks, state, last = hidden
        model, game = self.model, self.game
        found = []
        for cells, w in zip(game.placements, sense_weights(model, game, state, last).tolist()):
            if w == 0:
                continue
            contents = game.shown(*self._seats(own, marks), cells)
            child = model.info_next(state, last, (cells, contents))
            probs = check_distribution(model.info_policy(child), 9, name_of(model), child)
            for a in np.flatnonzero(probs > 0).tolist():
                placed, reason = self.place(marks, own, a)
                if reason is None:  # the game goes on
                    found.append(((placed, child, a), w * float(probs[a])))
                elif reason not in (Reason.WIN, Reason.DRAW, Reason.ILLEGAL):
                    raise AssertionError(reason)
        self._turns[key] = found
        return found


__all__ = ["BlindOpponentTracker", "Hidden", "JointBelief"]
