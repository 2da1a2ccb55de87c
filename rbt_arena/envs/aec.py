"""Reconnaissance Blind TicTacToe as a PettingZoo AEC environment.

    >>> import rbt_arena
    >>> env = rbt_arena.env(window="2x2"); env.reset(seed=0)

Tic-tac-toe where one player is blind. Before each of its turns the ``blind_0`` agent is shown
the true contents of a randomly placed rectangular window of the board; ``sighted_0`` sees
everything. Any cell may be played, but a move onto an occupied cell loses at once. The blind
agent must keep a belief over the boards it cannot see. The rules, with examples, are in
``docs/rules.md``.

| | |
|---|---|
| Import | ``import rbt_arena; env = rbt_arena.env()`` |
| Agents | ``["blind_0", "sighted_0"]`` (``["blind_0", "blind_1"]`` with ``both_blind``); the first mover plays X |
| Actions | ``Discrete(rows * cols)``: a cell, row-major from the top left (chosen sensing: + placements) |
| Observations | ``{"observation": int8 (rows, cols, planes), "action_mask": int8 (actions,)}`` |
| Parallel API | no (turn-based) |

**Arguments.** ``window="2x2"`` (``"RxC"`` or ``(rows, cols)``: every placement fully inside the
board is equally likely; ``"0x0"`` shows nothing), ``rotate=False`` (also the ``cols x rows``
placements), ``blind_first=True``, ``board="3x3"`` (3 to 8 rows and columns), ``k=3`` (marks in
a row that win), ``render_mode=None`` (``"human"``, ``"ansi"`` or ``"rgb_array"``),
``observation="planes"`` (or ``"history"``, below), ``sensing="random"`` (or ``"chosen"``,
below), ``both_blind=False``. Booleans must be ``True`` or ``False``. See
:class:`rbt_arena.rules.game.Game`.

**Chosen sensing.** With ``sensing="chosen"`` a blind agent plays two steps a turn: first a
*sense*, action ``cells + p`` for window placement ``p`` of ``env.game.placements`` (on 3x3 with
the 2x2 window: moves 0–8, senses 9–12), then its move, a cell. The action mask allows only the
actions of the current step, and ``info["phase"]`` says which it is (``"sense"`` or ``"move"``).
An action of the other step loses at once (reason ``"illegal"``), as a move onto a mark does.
The opponent is never told where a seat looked.

**Both blind.** With ``both_blind=True`` the second seat (``blind_1``) is blind too: before each
of its moves it is shown a window of the same shape, drawn or chosen as ``sensing`` says, and it
sees what the first seat sees of its own game (the same planes, the same masks). A move onto a
cell the opponent holds loses at once, for either seat.

**Observations.** ``blind_0`` has four planes: its own marks; the opponent marks in this turn's
window (its last window, before it chooses the next); the cells of that window; every opponent
mark it has been shown this game. Its
observation, mask and infos depend only on its own moves and what its windows showed, never on
hidden cells. ``sighted_0`` has two planes: its own marks and the opponent's. The seats' shapes
differ, so wrappers that stack all agents' observations (PettingZoo's SB3 action-masking
tutorial wrapper, for one) do not apply; train one seat with :class:`bots.SingleAgentEnv`.

**The history observation.** ``observation="history"`` gives each seat a flat int8 encoding of
its whole history instead (:mod:`rbt_arena.envs.observation`): distinct histories give distinct
observations, so it is enough for optimal play, which the planes are not. The masks are the same.
:func:`rbt_arena.envs.observation.blind_observation` computes either mode from a blind history.

**Action mask.** For the agent to move: the sighted seat's empty cells; for the blind seat,
every cell that is neither its own mark nor an opponent mark it has been shown (unseen opponent
marks are not masked: playing one is an illegal move). All zeros for the agent not to move.

**Rewards.** +1 to the winner and −1 to the loser at the end, 0 otherwise (a draw: 0 each). The
game ends with ``info["reason"]``: ``"win"`` (k in a row), ``"draw"`` (full board) or
``"illegal"`` (the mover played an occupied cell and loses); ``info["winner"]`` is the winning
agent or None. ``infos["blind_0"]["window"]`` lists the cells shown this turn (and
``infos["blind_1"]["window"]`` the second seat's, when both are blind).

**Render.** Three grids of the board: the true board, this turn's window over it, and what the
blind seat knows (its marks, the opponent marks it has been shown, ``?`` elsewhere).
``render_mode="ansi"`` returns them as text with a status line, ``"human"`` prints that text, and
``"rgb_array"`` returns them as a uint8 H×W×3 picture (window cells tinted, unknown cells grey),
drawn with numpy alone (no pygame). The picture of a game in ``docs/environment.md`` is made of
these (``docs/pictures.py``).

**Randomness.** The only randomness is the window placement (under random sensing), drawn from
the game's chance stream (:mod:`rbt_arena.rules.streams`; the second seat's own, when both are
blind): ``reset(seed=g)`` plays exactly the windows of game seed ``g``
everywhere in RBT Arena (``bots.play_game``, tournaments, :class:`bots.SingleAgentEnv`). A
``reset()`` without a seed continues a sequence of game seeds fixed by the last seed given (or
drawn from the operating system if none was); ``env.game_seed`` is the current game's.

**Bad input.** An action that is not a cell (9, −1, 1.5, ``"a"``, None for a live agent, an
array that is not a single number) raises ``TypeError`` or
:class:`~rbt_arena.errors.IllegalAction` (a ``ValueError``) naming the agent and the value, and
changes nothing. ``step`` before ``reset`` raises.

**Version history.** ``rbt_v0``: first release; RBT Arena 0.2 added board geometry (``board``,
``k``) and the project's own seeding (the window sequence of a seed changed); 0.3 added
``sensing`` and ``both_blind`` (the default game is unchanged).
"""

from __future__ import annotations

import operator
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import AECEnv
from pettingzoo.utils import wrappers

from rbt_arena.envs import render as _render
from rbt_arena.envs.observation import blind_turns, cells_of, check_mode
from rbt_arena.envs.observation import shape as obs_shape
from rbt_arena.envs.registry import register_envs
from rbt_arena.errors import IllegalAction
from rbt_arena.rules.game import AGENTS, BLIND, SEATS, Game, Seat, State, mask_of, windows_of
from rbt_arena.rules.streams import Stream, chance_key, fresh_seed, label, mix64, seed_word

BLIND_AGENT, SIGHTED_AGENT = AGENTS

def check_action(agent: str, action: Any, cells: int = 9, first: int = 0, what: str = "cell") -> int:
    """``action`` as an integer ``first .. first + cells - 1`` (a cell, by default), or an error
    naming the agent and the bad value.

    Accepts Python and numpy integers (and 0-d integer arrays); rejects everything else.
    """
    value, last = action, first + cells - 1
    if isinstance(value, np.ndarray):
        if value.shape != ():
            raise IllegalAction(f"{agent}: action must be a single {what} {first}-{last}, "
                                f"got an array of shape {value.shape}")
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{agent}: action must be an integer {what} {first}-{last}, "
                        f"got {action!r} ({type(action).__name__})")
    number = int(value)
    if not first <= number <= last:
        raise IllegalAction(f"{agent}: action must be a {what} {first}-{last}, got {number}")
    return number


def env(**kwargs: Any) -> AECEnv:
    """The environment users call: :class:`raw_env` behind PettingZoo's order checks.

    Illegal moves are part of the game, so no ``TerminateIllegalWrapper``; bad input is rejected
    by the raw env itself with an error that names the value.
    """
    return wrappers.OrderEnforcingWrapper(raw_env(**kwargs))


class raw_env(AECEnv):
    """The AEC environment (see the module docstring)."""

    metadata: dict[str, Any] = {
        "name": "rbt_v0",
        "render_modes": ["human", "ansi", "rgb_array"],
        "is_parallelizable": False,
        "render_fps": 2,
    }

    def __init__(self, window: Any = "2x2", rotate: Any = False, blind_first: Any = True,
                 render_mode: str | None = None, board: Any = "3x3", k: Any = 3, observation: str = "planes",
                 sensing: Any = "random", both_blind: Any = False) -> None:
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.game = game = Game.make(window, rotate, blind_first, board, k, sensing, both_blind)
        self.observation_mode = check_mode(observation)
        self.render_mode = render_mode
        self.possible_agents = list(game.agents)
        self._seat_of = {game.agent(seat): seat for seat in SEATS}
        n = game.geometry.cells
        self.n_actions = n + len(game.placements) if game.chosen else n
        self.observation_spaces = {
            game.agent(seat): spaces.Dict({
                "observation": spaces.Box(0, 1, shape=obs_shape(game, seat, observation), dtype=np.int8),
                "action_mask": spaces.Box(0, 1, shape=(self.n_actions,), dtype=np.int8),
            })
            for seat in SEATS
        }
        self.action_spaces = {agent: spaces.Discrete(self.n_actions) for agent in self.possible_agents}
        self._state: State | None = None
        self._episodes: Stream | None = None
        self._zero_mask = np.zeros(self.n_actions, dtype=np.int8)
        self._sense_mask = np.concatenate([np.zeros(n, dtype=np.int8), np.ones(self.n_actions - n, dtype=np.int8)])
        self._masks: dict[tuple[int, ...], int] = {}  # window cells -> mask

    @classmethod
    def for_game(cls, game: Game, render_mode: str | None = None, observation: str = "planes") -> raw_env:
        """The env of a :class:`~rbt_arena.rules.game.Game`."""
        return cls(game.window, game.rotate, game.blind_first, render_mode, (game.rows, game.cols), game.k,
                   observation, game.sensing, game.both_blind)

    def observation_space(self, agent: str) -> spaces.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    # --- state -------------------------------------------------------------------------------

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        if seed is not None:
            seed = operator.index(seed)
            self._episodes = Stream(mix64(seed_word(seed) ^ label("episodes")))
        elif self._episodes is not None:
            seed = self._episodes.next() >> 1
        else:
            seed = fresh_seed()
        self.game_seed = seed
        self._chance = {seat: Stream(chance_key(seed, seat.value)) for seat in SEATS if self.game.is_blind(seat)}
        self.agents = self.possible_agents[:]
        self.rewards = {a: 0 for a in self.agents}
        self._cumulative_rewards = {a: 0 for a in self.agents}
        self.terminations = {a: False for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos: dict[str, dict[str, Any]] = {a: {} for a in self.agents}
        for seat in self._chance:
            self.infos[self.game.agent(seat)]["window"] = []
        self._state = State(self.game)
        # Per blind seat: the opponent marks each of its windows showed (the history observation),
        # and its last window's cells and marks (its planes).
        self._shown: dict[Seat, list[int]] = {seat: [] for seat in self._chance}
        self._last: dict[Seat, tuple[tuple[int, ...], int]] = {seat: ((), 0) for seat in self._chance}
        self.agent_selection = self.game.agent(self.game.first)
        self._sense()

    @property
    def game_state(self) -> State:
        """The :class:`~rbt_arena.rules.game.State` of the game being played (after ``reset``). (Not
        PettingZoo's ``state()``, the optional global observation, which this env does not offer.)"""
        if self._state is None:
            raise RuntimeError("reset() must be called first")
        return self._state

    @property
    def started(self) -> bool:
        """Whether ``reset`` has been called."""
        return self._state is not None

    def _sense(self) -> None:
        """At the start of a blind seat's turn: show it its window if it is drawn, or ask for its
        choice (``info["phase"]``) if it is chosen."""
        state = self.game_state
        if state.is_chance():
            seat = state.to_move
            assert seat is not None
            self._show(seat, self._chance[seat].below(len(self.game.placements)))
        elif state.to_sense is not None:
            agent = self.game.agent(state.to_sense)
            self.infos[agent] = {**self.infos[agent], "phase": "sense"}

    def _show(self, seat: Seat, placement: int) -> None:
        state = self.game_state
        state.sense(placement)
        self._shown[seat].append(state.visible)
        self._last[seat] = (state.window, state.visible)
        info: dict[str, Any] = {"window": list(state.window)}
        if self.game.chosen:
            info["phase"] = "move"
        self.infos[self.game.agent(seat)] = info

    @property
    def board(self) -> str:
        """The true board in text form, for example ``"....X...."``."""
        return self.game_state.board_text()

    @property
    def outcome(self) -> Any:
        """The :class:`~rbt_arena.rules.game.Outcome` once the game is over, else None."""
        return self.game_state.outcome

    def observe(self, agent: str) -> dict[str, np.ndarray]:
        return self.observe_as(agent, self.observation_mode)

    def observe_as(self, agent: str, mode: str) -> dict[str, np.ndarray]:
        """``agent``'s observation in either mode, whatever the env's (the built-in bots read the
        planes)."""
        state, n = self.game_state, self.game.geometry.cells
        seat = self._seat_of[agent]
        if mode == "history":
            return {"observation": self._history(seat), "action_mask": self._mask(seat)}
        if seat is BLIND:
            planes = cells_of([state.blind, state.visible, self._window_mask(state.window), state.seen], n) \
                if not self.game.both_blind and not self.game.chosen else self._blindcells_of(seat)
        elif self.game.both_blind:
            planes = self._blindcells_of(seat)
        else:
            planes = cells_of([state.sighted, state.blind], n)
        return {"observation": planes.T.reshape(self.game.rows, self.game.cols, -1), "action_mask": self._mask(seat)}

    def _blindcells_of(self, seat: Seat) -> np.ndarray:
        """A blind seat's planes from its own last window (another seat may have sensed since)."""
        state = self.game_state
        window, visible = self._last[seat]
        return cells_of([state.marks(seat), visible, self._window_mask(window), state.seen_of(seat)],
                       self.game.geometry.cells)

    def _mask(self, seat: Seat) -> np.ndarray:
        state, n = self.game_state, self.game.geometry.cells
        if state.to_move is not seat:
            return self._zero_mask.copy()
        if state.to_sense is seat:
            return self._sense_mask.copy()
        if n == 9 and self.n_actions == 9:
            return cells_of(state.allowed(seat), 9).copy()  # one row of the table: a view, then a copy
        mask = self._zero_mask.copy()
        mask[:n] = cells_of([state.allowed(seat)], n)[0]
        return mask

    def _history(self, seat: Seat) -> np.ndarray:
        """The history observation (:mod:`rbt_arena.envs.observation`), from the game's own record."""
        state, n = self.game_state, self.game.geometry.cells
        if self.game.is_blind(seat):
            out = np.zeros((blind_turns(self.game, seat), 3, n), dtype=np.int8)
            first = 0 if self.game.first is seat else 1
            blind_moves = state.moves[first::2]
            for t, (cells, shown) in enumerate(zip(windows_of(self.game, seat, state.windows), self._shown[seat])):
                out[t, 0, list(cells)] = 1
                out[t, 1] = cells_of([shown], n)[0]
                if t < len(blind_moves):
                    out[t, 2, blind_moves[t]] = 1
            return out.reshape(-1)
        moves = np.zeros((n, n), dtype=np.int8)
        moves[np.arange(len(state.moves)), state.moves] = 1
        return moves.reshape(-1)

    def _window_mask(self, cells: tuple[int, ...]) -> int:
        found = self._masks.get(cells)
        if found is None:
            found = self._masks[cells] = mask_of(cells)
        return found

    # --- dynamics ----------------------------------------------------------------------------

    def step(self, action: Any) -> None:
        if self._state is None:
            raise RuntimeError("reset() must be called before step()")
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        n, seat = self.game.geometry.cells, self._seat_of[agent]
        number = check_action(agent, action, self.n_actions, 0, "cell" if self.n_actions == n else "cell or sense")
        self._cumulative_rewards[agent] = 0
        sensing = self._state.to_sense is seat
        if sensing and number >= n:
            self._show(seat, number - n)
            if self.render_mode == "human":
                self.render()
            return
        # An action of the other phase loses, as a move onto a mark does (the mask rules both out).
        outcome = self._state.misplay() if sensing or number >= n else self._state.move(number)
        other = self.game.agent(seat.other)
        if outcome is not None:
            winner = None if outcome.winner is None else self.game.agent(outcome.winner)
            for a in self.agents:
                self.rewards[a] = outcome.returns(self._seat_of[a])
                self.terminations[a] = True
                self.infos[a] = {**self.infos[a], "reason": outcome.reason.value, "winner": winner}
            self._accumulate_rewards()
        self.agent_selection = other
        self._sense()
        if self.render_mode == "human":
            self.render()

    # --- rendering ---------------------------------------------------------------------------

    def render(self) -> str | np.ndarray | None:
        if self.render_mode is None:
            return None
        if self.render_mode == "rgb_array":
            return _render.rgb(self.game_state)
        text = _render.ansi(self.game_state)
        if self.render_mode == "human":
            print(text)
            return None
        return text

    def close(self) -> None:
        pass


register_envs()  # Gymnasium and PettingZoo are loaded now: the ids cost nothing more
