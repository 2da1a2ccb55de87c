"""Paired games and the SPRT that runs on them (``rbt sprt``).

**How pairs are formed.** Pair ``i`` is two games with the same seed, ``game_seed(seed, i)``
(:mod:`tournaments.running.schedule`): the same windows, and the same draws for whoever sits a seat.
In a tournament each bot's stream is keyed by the seed, its seat and its own spec; in paired
games it is keyed by the seed and the seat alone (:data:`PAIRED`), so NEW and BASE also break
their ties with the same numbers. The two games differ only where the two tested bots do, and
their difference is measured with common random numbers. (Games keyed so are not a tournament's
games: they are kept in a store of their own identity, ``streams = "=paired"``.)

- ``seat=blind``: NEW and BASE each sit blind against opponent ``against[i % len(against)]``.
- ``seat=sighted``: NEW and BASE each sit sighted against that blind opponent.
- ``head_to_head``: NEW blind against BASE sighted, and BASE blind against NEW sighted
  (fastchess's colour swap; both bots must sit both seats).

The pair's score for NEW is ``1 + score(NEW's game) − score(BASE's game)`` (or NEW's total
score, head to head), a win 1, a draw ½, a loss, an illegal move or a forfeit 0. Pairs are
played in batches of fixed index ranges (64, 128, 256, ... up to 1,024 pairs) and the test
checks its bounds after every pair, in index order, so where it stops depends only on the
results, never on interruptions: a stopped test run again reads its stored pairs and goes on
where it was.

    >>> plan = PairPlan("qmix", "maxbelief", Seat.BLIND, ("random",))
    >>> plan.games(3)
    (('qmix', 'random'), ('maxbelief', 'random'))
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from rbt_arena.errors import InvalidValue
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.game import Game, Seat
from tournaments.running import runner
from tournaments.running.players import Referee
from tournaments.running.schedule import Games
from tournaments.statistics.sprt import Estimate, Sprt, estimate
from tournaments.storage.store import Store

FIRST_BATCH, LARGEST_BATCH = 64, 1024
PAIRED = "=paired"
"""The stream name of paired games: every bot of a seat draws what the other bot of that seat
draws in the other game of the pair (no spec can be spelled so)."""


@dataclass(frozen=True)
class PairPlan:
    """Who plays pair ``i`` (see the module's docstring)."""

    new: str
    base: str
    seat: Seat = Seat.BLIND
    against: tuple[str, ...] = ("random",)
    head_to_head: bool = False

    def __post_init__(self) -> None:
        if self.new == self.base:
            raise InvalidValue(f"NEW and BASE are the same spec ({self.new!r}): their games would be identical; "
                               "to test a bot against itself give it two spellings (e.g. 'random' and 'random:')")
        if not self.head_to_head and not self.against:
            raise InvalidValue("a paired test needs at least one opponent (--against)")

    def games(self, i: int) -> tuple[tuple[str, str], tuple[str, str]]:
        """The (blind, sighted) pairings of pair ``i``'s two games, NEW's game first."""
        if self.head_to_head:
            return (self.new, self.base), (self.base, self.new)
        opponent = self.against[i % len(self.against)]
        if self.seat is Seat.BLIND:
            return (self.new, opponent), (self.base, opponent)
        return (opponent, self.new), (opponent, self.base)

    def pairings(self) -> list[tuple[str, str]]:
        return list(dict.fromkeys(g for i in range(max(1, len(self.against))) for g in self.games(i)))

    def pair_bin(self, first: int, second: int) -> int:
        """The pentanomial bin (0..4) of a pair from its two games' blind returns."""
        if self.head_to_head:  # NEW blind in the first game, sighted in the second
            return (first + 1) + (1 - second)
        sign = 1 if self.seat is Seat.BLIND else -1
        return 2 + sign * (first - second)  # 2·(1 + s_new − s_base), with s = (±return + 1)/2


def batches() -> Iterator[range]:
    """The fixed index ranges pairs are played in: 64, 128, ... then 1,024 at a time."""
    lo, size = 0, FIRST_BATCH
    while True:
        yield range(lo, lo + size)
        lo, size = lo + size, min(2 * size, LARGEST_BATCH)


@dataclass
class SprtState:
    """Where a test stands: its pentanomial counts, LLR and decision after ``pairs`` pairs."""

    sprt: Sprt
    penta: list[int] = field(default_factory=lambda: [0] * 5)
    llr: float = 0.0
    decision: str = "inconclusive"

    @property
    def pairs(self) -> int:
        return sum(self.penta)

    def add(self, bin_: int) -> None:
        self.penta[bin_] += 1
        self.llr = self.sprt.llr(self.penta)
        self.decision = self.sprt.decision(self.llr)

    @property
    def estimate(self) -> Estimate:
        return estimate(self.penta)

    def to_dict(self) -> dict[str, Any]:
        """The documented JSON form (``rbt sprt --json``)."""
        e = self.estimate
        return {"decision": self.decision, "llr": self.llr, "lower": self.sprt.lower, "upper": self.sprt.upper,
                "pairs": self.pairs, "penta": list(self.penta), "elo": e.elo, "elo_ci95": list(e.elo_ci95),
                "nelo": e.nelo, "nelo_ci95": e.nelo_ci95, "score_difference": e.score_difference,
                "score_difference_ci95": e.score_difference_ci95, "los": e.los,
                "elo0": self.sprt.elo0, "elo1": self.sprt.elo1, "alpha": self.sprt.alpha, "beta": self.sprt.beta}

    def line(self) -> str:
        """One fastchess-like line."""
        e = self.estimate
        return (f"Pairs {self.pairs}  Score diff {e.score_difference:+.4f} ± {e.score_difference_ci95:.4f}  "
                f"Elo {e.elo:+.2f} [{e.elo_ci95[0]:+.2f}, {e.elo_ci95[1]:+.2f}]  "
                f"nElo {e.nelo:+.2f} ± {e.nelo_ci95:.2f}  "
                f"LOS {100 * e.los:.2f} %  LLR {self.llr:.2f} ({self.sprt.lower:.2f}, {self.sprt.upper:.2f}) "
                f"[{self.sprt.elo0:g}, {self.sprt.elo1:g}]  Ptnml(0-2) {self.penta}  {self.verdict}")

    @property
    def verdict(self) -> str:
        return {"H1": "H1 accepted", "H0": "H0 accepted"}.get(self.decision, "inconclusive")


def exact_difference(plan: PairPlan, game: Game) -> float | None:
    """The exact expected score difference per game (NEW − BASE) by :func:`rbt_arena.exact.evaluation.evaluate`,
    if every game of the plan is between a blind and a sighted ``PolicyBot`` (None otherwise)."""
    import bots
    from rbt_arena.errors import NotEvaluable, RBTError
    from rbt_arena.exact.evaluation import evaluate

    def value(blind: str, sighted: str) -> float:
        return evaluate(as_blind_policy(bots.load(blind)), bots.load(sighted), game).expected_return

    try:
        diffs = []
        for j in range(1 if plan.head_to_head else len(plan.against)):
            (b1, s1), (b2, s2) = plan.games(j)
            if plan.head_to_head:  # NEW's mean score over its two games, minus BASE's
                diffs.append((value(b1, s1) - value(b2, s2)) / 2)
            elif plan.seat is Seat.BLIND:
                diffs.append((value(b1, s1) - value(b2, s2)) / 2)
            else:
                diffs.append((value(b2, s2) - value(b1, s1)) / 2)
    except (NotEvaluable, RBTError, ValueError):
        return None
    return sum(diffs) / len(diffs)


def play_pairs(plan: PairPlan, game: Game, seed: int, indices: range, streams: str | None = PAIRED) -> list[int]:
    """The pentanomial bins of pairs ``indices`` played here, in this process, with no store (the
    same games as :func:`run_sprt` plays: for studies and tests of the statistics). With
    ``streams=None`` each bot keeps its own draws, as in a tournament."""
    import bots
    from bots.batch import play_games
    from rbt_arena.rules.streams import game_seed

    k = 1 if plan.head_to_head else len(plan.against)
    returns: dict[tuple[str, str], dict[int, int]] = {}
    for j in range(k):
        mine = [i for i in indices if i % k == j]
        for blind, sighted in plan.games(j):
            records = play_games(bots.load(blind), bots.load(sighted), game, [game_seed(seed, i) for i in mine],
                                 streams=streams)
            returns.setdefault((blind, sighted), {}).update(
                (i, r.blind_return) for i, r in zip(mine, records))
    out = []
    for i in indices:
        a, b = plan.games(i)
        out.append(plan.pair_bin(returns[a][i], returns[b][i]))
    return out


def _missing(store: Store, blind: str, sighted: str, indices: range) -> list[range]:
    """The indices of ``indices`` (a range, maybe stepped) with no stored game, as runs."""
    stored = store.returns(blind, sighted, indices.start, indices.stop)
    runs: list[range] = []
    start = None
    for i in indices:
        if i in stored:
            if start is not None:
                runs.append(range(start, i, indices.step))
                start = None
        elif start is None:
            start = i
    if start is not None:
        runs.append(range(start, indices.stop, indices.step))
    return runs


def run_sprt(plan: PairPlan, sprt: Sprt, game: Game, seed: int, store: Store, referee: Referee, jobs: int,
             max_pairs: int, on_batch: Callable[[SprtState], None] | None = None) -> SprtState:
    """Play and read pairs in order until the test decides or ``max_pairs`` pairs are in."""
    state = SprtState(sprt)
    k = 1 if plan.head_to_head else len(plan.against)
    for batch in batches():
        batch = range(batch.start, min(batch.stop, max_pairs))
        if not len(batch):
            break
        pending = []
        for j in range(k):  # the pairs of one opponent: indices j, j + k, ... of the batch
            first = batch.start + (j - batch.start) % k
            for blind, sighted in plan.games(j):
                runs = _missing(store, blind, sighted, range(first, batch.stop, k))
                if runs:
                    pending.append(Games(blind, sighted, runs, seed))
        merged = _merge(pending)
        runner.run(merged, game, referee, jobs, lambda keys: None, store=store.path)
        results = {p: store.returns(*p, batch.start, batch.stop) for p in plan.pairings()}
        for i in batch:
            a, b = plan.games(i)
            state.add(plan.pair_bin(results[a][i], results[b][i]))
            if state.decision != "inconclusive":
                break
        if on_batch:
            on_batch(state)
        if state.decision != "inconclusive":
            break
    return state


def _merge(pending: list[Games]) -> list[Games]:
    """One Games per pairing (the runner wants each pairing once)."""
    by: dict[tuple[str, str], Games] = {}
    for g in pending:
        found = by.get((g.blind, g.sighted))
        if found is None:
            by[(g.blind, g.sighted)] = g
        else:
            found.ranges.extend(g.ranges)
            found.count += g.count
    return list(by.values())


__all__ = ["PAIRED", "PairPlan", "SprtState", "batches", "exact_difference", "play_pairs", "run_sprt"]
