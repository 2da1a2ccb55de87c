"""Beliefs and Q-values against the paper's example and independent brute force ."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
from bots.base import allowed_cells, uniform_over
from rbt_arena.belief.exact import Belief, _sum, permuted, posterior
from rbt_arena.belief.nodes import Tracker
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.fully_observable.qvalues import maximisers, q_table
from rbt_arena.rules.positions import (
    CELLS,
    CHILD,
    INDEX,
    N_POSITIONS,
    ONGOING,
    OUTCOME,
    SYMMETRIES,
    board_from_text,
    placements,
    position_permutation,
)
from rbt_arena.rules.streams import Rng
from tests.brute import brute_q as _brute_q
from tests.helpers import examples


def test_there_are_5478_positions():
    assert N_POSITIONS == 5478


def test_paper_figure_1_golden_belief():
    belief = posterior([4, 1], [([0, 1, 3, 4], "...X"), ([1, 2, 4, 5], "X.XO")])
    assert belief == {
        "OX..XO...": 0.125,
        ".X.OXO...": 0.125,
        ".X..XOO..": 0.25,
        ".X..XO.O.": 0.25,
        ".X..XO..O": 0.25,
    }


def test_posterior_sighted_first_and_errors():
    belief = posterior([], [([4], "X")], blind_first=False)
    assert belief == {"....X....": 1.0}  # the first mover, sighted here, plays X
    belief = posterior([], [([0], ".")], blind_first=False)
    assert len(belief) == 8 and abs(sum(belief.values()) - 1) < 1e-12
    with pytest.raises(ValueError, match="expected 1 windows"):
        posterior([4], [])
    with pytest.raises(ValueError, match="no board"):
        posterior([4], [([4], ".")])
    with pytest.raises(ValueError, match="characters"):
        posterior([4], [([0, 1], "Z.")])


def test_placements():
    assert len(placements((2, 2))) == 4
    assert len(placements((3, 1))) == 3 and placements((3, 1))[0] == (0, 3, 6)
    assert len(placements((3, 1), rotate=True)) == 6
    assert len(placements((2, 2), rotate=True)) == 4
    assert len(placements((0, 0))) == 16 and placements((0, 0))[0] == ()
    assert placements((3, 3)) == (tuple(range(9)),)
    for r in range(4):
        for c in range(4):
            assert len(placements((r, c))) == (4 - r) * (4 - c)


def test_uniform_q_on_the_empty_board_matches_brute_force():
    Q = q_table("uniform")
    assert np.allclose(Q[0], [_brute_q("." * 9, "X", a) for a in range(9)], atol=1e-12)
    for text in ("X...O....", "XO..X...O", "....X..O."):
        x, o = board_from_text(text)
        me = "X" if text.count("X") == text.count("O") else "O"
        assert np.allclose(Q[INDEX[(x, o)]], [_brute_q(text, me, a) for a in range(9)], atol=1e-12)


def test_q_spot_checks():
    Q, Qm = q_table("uniform"), q_table("uniform", "minimax")
    row = INDEX[board_from_text("XX.OO....")]  # X to move: 2 wins at once
    assert Q[row, 2] == 1.0 and Qm[row, 2] == 1.0
    assert all(Q[row, c] == -1.0 and Qm[row, c] == -1.0 for c in (0, 1, 3, 4))  # occupied
    # X to move, no win of its own; O threatens 2 (0-1-2) and 8 (0-4-8): a forced loss.
    forced = INDEX[board_from_text("OO.XOX.X.")]
    assert Qm[forced].max() == -1.0
    # Against the uniform model, blocking at 2 (or 8) leaves O two cells: one wins for O, the
    # other lets X complete 2-5-8. Playing 6 leaves O two winning cells.
    assert list(Q[forced, [2, 6, 8]]) == [0.0, -1.0, 0.0]


def test_minimax_q_is_adversarial_and_never_above_expectimax():
    Q, Qm = q_table("uniform"), q_table("uniform", "minimax")
    assert set(np.unique(Qm)) <= {-1.0, 0.0, 1.0}
    assert np.all(Qm <= Q + 1e-12)
    assert np.all(Qm[0] == 0.0)  # tic-tac-toe is a draw


# --- the bot's belief is the posterior of its history -------------------------------------

MODELS = ["uniform", "minimax", "epsilon:0.3"]


@examples(300)
@given(
    model=st.sampled_from(MODELS),
    window=st.sampled_from(["1x1", "2x1", "2x2", "3x1", "3x2"]),
    blind_first=st.booleans(),
    seed=st.integers(0, 2**31),
)
def test_qmix_belief_equals_posterior_and_contains_the_true_board(model, window, blind_first, seed):
    import rbt_arena

    env = rbt_arena.raw_env(window=window, blind_first=blind_first)
    env.reset(seed=seed)
    blind = bots.load(f"qmix:opponent_model={model}")
    sighted = bots.load("minimax" if model == "minimax" else "random")
    game = env.game
    blind.reset("blind", Rng(seed), game)
    sighted.reset("sighted", Rng(seed + 1), game)
    windows, moves = [], []
    while env.outcome is None:
        agent = env.agent_selection
        obs, info = env.observe(agent), dict(env.infos[agent])
        if agent == "blind_0":
            cells = info["window"]
            windows.append((cells, "".join(env.board[c] for c in cells)))
            move = blind.act(obs, info)
            tracked = blind.tracker.belief(blind.history[:-1]).as_dict()
            # posterior() takes the windows shown after sighted moves: not the opening one.
            expected = posterior(moves, windows[1:] if blind_first else windows, model, blind_first)
            assert tracked.keys() == expected.keys()
            assert all(abs(tracked[k] - expected[k]) < 1e-12 for k in tracked)
            assert env.board in tracked
            moves.append(move)
        else:
            move = sighted.act(obs, info)
        env.step(move)


def _advance_by_arrays(belief, action, model):
    """The belief update as whole-array numpy operations, as it was first written: the list
    code that replaced it must give the same numbers to the last bit."""
    after = CHILD[belief.states, action]
    ok = after >= 0
    ok[ok] = OUTCOME[after[ok]] == ONGOING
    after, probs = after[ok], belief.probs[ok]
    weights = probs[:, None] * policy_table(model)[after]
    replies = CHILD[after]
    live = (replies >= 0) & (weights > 0)
    live[live] = OUTCOME[replies[live]] == ONGOING
    states, inverse = np.unique(replies[live], return_inverse=True)
    return states, np.bincount(inverse, weights=weights[live])


@examples(60)
@given(
    model=st.sampled_from(MODELS),
    window=st.sampled_from([(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)]),
    blind_first=st.booleans(),
    seed=st.integers(0, 2**31),
)
def test_tracker_updates_equal_the_array_definition_bit_for_bit(model, window, blind_first, seed):
    rng = np.random.default_rng(seed)
    tracker, walker = Tracker(model, blind_first), Tracker(model, blind_first)  # walker: child() alone
    spots = placements(window, rotate=True)
    node, walked, action = -1, -1, None
    for _ in range(5):
        if node >= 0:
            states, probs = _advance_by_arrays(tracker.beliefs[node], action, model)
            assert tracker.prior(node, action) == (states.tolist(), probs.tolist())
        else:
            states, probs = tracker.start.states, tracker.start.probs
        cells = spots[rng.integers(len(spots))]
        children = tracker.window_children(node, action, cells)
        shown = ["".join(".XO"[v] for v in CELLS[s, list(cells)]) for s in states]
        assert [obs for obs, _, _ in children] == [(cells, c) for c in dict.fromkeys(shown)]
        for (_, contents), child, mass in children:
            rows = [i for i, c in enumerate(shown) if c == contents]
            assert mass == float(probs[rows].sum())
            belief = tracker.beliefs[child]  # equal up to the rounding that merges nodes
            assert belief.states.tobytes() == states[rows].astype(np.int32).tobytes()
            assert np.array_equal(belief.probs.round(12), (probs[rows] / mass).round(12))
        if not children:
            break
        obs, node, _ = children[rng.integers(len(children))]
        walked = walker.child(walked, action, obs)
        assert walker.beliefs[walked].fingerprint == tracker.beliefs[node].fingerprint
        legal = np.flatnonzero((CHILD[tracker.beliefs[node].states] >= 0).all(axis=0))
        if not legal.size:
            break
        action = int(rng.choice(legal))


def _true_plies(rng, games: int, window, blind_first: bool) -> list[list[tuple]]:
    """Random games of a blind player against a random sighted one (the true boards): for each
    ply of the blind seat, each live game's ``(game, last blind move or None, window)``."""
    spots = placements(window, rotate=True)
    boards = [0] * games
    if not blind_first:
        boards = [int(CHILD[0, rng.integers(9)]) for _ in range(games)]  # the sighted seat's opening
    plies: list[list[tuple]] = []
    last: list[int | None] = [None] * games
    live = list(range(games))
    while live:
        ply = []
        for g in live:
            cells = spots[rng.integers(len(spots))]
            ply.append((g, last[g], (cells, "".join(".XO"[v] for v in CELLS[boards[g], list(cells)]))))
        plies.append(ply)
        still = []
        for g in live:
            empty = np.flatnonzero(CHILD[boards[g]] >= 0)
            last[g] = int(rng.choice(empty))
            after = int(CHILD[boards[g], last[g]])
            if OUTCOME[after] != ONGOING:
                continue
            boards[g] = int(CHILD[after, rng.choice(np.flatnonzero(CHILD[after] >= 0))])
            if OUTCOME[boards[g]] == ONGOING:
                still.append(g)
        live = still
    return plies


@examples(40)
@given(
    model=st.sampled_from(MODELS),
    window=st.sampled_from([(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)]),
    blind_first=st.booleans(),
    seed=st.integers(0, 2**31),
)
def test_a_plys_steps_at_once_are_the_steps_one_by_one_bit_for_bit(model, window, blind_first, seed):
    """Tracker.children, a ply of many games' steps at once, makes the nodes that child makes one
    step at a time: the same numbers, beliefs, priors and fallbacks (a random opponent does what a
    minimax model rules out)."""
    batch, single = Tracker(model, blind_first), Tracker(model, blind_first)
    rng = np.random.default_rng(seed)
    plies = _true_plies(rng, 40, window, blind_first)
    at_batch, at_single = [-1] * 40, [-1] * 40
    for ply in plies:
        got = batch.children([at_batch[g] for g, _, _ in ply], [a for _, a, _ in ply], [o for _, _, o in ply])
        want = [single.child(at_single[g], a, o) for g, a, o in ply]
        assert got == want
        for (g, _, _), node in zip(ply, got):
            at_batch[g] = at_single[g] = node
    assert len(batch.beliefs) == len(single.beliefs) > 40
    for one, other in zip(batch.beliefs, single.beliefs):
        assert one.states.tobytes() == other.states.tobytes() and one.probs.tobytes() == other.probs.tobytes()
    assert batch._priors == single._priors and batch._fallback_of == single._fallback_of


@given(st.lists(st.floats(0, 1), max_size=300))
def test_belief_sums_are_numpys_to_the_last_bit(values):
    assert _sum(values) == float(np.add.reduce(np.array(values, dtype=np.float64)))


@given(st.floats(0, 1))
def test_tracker_key_rounds_probabilities_like_the_fingerprint(p):
    assert round(p * 1e12) / 1e12 == np.round(np.float64(p), 12)


@given(st.lists(st.floats(-2, 2), min_size=9, max_size=9), st.lists(st.booleans(), min_size=9, max_size=9))
def test_maximisers_and_uniform_over_equal_their_array_definitions(values, mask):
    values, allowed = np.array(values), np.array(mask)
    if allowed.any():
        expected = np.flatnonzero(np.where(allowed, values, -np.inf) >= np.where(allowed, values, -np.inf).max() - 1e-9)
        assert maximisers(values, allowed).tolist() == expected.tolist()
    assert maximisers(values).tolist() == np.flatnonzero(values >= values.max() - 1e-9).tolist()
    cells = np.flatnonzero(allowed)
    if cells.size:
        probs = np.zeros(9)
        probs[cells] = 1.0 / cells.size
        assert uniform_over(cells).tobytes() == probs.tobytes()
    own = int(sum(1 << c for c in range(9) if not mask[c]))
    assert allowed_cells(own, 0).tolist() == mask


@given(st.sets(st.integers(0, N_POSITIONS - 1), min_size=1, max_size=80), st.sampled_from(SYMMETRIES), st.randoms())
def test_permuted_equals_its_array_definition(states, g, rnd):
    states = np.array(sorted(states), dtype=np.int32)
    probs = np.array([rnd.random() + 1e-3 for _ in states])
    mapped = position_permutation(g)[states]
    order = np.argsort(mapped)
    moved = permuted(Belief(states, probs / probs.sum()), g)
    assert moved.states.tobytes() == mapped[order].tobytes()
    assert moved.probs.tobytes() == (probs / probs.sum())[order].tobytes()
