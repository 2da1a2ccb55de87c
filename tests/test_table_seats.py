"""The fast runner's table seats (bots.batch.TableSeat): a ply's first visits in one call of the
bot's batch rule, where that gives its one-by-one floats bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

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


@pytest.mark.parametrize("spec", ["qmix", "maxbelief", "qmix:opponent_model=minimax"])
def test_batched_first_visits_build_the_same_tables_and_games(spec):
    """A table seat filled a ply at a time holds the same states and cdfs as one filled state by
    state, and plays the same games."""
    game, seeds = Game((2, 2)), list(range(300))
    played = []
    for batched in (True, False):
        bot, sighted = bots.load(spec), bots.load("minimax")
        if not batched:
            bot.info_policies = lambda states: None  # the state-by-state path
        records = [r for c in range(0, 300, 64) for r in bots.batch.play_games(bot, sighted, game, seeds[c:c + 64])]
        seat = bots.batch.TableSeat.of(bot, Seat.BLIND, game)
        assert seat is not None and seat.batches is batched
        played.append(([(r.moves, r.windows, r.reason) for r in records], seat.states, seat.cdfs.copy()))
    (games_a, states_a, cdfs_a), (games_b, states_b, cdfs_b) = played
    assert games_a == games_b and states_a == states_b and np.array_equal(cdfs_a, cdfs_b)
