"""The Bayes-optimal blind policy: the belief-MDP of RBT solved exactly (beyond the paper).

From a belief β the optimal value is

    V(β) = max_a  Σ_s β(s) [immediate outcome of a in s]
                 + Σ_(window, contents) P(window, contents | β, a) · V(β')

with the sighted seat playing the opponent model. Under chosen sensing the window is the blind
seat's choice, not chance: the sum over windows becomes a maximum over placements of the sum
over contents, so the solver also gives the exact worth of looking well. The game is finite (at most five blind turns),
so this is the exact solution. The solver computes it for every reachable belief at once, one
blind turn at a time with whole-array operations (:mod:`rbt_arena.belief.layers`), and keeps the action
values per belief up to the board's symmetries. A belief met later (a tracker node in play) is
looked up by its canonical key; one not in the table is solved by memoised recursion on the
interned belief nodes of :class:`rbt_arena.belief.nodes.Tracker`, the reference implementation.

    >>> round(Solver(Game(window=(3, 2))).value(), 4)
    0.9831
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rbt_arena.belief import layers
from rbt_arena.belief.exact import Belief
from rbt_arena.belief.nodes import Tracker
from rbt_arena.fully_observable.opponents import canonical, invariant, policy_table
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import CHILD, GOES_ON, ILLEGAL, RESULT, WINS, window_symmetries


class Solver:
    """Optimal action values ``q(node)`` for every belief node the blind seat can reach."""

    def __init__(self, game: Game = Game(), opponent_model: str = "uniform", tracker: Tracker | None = None,
                 on_node: Callable[[int], None] | None = None) -> None:
        game.require_classic("the optimal solver", chosen=True)
        self.game = game
        self.opponent_model = canonical(opponent_model)
        self.tracker = tracker or Tracker(self.opponent_model, game.blind_first)
        if (self.tracker.opponent_model, self.tracker.blind_first) != (self.opponent_model, game.blind_first):
            raise ValueError("the tracker must use the solver's opponent model and move order")
        self.placements = game.placements
        self.q: dict[int, np.ndarray] = {}  # per tracker node
        # Per belief *up to symmetry*: the game, the window placements and the opponent models
        # are invariant under these board symmetries, so a belief and its images share values.
        self.symmetries = tuple(g for g in window_symmetries(game) if invariant(self.opponent_model, g))
        self.canonical_q: dict[tuple[bytes, bytes], np.ndarray] = {}
        self.loaded = False
        self.on_node = on_node

    def _canonical(self, node: int) -> tuple[tuple[bytes, bytes], np.ndarray]:
        """The belief's canonical key and the cell map into its canonical frame."""
        belief = self.tracker.beliefs[node]
        key, g = layers.key_of(belief.states, belief.probs, self.symmetries)
        return key, np.array(g)

    def values(self, node: int) -> np.ndarray:
        """Optimal expected final return of each of the 9 moves at a belief node."""
        found = self.q.get(node)
        if found is None:
            key, cells = self._canonical(node)
            canon = self.canonical_q.get(key)
            if canon is None:
                found = self._solve(node)
                canon = self.canonical_q[key] = np.empty(9)
                canon[cells] = found  # move a of this belief is move cells[a] of the canonical one
                if self.on_node:
                    self.on_node(len(self.canonical_q))
            else:
                found = canon[cells]
            self.q[node] = found
        return found

    def belief_values(self, states: np.ndarray, probs: np.ndarray) -> np.ndarray:
        """:meth:`values` of the belief ``(states, probs)``, given as arrays."""
        key, g = layers.key_of(states, probs, self.symmetries)
        canon = self.canonical_q.get(key)
        if canon is not None:
            return canon[np.array(g)]
        return self.values(self.tracker.intern(Belief(np.asarray(states, dtype=np.int32), np.asarray(probs))))

    def beliefs_values(self, beliefs: layers.Beliefs) -> np.ndarray:
        """:meth:`belief_values` of every belief of ``beliefs`` (one row each), canonicalised
        all at once."""
        images, chosen, _ = layers.canonical(beliefs, self.symmetries)
        rows, missing = np.zeros((len(beliefs), 9)), []
        for i, key in enumerate(layers.keys(images)):
            canon = self.canonical_q.get(key)
            if canon is None:
                missing.append(i)
            else:
                rows[i] = canon
        # Move a of a belief is move g[a] of its canonical image.
        out = np.take_along_axis(rows, np.array(self.symmetries)[chosen], axis=1)
        for i in missing:  # not in the table: solved by the recursion
            lo, hi = beliefs.offsets[i], beliefs.offsets[i + 1]
            out[i] = self.belief_values(beliefs.states[lo:hi], beliefs.probs[lo:hi])
        return out

    # --- the disk cache: one table per (window, rotate, model, move order) ------------------

    @property
    def cache_name(self) -> str:
        g, model = self.game, self.opponent_model.replace(":", "-")
        return (f"optimal-{g.window[0]}x{g.window[1]}{'-rotate' if g.rotate else ''}-{model}"
                f"-{'blind' if g.blind_first else 'sighted'}first{'-chosen' if g.chosen else ''}.npz")

    @property
    def cache_meta(self) -> str:
        g = self.game
        meta = f"optimal v3 window={g.window} rotate={g.rotate} model={self.opponent_model} blind_first={g.blind_first}"
        return meta + " sensing=chosen" if g.chosen else meta

    def table(self) -> dict[str, np.ndarray]:
        """Every solved canonical belief and its action values, as arrays (probabilities rounded
        to 12 decimals, as integers: see :func:`rbt_arena.belief.layers.canonical_key`)."""
        keys = sorted(self.canonical_q)
        states = [np.frombuffer(k[0], dtype=np.int32) for k in keys]
        rounded = [np.frombuffer(k[1], dtype=np.int64) for k in keys]
        return {
            "offsets": np.concatenate([[0], np.cumsum([len(s) for s in states])]).astype(np.int64),
            "states": np.concatenate(states).astype(np.int32),
            "rounded": np.concatenate(rounded).astype(np.int64),
            "q": np.array([self.canonical_q[k] for k in keys]),
        }

    def preload(self, arrays: dict[str, np.ndarray]) -> None:
        """Take action values solved earlier (see :meth:`table`)."""
        off, states, rounded = arrays["offsets"], arrays["states"], arrays["rounded"]
        for i, q in enumerate(arrays["q"]):
            lo, hi = off[i], off[i + 1]
            self.canonical_q[(states[lo:hi].tobytes(), rounded[lo:hi].tobytes())] = q
        self.loaded = True

    def solve_layers(self) -> float:
        """Solve every reachable belief at once, layer by layer (:mod:`rbt_arena.belief.layers`);
        the game's value."""
        built = layers.build(self.game, self.opponent_model, self.symmetries)
        values = built.values()
        for step, q in zip(built.steps, values):
            for key, row in zip(layers.keys(step.beliefs), q):
                self.canonical_q.setdefault(key, row)
            if self.on_node:
                self.on_node(len(self.canonical_q))
        return self._after_window(-1, None)

    def solve(self, use_cache: bool = True) -> float:
        """Solve every reachable belief (loading or filling the disk cache); the game's value."""
        from rbt_arena import cache

        if use_cache:
            cache.check_writable()  # before the work, not after it
        if use_cache and not self.canonical_q:
            arrays = cache.load(self.cache_name, self.cache_meta)
            if arrays is not None:
                self.preload(arrays)
        fresh = not self.loaded
        value = self.value()
        if use_cache and fresh:
            cache.save(self.cache_name, self.cache_meta, self.table())
        return value

    @property
    def beliefs_solved(self) -> int:
        """Distinct beliefs, up to the board's symmetries, with known action values."""
        return len(self.canonical_q)

    def node_value(self, node: int) -> float:
        return float(self.values(node).max())

    def _solve(self, node: int) -> np.ndarray:
        belief = self.tracker.beliefs[node]
        states, probs = belief.states, belief.probs
        q = np.full(9, -1.0)  # a cell occupied in every state loses for sure
        for a in np.flatnonzero((RESULT[states] != ILLEGAL).any(axis=0)):
            result = RESULT[states, a]
            value = -probs[result == ILLEGAL].sum() + probs[result == WINS].sum()
            live = result == GOES_ON
            if live.any():
                # The sighted reply: its wins count −1; what goes on is spread over windows.
                after = CHILD[states[live], a]
                pi = policy_table(self.opponent_model)[after] * probs[live, None]
                value -= pi[(RESULT[after] == WINS) & (pi > 0)].sum()
                value += self._after_window(node, int(a))
            q[a] = value
        return q

    def placement_values(self, node: int, action: int | None) -> np.ndarray:
        """Per window placement, the expected optimal value after ``action`` and that window
        (unnormalised by P(game goes on))."""
        out = np.zeros(len(self.placements))
        for i, cells in enumerate(self.placements):
            for _, child, mass in self.tracker.window_children(node, action, cells):
                out[i] += mass * self.node_value(child)
        return out

    def _after_window(self, node: int, action: int | None) -> float:
        """Expected optimal value after ``action`` (unnormalised by P(game goes on)): over the
        drawn windows, or through the best window under chosen sensing."""
        if self.game.chosen:
            return float(self.placement_values(node, action).max())
        total = 0.0
        for cells in self.placements:
            for _, child, mass in self.tracker.window_children(node, action, cells):
                total += mass * self.node_value(child)
        return total / len(self.placements)

    def value(self) -> float:
        """The optimal expected return of the whole game for the blind seat (solving every
        belief first, unless some are known)."""
        if not self.canonical_q:
            return self.solve_layers()
        return self._after_window(-1, None)

    def recursive_value(self) -> float:
        """The value by memoised recursion from the first window, without the layered engine:
        the reference that :meth:`solve_layers` is tested against (and much slower)."""
        return self._after_window(-1, None)
