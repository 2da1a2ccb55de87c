"""One seat of RBT in ``num_envs`` games at once: a Gymnasium ``VectorEnv`` on the batched engine.

    >>> import gymnasium, rbt_arena
    >>> envs = gymnasium.make_vec("rbt_arena/RBT-v0", num_envs=4, vectorization_mode="vector_entry_point")
    >>> obs, infos = envs.reset(seed=0)
    >>> obs["observation"].shape, envs.action_masks().shape
    ((4, 3, 3, 4), (4, 9))

Env ``i`` of ``reset(seed=s)`` plays the games :class:`bots.SingleAgentEnv` plays after
``reset(seed=s + i)``: the same windows, the same opponent draws, and after each game the next
game seed that env would take (``tests/test_vector.py`` checks this step by step). The
arguments are those of :class:`bots.SingleAgentEnv` (``seat``, ``opponent``, ``observation``,
``window``, ``rotate``, ``blind_first``, ``board``, ``k``), plus ``autoreset_mode``:
``"next_step"`` (Gymnasium's default: the step after a game ends resets that env and ignores
its action; the mask of a game that has ended allows every action, as pgx's does, so that it
never empties) or ``"same_step"`` (the ending step returns the next game's first observation, the
last one in ``infos["final_obs"]``, as Stable-Baselines3 expects), and ``opening``.

``opening=N`` gives exploring starts, for learning values at positions that play from the empty
board rarely reaches: each game begins with the learner's first ``j`` moves played uniformly at
random (by ``random``, the opponent answering as usual), ``j`` drawn from ``0 .. N`` by the game's
seed; the env's first observation is the position after them. A game that ends inside its opening
is replaced by the env's next one. With ``opening=0`` (the default) the games are as above.

If the opponent fails in a game, that game is forfeited (the opponent loses) and the step raises
:class:`~bots.isolation.faults.BotFailed` naming the env, as :class:`bots.SingleAgentEnv` raises;
the next step starts that env's next game.

The games are those of the paper's model (random windows, one blind seat), and the opponent a
*table bot* (``random``, ``minimax`` and the belief bots on 3x3: :mod:`bots.batch`), played for
the whole batch at once. Other opponents and games raise an error that says so; Gymnasium's
``vectorization_mode="sync"`` steps :class:`bots.SingleAgentEnv` copies for them.

Why the AEC API itself does not batch: PettingZoo's ``AECEnv`` is one game whose agents act in
turn, one ``step`` per action; its ``ParallelEnv`` is one game whose agents act at once. Neither
holds many games. RBT's two seats never act at once, so a batch of two-seat games is
:class:`rbt_arena.rules.batch.Games` itself: each ply, the seat to move acts in every game
(``Games.sense`` and ``Games.move``), which is what this class and :mod:`bots.batch` drive.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from bots.base import role
from bots.batch import TableSeat
from bots.isolation.faults import BotFailed
from bots.loading import load
from bots.play import name_of
from bots.single import _as_bot
from rbt_arena.envs.aec import raw_env
from rbt_arena.envs.observation import (
    blind_history_rows,
    blind_turns,
    cells_of,
    check_mode,
    planes,
    sighted_history_rows,
)
from rbt_arena.errors import IllegalAction, InvalidGame
from rbt_arena.rules.batch import RETURNS, Games
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import below_at, bot_keys, fresh_seed, label, mix64s, seed_words, word_at

__all__ = ["VectorEnv"]


def _autoreset_mode(value: Any) -> AutoresetMode:
    modes = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP}
    found = modes.get(value) or next((m for m in modes.values() if value in (m, m.value)), None)
    if found is None:
        raise ValueError(f"autoreset_mode must be 'next_step' or 'same_step', got {value!r}")
    return found


class VectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` games of one seat against a table bot (see the module docstring)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, seat: str = "blind", opponent: Any = "random", observation: str = "planes",
                 autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP, opening: int = 0,
                 **env_kwargs: Any) -> None:
        if not isinstance(num_envs, int) or isinstance(num_envs, bool) or num_envs < 1:
            raise ValueError(f"num_envs must be a whole number of at least 1, got {num_envs!r}")
        if not isinstance(opening, int) or isinstance(opening, bool) or opening < 0:
            raise ValueError(f"opening must be a whole number of at least 0 (the learner's random first moves), "
                             f"got {opening!r}")
        self.opening = opening
        self.num_envs = num_envs
        self.seat, self.observation_mode = Seat.parse(seat), check_mode(observation)
        self.other = self.seat.other
        self.autoreset_mode = _autoreset_mode(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        single = raw_env.for_game(raw_env(**env_kwargs).game, observation=observation)
        self.game: Game = single.game
        if not self.game.paper_model:
            raise InvalidGame(f"the vector env plays the paper's model (random windows, one blind seat), not "
                              f"{self.game.describe()}; use vectorization_mode='sync'")
        self.opponent = _as_bot(opponent)
        needed = role(self.game, self.other)
        if needed not in getattr(self.opponent, "seats", (needed,)):
            raise ValueError(f"opponent {name_of(self.opponent)!r} cannot sit {needed}; "
                             f"it plays {', '.join(self.opponent.seats)}")
        for hook in ("check", "prepare"):
            if callable(getattr(self.opponent, hook, None)):
                getattr(self.opponent, hook)(self.game)
        table = TableSeat.of(self.opponent, self.other, self.game)
        if table is None:
            raise ValueError(f"opponent {name_of(self.opponent)!r} is not a table bot (bots.batch), so it does not "
                             "play in batches; use vectorization_mode='sync'")
        self.table = table
        # exploring starts: the learner's first moves by the uniform bot, on tables as the opponent's
        self.opener = TableSeat.of(load("random"), self.seat, self.game) if opening else None
        agent = self.game.agent(self.seat)
        self.single_observation_space = single.observation_space(agent)
        self.single_action_space = single.action_space(agent)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.cells = self.game.geometry.cells
        self.games = Games(self.game, n=num_envs)
        self.seeds: list[int] = [0] * num_envs  # each env's game seed
        self._episodes = np.zeros(num_envs, dtype=np.uint64)  # each env's stream of next game seeds
        self._played = np.zeros(num_envs, dtype=np.int64)  # words taken from it
        table.begin(np.zeros(num_envs, dtype=np.uint64))  # the opponent's stream in each game: set at each start
        if self.opener is not None:
            self.opener.begin(np.zeros(num_envs, dtype=np.uint64))
        self._ended = np.zeros(num_envs, dtype=bool)  # next_step mode: ended last step, resets at this one
        self._started = False

    # --- games -------------------------------------------------------------------------------

    def _start(self, index: np.ndarray, seeds: list[int]) -> None:
        """Start the games of ``seeds`` in envs ``index`` and play up to the learner's turn."""
        games = self.games
        for i, seed in zip(index.tolist(), seeds):
            self.seeds[i] = seed
        games.reset(index, seeds)
        self.table.restart(index, bot_keys(seeds, self.other.value, self.table.name))
        if self.opener is not None:
            self._open(index, seeds)
        self._respond(index)

    def _open(self, index: np.ndarray, seeds: list[int]) -> None:
        """Exploring starts: the learner's first moves in the new games ``index`` played by the
        uniform bot; games that end inside them start over with their env's next seed."""
        assert self.opener is not None
        games, keys = self.games, bot_keys(seeds, self.seat.value, "opening")
        self.opener.restart(index, keys)
        plies = below_at(bot_keys(seeds, self.seat.value, "opening length"), np.zeros(len(index)), self.opening + 1)
        for ply in range(self.opening):
            self._respond(index, sense=False)  # the opener is shown its own windows
            part = index[(plies > ply) & (games.outcome[index] == 0)]
            if not len(part):
                break
            cells, _ = self.opener.moves_in(games, part)  # the uniform bot does not fail
            games.move(part, cells)
        self._respond(index, sense=False)  # the answers to the last of them
        ended = index[games.outcome[index] != 0]
        if len(ended):
            self._start(ended, self._next_seeds(ended))

    def _respond(self, index: np.ndarray, sense: bool = True) -> None:
        """In the games ``index`` going on: the opponent's move if it is to move, then (if
        ``sense``) the learner's window if it is blind."""
        games = self.games
        index = index[games.outcome[index] == 0]
        opponent_blind = self.other is Seat.BLIND
        part = index[games.blind_to_move(index) == opponent_blind]
        failed: dict[int, str] = {}
        if len(part):
            cells, failed = self.table.moves_in(games, part)
            games.forfeit(part[cells < 0], np.full(int(np.sum(cells < 0)), opponent_blind))
            games.move(part[cells >= 0], cells[cells >= 0])
        if sense and self.seat is Seat.BLIND:
            games.sense(index[games.needs_window[index] & (games.outcome[index] == 0)])
        if failed:  # as SingleAgentEnv: the opponent forfeits and the error reaches the caller
            raise BotFailed("; ".join(f"env {i}: {m}" for i, m in sorted(failed.items())))

    def _next_seeds(self, index: np.ndarray) -> list[int]:
        """The next game seed of each env ``index`` (SingleAgentEnv's ``reset()`` after a seed)."""
        seeds = word_at(self._episodes[index], self._played[index]) >> np.uint64(1)
        self._played[index] += 1
        return seeds.tolist()

    # --- the Gymnasium API -------------------------------------------------------------------

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None) -> tuple[dict, dict]:
        super().reset(seed=seed if isinstance(seed, int) else None)
        if seed is None:
            seed = fresh_seed()
        seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"reset needs one seed or {self.num_envs} seeds, got {len(seeds)}")
        index = np.arange(self.num_envs)
        self._episodes = mix64s(seed_words(seeds) ^ np.uint64(label("episodes")))
        self._played[:] = 0
        self._ended[:] = False
        self._start(index, seeds)
        self._started = True
        return self._observe(), {}

    def step(self, actions: Any) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        if not self._started:
            raise RuntimeError("reset() must be called before step()")
        actions = np.asarray(actions)
        if actions.shape != (self.num_envs,) or not np.issubdtype(actions.dtype, np.integer):
            raise IllegalAction(f"step takes {self.num_envs} whole-number actions (one per env), "
                                f"got shape {actions.shape} of {actions.dtype}")
        games, rewards = self.games, np.zeros(self.num_envs)
        over = self._ended | (games.outcome != 0)  # ended last step (or forfeited by a failing opponent)
        restart, play = np.flatnonzero(over), np.flatnonzero(~over)
        bad = play[(actions[play] < 0) | (actions[play] >= self.cells)]
        if len(bad):
            raise IllegalAction(f"env {int(bad[0])}: a move is a cell 0..{self.cells - 1}, got {actions[bad[0]]!r}")
        games.move(play, actions[play])
        self._respond(play)
        ended = play[games.outcome[play] != 0]
        rewards[ended] = RETURNS[self.seat][games.outcome[ended]]
        terminated = np.zeros(self.num_envs, dtype=bool)
        terminated[ended] = True
        infos: dict[str, Any] = {}
        if len(restart):
            self._start(restart, self._next_seeds(restart))
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            self._ended[:] = False
            self._ended[ended] = True
            return self._observe(), rewards, terminated, np.zeros(self.num_envs, dtype=bool), infos
        if len(ended):  # same_step: the last observation goes in infos, the next game starts now
            final = self._observe()
            infos["final_obs"] = np.array([None] * self.num_envs, dtype=object)
            infos["final_info"] = np.array([None] * self.num_envs, dtype=object)
            for i in ended.tolist():
                infos["final_obs"][i] = {key: value[i] for key, value in final.items()}
                infos["final_info"][i] = {}
            infos["_final_obs"] = infos["_final_info"] = terminated.copy()
            self._start(ended, self._next_seeds(ended))
        return self._observe(), rewards, terminated, np.zeros(self.num_envs, dtype=bool), infos


    def action_masks(self) -> np.ndarray:
        """Each env's action mask as booleans; every action in a game that is over (its action is ignored)."""
        return self._mask().astype(bool)

    def _mask(self) -> np.ndarray:
        # pgx's convention: at a terminal state every action is legal and ignored, so a row never
        # empties and a masked sampler (MaskablePPO, a CleanRL-style PPO) never divides by zero.
        games, full = self.games, self.game.geometry.full
        known = games.blind | (games.seen if self.seat is Seat.BLIND else games.sighted)
        to_move = games.blind_to_move(np.arange(self.num_envs)) == (self.seat is Seat.BLIND)
        mask = np.where(to_move, full & ~known, 0)
        return cells_of(np.where(games.outcome != 0, full, mask), self.cells)

    def _observe(self) -> dict[str, np.ndarray]:
        games, game = self.games, self.game
        if self.observation_mode == "planes":
            if self.seat is Seat.BLIND:
                window = np.where(games.placement >= 0, games.masks[games.placement], 0)
                masks = np.stack([games.blind, games.visible, window, games.seen], axis=1)
            else:
                masks = np.stack([games.sighted, games.blind], axis=1)
            observation = planes(masks, game)
        elif self.seat is Seat.BLIND:
            turns = blind_turns(game, Seat.BLIND)
            shown_turns = np.arange(turns)[None, :] < games.turns[:, None]
            windows = np.where(shown_turns, games.masks[np.maximum(games.windows[:, :turns], 0)], 0)
            own = games.moves[:, games.blind_parity::2][:, :turns].astype(np.int64)
            observation = blind_history_rows(windows, games.shown[:, :turns], own, game)
        else:
            observation = sighted_history_rows(games.moves.astype(np.int64), game)
        return {"observation": observation, "action_mask": self._mask()}

    def close_extras(self, **kwargs: Any) -> None:
        pass
