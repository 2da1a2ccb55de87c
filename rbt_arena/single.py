"""A gymnasium single-agent view of RBT: train one seat against a fixed opponent.

    >>> env = SingleAgentEnv(seat="blind", opponent="random", window="2x2")
    >>> obs, info = env.reset(seed=0)

``action_masks()`` makes sb3-contrib's ``MaskablePPO`` work out of the box.
"""

from __future__ import annotations

from typing import Any, Callable

import gymnasium
import numpy as np

from rbt_arena.env import BLIND, SIGHTED, raw_env

Opponent = Any  # a bots.Bot, a spec string, or a callable: observation dict -> cell


class _CallableBot:
    """Adapts ``f(observation) -> cell`` to the bot interface."""

    def __init__(self, fn: Callable[[dict], int]) -> None:
        self.fn = fn

    def reset(self, seat: str, rng: np.random.Generator, game: Any = None) -> None:
        pass

    def act(self, observation: dict, info: dict) -> int:
        return self.fn(observation)


def _as_bot(opponent: Opponent) -> Any:
    if isinstance(opponent, str):
        import bots

        return bots.load(opponent)
    if hasattr(opponent, "act") and hasattr(opponent, "reset"):
        return opponent
    if callable(opponent):
        return _CallableBot(opponent)
    raise TypeError(
        f"opponent must be a bot, a bot spec string or a callable, got {opponent!r}"
    )


class SingleAgentEnv(gymnasium.Env):
    """One seat of RBT as a ``gymnasium.Env``; the other seat is played by ``opponent``.

    The reward is the seat's final return (+1 win, 0 draw, −1 loss or illegal move), given on
    the last step. ``env_kwargs`` go to :class:`rbt_arena.raw_env` (``window``, ``rotate``,
    ``blind_first``, ``render_mode``).
    """

    metadata = {"render_modes": raw_env.metadata["render_modes"], "render_fps": 2}

    def __init__(self, seat: str = "blind", opponent: Opponent = "random", **env_kwargs: Any):
        if seat not in ("blind", "sighted"):
            raise ValueError(f"seat must be 'blind' or 'sighted', got {seat!r}")
        self.seat = seat
        self.agent = BLIND if seat == "blind" else SIGHTED
        self.other = SIGHTED if seat == "blind" else BLIND
        self.opponent = _as_bot(opponent)
        other_seat = "sighted" if seat == "blind" else "blind"
        if other_seat not in getattr(self.opponent, "seats", (other_seat,)):
            raise ValueError(
                f"opponent {getattr(self.opponent, 'spec', '') or opponent!r} cannot sit "
                f"{other_seat}; it plays {tuple(self.opponent.seats)}"
            )
        self.aec = raw_env(**env_kwargs)
        self.render_mode = self.aec.render_mode
        self.observation_space = self.aec.observation_space(self.agent)
        self.action_space = self.aec.action_space(self.agent)

    def _game_info(self) -> Any:
        from bots.base import GameInfo

        return GameInfo(self.aec.window, self.aec.rotate, self.aec.blind_first)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        env_seed, bot_seed = (int(s) for s in self.np_random.integers(2**63, size=2))
        self.aec.reset(seed=env_seed)
        other_seat = "blind" if self.other == BLIND else "sighted"
        self.opponent.reset(other_seat, np.random.default_rng(bot_seed), self._game_info())
        self._play_opponent()
        return self.aec.observe(self.agent), dict(self.aec.infos[self.agent])

    def _play_opponent(self) -> None:
        while self.aec.reason is None and self.aec.agent_selection == self.other:
            move = self.opponent.act(self.aec.observe(self.other), dict(self.aec.infos[self.other]))
            self.aec.step(move)

    def step(self, action: Any):
        if self.aec.reason is not None:
            raise RuntimeError("the game is over: call reset() before step()")
        self.aec.step(action)
        self._play_opponent()
        done = self.aec.reason is not None
        reward = float(self.aec.rewards[self.agent]) if done else 0.0
        return self.aec.observe(self.agent), reward, done, False, dict(self.aec.infos[self.agent])

    def action_masks(self) -> np.ndarray:
        """The seat's action mask as booleans (all False when the game is over)."""
        return self.aec.observe(self.agent)["action_mask"].astype(bool)

    def render(self):
        return self.aec.render()

    def close(self) -> None:
        self.aec.close()
