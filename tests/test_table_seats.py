"""The fast runner's table seats (bots.batch.TableSeat): a ply's first visits in one call of the
bot's batch rule, where that gives its one-by-one floats bit for bit."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
import bots.batch
from rbt_arena.rules.game import Game, Seat


def _node_moves_both_ways(monkeypatch, spec: str, game: Game) -> tuple[int, int]:
    """Every belief the exact evaluation meets, with its allowed cells: the bot's batch rule
    (``belief_policies``) against its rule one belief at a time (``decide``). (beliefs, differing)."""
    import rbt_arena.exact.layered_evaluation as layered
    from rbt_arena.exact.evaluation import evaluate

    seen = [0, 0]
    original = layered.node_moves

    def both(blind, beliefs, node_keys, own_marks):
        belief, known = node_keys // 512, node_keys % 512
        allowed = layered.ALLOWED[own_marks[beliefs.states[beliefs.offsets[belief]]] | known]
        nodes = beliefs.select(belief)
        batch, off = np.asarray(blind.belief_policies(nodes, allowed)), nodes.offsets
        for i in range(len(belief)):
            one = blind.decide(nodes.states[off[i]:off[i + 1]], nodes.probs[off[i]:off[i + 1]], allowed[i])
            seen[0] += 1
            seen[1] += not np.array_equal(one, batch[i])
        return original(blind, beliefs, node_keys, own_marks)

    monkeypatch.setattr(layered, "node_moves", both)
    for sighted in ("random", "minimax"):
        evaluate(bots.load(spec), bots.load(sighted), game)  # type: ignore[arg-type]
    return seen[0], seen[1]


PAPER_GAMES = [Game(w, blind_first=first) for w in ((1, 1), (2, 1), (2, 2), (3, 1), (3, 2)) for first in (True, False)]


@pytest.mark.parametrize("game", [pytest.param(g, marks=pytest.mark.slow) if g.window != (2, 2) else g
                                  for g in PAPER_GAMES], ids=str)
@pytest.mark.parametrize("spec", ["qmix", "maxbelief", "maxbelief:ties=sample"])
def test_a_rule_batches_only_where_its_batch_gives_its_floats_bit_for_bit(monkeypatch, spec, game):
    """The fast runner takes a ply's new decisions in one call where ``batches`` says so: there the
    batch rule must give ``decide``'s floats exactly at every belief of the game."""
    beliefs, differing = _node_moves_both_ways(monkeypatch, spec, game)
    assert beliefs > 100
    if bots.load(spec).batches:
        assert differing == 0
    else:
        assert spec == "maxbelief:ties=sample"  # its rows average in another order: it asks belief by belief


def _played(spec: str, batched: bool, before: str | None = None) -> tuple[list, dict]:
    """300 games of ``spec`` against ``minimax`` from a fresh process state (after ``before``'s
    games, if given, whose seat may share its states): the games and the seat's decisions."""
    from rbt_arena import memo

    memo.clear()
    game, seeds = Game((2, 2)), list(range(300))
    if before is not None:
        bots.batch.play_games(bots.load(before), bots.load("minimax"), game, seeds)
    bot: Any = bots.load(spec)
    sighted = bots.load("minimax")
    if not batched:
        bot.info_policies = lambda states: None  # the state-by-state path
        bot.batch_info = lambda: None
    records = [r for c in range(0, 300, 64) for r in bots.batch.play_games(bot, sighted, game, seeds[c:c + 64])]
    seat = bots.batch.TableSeat.of(bot, Seat.BLIND, game)
    assert seat is not None and seat.batches is batched and (seat.steps is not None) is batched
    beliefs = bot.tracker.beliefs  # a state by its belief's content: node numbers depend on the order met
    decided = {(beliefs[node].fingerprint, own, seen): cdf for (node, own, seen), cdf in seat.decisions().items()}
    return [(r.moves, r.windows, r.reason) for r in records], decided


@pytest.mark.parametrize("spec", ["qmix", "maxbelief", "qmix:opponent_model=minimax"])
def test_batched_first_visits_build_the_same_tables_and_games(spec):
    """A table seat filled a ply at a time (the new steps' beliefs, then their decisions, each in
    one call) holds the same states and cdfs as one filled state by state, and plays the same games."""
    games_a, decided_a = _played(spec, batched=True)
    games_b, decided_b = _played(spec, batched=False)
    assert games_a == games_b and decided_a == decided_b and len(decided_a) > 50


@pytest.mark.parametrize("spec, before", [("maxbelief", "qmix"), ("qmix", "maxbelief"),
                                          ("maxbelief:opponent_model=minimax", "qmix:opponent_model=minimax")])
def test_bots_on_one_tracker_share_their_states_and_play_as_alone(spec, before):
    """qmix and maxbelief move through the same information states (one tracker): the second
    one's seat takes the first one's steps as its own, and plays the games it plays alone."""
    game = Game((2, 2))
    alone, decided_alone = _played(spec, batched=True)
    after, decided_after = _played(spec, batched=True, before=before)
    assert alone == after and decided_alone == decided_after
    seat = bots.batch.TableSeat.of(bots.load(spec), Seat.BLIND, game)
    other = bots.batch.TableSeat.of(bots.load(before), Seat.BLIND, game)
    assert seat is not None and other is not None and seat.transitions is other.transitions
    if "minimax" not in spec:  # another model, another tracker: other states
        third = bots.batch.TableSeat.of(bots.load("qmix:opponent_model=minimax"), Seat.BLIND, game)
        assert third is not None and third.transitions is not seat.transitions


@given(st.lists(st.tuples(st.integers(-3, 3), st.integers(0, 2**40), st.integers(0, 4)), min_size=1, max_size=60))
def test_unique_rows_is_numpys_unique_of_rows(rows):
    keys = np.array(rows, dtype=np.int64)
    new, where = bots.batch.unique_rows(keys)
    want, inverse = np.unique(keys, axis=0, return_inverse=True)
    assert np.array_equal(new, want) and np.array_equal(where, inverse.reshape(-1))


@pytest.mark.parametrize("seat", [Seat.BLIND, Seat.SIGHTED])
@pytest.mark.parametrize("board", [(3, 3, 3), (4, 3, 3)])
def test_minimax_on_its_known_boards_plays_the_games_of_its_tables(seat, board):
    """minimax's batch form (a row per known board, bots.builtin.simple.KnownRows) plays the
    games that its information-state tables play."""
    rows, cols, k = board
    game, seeds = Game((2, 2), rows=rows, cols=cols, k=k), list(range(200))
    played = []
    for known_rows in (True, False):
        bot = bots.load("minimax")
        if not known_rows:
            bot.batch_policy = lambda: None
        other = bots.load("random")
        pair = (bot, other) if seat is Seat.BLIND else (other, bot)
        played.append([(r.moves, r.windows, r.reason) for r in bots.batch.play_games(*pair, game, seeds)])
        table = bots.batch.TableSeat.of(bot, seat, game)
        assert table is not None and (table.batch_policy is not None) is known_rows
    assert played[0] == played[1]


@pytest.mark.parametrize("blind_first", [True, False])
@pytest.mark.parametrize("seat", [Seat.BLIND, Seat.SIGHTED])
def test_minimax_rows_of_many_boards_are_its_rows_one_by_one_bit_for_bit(seat, blind_first):
    """On 3x3, minimax's rows of many known boards at once are checked_cdf of its info_policy
    (blind: every board with an empty cell) or policy (sighted: every position it moves in)."""
    from bots.builtin.simple import KnownRows
    from rbt_arena.rules.positions import MOVER, ONGOING, OUTCOME, POSITIONS

    game = Game((2, 2), blind_first=blind_first)
    bot: Any = bots.load("minimax")
    bot.reset(seat, None, game)
    if seat is Seat.BLIND:
        masks = np.arange(512)
        own, known = np.nonzero((masks[:, None] & masks[None, :]) == 0)
        own, known = own[(own | known) != 511], known[(own | known) != 511]
    else:
        mover = 1 if game.mark(Seat.SIGHTED) == "X" else 2
        moving = np.flatnonzero((OUTCOME == ONGOING) & (MOVER == mover))
        x, o = np.array([POSITIONS[i] for i in moving]).T
        own, known = (x, o) if mover == 1 else (o, x)
    rows = KnownRows(bot, seat, bot._known_policies)
    table, at = rows(own, known)
    one_by_one = KnownRows(bot, seat)
    for i in range(0, len(own), 7):  # a spread of them, one by one
        assert table[at[i]].tolist() == one_by_one._cdf(int(own[i]), int(known[i]))
    assert len(own) > 1000
