"""The vector env (bots.vector): env i of reset(seed=s) is SingleAgentEnv after reset(seed=s + i)."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
import pytest

import rbt_arena  # noqa: F401  (registers the ids)
from bots.single import SingleAgentEnv
from bots.vector import VectorEnv
from rbt_arena.errors import IllegalAction, InvalidGame

SETTINGS: list[dict] = [
    dict(seat="blind", opponent="random", observation="planes", window="2x2"),
    dict(seat="blind", opponent="minimax", observation="history", window="3x1", rotate=True),
    dict(seat="sighted", opponent="qmix", observation="planes", window="2x2"),
    dict(seat="sighted", opponent="random", observation="history", window="1x1", blind_first=False),
    dict(seat="blind", opponent="random", observation="history", window="2x2", board="4x4"),
    dict(seat="blind", opponent="random", observation="planes", window="3x3", board="8x8", k=5),
    dict(seat="sighted", opponent="random", observation="history", window="2x2", board="8x7", k=4),
    dict(seat="blind", opponent="minimax", observation="planes", window="2x2", blind_first=False),
]


def _same(a: dict, b: dict) -> bool:
    return all(np.array_equal(a[k], b[k]) for k in ("observation", "action_mask"))


def _play(settings: dict, n: int, seed: int, steps: int, mode: str = "next_step") -> int:
    """Step the vector env and n SingleAgentEnvs side by side with the same actions (now and then
    a masked one, which loses); compare everything; return the games finished."""
    envs = VectorEnv(n, autoreset_mode=mode, **settings)
    singles = [SingleAgentEnv(**settings) for _ in range(n)]
    obs, _ = envs.reset(seed=seed)
    for i, single in enumerate(singles):
        assert _same({k: v[i] for k, v in obs.items()}, single.reset(seed=seed + i)[0])
    assert envs.observation_space.contains(obs)
    rng, ended, finished = np.random.default_rng(seed), np.zeros(n, dtype=bool), 0
    for _ in range(steps):
        masks = envs.action_masks()
        actions = np.array([rng.choice(np.flatnonzero(m)) if m.any() and rng.random() > 0.05
                            else rng.integers(envs.cells) for m in masks])
        obs, rewards, terminated, truncated, infos = envs.step(actions)
        assert not truncated.any()
        for i, single in enumerate(singles):
            if ended[i]:  # next_step: this step started env i's next game
                expect, reward, done = single.reset()[0], 0.0, False
            else:
                expect, reward, done, _, _ = single.step(int(actions[i]))
                if done:  # a game that is over allows every action (pgx's convention)
                    expect = {**expect, "action_mask": np.ones(envs.cells, dtype=np.int8)}
                if done and mode == "same_step":
                    assert _same(infos["final_obs"][i], expect) and infos["_final_obs"][i]
                    expect = single.reset()[0]
            assert _same({k: v[i] for k, v in obs.items()}, expect), (i, single.aec.game_seed)
            assert (rewards[i], terminated[i]) == (reward, done)
            assert envs.seeds[i] == single.aec.game_seed
            assert np.array_equal(envs.action_masks()[i], expect["action_mask"].astype(bool))
        finished += int(terminated.sum())
        ended = terminated if mode == "next_step" else np.zeros(n, dtype=bool)
    return finished


@pytest.mark.parametrize("settings", SETTINGS, ids=lambda s: "-".join(map(str, s.values())))
def test_each_env_plays_single_agent_env_games(settings: dict) -> None:
    long = settings.get("board", "3x3") in ("8x8", "8x7")  # games of up to 32 turns a seat
    assert _play(settings, n=6, seed=11, steps=120 if long else 40) > 20  # many games, autoresets between them


@pytest.mark.parametrize("seat", ["blind", "sighted"])
def test_masks_never_empty_so_a_masked_sampler_runs_through_autoresets(seat: str) -> None:
    """A masked categorical sampler (MaskablePPO's, CleanRL's) over 64 envs: -inf logits off the
    mask, softmax, draw. An empty row would be 0/0; under next_step autoreset the row of a game that
    has just ended allows every action, and that action is ignored."""
    envs = VectorEnv(64, seat=seat, opponent="random", window="2x2")
    obs, _ = envs.reset(seed=1)
    rng, logits, games = np.random.default_rng(0), np.zeros((64, envs.cells)), np.zeros(64, dtype=int)
    was_over = np.zeros(64, dtype=bool)
    for _ in range(60):
        masks = envs.action_masks()
        assert np.array_equal(masks, obs["action_mask"].astype(bool)) and masks.any(axis=1).all()
        assert masks[was_over].all()  # just ended: every action allowed
        with np.errstate(divide="ignore"):
            masked = logits + np.log(masks)
        p = np.exp(masked - masked.max(axis=1, keepdims=True))
        p /= p.sum(axis=1, keepdims=True)
        assert np.isfinite(p).all()
        actions = np.array([rng.choice(envs.cells, p=row) for row in p])
        obs, rewards, terminated, _, _ = envs.step(actions)
        assert not rewards[was_over].any() and not terminated[was_over].any()  # the ignored action
        games += terminated
        was_over = terminated
    assert games.min() >= 3  # several autoresets in every env


def test_same_step_autoreset_and_seeds_beyond_64_bits() -> None:
    assert _play(SETTINGS[0], n=3, seed=5, steps=30, mode="same_step") > 10
    assert _play(SETTINGS[2], n=2, seed=2**64 - 1, steps=20, mode="same_step") > 5


def test_make_vec_builds_it_with_the_env_arguments() -> None:
    envs = gymnasium.make_vec("rbt_arena/RBT-v0", num_envs=8, vectorization_mode="vector_entry_point",
                              seat="blind", opponent="random", window="3x2", observation="history")
    assert isinstance(envs, VectorEnv) and envs.game.window == (3, 2)
    obs, _ = envs.reset(seed=3)
    assert obs["observation"].shape == (8, 5 * 3 * 9) and envs.action_space.shape == (8,)
    assert envs.metadata["autoreset_mode"] is gymnasium.vector.AutoresetMode.NEXT_STEP


def test_bad_use_gets_a_clear_error() -> None:
    envs = VectorEnv(2)
    with pytest.raises(RuntimeError, match="reset"):
        envs.step(np.array([0, 0]))
    envs.reset(seed=0)
    with pytest.raises(IllegalAction, match="2 whole-number actions"):
        envs.step(np.array([0, 1, 2]))
    with pytest.raises(IllegalAction, match="env 1: a move is a cell 0..8"):
        envs.step(np.array([0, 9]))
    with pytest.raises(ValueError, match="not a table bot"):
        VectorEnv(2, opponent=lambda observation: 0)
    with pytest.raises(InvalidGame, match="vectorization_mode='sync'"):
        VectorEnv(2, sensing="chosen")
    with pytest.raises(ValueError, match="cannot sit"):
        VectorEnv(2, seat="blind", opponent="qmix")
    with pytest.raises(ValueError, match="num_envs"):
        VectorEnv(0)
    with pytest.raises(ValueError, match="opening must be a whole number of at least 0"):
        VectorEnv(2, opening=-1)


def _first_positions(envs: VectorEnv, steps: int) -> list[tuple[int, int, int]]:
    """(blind marks, sighted marks, outcome) of every game's first position, at reset and at each
    same-step autoreset, stepping uniformly random legal moves."""
    obs, _ = envs.reset(seed=3)
    games, rng = envs.games, np.random.default_rng(0)
    first = [(int(games.blind[i]).bit_count(), int(games.sighted[i]).bit_count(), int(games.outcome[i]))
             for i in range(envs.num_envs)]
    for _ in range(steps):
        actions = np.array([rng.choice(np.flatnonzero(m)) for m in envs.action_masks()])
        _, _, terminated, _, _ = envs.step(actions)
        first += [(int(games.blind[i]).bit_count(), int(games.sighted[i]).bit_count(), int(games.outcome[i]))
                  for i in np.flatnonzero(terminated)]
    return first


@pytest.mark.parametrize("seat, opponent", [("blind", "random"), ("blind", "minimax"), ("sighted", "random")])
def test_opening_starts_each_game_after_up_to_n_random_learner_moves(seat: str, opponent: str) -> None:
    """Exploring starts: every game's first position has 0..N marks of the learner, each count comes
    up, the opponent has answered each (the blind seat moves first), the game is going on (one that
    ended inside its opening was replaced), and the same seed gives the same games."""
    settings: dict[str, Any] = dict(seat=seat, opponent=opponent, board="4x4", window="4x4",
                                    autoreset_mode="same_step")
    first = _first_positions(VectorEnv(32, opening=4, **settings), 200)
    learner = [blind if seat == "blind" else sighted for blind, sighted, _ in first]
    assert set(learner) == {0, 1, 2, 3, 4}
    assert all(blind == sighted + (seat == "sighted") and outcome == 0 for blind, sighted, outcome in first)
    assert first == _first_positions(VectorEnv(32, opening=4, **settings), 200)
    plain = _first_positions(VectorEnv(32, **settings), 200)
    assert {blind if seat == "blind" else sighted for blind, sighted, _ in plain} == {0}


def test_a_seed_per_env_and_reset_starts_every_env_anew() -> None:
    envs = VectorEnv(2, window="3x1")
    obs, _ = envs.reset(seed=[5, 9])
    for i, seed in enumerate((5, 9)):
        assert _same({k: v[i] for k, v in obs.items()}, SingleAgentEnv(window="3x1").reset(seed=seed)[0])
    envs.step(envs.action_masks().argmax(axis=1))
    again, _ = envs.reset(seed=[5, 9])
    assert all(np.array_equal(obs[k], again[k]) for k in obs) and envs.seeds == [5, 9]
    with pytest.raises(ValueError, match="one seed or 2 seeds"):
        envs.reset(seed=[1, 2, 3])


def test_a_failing_opponent_forfeits_its_game_raises_and_the_env_goes_on() -> None:
    from bots.builtin.simple import RandomBot
    from bots.isolation.faults import BotFailed

    class Fragile(RandomBot):  # fails on the first board with a mark in the centre
        def policy(self, board: str) -> np.ndarray:
            if board[4] != ".":
                raise ValueError("no centre")
            return super().policy(board)

    envs = VectorEnv(3, opponent=Fragile())
    envs.reset(seed=0)
    with pytest.raises(BotFailed, match="env 0: sighted bot failed: ValueError: no centre"):
        envs.step(np.array([4, 0, 8]))  # env 0 plays the centre
    assert envs.games.outcome[0] != 0 and envs.games.outcome[1] == 0
    obs, rewards, terminated, _, _ = envs.step(envs.action_masks().argmax(axis=1))
    assert envs.games.plies[0] <= 1 and rewards[0] == 0 and not terminated[0]  # env 0's next game began
