"""``ObservationBot``: a blind policy of the env's observations, as an exactly evaluable bot.

A policy trained on the env (PPO on :class:`bots.SingleAgentEnv`, say) maps an observation dict
to move probabilities. Subclass, set ``observation`` to the mode it was trained on, and
implement :meth:`ObservationBot.observation_policy`; the bot then plays in matches and
tournaments and ``rbt evaluate`` evaluates it exactly, because every blind history is turned
into the observation the env would have given (:func:`rbt_arena.envs.observation.blind_observation`).
With the history observation that walks every blind history (about 430,000 with the whole board
in view, 90 s); with the planes, histories that give the same planes are evaluated once.

    >>> import numpy as np
    >>> class Masked(ObservationBot):
    ...     def observation_policy(self, observation):
    ...         mask = observation["action_mask"].astype(float)
    ...         return mask / mask.sum()
    >>> from rbt_arena.exact.evaluation import evaluate
    >>> from rbt_arena.rules.game import Game
    >>> import bots
    >>> Masked.observation = "planes"  # quick to evaluate: histories with the same planes share
    >>> round(evaluate(Masked(), bots.load("random"), Game(window=(3, 3))).expected_return, 6)  # = random's
    0.296825
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bots.base import PolicyBot
from rbt_arena.envs.observation import blind_observation


class ObservationBot(PolicyBot):
    """A blind bot whose move distribution is a function of its current observation.

    Under chosen sensing the policy is asked for its senses too when ``senses`` is true: it is
    then given the env's whole action mask (moves, then window placements) and returns
    probabilities over every action. Otherwise it sees the move mask only (the actions it was
    trained on in a game of random windows) and senses at random."""

    seats = ("blind",)
    observation = "history"
    """The observation mode the policy reads: ``"history"`` or ``"planes"``."""
    senses = False
    """Whether the policy chooses windows too (trained under chosen sensing)."""

    def observation_policy(self, observation: dict[str, np.ndarray]) -> Any:
        """Probabilities over the actions of ``observation["action_mask"]`` for an observation
        dict (``"observation"``, ``"action_mask"``): the cells, and the window placements if
        :attr:`senses`."""
        raise NotImplementedError

    def _observation(self, history: Any, phase: str = "move") -> dict[str, np.ndarray]:
        obs = blind_observation(history, self.game, self.observation, seat=self.seat, phase=phase)
        if not self.senses:
            obs["action_mask"] = obs["action_mask"][:self.game.geometry.cells]
        return obs

    def blind_policy(self, history: Any) -> np.ndarray:
        probs = np.asarray(self.observation_policy(self._observation(history)), dtype=np.float64)
        return probs[:self.game.geometry.cells]

    def sense_policy(self, history: Any) -> np.ndarray:
        if not self.senses:
            return super().sense_policy(history)
        probs = np.asarray(self.observation_policy(self._observation(history, "sense")), dtype=np.float64)
        return probs[self.game.geometry.cells:]

    def info_sense(self, state: Any, action: int | None) -> np.ndarray:
        if not self.senses:
            return super().sense_policy(())
        if self.observation == "history":
            return self.sense_policy(state if action is None else state + (action,))
        history = self._planes_history(state)
        return self.sense_policy(history if action is None else history + (action,))

    # Information states. With the history observation the history itself (every history is an
    # observation of its own); with the planes, what the planes are made of, so that histories
    # with the same planes share one evaluation.
    def info_start(self) -> Any:
        return () if self.observation == "history" else (0, 0, (), "")

    def info_next(self, state: Any, action: int | None, obs: Any) -> Any:
        if self.observation == "history":
            return super().info_next(state, action, obs)
        own, seen, _, _ = state
        own |= 0 if action is None else 1 << action
        cells, contents = obs
        opp = self.game.mark(self.seat.other)
        seen |= sum(1 << c for c, ch in zip(cells, contents) if ch == opp)
        return own, seen, tuple(cells), contents

    def info_policy(self, state: Any) -> np.ndarray:
        if self.observation == "history":
            return self.blind_policy(state)
        return self.blind_policy(self._planes_history(state))

    def _planes_history(self, state: Any) -> tuple:
        """A history with the planes of ``state``: own moves as moves, seen marks as a first
        window, the last window as it was."""
        own, seen, cells, contents = state
        opp = self.game.mark(self.seat.other)
        n = self.game.geometry.cells
        past = tuple(c for c in range(n) if seen >> c & 1)
        moves = [c for c in range(n) if own >> c & 1]
        windows = [(past, opp * len(past))] + [((), "")] * (len(moves) - 1) if moves else []
        history: tuple = ()
        for w, c in zip(windows, moves):
            history += (w, c)
        return history + ((cells, contents),)


__all__ = ["ObservationBot"]
