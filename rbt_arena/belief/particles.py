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

A particle is the sighted seat's marks, one ``int64`` mask: the blind seat knows its own.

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

On the 3x3 board the opponent model is read from its table (:mod:`rbt_arena.fully_observable.opponents`,
any model, ``bot:<spec>`` ones too), and the filter draws the same numbers as RBT Arena 0.2's,
which kept 3x3 position numbers; beyond, the models are those of
:mod:`rbt_arena.fully_observable.engine`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from rbt_arena.fully_observable.engine import engine_for
from rbt_arena.fully_observable.opponents import canonical, policy_table
from rbt_arena.rules.game import GOES_ON_CODE, Game, Geometry, Seat
from rbt_arena.rules.history import Observation, window_masks
from rbt_arena.rules.positions import position_numbers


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

    def masks(self) -> tuple[np.ndarray, np.ndarray]:
        """Distinct sighted masks (sorted) and their total weights."""
        masks, inverse = np.unique(self.boards, return_inverse=True)
        return masks, np.bincount(inverse.reshape(-1), weights=self.weights)

    @cached_property
    def _distribution(self) -> tuple[np.ndarray, np.ndarray]:  # rbt_arena.belief.particle_batch fills it in batches
        positions = _positions(self.game, self.own, self.boards)  # type: ignore[arg-type]
        if len(positions) <= 64:  # np.unique's fixed cost dwarfs a few particles: the same sums in Python
            totals: dict[int, float] = {}
            for p, w in zip(positions.tolist(), self.weights.tolist()):
                totals[p] = totals.get(p, 0.0) + w  # bincount's order: particle by particle
            states = sorted(totals)
            return np.array(states, dtype=np.int32), np.array([totals[p] for p in states], dtype=np.float64)
        found, inverse = np.unique(positions, return_inverse=True)
        return found.astype(np.int32), np.bincount(inverse.reshape(-1), weights=self.weights)

    def distribution(self) -> tuple[np.ndarray, np.ndarray]:
        """On the 3x3 board: distinct boards as position numbers (sorted, as
        :class:`rbt_arena.belief.exact.Belief` holds them) and their total weights (computed once)."""
        if self.game is None or not self.game.is_classic:
            raise ValueError("position numbers are the 3x3 board's: use masks() on other boards")
        states, probs = self._distribution
        return states.copy(), probs.copy()


def _positions(game: Game, own: int, sighted: np.ndarray) -> np.ndarray:
    """The 3x3 position number of each board."""
    if game.blind_first:
        return position_numbers(np.full(len(sighted), own), sighted)
    return position_numbers(sighted, np.full(len(sighted), own))


def _results(mover: np.ndarray, other: np.ndarray, geometry: Geometry, cells: np.ndarray | None = None) -> np.ndarray:
    """What the mover playing each cell (every cell, or ``cells[i]`` for board i) does: the codes of
    :data:`~rbt_arena.rules.game.MOVE_RESULTS`, by :meth:`~rbt_arena.rules.game.Geometry.place_many`."""
    mover, other = mover.astype(np.int64), other.astype(np.int64)
    if cells is None:
        mover, other = mover[:, None], other[:, None]
        cells = np.arange(geometry.cells)[None, :]
    return geometry.place_many(mover, other, cells)[1]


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
        self._geometry = self.game.geometry
        self._cells = self.game.geometry.cells
        self._sighted_mark = self.game.mark(Seat.SIGHTED)
        self._blind_mark = self.game.mark(Seat.BLIND)

    # --- the opponent model --------------------------------------------------------------

    def _pi(self, model: str, own: int, sighted: np.ndarray) -> np.ndarray:
        """The model's reply distribution at each board (the sighted seat to move)."""
        if self.game.is_classic and not len(sighted):
            return np.zeros((0, 9))
        return self._pi_rows(model, np.full(len(sighted), own, dtype=np.int64), sighted)

    def _pi_rows(self, model: str, own: np.ndarray, sighted: np.ndarray) -> np.ndarray:
        """:meth:`_pi` with the blind marks of each board (``own[i]``)."""
        if self.game.is_classic:
            x, o = (own, sighted) if self.game.blind_first else (sighted, own)
            return policy_table(model)[position_numbers(x, o)]
        engine = self._engine if model == self.opponent_model else self._uniform_engine
        return engine.model_rows(sighted, own)

    # --- the two steps -------------------------------------------------------------------

    def start(self, rng: np.random.Generator, obs: Observation) -> ParticleBelief:
        """The belief at the blind seat's first turn, after its first window ``obs``."""
        boards = np.zeros(self.n, dtype=np.int64)
        if not self.game.blind_first:
            boards, alive = self._replies(rng, 0, boards, self.opponent_model)
            boards = boards[alive]
        return self._settle(rng, 0, boards, (obs,), obs, regenerations=0, regenerated=0)

    def update(self, belief: ParticleBelief, rng: np.random.Generator, action: int,
               obs: Observation) -> ParticleBelief:
        """The belief after the blind seat's ``action``, the sighted reply and the window ``obs``."""
        boards = belief.boards
        moved = _results(np.full(len(boards), belief.own), boards, self._geometry,
                         np.full(len(boards), action)) == GOES_ON_CODE
        own = belief.own | 1 << action
        replies, alive = self._replies(rng, own, boards[moved], self.opponent_model)
        return self._settle(rng, own, replies[alive], belief.history + (action, obs), obs,
                            belief.regenerations, belief.regenerated)

    # --- inside --------------------------------------------------------------------------

    def _replies(self, rng: np.random.Generator, own: int, boards: np.ndarray,
                 model: str) -> tuple[np.ndarray, np.ndarray]:
        """One reply per board drawn from the model: the boards after it, and which go on."""
        if not len(boards):
            return boards, np.zeros(0, dtype=bool)
        cdf = np.cumsum(self._pi(model, own, boards), axis=1)
        u = rng.random(len(boards)) * cdf[:, -1]
        cells = np.minimum((cdf <= u[:, None]).sum(axis=1), self._cells - 1)
        result = _results(boards, np.full(len(boards), own), self._geometry, cells)
        return boards | np.left_shift(np.int64(1), cells), (result == GOES_ON_CODE) & (cdf[:, -1] > 0)

    def _shows(self, own: int, boards: np.ndarray, obs: Observation) -> np.ndarray:
        """Which boards show ``obs`` through its window."""
        window, own_shown, shown = window_masks(self.game, obs)
        if own & window != own_shown:
            return np.zeros(len(boards), dtype=bool)
        return (boards & window) == shown

    def _settle(self, rng: np.random.Generator, own: int, boards: np.ndarray, history: tuple, obs: Observation,
                regenerations: int, regenerated: int) -> ParticleBelief:
        """Keep the boards that show ``obs``, regenerate the missing ones, resample to ``n``."""
        if obs[0]:
            boards = boards[self._shows(own, boards, obs)]
        kept = len(boards)
        weights = np.full(kept, 1.0 / self.n) if kept else np.zeros(0)
        if kept < self.n:
            fresh, fresh_weights = self.regenerate(rng, history, self.n - kept)
            weights = np.concatenate([weights, fresh_weights * ((self.n - kept) / self.n)])
            boards = np.concatenate([boards, fresh])
            regenerations, regenerated = regenerations + 1, regenerated + len(fresh)
        weights = weights / weights.sum()
        picks = systematic(rng, weights, self.n)
        return ParticleBelief(boards[picks].astype(np.int64), np.full(self.n, 1.0 / self.n), history,
                              regenerations, regenerated, own, self.game)

    def regenerate(self, rng: np.random.Generator, history: tuple, count: int) -> tuple[np.ndarray, np.ndarray]:
        """``count`` boards drawn afresh so as to agree with every window of ``history``, and
        their importance weights (summing to 1); see the module docstring."""
        for model in (self.opponent_model, "uniform"):
            boards, weights = self._sample(rng, history, count, model)
            if len(boards):
                return boards, weights / weights.sum()
        board = self._search(history)  # the true history exists: some board is consistent
        return np.full(count, board, dtype=np.int64), np.full(count, 1.0 / count)

    def _sample(self, rng: np.random.Generator, history: tuple, count: int,
                model: str) -> tuple[np.ndarray, np.ndarray]:
        """Constrained sequential sampling, all samples at once; dead ends drawn again, up to
        ``100 count`` tries in all."""
        plan = _Plan(self.game, history)
        got_boards: list[np.ndarray] = []
        got_weights: list[np.ndarray] = []
        tries, have = 0, 0
        while have < count and tries < 100 * count:
            m = max(2 * (count - have), 8)
            tries += m
            boards = np.zeros(m, dtype=np.int64)
            logw = np.zeros(m)
            alive = np.ones(m, dtype=bool)
            own = 0
            for step in plan.steps:
                if step.blind is not None:
                    alive &= _results(np.full(m, own), boards, self._geometry, np.full(m, step.blind)) == GOES_ON_CODE
                    own |= 1 << step.blind
                    boards = np.where(alive, boards, 0)
                    continue
                pi = np.zeros((m, self._cells))  # dead samples keep zero rows: nothing of theirs is used
                pi[alive] = self._pi(model, own, boards[alive])
                free = (boards | own)[:, None] >> np.arange(self._cells) & 1 == 0
                allowed = (pi > 0) & (_results(boards, np.full(m, own), self._geometry) == GOES_ON_CODE) \
                    & ~step.forbidden[None, :]
                forced = step.required & free
                n_forced = forced.sum(axis=1)
                alive &= n_forced <= 1
                choice_mask = np.where((n_forced == 1)[:, None], forced & allowed, allowed)
                weights = np.where(choice_mask, pi, 0.0)
                total = weights.sum(axis=1)
                alive &= total > 0
                cdf = np.cumsum(weights, axis=1)
                u = rng.random(m) * total
                cells = np.minimum((cdf <= u[:, None]).sum(axis=1), self._cells - 1)
                chosen = pi[np.arange(m), cells]
                # importance weight of this ply: model probability over sampler probability
                logw += np.where(alive, np.log(np.where(alive, np.where(n_forced == 1, chosen, total), 1.0)), 0.0)
                alive &= free[np.arange(m), cells]
                boards = np.where(alive, boards | np.left_shift(np.int64(1), cells), 0)
            ok = alive & plan.consistent(boards)
            got_boards.append(boards[ok])
            got_weights.append(np.exp(logw[ok]))
            have += int(ok.sum())
        if not have:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        boards, weights = np.concatenate(got_boards)[:count], np.concatenate(got_weights)[:count]
        return boards, weights

    def _search(self, history: tuple) -> int:
        """A board consistent with ``history``, by depth-first search over the sighted moves."""
        plan = _Plan(self.game, history)
        geometry = self._geometry

        def walk(own: int, board: int, at: int) -> int | None:
            if at == len(plan.steps):
                return board if plan.consistent(np.array([board]))[0] else None
            step = plan.steps[at]
            if step.blind is not None:
                if not _goes_on(own, board, step.blind, geometry):
                    return None
                return walk(own | 1 << step.blind, board, at + 1)
            empty = [c for c in range(geometry.cells) if not (own | board) >> c & 1]
            required = [c for c in np.flatnonzero(step.required).tolist() if c in empty]
            if len(required) > 1:
                return None
            for c in required or [c for c in empty if not step.forbidden[c]]:
                if not step.forbidden[c] and _goes_on(board, own, c, geometry):
                    found = walk(own, board | 1 << c, at + 1)
                    if found is not None:
                        return found
            return None

        found = walk(0, 0, 0)
        if found is None:
            raise ValueError("no board agrees with this history: it cannot have happened")
        return found

    # --- checks ----------------------------------------------------------------------------

    def consistent(self, belief: ParticleBelief) -> np.ndarray:
        """For each particle, whether a history of sighted moves leads to it that agrees with every
        window the blind seat saw and with its own moves (the property the filter keeps)."""
        return np.array([self._agrees(int(b), belief.history) for b in belief.boards])

    def _agrees(self, board: int, history: tuple) -> bool:
        plan = _Plan(self.game, history)
        if not plan.consistent(np.array([board]))[0]:
            return False
        return _reaches(plan, board, self._geometry)


def _goes_on(mover: int, other: int, cell: int, geometry: Geometry) -> bool:
    """Whether the mover playing ``cell`` leaves the game going on (:meth:`Geometry.place`)."""
    return geometry.place(mover, other, cell)[1] is None


@dataclass
class _Step:
    blind: int | None = None  # a blind move, or a sighted ply (None) with its constraints
    forbidden: Any = None  # cells no sighted mark may take at this ply
    required: Any = None  # cells the next window shows holding the sighted mark


class _Plan:
    """The plies of a history in order, with what each sighted ply must respect."""

    def __init__(self, game: Game, history: tuple) -> None:
        self.game = game
        n = game.geometry.cells
        observations = list(history[0::2])
        moves = list(history[1::2])
        sighted_mark = game.mark(Seat.SIGHTED)
        # turn t: window observations[t] is shown before the blind seat's move t (if any)
        shown_empty = [np.zeros(n, dtype=bool) for _ in observations]
        shown_mark = [np.zeros(n, dtype=bool) for _ in observations]
        for t, (cells, contents) in enumerate(observations):
            for c, ch in zip(cells, contents):
                shown_empty[t][c] = ch == "."
                shown_mark[t][c] = ch == sighted_mark
        self.observations = observations
        self.last = window_masks(game, observations[-1]) if observations else None
        self.steps: list[_Step] = []
        plies = []
        if not game.blind_first:
            plies.append(("s", 0))  # the sighted ply before window 0
        for t, move in enumerate(moves):
            plies.append(("b", move))
            plies.append(("s", t + 1))  # the sighted ply before window t+1
        for kind, value in plies:
            if kind == "b":
                self.steps.append(_Step(blind=value))
                continue
            t = value  # the window this ply comes before
            later_empty = np.zeros(n, dtype=bool)
            for u in range(t, len(observations)):
                later_empty |= shown_empty[u]
            later_moves = np.zeros(n, dtype=bool)
            for u in range(t, len(moves)):
                later_moves[moves[u]] = True
            self.steps.append(_Step(forbidden=later_empty | later_moves, required=shown_mark[t]))

    def consistent(self, boards: np.ndarray) -> np.ndarray:
        """Whether each final board shows the last window's sighted marks (and nothing in an empty
        cell it showed): the boards a valid history of these plies can end on."""
        if self.last is None:
            return np.ones(len(boards), dtype=bool)
        window, _, shown = self.last
        return (np.asarray(boards, dtype=np.int64) & window) == shown


def _reaches(plan: _Plan, board: int, geometry: Geometry) -> bool:
    """Whether some history of sighted moves through ``plan`` ends on ``board`` (a search over the
    sighted marks of ``board``, placed in the plies the windows allow)."""

    def walk(own: int, current: int, at: int) -> bool:
        if at == len(plan.steps):
            return current == board
        step = plan.steps[at]
        if step.blind is not None:
            return _goes_on(own, current, step.blind, geometry) and walk(own | 1 << step.blind, current,
                                                                                     at + 1)
        empty = [c for c in range(geometry.cells) if not (own | current) >> c & 1]
        required = [c for c in np.flatnonzero(step.required).tolist() if c in empty]
        if len(required) > 1:
            return False
        for c in required or [c for c in empty if board >> c & 1]:
            if step.forbidden[c] or not _goes_on(current, own, c, geometry) or not board >> c & 1:
                continue
            if walk(own, current | 1 << c, at + 1):
                return True
        return False

    return walk(0, 0, 0)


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
