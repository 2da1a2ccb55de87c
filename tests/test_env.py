"""The environment: PettingZoo's own tests, leak-freeness, invariants, bad input."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pettingzoo.test import api_test, render_test, seed_test

import rbt_arena
from rbt_arena.envs.aec import BLIND_AGENT as BLIND
from rbt_arena.envs.aec import SIGHTED_AGENT as SIGHTED
from rbt_arena.rules.game import Outcome
from tests.helpers import examples

PAPER_WINDOWS = ["1x1", "2x1", "2x2", "3x1", "3x2"]
CONFIGS = [
    {"window": w} for w in ["0x0", *PAPER_WINDOWS, "3x3"]
] + [{"window": "2x1", "rotate": True}, {"window": "3x2", "rotate": True}, {"blind_first": False},
     {"board": "4x4"}, {"board": "4x4", "k": 4, "window": "1x3", "rotate": True},
     {"board": "6x5", "k": 4, "window": "2x3", "blind_first": False}, {"board": "3x6", "k": 6, "window": "3x1"},
     {"board": "8x8", "k": 5, "window": "3x3"}, {"board": "7x8", "k": 4, "window": "2x2", "blind_first": False}]


@pytest.mark.parametrize("kwargs", CONFIGS, ids=lambda k: ",".join(f"{a}={b}" for a, b in k.items()))
def test_pettingzoo_api_seed_render(kwargs, capsys):
    api_test(rbt_arena.env(**kwargs), num_cycles=200)
    seed_test(lambda **kw: rbt_arena.env(**kwargs, **kw), num_cycles=100)
    render_test(lambda render_mode: rbt_arena.env(**kwargs, render_mode=render_mode))


def test_metadata_and_agents():
    env = rbt_arena.env()
    assert env.metadata["name"] == "rbt_v0"
    assert env.metadata["render_modes"] == ["human", "ansi", "rgb_array"]
    assert env.metadata["is_parallelizable"] is False
    assert env.possible_agents == ["blind_0", "sighted_0"]
    assert env.observation_space(BLIND)["observation"].shape == (3, 3, 4)
    assert env.observation_space(SIGHTED)["observation"].shape == (3, 3, 2)
    big = rbt_arena.env(board="4x5", k=4)
    assert big.observation_space(BLIND)["observation"].shape == (4, 5, 4)
    assert big.action_space(SIGHTED).n == 20


def _play(env, actions):
    """Step through ``actions`` (cells, used in order); return the per-step log."""
    log = []
    actions = list(actions)
    for agent in env.agent_iter():
        obs, reward, term, trunc, info = env.last()
        log.append((agent, obs, reward, term, trunc, copy.deepcopy(info)))
        if term or trunc:
            env.step(None)
        else:
            env.step(actions.pop(0) if actions else 0)
    return log


# --- the paper's example: blind first, X plays 4 then 1 ------------------------------------


def test_first_mover_plays_x_and_window_is_sensed_before_every_blind_turn():
    env = rbt_arena.env(window="2x2")
    env.reset(seed=3)
    assert env.agent_selection == BLIND
    first = env.infos[BLIND]["window"]
    assert len(first) == 4
    env.step(4)
    assert env.unwrapped.board == "....X...."
    assert env.agent_selection == SIGHTED
    env.step(0)
    assert env.unwrapped.board == "O...X...."
    assert len(env.unwrapped.game_state.windows) == 2
    env2 = rbt_arena.env(window="2x2", blind_first=False)
    env2.reset(seed=3)
    assert env2.agent_selection == SIGHTED and env2.infos[BLIND]["window"] == []
    env2.step(4)
    assert env2.unwrapped.board == "....X...." and env2.agent_selection == BLIND


def test_window_3x3_shows_the_whole_board():
    env = rbt_arena.env(window="3x3")
    rng = np.random.default_rng(0)
    for game in range(50):
        env.reset(seed=game)
        for agent in env.agent_iter():
            obs, _, term, trunc, _ = env.last()
            if term or trunc:
                env.step(None)
                continue
            if agent == BLIND:
                board = env.unwrapped.board
                blind_mark = "X"
                planes = obs["observation"].reshape(9, 4)
                assert [bool(p) for p in planes[:, 2]] == [True] * 9
                for c, ch in enumerate(board):
                    assert planes[c, 0] == (ch == blind_mark)
                    assert planes[c, 1] == (ch == "O") == planes[c, 3]
                assert list(obs["action_mask"]) == [int(ch == ".") for ch in board]
            env.step(int(rng.choice(np.flatnonzero(obs["action_mask"]))))


def test_illegal_move_ends_the_game_and_loses():
    env = rbt_arena.env(window="0x0")
    env.reset(seed=0)
    env.step(4)
    env.step(0)
    env.step(0)  # blind plays onto the unseen O
    assert all(env.terminations.values())
    assert env.rewards == {BLIND: -1, SIGHTED: 1}
    for agent in env.agents:
        assert env.infos[agent]["reason"] == "illegal"
        assert env.infos[agent]["winner"] == SIGHTED


def test_win_and_draw_rewards():
    env = rbt_arena.env(window="3x3")
    env.reset(seed=0)
    for cell in (0, 3, 1, 4, 2):
        env.step(cell)
    assert env.rewards == {BLIND: 1, SIGHTED: -1}
    assert env.infos[SIGHTED] == {"reason": "win", "winner": BLIND}
    env.reset(seed=0)
    for cell in (0, 1, 2, 4, 3, 5, 7, 6, 8):
        env.step(cell)
    assert env.rewards == {BLIND: 0, SIGHTED: 0}
    assert env.infos[BLIND]["reason"] == "draw" and env.infos[BLIND]["winner"] is None


def test_mask_of_agent_not_to_move_is_zero_and_observations_are_fresh():
    env = rbt_arena.env()
    env.reset(seed=1)
    assert not env.observe(SIGHTED)["action_mask"].any()
    obs = env.observe(BLIND)
    obs["action_mask"][:] = 0
    obs["observation"][:] = 1
    assert env.observe(BLIND)["action_mask"].sum() == 9
    assert env.observe(BLIND)["observation"][:, :, 0].sum() == 0


# --- property tests ------------------------------------------------------------------------

game_cfg = st.fixed_dictionaries(
    {
        "window": st.sampled_from(["0x0", "1x1", "2x1", "2x2", "3x1", "3x2", "3x3", "1x3"]),
        "rotate": st.booleans(),
        "blind_first": st.booleans(),
    }
)


@pytest.mark.slow
@examples(1500)
@given(cfg=game_cfg, seed=st.integers(0, 2**32 - 1), moves=st.lists(st.integers(0, 8), min_size=18, max_size=18))
def test_random_games_keep_the_invariants(cfg, seed, moves):
    env = rbt_arena.env(**cfg)
    env.reset(seed=seed)
    log = _play(env, moves)
    steps = [entry for entry in log if not entry[3]]
    assert len(steps) <= 17
    finals = {agent: reward for agent, _, reward, term, _, _ in log if term}
    assert set(finals) == {BLIND, SIGHTED}
    assert finals[BLIND] + finals[SIGHTED] == 0
    for agent, obs, reward, term, _, info in log:
        assert env.observation_space(agent).contains(obs), (agent, obs)
        if not term:
            assert reward == 0
        else:
            assert info["reason"] in ("win", "draw", "illegal")
    raw = env.unwrapped
    board, outcome, moves_played = raw.board, raw.outcome, raw.game_state.moves
    from tests.brute import won

    winner_mark = {BLIND: "X" if cfg["blind_first"] else "O", SIGHTED: "O" if cfg["blind_first"] else "X"}
    winner = None if outcome.winner is None else outcome.winner.agent
    if outcome.reason == "draw":
        assert "." not in board and not won(board, "X") and not won(board, "O") and winner is None
    elif outcome.reason == "win":
        assert won(board, winner_mark[winner]) and board[moves_played[-1]] == winner_mark[winner]
    else:
        assert outcome.reason == "illegal"
        loser = SIGHTED if winner == BLIND else BLIND
        assert moves_played[-1] in moves_played[:-1] and not won(board, "X") and not won(board, "O")
        assert (len(moves_played) % 2 == 1) == (winner_mark[loser] == "X")
    assert finals[winner] == 1 if winner else finals[BLIND] == 0


def _blind_view(cfg, seed, sighted_moves, blind_moves):
    """Play and collect what the blind seat sees on each of its turns until the game ends."""
    env = rbt_arena.env(**cfg)
    env.reset(seed=seed)
    views = []
    blind_moves, sighted_moves = list(blind_moves), list(sighted_moves)
    for agent in env.agent_iter():
        obs, _, term, _, info = env.last()
        if term:
            break
        if agent == BLIND:
            views.append((obs["observation"].tolist(), obs["action_mask"].tolist(), dict(info)))
            env.step(blind_moves.pop(0))
        else:
            empty = [c for c, ch in enumerate(env.unwrapped.board) if ch == "."]
            env.step(empty[sighted_moves.pop(0) % len(empty)])
    return views


@pytest.mark.slow
@examples(800)
@given(
    cfg=game_cfg,
    seed=st.integers(0, 2**32 - 1),
    blind=st.permutations(range(9)),
    sighted_a=st.lists(st.integers(0, 99), min_size=9, max_size=9),
    sighted_b=st.lists(st.integers(0, 99), min_size=9, max_size=9),
)
def test_blind_seat_leaks_nothing(cfg, seed, blind, sighted_a, sighted_b):
    """Two games with the same blind moves and windows but different hidden sighted moves give
    the blind seat identical views for as long as its window contents agree."""
    a = _blind_view(cfg, seed, sighted_a, blind)
    b = _blind_view(cfg, seed, sighted_b, blind)
    for (obs_a, mask_a, info_a), (obs_b, mask_b, info_b) in zip(a, b):
        assert info_a == info_b  # the same windows, drawn from the env's own generator
        seen_a = np.array(obs_a)[:, :, [1, 3]]
        seen_b = np.array(obs_b)[:, :, [1, 3]]
        if not np.array_equal(seen_a, seen_b):
            break  # the histories now differ in what blind was shown: no longer comparable
        assert obs_a == obs_b and mask_a == mask_b


def test_blind_view_is_a_function_of_its_history_not_of_hidden_cells():
    """A hand-made pair: the sighted seat plays 8 or 6, both outside every window shown."""
    cfg = {"window": "1x1"}
    for seed in range(200):
        env = rbt_arena.env(**cfg)
        env.reset(seed=seed)
        if env.infos[BLIND]["window"] != [0]:
            continue
        views = []
        for hidden in (8, 6):
            e = rbt_arena.env(**cfg)
            e.reset(seed=seed)
            e.step(4)
            e.step(hidden)
            obs = e.observe(BLIND)
            if e.infos[BLIND]["window"][0] in (8, 6):
                break
            views.append((obs["observation"].tolist(), obs["action_mask"].tolist(), e.infos[BLIND]))
        if len(views) == 2:
            assert views[0] == views[1]
            return
    pytest.fail("no suitable seed found")


# --- bad input -----------------------------------------------------------------------------


def _state(env):
    raw = env.unwrapped
    return copy.deepcopy(
        (raw.game_state.to_text(), raw.board, raw.agent_selection, raw.rewards, raw.infos, raw.terminations,
         raw.game_state.seen, tuple(s.count for s in raw._chance.values()))
    )


@pytest.mark.parametrize(
    "action, error",
    [(9, ValueError), (-1, ValueError), (1.5, TypeError), ("a", TypeError), (None, TypeError),
     (np.array([1, 2]), ValueError), (True, TypeError)],
)
def test_bad_input_is_rejected_and_changes_nothing(action, error):
    env = rbt_arena.env()
    env.reset(seed=5)
    env.step(4)
    before = _state(env)
    with pytest.raises(error) as info:
        env.step(action)
    assert "sighted_0" in str(info.value)
    if not isinstance(action, np.ndarray):
        assert repr(action) in str(info.value) or str(action) in str(info.value)
    assert _state(env) == before


def test_numpy_integers_are_accepted():
    env = rbt_arena.env()
    env.reset(seed=5)
    env.step(np.int64(4))
    env.step(np.int8(0))
    env.step(np.array(8))
    assert env.unwrapped.game_state.moves == [4, 0, 8]


def test_step_before_reset_is_a_clear_error():
    with pytest.raises(AssertionError, match="reset"):
        rbt_arena.env().step(0)
    with pytest.raises(RuntimeError, match="reset"):
        rbt_arena.raw_env().step(0)


@pytest.mark.parametrize("kwargs, message", [
    ({"window": "4x1"}, "window 4x1 does not fit the 3x3 board"),
    ({"window": "big"}, "window must look like 'RxC'"),
    ({"window": (-1, 2)}, "window must be 'RxC' or a (rows, cols) pair"),
    ({"window": "1x4", "board": "3x4", "rotate": True}, "window 4x1 (rotated) does not fit the 3x4 board"),
    ({"render_mode": "pygame"}, "render_mode"),
    ({"board": "9x3"}, "3 to 8 rows and columns"),
    ({"board": "4x4", "k": 5}, "k must be 3 to 4"),
    ({"board": "4x4", "k": 2}, "k must be 3 to 4"),
    ({"rotate": "no"}, "rotate must be True or False, got 'no'"),
    ({"blind_first": "false"}, "blind_first must be True or False"),
    ({"blind_first": 1}, "blind_first must be True or False"),
])
def test_bad_constructor_arguments(kwargs, message):
    with pytest.raises(ValueError) as info:
        rbt_arena.env(**kwargs)
    assert message in str(info.value)


def test_a_copied_or_pickled_env_goes_on_from_the_same_point():
    env = rbt_arena.env(window="1x1")
    env.reset(seed=11)
    env.step(4)
    env.step(0)
    for other in (copy.deepcopy(env), pickle.loads(pickle.dumps(env))):
        assert other.unwrapped.game_state.to_text() == env.unwrapped.game_state.to_text()
        assert other.agent_selection == env.agent_selection
        for e in (env, other):
            e.step(8)
            e.step(2)
        assert other.unwrapped.game_state.to_text() == env.unwrapped.game_state.to_text()
        env.reset(seed=11)
        env.step(4)
        env.step(0)


def test_reset_without_a_seed_continues_the_seeded_sequence():
    a, b = rbt_arena.env(), rbt_arena.env()
    for env in (a, b):
        env.reset(seed=3)
    seeds = []
    for _ in range(5):
        a.reset()
        b.reset()
        assert a.unwrapped.game_seed == b.unwrapped.game_seed
        assert a.unwrapped.game_state.windows == b.unwrapped.game_state.windows
        seeds.append(a.unwrapped.game_seed)
    assert len(set(seeds)) == 5 and 3 not in seeds
    fresh = rbt_arena.env()
    fresh.reset()
    fresh.reset()  # never seeded: seeds from the operating system
    assert fresh.unwrapped.game_seed >= 0


def test_bigger_boards_play_by_their_own_lines():
    env = rbt_arena.env(board="4x4", k=3, window="4x4")
    env.reset(seed=0)
    for cell in (5, 0, 10, 1, 15):  # X on the diagonal 5-10-15
        env.step(cell)
    assert env.unwrapped.outcome is Outcome.BLIND_WINS
    env = rbt_arena.env(board="4x4", k=4, window="4x4")
    env.reset(seed=0)
    for cell in (5, 0, 10, 1, 15, 2, 6):
        env.step(cell)
    assert env.unwrapped.outcome is None  # three in a row is not enough with k=4
    env.step(3)
    assert env.unwrapped.outcome is Outcome.SIGHTED_WINS


# --- rendering -----------------------------------------------------------------------------


def test_ansi_render_shows_board_window_and_knowledge():
    env = rbt_arena.env(window="2x2", render_mode="ansi")
    env.reset(seed=0)
    env.step(4)
    env.step(8)
    text = env.render()
    lines = text.splitlines()
    assert lines[0].split()[0] == "board"
    rows = [line.split() for line in lines[1:4]]
    assert [r[:3] for r in rows] == [[".", ".", "."], [".", "X", "."], [".", ".", "O"]]
    window = env.unwrapped.game_state.window
    for c in range(9):
        cell = rows[c // 3][3 + c % 3]
        assert (cell == "#") == (c not in window)
    assert rows[1][7] == "X"  # blind knows its own mark
    assert ("O" == rows[2][8]) == (8 in window)
    assert "blind_0 (X) to move" in lines[4]


def test_rgb_render_is_an_image():
    env = rbt_arena.env(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(4)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert (img != 255).any()
