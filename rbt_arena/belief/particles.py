"""A sampled (particle) belief of the blind seat, on any board, for bots that cannot or will not
track the exact one: ``n`` boards with weights, updated only from what the blind seat observes,
through an opponent model. Every random number comes from the generator it is given, so a seeded
bot plays the same games.

    >>> import numpy as np
    >>> from rbt_arena.rules.game import Game
    >>> f = ParticleFilter(Game(window=(2, 2)), n=64)
    >>> b = f.start(np.random.default_rng(1), ((0, 1, 3, 4), "...."))
    >>> b = f.update(b, np.random.default_rng(2), 4, ((1, 2, 4, 5), "..X."))
    >>> round(float(b.weights.sum()), 12), len(b.boards) == 64
    (1.0, True)

A particle is the sighted seat's marks, one ``uint64`` mask (:data:`~rbt_arena.rules.board.MASK`):
the blind seat knows its own.

**The update.** Each particle plays the blind move; the ones where it was illegal or ended the
game are dropped (the game went on). Each survivor draws the sighted reply from the opponent
model; the ones where the reply ended the game are dropped. The ones whose board does not show
what the window showed are dropped. RBT's observations are exact, so a particle survives or not:
its weight is 0 or 1, and depletion is the normal case, not an accident.

**Regeneration.** When fewer than ``n`` particles survive, the missing ones are drawn afresh from
the whole history: the sighted seat's moves are sampled ply by ply from the opponent model,
restricted to the moves every window seen says were possible (a cell a later window shows empty
or the blind seat plays later cannot hold a sighted mark yet; one that the next window shows must
be there by then; no move may end the game), and each such particle is weighted by the model's
probability of its moves over the sampler's (sequential importance sampling). A sample that runs
into a dead end is drawn again; if ``100 n`` tries find none, a depth-first search finds one (the
true history always exists). So a particle is never inconsistent with what the blind seat saw.
If the model rules every history out (a ``minimax`` model meeting a player who is not), the
particles are drawn under the uniform model, as the exact belief falls back to its posterior.

**Resampling.** Survivors and regenerated particles are two weighted samples of the same
posterior; they are mixed in proportion to their numbers and resampled (systematically) to ``n``
particles of equal weight.

**One engine for one game and for many.** :meth:`ParticleFilter.start_many` and
:meth:`ParticleFilter.update_many` filter a batch of games at the same blind turn at once, each
game drawing from its own generator in the order one game draws (the replies, then each
regeneration round, then the resampling): a batch holds, game by game, the particles of each
game filtered alone, and :meth:`~ParticleFilter.start` and :meth:`~ParticleFilter.update` are a
batch of one. The regeneration lives in :mod:`rbt_arena.belief.regeneration`, its inner loops
compiled in :mod:`rbt_arena.belief.particle_kernels` where numba is installed.

On the 3x3 board the opponent model is read from its table (:mod:`rbt_arena.fully_observable.opponents`,
any model, ``bot:<spec>`` ones too), and the filter draws the same numbers as RBT Arena 0.2's,
which kept 3x3 position numbers; beyond, the models are those of
:mod:`rbt_arena.fully_observable.engine`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from itertools import accumulate

import numpy as np

from rbt_arena.belief import regeneration
from rbt_arena.belief.regeneration import Plans, particle_kernels, search
from rbt_arena.fully_observable.engine import engine_for
from rbt_arena.fully_observable.opponents import canonical, policy_table
from rbt_arena.rules.game import GOES_ON_CODE, MASK, Game
from rbt_arena.rules.history import Observation, window_masks
from rbt_arena.rules.kernels import bit, board_arrays
from rbt_arena.rules.positions import position_numbers

__all__ = ["Observation", "ParticleBelief", "ParticleFilter", "systematic", "total_variation"]


@dataclass(frozen=True)
class ParticleBelief:
    """``n`` particles (sighted masks) with weights summing to 1, the blind seat's marks ``own``,
    the history they agree with, and how often this game's filter had to regenerate particles."""

    boards: np.ndarray
    weights: np.ndarray
    history: tuple = ()
    regenerations: int = 0
    regenerated: int = 0
    """Particles drawn afresh so far this game (the number of updates that needed it is ``regenerations``)."""
    own: int = 0
    game: Game | None = field(default=None, compare=False)
    positions: tuple[np.ndarray, np.ndarray] | None = field(default=None, compare=False, repr=False)
    """On the 3x3 board, :meth:`distribution` as a batch's filter computed it for all its games
    in one sort (None: computed when first asked)."""

    def masks(self) -> tuple[np.ndarray, np.ndarray]:
        """Distinct sighted masks (sorted) and their total weights."""
        masks, inverse = np.unique(self.boards, return_inverse=True)
        return masks, np.bincount(inverse.reshape(-1), weights=self.weights)

    def distribution(self) -> tuple[np.ndarray, np.ndarray]:
        """On the 3x3 board: distinct boards as position numbers (sorted, as
        :class:`rbt_arena.belief.exact.Belief` holds them) and their total weights."""
        if self.game is None or not self.game.is_classic:
            raise ValueError("position numbers are the 3x3 board's: use masks() on other boards")
        states, probs = self.positions or self._distribution
        return states.copy(), probs.copy()

    @cached_property
    def _distribution(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`distribution` of this belief alone, the same sums as :func:`_distributions`."""
        assert self.game is not None
        if len(self.boards) > 64:
            return _distributions(self.game, [self.own], [self.boards], [self.weights])[0]
        # np.unique's fixed cost dwarfs a few particles: the same sums in Python
        owns = np.full(len(self.boards), self.own, dtype=MASK)
        positions = position_numbers(*((owns, self.boards) if self.game.blind_first else (self.boards, owns)))
        totals: dict[int, float] = {}
        for p, w in zip(positions.tolist(), self.weights.tolist()):
            totals[p] = totals.get(p, 0.0) + w  # bincount's order: particle by particle
        states = sorted(totals)
        return np.array(states, dtype=np.int32), np.array([totals[p] for p in states], dtype=np.float64)


def _distributions(game: Game, owns: Sequence[int], boards: Sequence[np.ndarray],
                   weights: Sequence[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each game's distinct 3x3 position numbers and their total weights, all in one sort: the
    distinct (game, position number) pairs, each one's weights summed particle by particle in
    the game's order, as ``np.bincount`` sums one game's."""
    counts = [len(b) for b in boards]
    mine = np.repeat(np.asarray(owns, dtype=MASK), counts)
    sighted = np.concatenate(boards)
    numbers = position_numbers(*((mine, sighted) if game.blind_first else (sighted, mine)))
    keys = np.repeat(np.arange(len(boards), dtype=np.int64), counts) << 32 | numbers
    distinct, inverse = np.unique(keys, return_inverse=True)
    totals = np.bincount(inverse.reshape(-1), weights=np.concatenate(weights))
    bounds = np.searchsorted(distinct >> 32, np.arange(len(boards) + 1))
    states = (distinct & 0xFFFFFFFF).astype(np.int32)
    return [(states[bounds[i]:bounds[i + 1]], totals[bounds[i]:bounds[i + 1]]) for i in range(len(boards))]


@dataclass
class ParticleFilter:
    """The particle filter of one game's settings, ``n`` particles, an opponent model."""

    game: Game
    n: int = 64
    opponent_model: str = "uniform"

    def __post_init__(self) -> None:
        if not isinstance(self.n, int) or isinstance(self.n, bool) or self.n < 1:
            raise ValueError(f"a particle belief needs n >= 1 particles, got {self.n!r}")
        self.opponent_model = canonical(self.opponent_model)
        if not self.game.is_classic:
            self._engine = engine_for(self.game.geometry, self.opponent_model)
            self._uniform_engine = engine_for(self.game.geometry, "uniform")

    def model_rows(self, model: str, own: np.ndarray, sighted: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The model's reply distributions at the boards (the sighted seat to move; the blind
        marks ``own[i]``, the sighted ``sighted[i]``) as a table and each board's row in it: on
        3x3 the model's whole table by position number, beyond the boards' own rows
        (:data:`~rbt_arena.belief.regeneration.ModelRows`)."""
        if self.game.is_classic:
            x, o = (own, sighted) if self.game.blind_first else (sighted, own)
            return policy_table(model), position_numbers(x, o) if len(sighted) else np.zeros(0, dtype=np.int64)
        if not len(sighted):
            return np.zeros((1, self.game.geometry.cells)), np.zeros(0, dtype=np.int64)
        engine = self._engine if model == self.opponent_model else self._uniform_engine
        return engine.model_rows(sighted, own), np.arange(len(sighted))

    # --- the two steps, of one game and of a batch -----------------------------------------

    def start(self, rng: np.random.Generator, obs: Observation) -> ParticleBelief:
        """The belief at the blind seat's first turn, after its first window ``obs``."""
        return self.start_many([rng], [obs])[0]

    def update(self, belief: ParticleBelief, rng: np.random.Generator, action: int,
               obs: Observation) -> ParticleBelief:
        """The belief after the blind seat's ``action``, the sighted reply and the window ``obs``."""
        return self.update_many([belief], [rng], [action], [obs])[0]

    def start_many(self, rngs: Sequence[np.random.Generator], observations: Sequence[Observation]
                   ) -> list[ParticleBelief]:
        """:meth:`start` of each game: ``rngs[i]`` is game i's own generator, and
        ``observations[i]`` its first window."""
        g = _check(rngs, len(observations))
        owns = np.zeros(g, dtype=MASK)
        counts = np.full(g, self.n, dtype=np.int64)
        boards = np.zeros(int(counts.sum()), dtype=MASK)
        seg = np.repeat(np.arange(g), counts)
        if not self.game.blind_first:
            boards, alive = self._replies(rngs, owns, boards, seg, counts, regeneration.COMPILED)
            boards, seg = boards[alive], seg[alive]
        zero = [0] * g
        return self._settle(rngs, owns, boards, seg, [(o,) for o in observations], list(observations), zero, zero)

    def update_many(self, beliefs: Sequence[ParticleBelief], rngs: Sequence[np.random.Generator],
                    actions: Sequence[int], observations: Sequence[Observation]) -> list[ParticleBelief]:
        """:meth:`update` of each game: its belief, generator, the blind move and the next window.
        The beliefs must be at the same turn (histories of one length)."""
        g = _check(rngs, len(beliefs), len(actions), len(observations))
        if len({len(b.history) for b in beliefs}) > 1:
            raise ValueError("update_many takes games at the same blind turn: their histories differ in length")
        counts = np.array([len(b.boards) for b in beliefs], dtype=np.int64)
        boards = np.concatenate([b.boards for b in beliefs]) if g else np.zeros(0, dtype=MASK)
        seg = np.repeat(np.arange(g), counts)
        moves = np.asarray(actions, dtype=np.int64)
        owns = np.array([b.own for b in beliefs], dtype=MASK)
        fast = regeneration.COMPILED
        moved = regeneration.goes_on(self.game, owns[seg], boards, moves[seg], fast)
        owns = owns | bit(moves)
        boards, seg = boards[moved], seg[moved]
        replies, alive = self._replies(rngs, owns, boards, seg, np.bincount(seg, minlength=g), fast)
        histories = [b.history + (a, o) for b, a, o in zip(beliefs, actions, observations)]
        return self._settle(rngs, owns, replies[alive], seg[alive], histories, list(observations),
                            [b.regenerations for b in beliefs], [b.regenerated for b in beliefs])

    def advance(self, rng: np.random.Generator, own: int, boards: np.ndarray, action: int) -> np.ndarray:
        """The filter's step without its window, regeneration or resampling, for a planner's
        imagined histories: the boards (the blind seat holding ``own``) where ``action`` leaves the
        game going on, each after one reply drawn from the model where the game still goes on, in
        the order of ``boards``. X in the centre of four empty boards; O replies at cells 6, 2, 0, 0:

            >>> f = ParticleFilter(Game(window=(2, 2)), n=4)
            >>> f.advance(np.random.default_rng(0), 0, np.zeros(4, dtype=np.uint64), 4).tolist()
            [64, 4, 1, 1]
        """
        boards = np.asarray(boards, dtype=MASK)
        fast = regeneration.COMPILED
        moves = np.full(len(boards), action, dtype=np.int64)
        moved = boards[regeneration.goes_on(self.game, np.full(len(boards), own, dtype=MASK), boards, moves, fast)]
        after, alive = self._replies([rng], np.array([own | 1 << action], dtype=MASK), moved,
                                     np.zeros(len(moved), dtype=np.int64), np.array([len(moved)]), fast)
        return after[alive]

    def propagate(self, rng: np.random.Generator, own: int, boards: np.ndarray, action: int, window: int,
                  shown: int) -> np.ndarray:
        """:meth:`advance`'s boards that show the sighted marks ``shown`` in the cells of the mask
        ``window`` (none, if no board does). The window at cells 0, 1, 3 and 4 shows no O, so the
        boards of the replies drawn there are dropped:

            >>> f = ParticleFilter(Game(window=(2, 2)), n=4)
            >>> f.propagate(np.random.default_rng(0), 0, np.zeros(4, dtype=np.uint64), 4, 0b11011, 0).tolist()
            [64, 4]
        """
        after = self.advance(rng, own, boards, action)
        return after[(after & np.uint64(window)) == np.uint64(shown)]

    def regenerate(self, rng: np.random.Generator, history: tuple, count: int) -> tuple[np.ndarray, np.ndarray]:
        """``count`` boards drawn afresh so as to agree with every window of ``history``, and
        their importance weights (summing to 1); see the module docstring."""
        found = regeneration.regenerate(self.game, self.model_rows, self.opponent_model, [rng], [history],
                                        np.zeros(1, dtype=np.int64), np.array([count], dtype=np.int64))
        return found[0]

    # --- inside --------------------------------------------------------------------------

    def _replies(self, rngs: Sequence[np.random.Generator], owns: np.ndarray, boards: np.ndarray, seg: np.ndarray,
                 counts: np.ndarray, fast: bool) -> tuple[np.ndarray, np.ndarray]:
        """One reply per board (``seg``: each board's game) drawn from the model: the boards
        after it, and which go on."""
        if not len(boards):
            return boards, np.zeros(0, dtype=bool)
        own = owns[seg]
        table, rows = self.model_rows(self.opponent_model, own, boards)
        u = _uniforms(rngs, counts)
        if fast:
            arrays = board_arrays(self.game.geometry)
            return particle_kernels().replies(boards, own, table, rows, u, arrays.full, arrays.through_start,
                                              arrays.through_lines)
        cdf = np.cumsum(table[rows], axis=1)
        cells = np.minimum((cdf <= (u * cdf[:, -1])[:, None]).sum(axis=1), self.game.geometry.cells - 1)
        result = self.game.geometry.place_many(boards, own, cells)[1]
        return boards | bit(cells), (result == GOES_ON_CODE) & (cdf[:, -1] > 0)

    def _settle(self, rngs: Sequence[np.random.Generator], owns: np.ndarray, boards: np.ndarray, seg: np.ndarray,
                histories: list[tuple], observations: list[Observation], regenerations: list[int],
                regenerated: list[int]) -> list[ParticleBelief]:
        """Keep each game's boards that show its window, regenerate the missing ones, resample to ``n``."""
        g, n = len(rngs), self.n
        masks = np.array([window_masks(self.game, o) for o in observations], dtype=MASK)
        window, own_shown, shown = masks.reshape(g, 3).T
        looked = np.array([bool(o[0]) for o in observations], dtype=bool)
        fits = (owns & window) == own_shown
        keep = ~looked[seg] | (fits[seg] & ((boards & window[seg]) == shown[seg]))
        boards, seg = boards[keep], seg[keep]
        kept = np.bincount(seg, minlength=g).tolist()  # (Python lists: most batches are small, many of one game)
        off = list(accumulate(kept, initial=0))
        need = [i for i, k in enumerate(kept) if k < n]
        fresh = regeneration.regenerate(self.game, self.model_rows, self.opponent_model, rngs, histories,
                                        np.array(need, dtype=np.int64),
                                        np.array([n - kept[i] for i in need], dtype=np.int64),
                                        regeneration.COMPILED) if need else {}
        # A game that kept all n particles resamples equal weights: one cdf for all of them, and
        # one uniform each (systematic's), in one search.
        whole = [i for i, k in enumerate(kept) if k == n]
        picks_of = {}
        if whole:
            equal = np.full(n, 1.0 / n)
            picked = np.minimum(np.searchsorted(np.cumsum(equal / equal.sum()), (
                np.array([rngs[i].random() for i in whole])[:, None] + np.arange(n)) / n, side="right"), n - 1)
            picks_of = dict(zip(whole, picked))
        settled, counters = [], []
        for i in range(g):
            b, k = boards[off[i]:off[i + 1]], kept[i]
            regens, drawn = regenerations[i], regenerated[i]
            if k == n:
                settled.append(b[picks_of[i]])
            else:
                fb, fw = fresh[i]
                weights = np.concatenate([np.full(k, 1.0 / n) if k else np.zeros(0), fw * ((n - k) / n)])
                b = np.concatenate([b, fb])
                regens, drawn = regens + 1, drawn + len(fb)
                settled.append(b[systematic(rngs[i], weights / weights.sum(), n)])
            counters.append((regens, drawn))
        equal_weights = [np.full(n, 1.0 / n) for _ in range(g)]
        positions: list = [None] * g
        if self.game.is_classic and g > 1:  # one sort for every game (one game's is done when asked)
            positions = _distributions(self.game, owns.tolist(), settled, equal_weights)
        return [ParticleBelief(settled[i], equal_weights[i], histories[i], *counters[i], int(owns[i]), self.game,
                               positions[i]) for i in range(g)]

    # --- checks ----------------------------------------------------------------------------

    def consistent(self, belief: ParticleBelief) -> np.ndarray:
        """For each particle, whether a history of sighted moves leads to it that agrees with every
        window the blind seat saw and with its own moves (the property the filter keeps)."""
        plans = Plans(self.game, [belief.history])
        return np.array([search(self.game, plans, int(b)) is not None for b in belief.boards])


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
    parts = [rngs[j].random(c) for j, c in enumerate(counts.tolist()) if c]
    return parts[0] if len(parts) == 1 else np.concatenate(parts) if parts else np.zeros(0)


def systematic(rng: np.random.Generator, weights: np.ndarray, n: int) -> np.ndarray:
    """Systematic resampling: ``n`` indices with one uniform number."""
    positions = (rng.random() + np.arange(n)) / n
    return np.minimum(np.searchsorted(np.cumsum(weights), positions, side="right"), len(weights) - 1)


def total_variation(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> float:
    """The total-variation distance of two beliefs given as (sorted states, probabilities)."""
    at = np.minimum(np.searchsorted(b[0], a[0]), len(b[0]) - 1) if len(b[0]) else None
    if at is not None and (b[0][at] == a[0]).all():  # a's states are among b's: b's are the union
        gaps = np.abs(b[1])
        gaps[at] = np.abs(a[1] - b[1][at])
        return 0.5 * float(gaps.sum())
    states = np.union1d(a[0], b[0])
    pa = np.zeros(len(states))
    pb = np.zeros(len(states))
    pa[np.searchsorted(states, a[0])] = a[1]
    pb[np.searchsorted(states, b[0])] = b[1]
    return 0.5 * float(np.abs(pa - pb).sum())
