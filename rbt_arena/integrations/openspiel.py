"""RBT as an OpenSpiel game: importing this module registers ``python_rbt`` with pyspiel.

    >>> import pyspiel, rbt_arena.integrations.openspiel                         # doctest: +SKIP
    >>> game = pyspiel.load_game("python_rbt", {"window": "2x2"})     # doctest: +SKIP

Parameters: ``window`` (``"RxC"``, default ``"2x2"``), ``rotate``, ``blind_first``, ``board``,
``k``, ``sensing`` (``"random"`` or ``"chosen"``) and ``both_blind`` (as
:class:`rbt_arena.rules.game.Game` takes them). Player 0 is always the blind seat, player 1 the sighted
seat (both blind: the second blind seat, ``blind_1``). Chance nodes draw a blind seat's window (a
placement number, each equally likely); an action is a cell 0..8. Under chosen sensing there are
no chance nodes: the blind seat to look plays a sense action, ``cells + placement`` (9–12 for the
2x2 window on 3x3, the numbering of the env and of the literature's code), then its move. The
blind seat's legal actions are the cells it does not know to be taken (its env action mask): a
move onto a sighted mark it has not seen is legal and loses at once, as in the env. Returns are
+1/0/-1 at the end.

What each player observes (the rules in :mod:`rbt_arena.rules.game`; the arrays in
:mod:`rbt_arena.envs.observation`):

- *information state* (perfect recall). Blind: every window it was shown (or chose), what it
  showed and its own moves. Sighted: every move, in order (it never sees the windows). The
  tensor is ``player`` (2, one-hot) + ``blind`` (the blind seat's history observation, turns x 3
  x 9: window, sighted marks shown, own move) + ``sighted`` (9 x 9: row m one-hot at the m-th
  move of the game); the other player's part is all zeros. Both blind, the second part is
  ``blind_1``, that seat's history observation.
- *observation* (what the env's planes hold). The tensor is ``player`` (2) + ``blind`` (3 x 3 x
  4: own marks, sighted marks in this turn's window, this turn's window, every sighted mark ever
  shown) + ``sighted`` (3 x 3 x 2: own marks, blind marks); both blind, ``blind_1`` (3 x 3 x 4).

``ResampleFromInfostate`` draws a full history the player cannot tell from the true one. For
the blind seat it is exact under the uniformly random sighted model: a board is drawn from the
exact belief (:mod:`rbt_arena.belief.exact`), then an order of the sighted moves, uniformly among the
orders that every window agrees with (each order has the same probability under that model).
For the sighted seat the windows are drawn afresh from their uniform prior (every draw agrees
with what it saw). Under chosen sensing the same draws apply (the blind seat's windows are part of
what it knows; the sighted seat's draws are uniform, a determinisation rather than its
posterior). Both blind, resampling raises :class:`pyspiel.SpielError`: no exact sampler of a
blind seat's posterior over the other blind seat's knowledge is implemented. So OpenSpiel's
IS-MCTS runs on RBT; ``bots.OpenSpielBot`` plays any OpenSpiel bot in matches and tournaments.
Needs ``pip install -e ".[openspiel]"``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import cache, lru_cache
from typing import Any

import numpy as np

from rbt_arena.belief.exact import History, advance, initial
from rbt_arena.belief.nodes import tracker
from rbt_arena.belief.sets import SetTracker
from rbt_arena.envs.observation import blind_observation, blind_turns, sighted_observation
from rbt_arena.extras import missing
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.positions import CHILD, GOES_ON, POSITIONS, RESULT

try:
    import pyspiel
except ImportError as exc:
    raise missing("openspiel", "rbt_arena.integrations.openspiel", exc) from None

BLIND, SIGHTED = 0, 1


def _seat(player: int) -> Seat:
    return Seat.BLIND if player == BLIND else Seat.SIGHTED

DEFAULTS = {"window": "2x2", "rotate": False, "blind_first": True, "board": "3x3", "k": 3, "sensing": "random",
            "both_blind": False}

_GAME_TYPE = pyspiel.GameType(
    short_name="python_rbt",
    long_name="Python Reconnaissance Blind TicTacToe",
    dynamics=pyspiel.GameType.Dynamics.SEQUENTIAL,
    chance_mode=pyspiel.GameType.ChanceMode.EXPLICIT_STOCHASTIC,
    information=pyspiel.GameType.Information.IMPERFECT_INFORMATION,
    utility=pyspiel.GameType.Utility.ZERO_SUM,
    reward_model=pyspiel.GameType.RewardModel.TERMINAL,
    max_num_players=2,
    min_num_players=2,
    provides_information_state_string=True,
    provides_information_state_tensor=True,
    provides_observation_string=True,
    provides_observation_tensor=True,
    parameter_specification=dict(DEFAULTS),
)


def rbt_game(params: dict[str, Any]) -> Game:
    """The :class:`Game` of pyspiel parameters (missing ones take their defaults)."""
    merged = {**DEFAULTS, **params}
    return Game.make(window=merged["window"], rotate=merged["rotate"], blind_first=merged["blind_first"],
                     board=merged["board"], k=merged["k"], sensing=merged["sensing"], both_blind=merged["both_blind"])


def spiel_params(game: Game) -> dict[str, Any]:
    """The pyspiel parameters of ``game`` (the inverse of :func:`rbt_game`)."""
    return {"window": f"{game.window[0]}x{game.window[1]}", "rotate": game.rotate, "blind_first": game.blind_first,
            "board": f"{game.rows}x{game.cols}", "k": game.k, "sensing": game.sensing.value,
            "both_blind": game.both_blind}


class RBTGame(pyspiel.Game):
    """``python_rbt``: OpenSpiel's view of one :class:`rbt_arena.rules.game.Game`."""

    def __init__(self, params: dict[str, Any] | None = None) -> None:
        self.rbt = rbt_game(params or {})
        n, places = self.rbt.geometry.cells, len(self.rbt.placements)
        # Under chosen sensing a blind turn is two actions: its sense, then its move.
        blind_seats = (Seat.BLIND, Seat.SIGHTED) if self.rbt.both_blind else (Seat.BLIND,)
        senses = sum(blind_turns(self.rbt, seat) for seat in blind_seats) if self.rbt.chosen else 0
        info = pyspiel.GameInfo(num_distinct_actions=n + places if self.rbt.chosen else n,
                                max_chance_outcomes=0 if self.rbt.chosen else places, num_players=2,
                                min_utility=-1.0, max_utility=1.0, utility_sum=0.0, max_game_length=n + senses)
        super().__init__(_GAME_TYPE, info, params or {})

    def new_initial_state(self) -> RBTState:
        return RBTState(self)

    def replay(self, moves: Sequence[int], windows: Sequence[Sequence[int]]) -> RBTState:
        """The state after ``moves``, with ``windows[i]`` shown before the blind seat's i-th move
        (as :meth:`rbt_arena.rules.game.State.replay`), reached by applying OpenSpiel actions, so that
        its ``history()`` is the true one."""
        state = self.new_initial_state()
        index = self.rbt.placement_numbers
        pending_moves, pending_windows = iter(moves), iter(windows)
        sense_offset = self.rbt.geometry.cells if self.rbt.chosen else 0
        while not state.is_terminal():
            if state.state.needs_window:  # a chance node, or a sense action under chosen sensing
                cells = next(pending_windows, None)
                if cells is None:
                    break
                state.apply_action(sense_offset + index[tuple(cells)])
            else:
                move = next(pending_moves, None)
                if move is None:
                    break
                state.apply_action(int(move))
        return state

    def make_py_observer(self, iig_obs_type: Any = None, params: Any = None) -> RBTObserver | PublicObserver:
        if params:
            raise ValueError(f"python_rbt observers take no parameters, got {params}")
        if iig_obs_type is not None and iig_obs_type.private_info == pyspiel.PrivateInfoType.NONE:
            return PublicObserver(self.rbt)
        perfect_recall = iig_obs_type is not None and iig_obs_type.perfect_recall
        return RBTObserver(self.rbt, perfect_recall)


class RBTState(pyspiel.State):
    """A game in progress: an :class:`rbt_arena.rules.game.State` (the rules live there)."""

    def __init__(self, game: RBTGame) -> None:
        super().__init__(game)
        self.rbt = game.rbt
        self.state = self.rbt.new_state()

    def current_player(self) -> int:
        state = self.state
        if state.outcome is not None:
            return pyspiel.PlayerId.TERMINAL
        if state.is_chance():
            return pyspiel.PlayerId.CHANCE
        return BLIND if state.to_move is Seat.BLIND else SIGHTED

    def _legal_actions(self, player: int) -> list[int]:
        n = self.rbt.geometry.cells
        if self.state.to_sense is not None:
            return list(range(n, n + len(self.rbt.placements)))
        return self.rbt.geometry.cells_of(self.state.allowed(_seat(player)))

    def chance_outcomes(self) -> list[tuple[int, float]]:
        return self.state.chance_outcomes()

    def _apply_action(self, action: int) -> None:
        if self.state.is_chance():
            self.state.sense(int(action))
        elif self.state.to_sense is not None:
            self.state.sense(int(action) - self.rbt.geometry.cells)
        else:
            self.state.move(int(action))

    def _action_to_string(self, player: int, action: int) -> str:
        if player == pyspiel.PlayerId.CHANCE:
            return "window " + ",".join(map(str, self.rbt.placements[action]))
        n = self.rbt.geometry.cells
        if action >= n:
            return "look " + ",".join(map(str, self.rbt.placements[action - n]))
        mark = self.rbt.mark(_seat(player))
        return f"{mark.lower()}({action // self.rbt.cols},{action % self.rbt.cols})"

    def is_terminal(self) -> bool:
        return self.state.outcome is not None

    def returns(self) -> list[float]:
        outcome = self.state.outcome
        if outcome is None:
            return [0.0, 0.0]
        return [float(outcome.returns(Seat.BLIND)), float(outcome.returns(Seat.SIGHTED))]

    def resample_from_infostate(self, player_id: int, probability_sampler: Callable[[], float]) -> RBTState:
        if self.state.outcome is not None:
            raise pyspiel.SpielError("python_rbt: no resampling at a terminal state")
        if self.rbt.both_blind:
            raise pyspiel.SpielError("python_rbt: resampling supports one blind seat (both_blind=false)")
        draw = lambda: float(probability_sampler())  # noqa: E731
        state = self.state
        if player_id == SIGHTED:
            moves, windows = draw_windows(self.rbt, state.moves, len(state.windows), draw)
        else:
            moves, windows = draw_sighted(self.rbt, state.blind_history(), state.to_move is Seat.SIGHTED, draw)
        return self.get_game().replay(moves, windows)

    def __str__(self) -> str:
        text = self.state.board_text()
        cols = self.rbt.cols
        return "\n".join(text[r * cols:(r + 1) * cols] for r in range(self.rbt.rows))


# --- resampling ---------------------------------------------------------------------------------


def _pick(weights: Sequence[float], u: float) -> int:
    """The index that ``u`` in [0, 1) falls in, with probabilities proportional to ``weights``."""
    cdf = np.cumsum(weights)
    return min(int(np.searchsorted(cdf, u * cdf[-1], side="right")), len(weights) - 1)


def board_belief(game: Game, history: History, sighted_to_move: bool) -> tuple[list[tuple[int, int]], list[float]]:
    """The true board's ``(x mask, o mask)`` and probabilities, given only the blind seat's
    ``history`` (the exact belief under the uniformly random sighted model); ``sighted_to_move``:
    the sighted seat is to move now (else a window is due or the blind seat is to move). On the
    3x3 board it is :mod:`rbt_arena.belief.exact`'s belief, beyond :mod:`rbt_arena.belief.sets`'."""
    if not game.is_classic:
        return _set_belief(game, history, sighted_to_move)
    if not history:  # before the first window: the start, or the sighted seat's opening move
        if game.blind_first or sighted_to_move:
            return [(0, 0)], [1.0]
        belief = initial("uniform", game.blind_first)
        return [POSITIONS[s] for s in belief.states.tolist()], belief.probs.tolist()
    if isinstance(history[-1], tuple):  # the blind seat has just seen its window
        belief = tracker("uniform", game.blind_first).belief(history)
        return [POSITIONS[s] for s in belief.states.tolist()], belief.probs.tolist()
    before = tracker("uniform", game.blind_first).belief(history[:-1])
    action = history[-1]
    if sighted_to_move:  # the blind move is made and the game goes on; the reply is not made
        goes_on = RESULT[before.states, action] == GOES_ON
        return [POSITIONS[s] for s in CHILD[before.states[goes_on], action].tolist()], before.probs[goes_on].tolist()
    after = advance(before, action)  # and the reply, which did not end the game
    return [POSITIONS[s] for s in after.states.tolist()], after.probs.tolist()


@lru_cache(maxsize=4096)  # IS-MCTS resamples the same information state at every simulation
def _set_belief(game: Game, history: History, sighted_to_move: bool) -> tuple[list[tuple[int, int]], list[float]]:
    """:func:`board_belief` beyond the 3x3 board, from the exact set of boards."""
    tracker = SetTracker(game, "uniform")
    blind_first = game.blind_first

    def boards(own: int, sighted: np.ndarray) -> list[tuple[int, int]]:
        return [(own, s) if blind_first else (s, own) for s in sighted.tolist()]

    if not history:
        if blind_first or sighted_to_move:
            return [(0, 0)], [1.0]
        sighted, weights = tracker.opening()
        return boards(0, sighted), (weights / weights.sum()).tolist()
    if isinstance(history[-1], tuple):
        belief = tracker.belief(history)
        return boards(belief.own, belief.sighted), belief.probs.tolist()
    before, action = tracker.belief(history[:-1]), history[-1]
    own, sighted, probs = tracker.moved(before, action)
    if sighted_to_move:
        return boards(own, sighted), probs.tolist()
    sighted, weights = tracker.replies(own, sighted, probs)
    return boards(own, sighted), (weights / weights.sum()).tolist()


def draw_sighted(game: Game, history: History, sighted_to_move: bool, draw: Callable[[], float]
                 ) -> tuple[list[int], list[tuple[int, ...]]]:
    """The moves and windows of a game drawn as the blind seat's exact belief has them after its
    ``history`` (see the module docstring)."""
    boards, probs = board_belief(game, history, sighted_to_move)
    x, o = boards[_pick(probs, draw())]
    order = _order(game, history, o if game.blind_first else x, draw)
    return _interleave(game, list(history[1::2]), order), [cells for cells, _ in history[0::2]]


def draw_windows(game: Game, moves: Sequence[int], windows: int, draw: Callable[[], float]
                 ) -> tuple[list[int], list[tuple[int, ...]]]:
    """The game's ``moves`` with ``windows`` windows drawn afresh from their uniform prior (what
    the sighted seat knows of them)."""
    n = len(game.placements)
    return list(moves), [game.placements[min(int(draw() * n), n - 1)] for _ in range(windows)]


def _interleave(game: Game, blind: list[int], sighted: list[int]) -> list[int]:
    moves, turn = [], game.first
    queues = {Seat.BLIND: iter(blind), Seat.SIGHTED: iter(sighted)}
    for _ in range(len(blind) + len(sighted)):
        moves.append(next(queues[turn]))
        turn = turn.other
    return moves


def _order(game: Game, history: History, sighted: int, draw: Callable[[], float]) -> list[int]:
    """The sighted marks in an order drawn uniformly among those every window in ``history``
    agrees with: a mark shown at window t came before it, a cell shown empty at t was filled after."""
    offset = 0 if game.blind_first else 1  # the sighted move j comes before window t iff j < t + offset
    marks = game.geometry.cells_of(sighted)
    slots = len(marks)
    lo, hi = {m: 0 for m in marks}, {m: slots - 1 for m in marks}
    other = game.mark(Seat.SIGHTED)
    for t, (cells, contents) in enumerate(history[0::2]):
        for c, ch in zip(cells, contents):
            if c in lo:
                if ch == other:
                    hi[c] = min(hi[c], t + offset - 1)
                else:
                    lo[c] = max(lo[c], t + offset)

    @cache
    def completions(slot: int, left: frozenset[int]) -> int:
        if slot == slots:
            return 1
        return sum(completions(slot + 1, left - {m}) for m in sorted(left) if lo[m] <= slot <= hi[m])

    left = frozenset(marks)
    if completions(0, left) == 0:
        raise pyspiel.SpielError("python_rbt: no order of the sighted moves agrees with the windows")
    order = []
    for slot in range(slots):
        options = [m for m in sorted(left) if lo[m] <= slot <= hi[m] and completions(slot + 1, left - {m})]
        m = options[_pick([completions(slot + 1, left - {m}) for m in options], draw())]
        order.append(m)
        left = left - {m}
    return order


# --- observations -------------------------------------------------------------------------------


class RBTObserver:
    """OpenSpiel's observer (the PyObserver interface): ``tensor``, ``dict`` and ``string_from``."""

    def __init__(self, game: Game, perfect_recall: bool) -> None:
        self.game, self.perfect_recall = game, perfect_recall
        n, rows, cols = game.geometry.cells, game.rows, game.cols
        second = "blind_1" if game.both_blind else "sighted"
        self.parts = ("blind", second)
        if perfect_recall:
            pieces = [("player", (2,)), ("blind", (blind_turns(game), 3, n)),
                      (second, (blind_turns(game, Seat.SIGHTED), 3, n) if game.both_blind else (n, n))]
        else:
            pieces = [("player", (2,)), ("blind", (rows, cols, 4)), (second, (rows, cols, 4 if game.both_blind else 2))]
        self.tensor = np.zeros(sum(int(np.prod(s)) for _, s in pieces), np.float32)
        self.dict: dict[str, np.ndarray] = {}
        at = 0
        for name, piece_shape in pieces:
            size = int(np.prod(piece_shape))
            self.dict[name] = self.tensor[at:at + size].reshape(piece_shape)
            at += size

    def set_from(self, state: RBTState, player: int) -> None:
        self.tensor.fill(0)
        self.dict["player"][player] = 1
        mode = "history" if self.perfect_recall else "planes"
        rbt = state.state
        if self.game.is_blind(_seat(player)):
            seat, part = _seat(player), self.parts[player]
            obs = blind_observation(rbt.history_of(seat), self.game, mode, to_move=False, seat=seat)
            self.dict[part][...] = obs["observation"].reshape(self.dict[part].shape)
        else:
            obs = sighted_observation(rbt.moves, self.game, mode, to_move=False)
            self.dict["sighted"][...] = obs["observation"].reshape(self.dict["sighted"].shape)

    def string_from(self, state: RBTState, player: int) -> str:
        rbt = state.state
        if self.game.is_blind(_seat(player)):
            seat, name = _seat(player), "blind" if player == BLIND else "blind_1"
            history = rbt.history_of(seat)
            if not self.perfect_recall:
                obs = blind_observation(history, self.game, "planes", to_move=False, seat=seat)["observation"]
                own, window, seen = (np.flatnonzero(obs[..., i]).tolist() for i in (0, 2, 3))
                return f"{name} own:{_cells(own)} window:{_cells(window)} seen:{_cells(seen)}"
            parts = [f"w{_cells(item[0])}:{item[1] or '-'}" if isinstance(item, tuple) else str(item)
                     for item in history]
            return f"{name} " + " ".join(parts)
        if not self.perfect_recall:
            return "sighted " + rbt.board_text()
        return "sighted " + " ".join(map(str, rbt.moves))


class PublicObserver:
    """What both players know: how many moves have been made (the sighted seat sees them all,
    the blind seat only its own, but whose turn it is follows from the count)."""

    def __init__(self, game: Game) -> None:
        self.tensor = np.zeros(game.geometry.cells + 1, np.float32)
        self.dict = {"moves": self.tensor}

    def set_from(self, state: RBTState, player: int) -> None:
        self.tensor.fill(0)
        self.tensor[len(state.state.moves)] = 1

    def string_from(self, state: RBTState, player: int) -> str:
        return f"moves {len(state.state.moves)}"


def _cells(cells: Sequence[int]) -> str:
    return ",".join(map(str, cells)) or "-"


pyspiel.register_game(_GAME_TYPE, RBTGame)

__all__ = [
    "PublicObserver", "RBTGame", "RBTObserver", "RBTState", "board_belief", "draw_sighted", "draw_windows", "rbt_game",
    "spiel_params",
]
