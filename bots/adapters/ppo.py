"""``ppo:model=PATH``: a saved sb3-contrib ``MaskablePPO`` model as a blind bot.

    >>> bot = bots.load("ppo:model=ppo_blind_2x2.zip")          # doctest: +SKIP
    >>> evaluate(bot, bots.load("random"), Game(window=(2, 2)))  # doctest: +SKIP

The model is one trained on :class:`bots.SingleAgentEnv` for the blind seat
(``examples/train_ppo.py``), with either observation: the bot reads which one from the model's
observation space. It plays the model's most probable legal move (``greedy=false``: a move
drawn from the model's masked distribution). Under chosen sensing a model trained with chosen
sensing (its actions are the cells and then the placements) chooses its windows the same way;
one trained on random windows senses at random. Either way it is a :class:`bots.ObservationBot`,
so ``rbt evaluate`` evaluates it exactly. A model file is loaded once per process.

Needs the extra ``rbt-arena[rl]`` (torch and sb3-contrib).
"""

from __future__ import annotations

import os
from functools import lru_cache
from typing import Any

import numpy as np

from bots.adapters.observed import ObservationBot
from rbt_arena.envs.observation import shape
from rbt_arena.errors import UnsupportedGame
from rbt_arena.extras import require
from rbt_arena.models import shipped
from rbt_arena.rules.game import Game, Seat


@lru_cache(maxsize=8)
def _load(path: str, mtime: float) -> Any:
    """The model at ``path`` (keyed by its modification time too: a retrained file is reloaded)."""
    torch = require("torch", "rl", "the ppo bot")
    MaskablePPO = require("sb3_contrib", "rl", "the ppo bot").MaskablePPO
    torch.set_num_threads(1)  # a small MLP: one thread is quickest, and workers run side by side
    try:
        return MaskablePPO.load(path, device="cpu")
    except Exception as exc:
        raise ValueError(f"{os.path.basename(path)!r} is not a saved MaskablePPO model: {exc}") from None


class PPOBot(ObservationBot):
    """Plays a saved ``MaskablePPO`` model (``model=PATH``, a ``.zip`` that ``model.save`` wrote)."""

    seats = ("blind",)

    def __init__(self, model: str = "", greedy: bool = True) -> None:
        if not model:
            raise ValueError("give the model file: ppo:model=PATH")
        found = shipped(model)  # models/<file>: a shipped model, from any folder
        if not found.is_file():
            raise ValueError(f"model file not found: {model!r}")
        self.path = os.path.abspath(found)
        self.greedy = greedy
        self.model = _load(self.path, os.path.getmtime(self.path))
        space = getattr(self.model.observation_space, "spaces", {}).get("observation")
        self.shape = tuple(space.shape) if space is not None else ()
        self.observation = "planes" if len(self.shape) == 3 else "history"

    def check(self, game: Game) -> None:
        want = shape(game, Seat.BLIND, self.observation)
        if self.shape != want:
            raise UnsupportedGame(f"model {os.path.basename(self.path)!r} reads observations of shape {self.shape}, "
                                  f"not the blind seat's {want} ({self.observation}) in {game.describe()}")
        actions, cells = getattr(self.model.action_space, "n", None), game.geometry.cells
        with_senses = cells + len(game.placements) if game.chosen else None
        if actions not in (cells, with_senses):
            raise UnsupportedGame(f"model {os.path.basename(self.path)!r} has {actions} actions, not the "
                                  f"{cells} cells{f' or {with_senses} moves and senses' if with_senses else ''} "
                                  f"of {game.describe()}")

    def reset(self, seat: Any, rng: Any, game: Game) -> None:
        self.senses = game.chosen and getattr(self.model.action_space, "n", 0) > game.geometry.cells
        super().reset(seat, rng, game)

    def observation_policy(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        import torch

        mask = observation["action_mask"].astype(bool)
        with torch.no_grad():
            tensor, _ = self.model.policy.obs_to_tensor(observation)
            dist = self.model.policy.get_distribution(tensor, action_masks=mask[None])
            probs = dist.distribution.probs[0].numpy().astype(np.float64)
        probs[~mask] = 0.0
        if self.greedy:
            out = np.zeros(len(probs))
            out[int(np.argmax(probs))] = 1.0
            return out
        return probs / probs.sum()


__all__ = ["PPOBot"]
