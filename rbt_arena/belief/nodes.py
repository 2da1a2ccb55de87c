"""The exact belief of every blind history met, as a graph of interned nodes: :class:`Tracker`
(one per opponent model and move order, :func:`tracker`). A belief is a function of its history,
and histories with equal beliefs share their continuations, so a bot or an engine that walks
many histories computes each belief once (the updates are :mod:`rbt_arena.belief.exact`'s).

    >>> t = tracker("uniform", True)
    >>> node = t.child(t.root(((0, 1, 3, 4), "....")), 4, ((1, 2, 4, 5), "..X."))
    >>> len(t.beliefs[node])
    5
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rbt_arena import memo
from rbt_arena.belief.exact import (
    Belief,
    History,
    Observation,
    _advance,
    _content_codes,
    _model_arrays,
    _moved,
    _moves,
    _part,
    _parts,
    _sum_of,
    _window_codes,
    initial,
    observe,
)
from rbt_arena.fully_observable.opponents import canonical
from rbt_arena.rules.positions import CHILD, N_POSITIONS, window_codes


class Tracker:
    """Beliefs of blind histories as a graph of interned nodes (a belief is a function of its
    history, and histories with equal beliefs share their continuations).

    A node is a small integer: :meth:`root` and :meth:`child` move through the graph, ``beliefs``
    holds each node's belief. :meth:`belief` does the same for a whole history.

    When the opponent does something its model rules out (a ``minimax`` model meeting a random
    player), the history has probability zero under the model; the tracker then falls back to the
    posterior under the ``uniform`` model, which gives every legal history positive probability,
    and goes on with the model from there. A node therefore also remembers its fallback node.

    >>> t = Tracker("uniform", blind_first=True)
    >>> len(t.beliefs[t.root(((0, 1, 3, 4), "...."))])
    1
    """

    def __init__(self, opponent_model: str = "uniform", blind_first: bool = True) -> None:
        self.opponent_model = canonical(opponent_model)
        self.blind_first = blind_first
        self._fallback = None if self.opponent_model == "uniform" else Tracker("uniform", blind_first)
        self.beliefs: list[Belief] = []
        self._fallback_of: list[int | None] = []
        self._index: dict[tuple, int] = {}
        self.start = initial(self.opponent_model, blind_first)
        # (node, move) -> {window: child node}; node -1 with move None is the start.
        self._kids: dict[tuple, dict[Observation, int]] = {}
        self._priors: dict[tuple, tuple[list[int], list[float]]] = {}
        self._arrays: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}  # the priors as arrays (children)
        self._moves = _moves(self.opponent_model)
        self._splits: dict[tuple, list] = {}  # (node, move, window cells) -> window_children
        self._images: dict[tuple, int] = {}  # (node, symmetry) -> node

    def intern(self, belief: Belief, fallback: int | None = None) -> int:
        """The node of ``belief`` (created if new)."""
        return self._node(*belief.lists(), fallback, belief)

    def _node(self, states: list[int], probs: list[float], fallback: int | None, belief: Belief | None = None) -> int:
        # Keyed like Belief.fingerprint: np.round(p, 12) is rint(p * 1e12) / 1e12.
        key = (tuple(states), tuple([round(p * 1e12) for p in probs]), fallback)
        found = self._index.get(key)
        if found is None:
            found = self._index[key] = len(self.beliefs)
            self.beliefs.append(belief or Belief.of_lists(states, probs))
            self._fallback_of.append(fallback)
        return found

    def root(self, obs: Observation) -> int:
        """The node after the first window."""
        return self.child(-1, None, obs)

    def prior(self, node: int, action: int | None) -> tuple[list[int], list[float]]:
        """The belief after ``action`` and the opponent's reply, before the window, *unnormalised*
        (its weights sum to the probability that the game goes on), as lists of states and
        weights; node −1 is the start."""
        found = self._priors.get((node, action))
        if found is None:
            if node < 0 or action is None:
                found = self.start.lists()
            else:
                found = _advance(*self.beliefs[node].lists(), action, self._moves)
            self._priors[(node, action)] = found
        return found

    def window_children(self, node: int, action: int | None,
                        cells: tuple[int, ...]) -> list[tuple[Observation, int, float]]:
        """Every ``(window, child node, probability)`` that the window ``cells`` can show after
        ``action``; the probabilities sum to P(game goes on)."""
        key = (node, action, cells)
        found = self._splits.get(key)
        if found is None:
            found = self._splits[key] = [
                (obs, self._node(states, probs, self._fallback_child(node, action, obs)), mass)
                for obs, states, probs, mass in _parts(*self.prior(node, action), cells)
            ]
        return found

    def _fallback_child(self, node: int, action: int | None, obs: Observation) -> int | None:
        """The fallback tracker's node after ``action`` and ``obs`` from ``node``'s fallback (None
        for the uniform model, which needs none)."""
        if self._fallback is None:
            return None
        fallback = self._fallback_of[node] if node >= 0 else -1
        if fallback is None:
            raise ValueError(f"belief node {node} was interned without its fallback node")
        return self._fallback.child(fallback, action, obs)

    def child(self, node: int, action: int | None, obs: Observation) -> int:
        """The node after ``action`` from ``node`` and the window ``obs``. (Only the part of the
        prior that shows ``obs`` is computed: a game meets one window of each split.)"""
        kids = self._kids.get((node, action))
        if kids is None:
            kids = self._kids[(node, action)] = {}
        found = kids.get(obs)
        if found is None:
            states, probs = self.prior(node, action)
            cells, contents = obs
            code, codes = _content_codes(len(cells)).get(contents), _window_codes(tuple(cells))
            rows = [i for i, state in enumerate(states) if codes[state] == code]
            fallback = self._fallback_child(node, action, obs)
            if rows:
                found = self._node(*_part(states, probs, rows)[:2], fallback)
            else:  # the model rules this window out
                if self._fallback is None or fallback is None:  # observe() raises, naming the window
                    observe(Belief.of_lists(states, probs), *obs)
                    raise AssertionError("unreachable")
                found = self.intern(self._fallback.beliefs[fallback], fallback)
            kids[obs] = found
        return found

    def children(self, nodes: Sequence[int], actions: Sequence[int | None],
                 observations: Sequence[Observation]) -> list[int]:
        """:meth:`child` of many steps at once, the same nodes (the same floats, interned in the
        same order): the priors that are new and the windows' parts of them in whole-array passes,
        each new belief then interned. What a ply of a batch of games meets for the first time."""
        out: list[int] = [-1] * len(nodes)
        todo: list[int] = []
        for i, (node, action, obs) in enumerate(zip(nodes, actions, observations)):
            found = self._kids.get((node, action), {}).get(obs)
            if found is None:
                todo.append(i)
            else:
                out[i] = found
        if not todo:
            return out
        pairs = list(dict.fromkeys((nodes[i], actions[i]) for i in todo))
        self._advance_many([p for p in pairs if p not in self._priors])
        fallbacks: list[int | None] = [None] * len(todo)
        if self._fallback is not None:
            starts = [self._fallback_of[nodes[i]] if nodes[i] >= 0 else -1 for i in todo]
            if None in starts:
                raise ValueError("a belief node was interned without its fallback node")
            fallbacks = list(self._fallback.children(starts, [actions[i] for i in todo],  # type: ignore[arg-type]
                                                     [observations[i] for i in todo]))
        # Each distinct new step once, in the order met (the order child() would intern them in).
        steps = list(dict.fromkeys(zip([nodes[i] for i in todo], [actions[i] for i in todo],
                                       [observations[i] for i in todo], fallbacks)))
        made = self._parts_many(steps)
        for (node, action, obs, fallback), part in zip(steps, made):
            kids = self._kids.setdefault((node, action), {})
            if obs in kids:  # the fallback's own steps are in another tracker: only a repeat
                continue
            if part is None:  # the model rules this window out: child() falls back, or names the window
                kids[obs] = self.child(node, action, obs)
            else:
                states, rounded, make = part
                key = (states, rounded, fallback)
                found = self._index.get(key)
                if found is None:
                    found = self._index[key] = len(self.beliefs)
                    self.beliefs.append(make())
                    self._fallback_of.append(fallback)
                kids[obs] = found
        for i in todo:
            out[i] = self._kids[(nodes[i], actions[i])][observations[i]]
        return out

    def _parts_many(self, steps: list[tuple]) -> list[tuple | None]:
        """For each step ``(node, action, window, fallback)``: the part of its prior that shows the
        window, normalised (what :func:`_part` gives, to the last bit), as the key the tracker
        interns it by and a maker of its :class:`Belief`; None where no state shows the window."""
        priors = [self._prior_arrays(node, action) for node, action, _, _ in steps]
        owner = np.repeat(np.arange(len(steps)), [len(states) for states, _ in priors])
        states = np.concatenate([states for states, _ in priors])
        weights = np.concatenate([weights for _, weights in priors])
        windows = list(dict.fromkeys(obs[0] for _, _, obs, _ in steps))
        table = np.stack([window_codes(tuple(cells)) for cells in windows])
        at = {cells: k for k, cells in enumerate(windows)}
        where = np.array([at[obs[0]] for _, _, obs, _ in steps], dtype=np.int64)
        want = np.array([_content_codes(len(obs[0])).get(obs[1], -1) for _, _, obs, _ in steps], dtype=np.int64)
        keep = table[where[owner], states] == want[owner]
        states, weights, owner = states[keep], weights[keep], owner[keep]
        cuts = np.searchsorted(owner, np.arange(len(steps) + 1)).tolist()
        masses = [_sum_of(weights, a, b) for a, b in zip(cuts, cuts[1:])]
        probs = weights / np.array(masses)[owner] if len(owner) else weights
        rounded = np.rint(probs * 1e12).astype(np.int64).tolist()  # round(p * 1e12), as _node keys it
        state_list = states.tolist()
        kept32 = states.astype(np.int32)
        out: list[tuple | None] = []
        for a, b in zip(cuts, cuts[1:]):
            if a == b:
                out.append(None)
                continue
            out.append((tuple(state_list[a:b]), tuple(rounded[a:b]),
                        lambda a=a, b=b: Belief(kept32[a:b].copy(), probs[a:b].copy())))
        return out

    def _prior_arrays(self, node: int, action: int | None) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`prior` as arrays (int64 states, float64 weights), kept beside it."""
        found = self._arrays.get((node, action))
        if found is None:
            states, weights = self.prior(node, action)
            found = self._arrays[(node, action)] = (np.array(states, dtype=np.int64),
                                                    np.array(weights, dtype=np.float64))
        return found

    def _advance_many(self, pairs: list[tuple[int, int | None]]) -> None:
        """The priors of ``(node, action)`` pairs in one pass over their beliefs' states (each
        what :func:`_advance` gives, to the last bit: every reply's weights are added in the same
        order, state by state, by one ``np.bincount``)."""
        starts = [p for p in pairs if p[0] < 0 or p[1] is None]
        for pair in starts:
            self._priors[pair] = self.start.lists()
        pairs = [p for p in pairs if p[0] >= 0 and p[1] is not None]
        if not pairs:
            return
        beliefs = [self.beliefs[node] for node, _ in pairs]
        sizes = np.array([len(b) for b in beliefs])
        owner = np.repeat(np.arange(len(pairs)), sizes)
        states = np.concatenate([b.states for b in beliefs]).astype(np.int64)
        probs = np.concatenate([b.probs for b in beliefs])
        pi, ongoing = _model_arrays(self.opponent_model)
        after = CHILD[states, np.array([a for _, a in pairs], dtype=np.int64)[owner]]
        live = (after >= 0) & ongoing[np.maximum(after, 0)]
        replies = CHILD[np.where(live, after, 0)]  # (entries, 9): the position after each reply
        weights = probs[:, None] * pi[np.where(live, after, 0)]
        keep = live[:, None] & (replies >= 0) & ongoing[np.maximum(replies, 0)] & (weights > 0)
        entry, col = np.nonzero(keep)  # state by state, then reply by reply: _advance's order
        key = owner[entry] * N_POSITIONS + replies[entry, col]
        unique, inverse = np.unique(key, return_inverse=True)
        sums = np.bincount(inverse, weights=weights[entry, col], minlength=len(unique))
        cuts = np.searchsorted(unique // N_POSITIONS, np.arange(len(pairs) + 1)).tolist()
        reply = unique % N_POSITIONS
        reply_list, sum_list = reply.tolist(), sums.tolist()
        for k, pair in enumerate(pairs):
            a, b = cuts[k], cuts[k + 1]
            self._priors[pair] = reply_list[a:b], sum_list[a:b]
            self._arrays[pair] = reply[a:b], sums[a:b]

    def image(self, node: int, g: tuple[int, ...]) -> int:
        """The node of ``node``'s belief with every cell moved by the board symmetry ``g``
        (cell c to g[c]). The start (−1) is its own image: the opening belief is symmetric."""
        if node < 0:
            return node
        found = self._images.get((node, g))
        if found is None:
            fallback = self._fallback_of[node]
            if fallback is not None and self._fallback is not None:
                fallback = self._fallback.image(fallback, g)
            found = self._images[(node, g)] = self._node(*_moved(*self.beliefs[node].lists(), g), fallback)
        return found

    def node(self, history: History) -> int:
        """The node of a whole history ``(obs_0, a_0, ..., obs_k)``."""
        node = self.root(history[0])
        for i in range(1, len(history), 2):
            node = self.child(node, history[i], history[i + 1])
        return node

    def belief(self, history: History) -> Belief:
        """The exact belief after ``history``."""
        return self.beliefs[self.node(history)]


_TRACKERS: dict[tuple[str, bool], Tracker] = memo.table("belief trackers")


def tracker(opponent_model: str, blind_first: bool) -> Tracker:
    """The shared :class:`Tracker` of a model and move order (one per process)."""
    key = (canonical(opponent_model), bool(blind_first))
    if key not in _TRACKERS:
        _TRACKERS[key] = Tracker(*key)
    return _TRACKERS[key]


__all__ = ["Tracker", "tracker"]
