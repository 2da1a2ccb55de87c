"""Gymnasium's and PettingZoo's registries, the history observation and the observation helper."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pettingzoo
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test

import bots
import rbt_arena
from bots.adapters.observed import ObservationBot
from rbt_arena.envs.observation import blind_observation, sighted_observation
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.rules.game import Game, Seat


@pytest.mark.parametrize("seat, opponent", [("blind", "random"), ("sighted", "qmix")])
@pytest.mark.parametrize("observation", ["planes", "history"])
def test_gymnasium_make_builds_a_checked_single_agent_env(seat, opponent, observation):
    rbt_arena.register_envs()
    env = gymnasium.make("rbt_arena/RBT-v0", seat=seat, opponent=opponent, window="2x2", observation=observation)
    assert env.spec is not None and env.spec.id == "rbt_arena/RBT-v0"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning at all, the missing spec's included
        check_env(env.unwrapped)
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("observation", ["planes", "history"])
def test_pettingzoo_make_builds_the_aec_env_and_it_passes_the_api_test(observation):
    rbt_arena.register_envs()
    env = pettingzoo.make("aec", "rbt_arena/rbt-v0", window="3x2", observation=observation)
    api_test(env, num_cycles=300)


def random_games(game: Game, mode: str, games: int, seed: int):
    """Every observation the env gave in ``games`` random games, with the history behind it."""
    env = rbt_arena.raw_env.for_game(game, observation=mode)
    rng = np.random.default_rng(seed)
    for g in range(games):
        env.reset(seed=g + 1000 * seed)
        while env.game_state.outcome is None:
            agent = env.agent_selection
            state = env.game_state
            yield agent, env.observe(agent), state.blind_history(), list(state.moves)
            mask = env.observe(agent)["action_mask"]
            env.step(int(rng.choice(np.flatnonzero(mask))) if rng.random() < 0.9 else int(rng.integers(9)))


@pytest.mark.parametrize("game", [Game(window=(2, 2)), Game(window=(1, 1), blind_first=False),
                                  Game(window=(3, 1), rotate=True), Game(window=(0, 0))])
@pytest.mark.parametrize("mode", ["planes", "history"])
def test_the_helper_gives_the_env_s_observation(game, mode):
    seen = 0
    for agent, obs, history, moves in random_games(game, mode, 300, 1):
        if agent == Seat.BLIND.agent:
            expected = blind_observation(history, game, mode)
        else:
            expected = sighted_observation(moves, game, mode)
        assert np.array_equal(obs["observation"], expected["observation"]), (agent, history, moves)
        assert np.array_equal(obs["action_mask"], expected["action_mask"])
        seen += 1
    assert seen > 1500


@pytest.mark.slow  # 0.9 s
def test_the_history_observation_is_enough_and_the_planes_are_not():
    """Over the blind turns of games the optimal bot plays: each history observation comes from
    one history (so no two histories that share it can need different moves), while some planes
    come from histories whose optimal moves share no cell."""
    game = Game(window=(2, 2))
    optimal = bots.load("optimal")
    optimal.reset("blind", None, game)
    records = bots.play_games(bots.load("optimal"), bots.load("random"), game, range(1000))
    by_history: dict[bytes, set] = {}
    by_planes: dict[bytes, set] = {}
    for r in records:
        state = rbt_arena.State(game)
        windows = iter(r.windows)
        for move in r.moves:
            if state.to_move is Seat.BLIND:
                state.sense(game.placements.index(tuple(next(windows))))
                h = state.blind_history()
                best = frozenset(np.flatnonzero(optimal.blind_policy(h)).tolist())
                by_history.setdefault(blind_observation(h, game, "history")["observation"].tobytes(), set()).add(h)
                by_planes.setdefault(blind_observation(h, game, "planes")["observation"].tobytes(), set()).add(best)
            if state.outcome is None:
                state.move(move)
    assert all(len(hs) == 1 for hs in by_history.values())
    disjoint = sum(1 for sets in by_planes.values() if len(sets) > 1 and frozenset.intersection(*sets) == frozenset())
    assert disjoint > 0


class Masked(ObservationBot):
    observation = "planes"

    def observation_policy(self, observation):
        mask = observation["action_mask"].astype(float)
        return mask / mask.sum()


@pytest.mark.slow
def test_an_observation_policy_is_evaluated_exactly():
    game = Game(window=(3, 2))
    assert evaluate(Masked(), bots.load("random"), game).row == pytest.approx(
        evaluate(bots.load("random"), bots.load("random"), game).row, abs=1e-12)


def test_an_observation_bot_plays_what_its_policy_says_on_the_env_s_observations():
    class Seen(Masked):
        observation = "history"
        log: list = []

        def observation_policy(self, observation):
            self.log.append(observation["observation"].copy())
            return super().observation_policy(observation)

    game = Game(window=(2, 2))
    env = rbt_arena.raw_env.for_game(game, observation="history")
    env.reset(seed=5)
    record = bots.play_game(Seen(), bots.load("random"), game, 5)
    given = []
    for move in record.moves:
        if env.agent_selection == Seat.BLIND.agent:
            given.append(env.observe(Seat.BLIND.agent)["observation"])
        env.step(move)
    assert len(given) >= 2 and len(Seen.log) == len(given)
    assert all(np.array_equal(a, b) for a, b in zip(Seen.log, given))
