"""The Gymnasium single-agent env."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bots
from bots import SingleAgentEnv


@pytest.mark.parametrize("seat", ["blind", "sighted"])
@pytest.mark.parametrize("kwargs", [{}, {"window": "1x1", "blind_first": False}, {"window": "3x2", "rotate": True},
                                    {"board": "8x8", "k": 5, "window": "3x3"}])
def test_check_env_passes(seat, kwargs):
    check_env(SingleAgentEnv(seat=seat, opponent="random", **kwargs), skip_render_check=True)


def _first_allowed(obs):
    return int(np.flatnonzero(obs["action_mask"])[0])


@pytest.mark.parametrize("opponent", ["random", "minimax", bots.load("random"), _first_allowed])
def test_opponents_of_every_kind_play_full_games(opponent):
    env = SingleAgentEnv(seat="blind", opponent=opponent)
    rng = np.random.default_rng(0)
    returns = []
    for episode in range(200):
        obs, info = env.reset(seed=episode)
        done, total = False, 0.0
        while not done:
            mask = env.action_masks()
            assert mask.dtype == bool and mask.any()
            assert np.array_equal(mask, obs["action_mask"].astype(bool))
            obs, reward, done, truncated, info = env.step(int(rng.choice(np.flatnonzero(mask))))
            total += reward
        assert total in (-1.0, 0.0, 1.0) and "reason" in info
        assert not env.action_masks().any()
        returns.append(total)
    assert len(set(returns)) > 1


def test_sighted_seat_against_qmix_and_same_seed_same_game():
    env = SingleAgentEnv(seat="sighted", opponent="qmix", window="2x2")
    first, _ = env.reset(seed=7)
    again, _ = env.reset(seed=7)
    assert np.array_equal(first["observation"], again["observation"])
    assert first["observation"][:, :, 1].sum() == 1  # qmix (X) has moved


def test_bad_arguments():
    with pytest.raises(ValueError, match="seat"):
        SingleAgentEnv(seat="left")
    with pytest.raises(ValueError, match="qmix"):
        SingleAgentEnv(seat="blind", opponent="qmix")  # qmix cannot sit sighted
    with pytest.raises(bots.BotLoadError, match="unknown bot"):
        SingleAgentEnv(opponent="nobody")
    env = SingleAgentEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="blind_0"):
        env.step(11)


def test_an_opponent_that_fails_forfeits_and_never_plays_the_learners_seat():
    env = SingleAgentEnv(seat="blind", opponent=lambda obs: 9)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="sighted_0: action must be a cell 0-8, got 9"):
        env.step(4)
    assert env.aec.game_state.outcome.reason == "forfeit" and env.aec.game_state.outcome.winner == "blind"
    assert env.aec.game_state.moves == [4]
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    obs, _ = env.reset(seed=2)
    assert env.aec.game_state.moves == [] and obs["action_mask"].sum() == 9
