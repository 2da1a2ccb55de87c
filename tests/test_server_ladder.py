"""The ladder without a server: its pairing against a brute-force reading of the rule, and its
standings against a tournament's results over the same games."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from rbt_arena.rules.game import Outcome, Seat
from tests.helpers import examples
from tournaments.reports.tables import summarize
from tournaments.server.ladder import START, Ladder, Waiting

NAMES = ["a", "b", "c", "d", "e"]
seat_sets = st.sampled_from([(Seat.BLIND,), (Seat.SIGHTED,), (Seat.BLIND, Seat.SIGHTED)])
games = st.lists(st.tuples(st.sampled_from(NAMES), st.sampled_from(NAMES), st.sampled_from(list(Outcome)))
                 .filter(lambda g: g[0] != g[1]), max_size=30)


@examples(200)
@given(games=games, queue=st.lists(st.tuples(st.sampled_from(NAMES), seat_sets, st.integers(0, 3), st.integers(0, 3)),
                                   max_size=5, unique_by=lambda w: w[0]))
def test_the_longest_waiting_bot_plays_the_nearest_in_rating_in_the_seat_it_played_less(games, queue):
    ladder = Ladder({"name": "ladder"})
    for blind, sighted, outcome in games:
        ladder.record(blind, sighted, outcome)
    ladder.fit()
    waiting = [Waiting(n, seats, {Seat.BLIND: b, Seat.SIGHTED: s}) for n, seats, b, s in queue]

    def can(x, y):
        return Seat.BLIND in x.seats and Seat.SIGHTED in y.seats

    expected = None
    for i, a in enumerate(waiting):
        partners = [b for b in waiting[i + 1:] if can(a, b) or can(b, a)]
        if partners:
            b = min(partners, key=lambda p: abs(ladder.rating(a.name) - ladder.rating(p.name)))  # first of ties
            options = [(x, y) for x, y in ((a, b), (b, a)) if can(x, y)]
            expected = min(options, key=lambda p: p[0].played[Seat.BLIND] + p[1].played[Seat.SIGHTED])
            break
    assert ladder.pair(waiting) == expected


@examples(100)
@given(games=games)
def test_the_standings_are_a_tournaments_results_over_the_same_games(games):
    ladder = Ladder({"name": "ladder"})
    tallies: dict = {}
    for blind, sighted, outcome in games:
        ladder.record(blind, sighted, outcome)
        tallies.setdefault((blind, sighted), {}).setdefault(outcome, 0)
        tallies[(blind, sighted)][outcome] += 1
    assert ladder.stale == bool(games)
    ladder.fit()
    assert not ladder.stale
    if not games:
        assert ladder.results is None and ladder.rating("a") == START
        return
    pairs = sorted(tallies)
    most = max(sum(t.values()) for t in tallies.values())
    assert ladder.results == summarize(tallies, pairs, {"name": "ladder", "games": most})
    assert ladder.ratings == {row["bot"]: row["elo"] for row in ladder.results["standings"]}
