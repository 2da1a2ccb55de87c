"""One seat of RBT as a Gymnasium env: train a seat against a fixed bot.

    >>> env = SingleAgentEnv(seat="blind", opponent="random", window="2x2")
    >>> obs, info = env.reset(seed=0)

The other seat is played by ``opponent``: a bot, a bot spec string or a function from the
observation dict to a cell. ``action_masks()`` makes sb3-contrib's ``MaskablePPO`` work as is.
``reset(seed=g)`` plays game seed ``g`` exactly as ``bots.play_game`` and tournaments play it:
the same windows, and the opponent drawing from its own stream of that seed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium
import numpy as np

from bots.base import Bot, role
from bots.loading import load
from bots.play import name_of
from rbt_arena.envs.aec import raw_env
from rbt_arena.envs.observation import check_mode
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import Rng, bot_key


class _CallableBot(Bot):
    """Adapts ``f(observation) -> cell`` to the bot interface."""

    def __init__(self, fn: Callable[[dict], int]) -> None:
        self.fn = fn
        self.spec = getattr(fn, "__name__", "function")

    def act(self, observation: dict, info: dict) -> int:
        return self.fn(observation)


def _as_bot(opponent: Any) -> Any:
    if isinstance(opponent, str):
        return load(opponent)
    if callable(getattr(opponent, "act", None)) and callable(getattr(opponent, "reset", None)):
        return opponent
    if callable(opponent):
        return _CallableBot(opponent)
    raise TypeError(f"opponent must be a bot, a bot spec string or a callable, got {opponent!r}")


class SingleAgentEnv(gymnasium.Env):
    """One seat of RBT as a ``gymnasium.Env``; the other seat is played by ``opponent``.

    The reward is the seat's final return (+1 win, 0 draw, −1 loss or illegal move), given on
    the last step. ``observation="history"`` gives the seat the history observation
    (:mod:`rbt_arena.envs.observation`: enough for optimal play; a flat vector), the default the planes.
    ``env_kwargs`` go to :class:`rbt_arena.raw_env` (``window``, ``rotate``, ``blind_first``,
    ``board``, ``k``, ``render_mode``, ``sensing``, ``both_blind``): under chosen sensing the seat
    plays its senses too (actions ``cells + placement``, masked in its phase). If the opponent raises, it forfeits: the
    error reaches the caller and the game is over (``reset()`` starts the next).
    """

    metadata = {"render_modes": raw_env.metadata["render_modes"], "render_fps": 2}

    def __init__(self, seat: str = "blind", opponent: Any = "random", observation: str = "planes",
                 **env_kwargs: Any) -> None:
        self.seat = Seat.parse(seat)
        self.other = self.seat.other
        self.observation_mode = check_mode(observation)
        self.aec = raw_env(**env_kwargs)  # planes: what the opponent bot reads
        self.game: Game = self.aec.game
        self.opponent = _as_bot(opponent)
        needed = role(self.game, self.other)
        seats = getattr(self.opponent, "seats", (needed,))
        if needed not in seats:
            raise ValueError(f"opponent {name_of(self.opponent)!r} cannot sit {needed}; "
                             f"it plays {', '.join(seats)}")
        for hook in ("check", "prepare"):
            if callable(getattr(self.opponent, hook, None)):
                getattr(self.opponent, hook)(self.game)
        self.render_mode = self.aec.render_mode
        self.agent, self.other_agent = self.game.agent(self.seat), self.game.agent(self.other)
        self.observation_space = raw_env.for_game(self.game, observation=observation).observation_space(self.agent)
        self.action_space = self.aec.action_space(self.agent)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        super().reset(seed=seed)
        self.aec.reset(seed=seed)
        seed = self.aec.game_seed
        self.opponent.reset(self.other, Rng(bot_key(seed, self.other.value, name_of(self.opponent))), self.game)
        self._play_opponent()
        return self._observe(), dict(self.aec.infos[self.agent])

    def _observe(self) -> dict[str, np.ndarray]:
        return self.aec.observe_as(self.agent, self.observation_mode)

    def _play_opponent(self) -> None:
        aec, agent = self.aec, self.other_agent
        while aec.game_state.outcome is None and aec.agent_selection == agent:
            try:
                if aec.game_state.to_sense is self.other:  # chosen sensing: the opponent's window
                    aec.step(self.game.geometry.cells + self.opponent.sense(aec.observe(agent), dict(aec.infos[agent])))
                    continue
                move = self.opponent.act(aec.observe(agent), dict(aec.infos[agent]))
                aec.step(move)
            except BaseException:
                aec.game_state.forfeit(self.other)  # never left with the learner to move in its place
                raise

    def step(self, action: Any) -> tuple[dict, float, bool, bool, dict]:
        if not self.aec.started or self.aec.game_state.outcome is not None:
            raise RuntimeError("the game is over: call reset() before step()")
        self.aec.step(action)
        self._play_opponent()
        outcome = self.aec.game_state.outcome
        reward = 0.0 if outcome is None else float(outcome.returns(self.seat))
        return self._observe(), reward, outcome is not None, False, dict(self.aec.infos[self.agent])

    def action_masks(self) -> np.ndarray:
        """The seat's action mask as booleans (all False when the game is over)."""
        return self.aec.observe(self.agent)["action_mask"].astype(bool)

    def render(self) -> Any:
        return self.aec.render()

    def close(self) -> None:
        self.aec.close()
