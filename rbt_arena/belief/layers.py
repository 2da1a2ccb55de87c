"""Every belief of the blind seat, one turn (layer) at a time, as flat arrays: the exact engine
behind :class:`rbt_arena.exact.belief_mdp.Solver`.

Layer t holds each distinct belief the blind seat can hold before its t-th move, up to the board
symmetries of the game, in canonical form (see :func:`canonical_key`). :func:`build` expands a
layer into the next with whole-array operations, for all beliefs and all nine moves at once:
play the move in every state, spread each state by the opponent model's reply, split by every
window placement and its contents, normalise, canonicalise and merge equal beliefs. It keeps
what a backward pass needs: each move's immediate outcome and its children with their
probabilities.

    >>> from rbt_arena.rules.game import Game
    >>> [len(step.beliefs) for step in build(Game(window=(3, 2))).steps]
    [1, 27, 315, 585, 74]

Beliefs are merged by a 64-bit hash of their canonical image and then compared entry by entry,
so a hash collision cannot merge two different beliefs (the layer is then merged exactly, by
its entries).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np

from rbt_arena.belief.exact import initial
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import (
    CHILD,
    GOES_ON,
    ILLEGAL,
    N_POSITIONS,
    RESULT,
    WINS,
    position_permutation,
    window_codes,
    window_symmetries,
)

SCALE = 1e12
"""Probabilities are compared rounded to 12 decimals (``rint(p * SCALE)``), as everywhere."""


@dataclass(frozen=True, eq=False)
class Beliefs:
    """Beliefs as flat arrays: belief i is ``states[offsets[i]:offsets[i + 1]]`` (sorted) with
    ``probs`` over the same slice."""

    offsets: np.ndarray
    states: np.ndarray
    probs: np.ndarray

    def __len__(self) -> int:
        return len(self.offsets) - 1

    @property
    def owner(self) -> np.ndarray:
        """The belief of every entry."""
        return np.repeat(np.arange(len(self)), np.diff(self.offsets))

    def select(self, rows: np.ndarray) -> Beliefs:
        """The beliefs ``rows`` (in that order, repeats allowed)."""
        offsets, take = gather(self.offsets, rows)
        return Beliefs(offsets, self.states[take], self.probs[take])


def gather(offsets: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For segments ``rows`` of a flat array cut at ``offsets``: the offsets of those segments put
    end to end, and the index of each of their entries in the flat array."""
    lengths = np.diff(offsets)[rows]
    out = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    return out, np.repeat(offsets[rows] - out[:-1], lengths) + np.arange(out[-1])


@dataclass(frozen=True, eq=False)
class Step:
    """A layer and its moves: ``immediate[i, a]`` is the expected outcome of move a from belief
    i that the game ends with before the next window (blind win +1, illegal −1, the sighted
    reply winning −1); ``playable[i, a]`` says that a is empty in some state. Move a from belief
    i goes on to belief ``child[k]`` of the next layer with probability ``weight[k]`` where
    ``source[k] == 9 * i + a`` (sorted), through window placement ``placement[k]`` (``weight``
    counts the placement's chance ``1 / len(placements)``)."""

    beliefs: Beliefs
    immediate: np.ndarray
    playable: np.ndarray
    source: np.ndarray
    child: np.ndarray
    weight: np.ndarray
    placement: np.ndarray | None = None


# --- canonical forms ------------------------------------------------------------------------


def _mix(x: np.ndarray) -> np.ndarray:
    """splitmix64's finaliser: a well-spread 64-bit hash of each entry."""
    with np.errstate(over="ignore"):
        z = x.astype(np.uint64) + np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


def hashes(beliefs: Beliefs, states: np.ndarray | None = None) -> np.ndarray:
    """Each belief's hash: the wrapping sum of its entries' hashes (state, probability rounded to
    :data:`SCALE`), so it does not depend on the order of the entries. ``states`` (same layout)
    replaces the stored states: the hash of an image."""
    rounded = np.rint(beliefs.probs * SCALE).astype(np.int64) & ((1 << 40) - 1)
    states = beliefs.states if states is None else states
    entry = _mix((states.astype(np.int64) << 40) | rounded)
    return np.add.reduceat(entry, beliefs.offsets[:-1]) if len(beliefs) else entry[:0]


@cache
def permutations(symmetries: tuple[tuple[int, ...], ...]) -> np.ndarray:
    """``perms[k, s]``: position s with its cells moved by ``symmetries[k]``."""
    return np.array([position_permutation(g) for g in symmetries], dtype=np.int32)


def canonical(beliefs: Beliefs, symmetries: tuple[tuple[int, ...], ...]) -> tuple[Beliefs, np.ndarray, np.ndarray]:
    """Each belief's canonical image: its image under the symmetry whose image hashes lowest.
    Returns the images (same order), the index into ``symmetries`` chosen per belief, and the
    images' hashes. The hash of a belief is the wrapping sum of its entries' hashes, so it does
    not depend on the order of the entries."""
    n, owner = len(beliefs), beliefs.owner
    perms = permutations(symmetries)
    by_symmetry = np.array([hashes(beliefs, perms[k][beliefs.states]) for k in range(len(symmetries))],
                           dtype=np.uint64).reshape(len(symmetries), n)
    chosen = by_symmetry.argmin(axis=0)
    moved = perms[chosen[owner], beliefs.states]
    order = np.lexsort((moved, owner))
    images = Beliefs(beliefs.offsets, moved[order], beliefs.probs[order])
    return images, chosen, by_symmetry[chosen, np.arange(n)]


def merge(beliefs: Beliefs, hashes: np.ndarray) -> tuple[Beliefs, np.ndarray]:
    """The distinct beliefs among ``beliefs`` (images in canonical form with their ``hashes``),
    and the index of each belief among them."""
    _, first, inverse = np.unique(hashes, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    rep = first[inverse]
    if not _equal_to(beliefs, rep):  # a hash collision: merge by the entries themselves
        index: dict[tuple[bytes, bytes], int] = {}
        rep = np.array([index.setdefault(key, i) for i, key in enumerate(keys(beliefs))], dtype=np.int64)
        first, inverse = np.unique(rep, return_inverse=True)
        inverse = inverse.reshape(-1)
    return beliefs.select(first), inverse


def _equal_to(beliefs: Beliefs, rep: np.ndarray) -> bool:
    """Whether every belief i has the same entries (probabilities rounded) as belief rep[i]."""
    lengths = np.diff(beliefs.offsets)
    if not np.array_equal(lengths, lengths[rep]):
        return False
    owner = beliefs.owner
    mine = np.arange(len(beliefs.states))
    theirs = beliefs.offsets[rep][owner] + (mine - beliefs.offsets[owner])
    rounded = np.rint(beliefs.probs * SCALE)
    return bool(np.array_equal(beliefs.states[mine], beliefs.states[theirs])
                and np.array_equal(rounded[mine], rounded[theirs]))


def keys(beliefs: Beliefs) -> list[tuple[bytes, bytes]]:
    """Each belief's key: its states (as stored) and its probabilities rounded, as bytes. For
    beliefs in canonical form with int32 states, these are :func:`canonical_key`'s."""
    rounded = np.rint(beliefs.probs * SCALE).astype(np.int64)
    off, states = beliefs.offsets.tolist(), beliefs.states
    return [(states[off[i]:off[i + 1]].tobytes(), rounded[off[i]:off[i + 1]].tobytes()) for i in range(len(beliefs))]


def canonical_key(states: np.ndarray, probs: np.ndarray) -> tuple[bytes, bytes]:
    """The key of a belief already in canonical form: its states and rounded probabilities."""
    return (np.asarray(states, dtype=np.int32).tobytes(),
            np.rint(np.asarray(probs) * SCALE).astype(np.int64).tobytes())


def key_of(states: np.ndarray, probs: np.ndarray,
           symmetries: tuple[tuple[int, ...], ...]) -> tuple[tuple[bytes, bytes], tuple[int, ...]]:
    """The canonical key of one belief and the symmetry that takes it to its canonical image."""
    one = Beliefs(np.array([0, len(states)], dtype=np.int64), np.asarray(states, dtype=np.int32),
                  np.asarray(probs, dtype=np.float64))
    images, chosen, _ = canonical(one, symmetries)
    return canonical_key(images.states, images.probs), symmetries[int(chosen[0])]


# --- one layer to the next ------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Pieces:
    """What a window does to unnormalised beliefs: piece k (sorted by source, placement, code)
    comes from ``source[k]``, shows contents ``code[k]`` (see ``WINDOW_CODE``) through placement
    ``placement[k]``, has probability ``weight[k]`` (placements included) and is belief
    ``child[k]`` of ``beliefs`` after the board symmetry ``symmetry[k]`` (an index into the
    symmetries it was merged under)."""

    beliefs: Beliefs
    source: np.ndarray
    placement: np.ndarray
    code: np.ndarray
    symmetry: np.ndarray
    child: np.ndarray
    weight: np.ndarray
    n_places: int
    n_codes: int

    @cached_property
    def _index(self) -> tuple[np.ndarray, np.ndarray | None]:
        """The pieces' keys (sorted), and an array from key to piece when the keys are few enough."""
        keys = (self.source * self.n_places + self.placement) * self.n_codes + self.code
        dense = None
        if len(keys) and keys[-1] < 50_000_000:
            dense = np.full(keys[-1] + 1, -1, dtype=np.int64)
            dense[keys] = np.arange(len(keys))
        return keys, dense

    def find(self, source: np.ndarray, placement: int, code: np.ndarray) -> np.ndarray | None:
        """The piece of each (source, placement, contents code), or None if one has none."""
        keys, dense = self._index
        want = (source * self.n_places + placement) * self.n_codes + code
        if dense is not None:
            k = dense[np.minimum(want, len(dense) - 1)]
            return k if (k >= 0).all() and np.array_equal(keys[k], want) else None
        k = np.searchsorted(keys, want)
        ok = not k.size or (k.max() < len(keys) and np.array_equal(keys[k], want))
        return k if ok else None


def split(source: np.ndarray, states: np.ndarray, weights: np.ndarray, game: Game,
          symmetries: tuple[tuple[int, ...], ...]) -> Pieces:
    """Draw a window placement and show its contents: the distinct beliefs (canonical) that the
    unnormalised beliefs ``(source, states, weights)`` (sorted by source, then state) split into."""
    placements = game.placements
    n_places = len(placements)
    codes = np.stack([window_codes(cells)[states] for cells in placements])  # (placements, entries)
    entries = len(states)
    place = np.repeat(np.arange(n_places), entries)
    src = np.tile(source, n_places)
    code = codes.reshape(-1)
    order = np.lexsort((code, place, src))  # stable: states stay sorted within a piece
    src, place, code = src[order], place[order], code[order]
    row = np.tile(np.arange(entries), n_places)[order]
    new = np.ones(len(order), dtype=bool)
    new[1:] = (src[1:] != src[:-1]) | (place[1:] != place[:-1]) | (code[1:] != code[:-1])
    piece = np.cumsum(new) - 1
    starts = np.flatnonzero(new)
    mass = np.bincount(piece, weights=weights[row])
    pieces = Beliefs(np.append(starts, len(order)).astype(np.int64), states[row], weights[row] / mass[piece])
    images, chosen, hashes = canonical(pieces, symmetries)
    distinct, which = merge(images, hashes)
    return Pieces(distinct, src[starts], place[starts], code[starts], chosen, which, mass / n_places, n_places,
                  3 ** len(placements[0]))


def expand(beliefs: Beliefs, pi: np.ndarray,
           played: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every move from every belief, then the opponent's reply: ``immediate`` and ``playable``
    (see :class:`Step`), and the unnormalised beliefs the game goes on in, as ``(source,
    states, weights)`` sorted by source (``9 * belief + move``) and state. With ``played`` (a
    flag per source), only those moves are followed past the move itself."""
    n = len(beliefs)
    owner, states, probs = beliefs.owner, beliefs.states, beliefs.probs
    result = RESULT[states]  # (entries, 9)
    slot = owner[:, None] * 9 + np.arange(9)
    score = np.where(result == WINS, 1.0, np.where(result == ILLEGAL, -1.0, 0.0)) * probs[:, None]
    immediate = np.bincount(slot.reshape(-1), weights=score.reshape(-1), minlength=9 * n).reshape(n, 9)
    playable = np.bincount(slot.reshape(-1), weights=(result != ILLEGAL).reshape(-1), minlength=9 * n)
    e, a = np.nonzero(result == GOES_ON)
    if played is not None:
        keep = played[slot[e, a]]
        e, a = e[keep], a[keep]
    after = CHILD[states[e], a]
    reply_pi = pi[after] * probs[e, None]
    reply_result = RESULT[after]
    lost = np.where((reply_result == WINS) & (reply_pi > 0), reply_pi, 0.0).sum(axis=1)
    immediate -= np.bincount(slot[e, a], weights=lost, minlength=9 * n).reshape(n, 9)
    k, c = np.nonzero((reply_result == GOES_ON) & (reply_pi > 0))
    source = slot[e, a][k]
    key = source.astype(np.int64) * N_POSITIONS + CHILD[after[k], c]
    unique, inverse = np.unique(key, return_inverse=True)
    weights = np.bincount(inverse.reshape(-1), weights=reply_pi[k, c])
    states_after = (unique % N_POSITIONS).astype(np.int32)
    return immediate, playable.reshape(n, 9) > 0, unique // N_POSITIONS, states_after, weights


def after_moves(beliefs: Beliefs, pi: np.ndarray, played: np.ndarray, game: Game,
                symmetries: tuple[tuple[int, ...], ...]) -> Pieces:
    """The pieces the next window splits the beliefs into after the moves flagged in ``played``
    (one flag per ``9 * belief + move``) and the opponent model's replies."""
    _, _, source, states, weights = expand(beliefs, pi, played)
    return split(source, states, weights, game, symmetries)


@dataclass(frozen=True, eq=False)
class Layers:
    """Every layer of a game's beliefs, first to last, each with its moves; the opening window
    leads to belief ``opening_child[k]`` of the first layer with probability ``opening_weight[k]``."""

    steps: list[Step]
    opening_child: np.ndarray
    opening_weight: np.ndarray
    n_places: int = 1
    chosen: bool = False
    """Whether the blind seat chooses its windows (the values then take the best placement)."""
    opening_placement: np.ndarray | None = None

    def _ahead(self, source: np.ndarray, placement: np.ndarray | None, weight: np.ndarray, following: np.ndarray,
               n_sources: int) -> np.ndarray:
        """Per source, the expected value after the window: the placements' average (drawn), or
        the best placement's (chosen)."""
        if not self.chosen:
            return np.bincount(source, weights=weight * following, minlength=n_sources)
        assert placement is not None
        # Every board shows something through every placement: a source with boards has pieces
        # at every placement, one without (the game cannot go on) has none and is worth 0.
        per = np.bincount(source * self.n_places + placement, weights=weight * self.n_places * following,
                          minlength=n_sources * self.n_places).reshape(n_sources, self.n_places)
        return per.max(axis=1)

    def values(self) -> list[np.ndarray]:
        """The optimal action values of every belief of every layer (−1 for a move onto a cell
        occupied in every state), by one backward pass."""
        out: list[np.ndarray] = [np.empty((0, 9))] * len(self.steps)
        following = np.zeros(0)
        for t in range(len(self.steps) - 1, -1, -1):
            step = self.steps[t]
            n = len(step.beliefs)
            ahead = self._ahead(step.source, step.placement, step.weight, following[step.child], 9 * n)
            q = np.where(step.playable.reshape(-1), step.immediate.reshape(-1) + ahead, -1.0).reshape(n, 9)
            out[t] = q
            following = q.max(axis=1)
        return out

    def value(self, q: list[np.ndarray]) -> float:
        """The game's value for the blind seat, given the action values ``q`` of :meth:`values`."""
        if not self.steps:
            return 0.0
        following = q[0].max(axis=1)[self.opening_child]
        if not self.chosen:
            return float(self.opening_weight @ following)
        source = np.zeros(len(self.opening_child), dtype=np.int64)
        return float(self._ahead(source, self.opening_placement, self.opening_weight, following, 1)[0])


def build(game: Game, opponent_model: str = "uniform",
          symmetries: tuple[tuple[int, ...], ...] | None = None) -> Layers:
    """The layers of the blind seat's beliefs in ``game`` against ``opponent_model``, merged up
    to ``symmetries`` (default: every board symmetry that keeps the window placements)."""
    symmetries = window_symmetries(game) if symmetries is None else symmetries
    pi = policy_table(opponent_model)
    start = initial(opponent_model, game.blind_first)
    opening = split(np.zeros(len(start.states), dtype=np.int64), start.states, start.probs, game, symmetries)
    steps, beliefs = [], opening.beliefs
    while len(beliefs):
        immediate, playable, source, states, weights = expand(beliefs, pi)
        pieces = split(source, states, weights, game, symmetries)
        steps.append(Step(beliefs, immediate, playable, pieces.source, pieces.child, pieces.weight, pieces.placement))
        beliefs = pieces.beliefs
    return Layers(steps, opening.child, opening.weight, len(game.placements), game.chosen, opening.placement)
