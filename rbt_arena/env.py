"""Reconnaissance Blind TicTacToe as a PettingZoo AEC environment.

    >>> import rbt_arena
    >>> env = rbt_arena.env(window="2x2"); env.reset(seed=0)

``blind_0`` sees only a random window of the board at the start of each of its turns;
``sighted_0`` sees everything. A move onto an occupied cell loses at once (SPEC §1).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle, seeding
from pettingzoo import AECEnv
from pettingzoo.utils import wrappers

from rbt_arena import render as _render
from rbt_arena.rules import FULL, O, X, board_to_text, mask_of, parse_window, placements, play

BLIND, SIGHTED = "blind_0", "sighted_0"

# _PLANE[mask] is the 9-cell 0/1 plane of a mask; building observations is then table look-ups.
_PLANE = np.array([[m >> c & 1 for c in range(9)] for m in range(512)], dtype=np.int8)
_ZERO_MASK = np.zeros(9, dtype=np.int8)


def check_action(agent: str, action: Any) -> int:
    """Return ``action`` as a cell 0–8, or raise naming the agent and the bad value.

    Accepts Python and numpy integers (and 0-d integer arrays); rejects everything else.
    """
    value = action
    if isinstance(value, np.ndarray):
        if value.shape != ():
            raise ValueError(
                f"{agent}: action must be a single cell 0-8, got an array of shape {value.shape}"
            )
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(
            f"{agent}: action must be an integer cell 0-8, got {action!r} ({type(action).__name__})"
        )
    cell = int(value)
    if not 0 <= cell <= 8:
        raise ValueError(f"{agent}: action must be a cell 0-8, got {cell}")
    return cell


def env(**kwargs: Any) -> AECEnv:
    """The environment users call: :class:`raw_env` behind PettingZoo's order checks.

    Illegal moves are part of the game, so no ``TerminateIllegalWrapper``; bad input is rejected
    by the raw env itself with an error that names the value.
    """
    return wrappers.OrderEnforcingWrapper(raw_env(**kwargs))


class raw_env(AECEnv, EzPickle):
    """The AEC environment of SPEC §2 (see the module docstring)."""

    metadata = {
        "name": "rbt_v0",
        "render_modes": ["human", "ansi", "rgb_array"],
        "is_parallelizable": False,
        "render_fps": 2,
    }

    def __init__(
        self,
        window: str | tuple[int, int] = "2x2",
        rotate: bool = False,
        blind_first: bool = True,
        render_mode: str | None = None,
    ) -> None:
        EzPickle.__init__(self, window, rotate, blind_first, render_mode)
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.window = parse_window(window)
        self.rotate = bool(rotate)
        self.blind_first = bool(blind_first)
        self.render_mode = render_mode
        self.placements = placements(self.window, self.rotate)

        self.possible_agents = [BLIND, SIGHTED]
        first, second = (BLIND, SIGHTED) if self.blind_first else (SIGHTED, BLIND)
        self._order = (first, second)
        self.marks = {first: X, second: O}
        self.observation_spaces = {
            agent: spaces.Dict(
                {
                    "observation": spaces.Box(0, 1, shape=(3, 3, planes), dtype=np.int8),
                    "action_mask": spaces.Box(0, 1, shape=(9,), dtype=np.int8),
                }
            )
            for agent, planes in ((BLIND, 4), (SIGHTED, 2))
        }
        self.action_spaces = {agent: spaces.Discrete(9) for agent in self.possible_agents}
        self._has_reset = False
        self.np_random, self.np_random_seed = seeding.np_random(None)

    def observation_space(self, agent: str) -> spaces.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    # --- state -------------------------------------------------------------------------------

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        if seed is not None:
            self.np_random, self.np_random_seed = seeding.np_random(seed)
        self.agents = self.possible_agents[:]
        self.rewards = {a: 0 for a in self.agents}
        self._cumulative_rewards = {a: 0 for a in self.agents}
        self.terminations = {a: False for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos = {a: {} for a in self.agents}
        self.masks = {X: 0, O: 0}
        self.seen = 0  # opponent marks the blind seat has seen in any window
        self.window_cells: tuple[int, ...] = ()
        self.visible = 0  # opponent marks in this turn's window, as revealed when it was drawn
        self.moves: list[int] = []  # every move in order, the first mover's first
        self.windows: list[tuple[int, ...]] = []  # every window drawn, in order
        self.reason: str | None = None
        self.winner: str | None = None
        self.agent_selection = self._order[0]
        self._has_reset = True
        self.infos[BLIND]["window"] = []
        if self.agent_selection == BLIND:
            self._sense()

    def _sense(self) -> None:
        cells = self.placements[int(self.np_random.integers(len(self.placements)))]
        self.window_cells = cells
        self.windows.append(cells)
        # Stored, not recomputed in observe(): later sighted moves inside the old window stay hidden.
        self.visible = self.masks[self.marks[SIGHTED]] & mask_of(cells)
        self.seen |= self.visible
        self.infos[BLIND] = {"window": list(cells)}

    @property
    def board(self) -> str:
        """The true board in text form, for example ``"....X...."``."""
        return board_to_text(self.masks[X], self.masks[O])

    def _to_move(self) -> str | None:
        return None if self.reason is not None else self.agent_selection

    def _legal(self, agent: str) -> int:
        """Cells the agent may choose without knowingly breaking the rules (its action mask)."""
        own = self.masks[self.marks[agent]]
        if agent == BLIND:
            return FULL & ~(own | self.seen)
        return FULL & ~(own | self.masks[self.marks[SIGHTED] ^ 3])

    def observe(self, agent: str) -> dict[str, np.ndarray]:
        own = self.masks[self.marks[agent]]
        if agent == BLIND:
            window = mask_of(self.window_cells)
            planes = _PLANE[[own, self.visible, window, self.seen]]
        else:
            planes = _PLANE[[own, self.masks[self.marks[BLIND]]]]
        mask = (_PLANE[self._legal(agent)] if self._to_move() == agent else _ZERO_MASK).copy()
        return {"observation": planes.T.reshape(3, 3, -1), "action_mask": mask}

    # --- dynamics ----------------------------------------------------------------------------

    def step(self, action: Any) -> None:
        if not self._has_reset:
            raise RuntimeError("reset() must be called before step()")
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        cell = check_action(agent, action)
        self._cumulative_rewards[agent] = 0
        other = self._order[1] if agent == self._order[0] else self._order[0]
        mark = self.marks[agent]
        self.moves.append(cell)
        self.masks[mark], reason = play(self.masks[mark], self.masks[O if mark == X else X], cell)
        if reason == "illegal":
            self._finish(reason, winner=other, loser=agent)
        elif reason == "win":
            self._finish(reason, winner=agent, loser=other)
        elif reason == "draw":
            self._finish(reason)
        self.agent_selection = other
        if self.reason is None and other == BLIND:
            self._sense()
        if self.render_mode == "human":
            self.render()

    def _finish(self, reason: str, winner: str | None = None, loser: str | None = None) -> None:
        self.reason, self.winner = reason, winner
        if winner is not None:
            self.rewards[winner], self.rewards[loser] = 1, -1
        for a in self.agents:
            self.terminations[a] = True
            self.infos[a] = {**self.infos[a], "reason": reason, "winner": winner}
        self._accumulate_rewards()

    @property
    def result(self) -> int:
        """The blind seat's final return (+1, 0, −1), or 0 while the game goes on."""
        return {None: 0, BLIND: 1, SIGHTED: -1}[self.winner]

    # --- rendering ---------------------------------------------------------------------------

    def render(self) -> str | np.ndarray | None:
        if self.render_mode is None:
            return None
        if self.render_mode == "rgb_array":
            return _render.rgb(self)
        text = _render.ansi(self)
        if self.render_mode == "human":
            print(text)
            return None
        return text

    def close(self) -> None:
        pass

