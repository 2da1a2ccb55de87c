"""A sampled (particle) belief of the blind seat, for bots that cannot or will not track the exact
one: ``n`` full boards with weights, updated only from what the blind seat observes, through an
opponent model. Every random number comes from the generator it is given, so a seeded bot plays
the same games.

    >>> import numpy as np
    >>> from rbt_arena.rules.game import Game
    >>> f = ParticleFilter(Game(window=(2, 2)), n=64)
    >>> b = f.start(np.random.default_rng(1), ((0, 1, 3, 4), "...."))
    >>> b = f.update(b, np.random.default_rng(2), 4, ((1, 2, 4, 5), "..X."))
    >>> round(float(b.weights.sum()), 12), len(b.boards) == 64
    (1.0, True)

**The update.** Each particle plays the blind move; the ones where it was illegal or ended the
game are dropped (the game went on). Each survivor draws the sighted reply from the opponent
model; the ones where the reply ended the game are dropped. The ones whose board does not show
what the window showed are dropped. RBT's observations are exact, so a particle survives or not:
its weight is 0 or 1, and depletion is the normal case, not an accident.

**Regeneration.** When fewer than ``n`` particles survive, the missing ones are drawn afresh from
the whole history: the sighted seat's moves are sampled ply by ply from the opponent model,
restricted to the moves every window seen says were possible (a cell a later window shows empty
or the blind seat plays later cannot hold an O yet; an O that the next window shows must be there
by then; no move may end the game), and each such particle is weighted by the model's
probability of its moves over the sampler's (sequential importance sampling). A sample that runs
into a dead end is drawn again; if ``100 n`` tries find none, a depth-first search finds one (the
true history always exists). So a particle is never inconsistent with what the blind seat saw.
If the model rules every history out (a ``minimax`` model meeting a player who is not), the
particles are drawn under the uniform model, as the exact belief falls back to its posterior.

**Resampling.** Survivors and regenerated particles are two weighted samples of the same
posterior; they are mixed in proportion to their numbers and resampled (systematically) to ``n``
particles of equal weight.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np

from rbt_arena.fully_observable.opponents import canonical, policy_table
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import CELLS, CHILD, GOES_ON, RESULT, WINDOW_CODE, O, X, code_texts

Observation = tuple[tuple[int, ...], str]


@cache
def _codes(n: int) -> dict[str, int]:
    return {text: code for code, text in enumerate(code_texts(n))}


def _code(cells: tuple[int, ...], contents: str) -> int:
    """A window's contents as the integer ``WINDOW_CODE`` gives it."""
    return _codes(len(cells))[contents]


@dataclass(frozen=True)
class ParticleBelief:
    """``n`` boards (position numbers) with weights summing to 1, the history they agree with,
    and how often this game's filter had to regenerate particles."""

    boards: np.ndarray
    weights: np.ndarray
    history: tuple = ()
    regenerations: int = 0
    regenerated: int = 0
    """Particles drawn afresh so far this game (the number of updates that needed it is ``regenerations``)."""

    def distribution(self) -> tuple[np.ndarray, np.ndarray]:
        """Distinct boards (sorted) and their total weights."""
        states, inverse = np.unique(self.boards, return_inverse=True)
        return states.astype(np.int32), np.bincount(inverse.reshape(-1), weights=self.weights)


@dataclass
class ParticleFilter:
    """The particle filter of one game's settings, ``n`` particles, an opponent model."""

    game: Game
    n: int = 64
    opponent_model: str = "uniform"
    _pi: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.game.require_classic("the particle belief")
        if not isinstance(self.n, int) or isinstance(self.n, bool) or self.n < 1:
            raise ValueError(f"a particle belief needs n >= 1 particles, got {self.n!r}")
        self.opponent_model = canonical(self.opponent_model)
        self._pi = policy_table(self.opponent_model)
        self._blind_mark = X if self.game.blind_first else O
        self._sighted_mark = O if self.game.blind_first else X

    # --- the two steps -------------------------------------------------------------------

    def start(self, rng: np.random.Generator, obs: Observation) -> ParticleBelief:
        """The belief at the blind seat's first turn, after its first window ``obs``."""
        boards = np.zeros(self.n, dtype=np.int64)
        if not self.game.blind_first:
            boards, alive = self._replies(rng, boards, self._pi)
            boards = boards[alive]
        return self._settle(rng, boards, (obs,), obs, regenerations=0, regenerated=0)

    def update(self, belief: ParticleBelief, rng: np.random.Generator, action: int,
               obs: Observation) -> ParticleBelief:
        """The belief after the blind seat's ``action``, the sighted reply and the window ``obs``."""
        boards = belief.boards
        moved = RESULT[boards, action] == GOES_ON
        after = CHILD[boards[moved], action]
        replies, alive = self._replies(rng, after, self._pi)
        return self._settle(rng, replies[alive], belief.history + (action, obs), obs,
                            belief.regenerations, belief.regenerated)

    # --- inside --------------------------------------------------------------------------

    def _replies(self, rng: np.random.Generator, boards: np.ndarray, pi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One reply per board drawn from ``pi``: the boards after it, and which go on."""
        if not len(boards):
            return boards, np.zeros(0, dtype=bool)
        cdf = np.cumsum(pi[boards], axis=1)
        u = rng.random(len(boards)) * cdf[:, -1]
        cells = np.minimum((cdf <= u[:, None]).sum(axis=1), 8)
        return CHILD[boards, cells], (RESULT[boards, cells] == GOES_ON) & (cdf[:, -1] > 0)

    def _settle(self, rng: np.random.Generator, boards: np.ndarray, history: tuple, obs: Observation,
                regenerations: int, regenerated: int) -> ParticleBelief:
        """Keep the boards that show ``obs``, regenerate the missing ones, resample to ``n``."""
        cells, contents = obs
        if cells:
            boards = boards[(CELLS[boards][:, list(cells)] @ WINDOW_CODE[: len(cells)]) == _code(cells, contents)]
        kept = len(boards)
        weights = np.full(kept, 1.0 / self.n) if kept else np.zeros(0)
        if kept < self.n:
            fresh, fresh_weights = self.regenerate(rng, history, self.n - kept)
            weights = np.concatenate([weights, fresh_weights * ((self.n - kept) / self.n)])
            boards = np.concatenate([boards, fresh])
            regenerations, regenerated = regenerations + 1, regenerated + len(fresh)
        weights = weights / weights.sum()
        picks = _systematic(rng, weights, self.n)
        return ParticleBelief(boards[picks].astype(np.int64), np.full(self.n, 1.0 / self.n), history,
                              regenerations, regenerated)

    def regenerate(self, rng: np.random.Generator, history: tuple, count: int) -> tuple[np.ndarray, np.ndarray]:
        """``count`` boards drawn afresh so as to agree with every window of ``history``, and
        their importance weights (summing to 1); see the module docstring."""
        for pi in (self._pi, policy_table("uniform")):
            boards, weights = self._sample(rng, history, count, pi)
            if len(boards):
                return boards, weights / weights.sum()
        board = self._search(history)  # the true history exists: some board is consistent
        return np.full(count, board, dtype=np.int64), np.full(count, 1.0 / count)

    def _sample(self, rng: np.random.Generator, history: tuple, count: int,
                pi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
            for step in plan.steps:
                if step.blind is not None:
                    result = RESULT[boards, step.blind]
                    alive &= result == GOES_ON
                    boards = np.where(alive, CHILD[boards, step.blind], 0)
                    continue
                allowed = (pi[boards] > 0) & (RESULT[boards] == GOES_ON) & ~step.forbidden[None, :]
                forced = step.required & (CELLS[boards] == 0)
                n_forced = forced.sum(axis=1)
                alive &= n_forced <= 1
                choice_mask = np.where((n_forced == 1)[:, None], forced & allowed, allowed)
                weights = np.where(choice_mask, pi[boards], 0.0)
                total = weights.sum(axis=1)
                alive &= total > 0
                cdf = np.cumsum(weights, axis=1)
                u = rng.random(m) * total
                cells = np.minimum((cdf <= u[:, None]).sum(axis=1), 8)
                chosen = pi[boards, cells]
                # importance weight of this ply: model probability over sampler probability
                logw += np.where(alive, np.log(np.where(alive, np.where(n_forced == 1, chosen, total), 1.0)), 0.0)
                boards = np.where(alive, CHILD[boards, cells], 0)
                alive &= boards >= 0
                boards = np.maximum(boards, 0)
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

        def walk(board: int, at: int) -> int | None:
            if at == len(plan.steps):
                return board if plan.consistent(np.array([board]))[0] else None
            step = plan.steps[at]
            if step.blind is not None:
                if RESULT[board, step.blind] != GOES_ON:
                    return None
                return walk(int(CHILD[board, step.blind]), at + 1)
            required = [int(c) for c in np.flatnonzero(step.required) if CELLS[board, c] == 0]
            if len(required) > 1:
                return None
            options = required or [c for c in range(9) if RESULT[board, c] == GOES_ON and not step.forbidden[c]]
            for c in options:
                if RESULT[board, c] == GOES_ON and not step.forbidden[c]:
                    found = walk(int(CHILD[board, c]), at + 1)
                    if found is not None:
                        return found
            return None

        found = walk(0, 0)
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
        try:
            return _reaches(plan, board)
        except RecursionError:  # pragma: no cover
            return False


@dataclass
class _Step:
    blind: int | None = None  # a blind move, or a sighted ply (None) with its constraints
    forbidden: Any = None  # cells no O may take at this ply
    required: Any = None  # cells the next window shows holding the sighted mark


class _Plan:
    """The plies of a history in order, with what each sighted ply must respect."""

    def __init__(self, game: Game, history: tuple) -> None:
        self.game = game
        observations = list(history[0::2])
        moves = list(history[1::2])
        sighted_mark = O if game.blind_first else X
        # turn t: window observations[t] is shown before the blind seat's move t (if any)
        shown_empty = [np.zeros(9, dtype=bool) for _ in observations]
        shown_mark = [np.zeros(9, dtype=bool) for _ in observations]
        for t, (cells, contents) in enumerate(observations):
            for c, ch in zip(cells, contents):
                shown_empty[t][c] = ch == "."
                shown_mark[t][c] = ch == ("O" if sighted_mark == O else "X")
        self.observations = observations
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
            later_empty = np.zeros(9, dtype=bool)
            for u in range(t, len(observations)):
                later_empty |= shown_empty[u]
            later_moves = np.zeros(9, dtype=bool)
            for u in range(t, len(moves)):
                later_moves[moves[u]] = True
            self.steps.append(_Step(forbidden=later_empty | later_moves, required=shown_mark[t]))

    def consistent(self, boards: np.ndarray) -> np.ndarray:
        """Whether each final board shows every window's sighted marks and no later-seen empty
        cell holds a mark: the boards a valid history of these plies can end on."""
        ok = np.ones(len(boards), dtype=bool)
        if not self.observations:
            return ok
        cells, contents = self.observations[-1]
        if cells:
            ok &= (CELLS[boards][:, list(cells)] @ WINDOW_CODE[: len(cells)]) == _code(cells, contents)
        return ok


def _reaches(plan: _Plan, board: int) -> bool:
    """Whether some history of sighted moves through ``plan`` ends on ``board`` (a search over the
    sighted marks of ``board``, placed in the plies the windows allow)."""
    target = CELLS[board]

    def walk(current: int, at: int) -> bool:
        if at == len(plan.steps):
            return current == board
        step = plan.steps[at]
        if step.blind is not None:
            return RESULT[current, step.blind] == GOES_ON and walk(int(CHILD[current, step.blind]), at + 1)
        required = [int(c) for c in np.flatnonzero(step.required) if CELLS[current, c] == 0]
        if len(required) > 1:
            return False
        options = required or [c for c in range(9) if CELLS[current, c] == 0 and target[c] != 0
                               and target[c] != CELLS[0, c]]
        for c in options:
            if step.forbidden[c] or RESULT[current, c] != GOES_ON:
                continue
            child = int(CHILD[current, c])
            if CELLS[child, c] != target[c]:
                continue
            if walk(child, at + 1):
                return True
        return False

    return walk(0, 0)


def _systematic(rng: np.random.Generator, weights: np.ndarray, n: int) -> np.ndarray:
    """Systematic resampling: ``n`` indices with one uniform number."""
    positions = (rng.random() + np.arange(n)) / n
    return np.minimum(np.searchsorted(np.cumsum(weights), positions, side="right"), len(weights) - 1)


def total_variation(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> float:
    """The total-variation distance of two beliefs given as (sorted states, probabilities)."""
    states = np.union1d(a[0], b[0])
    pa = np.zeros(len(states))
    pb = np.zeros(len(states))
    pa[np.searchsorted(states, a[0])] = a[1]
    pb[np.searchsorted(states, b[0])] = b[1]
    return 0.5 * float(np.abs(pa - pb).sum())
