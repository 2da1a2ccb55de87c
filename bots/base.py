"""The bot interface: everything that sits at an RBT table implements :class:`Bot`.

    >>> import bots
    >>> bot = bots.load("qmix")

A bot's life, and what it may know at each moment (the runner calls these; a bot never calls the
env):

1. ``__init__(**params)``: once, from its spec's parameters (``qmix:opponent_model=minimax``).
2. ``check(game)``: before games of a :class:`~rbt_arena.rules.game.Game` are played; raise
   :class:`~rbt_arena.errors.UnsupportedGame` if the bot cannot play that board or window.
3. ``prepare(game)``: once per process before games of ``game``; build tables here (tournaments
   call it before their workers start, so the workers share them).
4. ``reset(seat, rng, game)``: before each game. ``seat`` is a :class:`~rbt_arena.rules.game.Seat`,
   ``rng`` a seeded :class:`numpy.random.Generator` (an :class:`~rbt_arena.rules.streams.Rng`: the
   bot's only source of randomness), ``game`` the public settings.
5. ``sense(observation, info)``: under chosen sensing (``game.sensing == "chosen"``), at the
   start of each of a blind seat's turns, with what its agent sees before the window: return the
   window placement to look through, a number ``0 .. len(game.placements) - 1``. By default a
   placement uniformly at random (from ``self.rng``): the paper's game, chosen by the bot.
6. ``act(observation, info)``: each time the bot is to move, with exactly what its PettingZoo
   agent sees then: the observation dict (``"observation"`` planes and ``"action_mask"``) and its
   infos (a blind seat's ``info["window"]`` lists the cells shown this turn). Return a cell.
7. ``game_over(outcome, record)``: after each game, with its :class:`~rbt_arena.rules.game.Outcome` and
   its record (moves, windows, seed, both bots); a bot that learns across games learns here. What
   it raises is ignored: the game's result stands.

A sighted bot may also implement ``policy(board)`` (a probability per cell for a full text board)
so that it can be an opponent model and be evaluated exactly.

``seats`` names the *roles* a bot can play: ``"blind"`` (seeing only its windows) and
``"sighted"``. In a both-blind game (``game.both_blind``) the second seat is blind too: a bot
that plays ``"blind"`` may sit there (it is reset with ``Seat.SIGHTED``, the second seat, and
``game.is_blind(seat)`` is true); a bot that plays only ``"sighted"`` may not.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Callable, Hashable
from itertools import accumulate
from typing import Any

import numpy as np

from rbt_arena.belief.exact import History, Observation
from rbt_arena.policies import checked_cdf
from rbt_arena.rules.game import SEATS, Game, Seat
from rbt_arena.rules.kernels import bits
from rbt_arena.rules.positions import ALLOWED, INDEX, board_from_text, mask_permutation
from rbt_arena.rules.streams import M64, Rng, Stream


class Bot:
    """Base class of all bots. Subclasses set ``seats`` and implement :meth:`act`.

    ``spec`` is the spec string the bot was loaded from (set by :func:`bots.load`).
    """

    seats: tuple[str, ...] = tuple(SEATS)
    """The seats the bot can play ("blind", "sighted"): set it in the class."""
    spec: str = ""

    def check(self, game: Game) -> None:
        """Called before games of ``game``: raise :class:`~rbt_arena.errors.UnsupportedGame` (or
        another ``ValueError``) if this bot cannot play it. By default it plays every game."""

    def prepare(self, game: Game) -> None:
        """Called once per process before games of ``game`` (optional): precompute what games
        reuse.

        Tournaments call it in the parent process before starting workers, so forked workers
        share the result."""

    def cache_group(self) -> Hashable:
        """Called once per tournament, in the parent process, before the workers start. Bots
        that return the same value share what they compute in a process (a belief tracker, say),
        so tournament workers keep their games together and compute it once. By default the
        bot's spec: a bot shares with no other.

            >>> import bots
            >>> bots.load("qmix").cache_group() == bots.load("maxbelief").cache_group()
            True
        """
        return self.spec

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        """Called before each game; keep the arguments (subclasses call ``super().reset``)."""
        seat = Seat.parse(seat)
        needed = role(game, seat)
        if needed not in self.seats:
            where = " (the second seat of a both-blind game)" if needed != seat.value else ""
            raise ValueError(f"{type(self).__name__} cannot sit {needed}{where}; it plays {', '.join(self.seats)}")
        self.seat, self.rng, self.game = seat, rng, game

    def sense(self, observation: dict, info: dict) -> int:
        """Called under chosen sensing before each of the bot's moves: return a window placement
        (``0 .. len(self.game.placements) - 1``). By default one uniformly at random."""
        return int(self.rng.integers(len(self.game.placements)))

    def act(self, observation: dict, info: dict) -> int:
        """Called when it is this bot's turn: return a cell."""
        raise NotImplementedError

    def policy(self, board: str) -> np.ndarray | None:
        """Sighted bots: probabilities over the cells on the full ``board``, or None."""
        return None

    def game_over(self, outcome: Any, record: Any) -> None:
        """Called after each game with its outcome and record (optional)."""

    def close(self) -> None:
        """Called when the bot will play no more games in this process (optional)."""


def sample(probs: np.ndarray | list[float], rng: np.random.Generator) -> int:
    """Draw a cell from ``probs`` with one uniform number from ``rng``: the first cell whose
    cumulative probability exceeds it."""
    return draw(cdf_of(probs), rng.random())


def cdf_of(probs: np.ndarray | list[float]) -> list[float]:
    """Cumulative sums of a move distribution (plain floats: the same sums as ``np.cumsum``,
    faster for 9)."""
    return list(accumulate(probs.tolist() if isinstance(probs, np.ndarray) else probs))


def draw(cdf: list[float], u: float) -> int:
    """The cell that the uniform number ``u`` in [0, 1) picks from ``cdf`` (see :func:`sample`)."""
    cell = bisect_right(cdf, u * cdf[-1])
    return cell if cell < len(cdf) else len(cdf) - 1  # u * total can round up to the total


def uniform_over(cells: Any, n: int = 9) -> np.ndarray:
    """The uniform distribution over ``cells`` as an ``n``-vector."""
    cells = list(cells)
    probs, share = [0.0] * n, 1.0 / len(cells)
    for c in cells:  # a list, then one array: several times quicker than numpy on 9 cells
        probs[c] = share
    return np.array(probs)


def board_of(observation: dict, game: Game) -> str:
    """The sighted seat's full board, in text form, from its observation planes."""
    planes = observation["observation"].reshape(-1, 2)
    own, opp = game.mark(Seat.SIGHTED), game.mark(Seat.BLIND)
    return "".join(own if p[0] else opp if p[1] else "." for p in planes)


def role(game: Game, seat: Seat) -> str:
    """The role ``seat`` plays in ``game``: ``"blind"`` or ``"sighted"`` (a both-blind game's second
    seat is blind)."""
    return "blind" if game.is_blind(seat) else "sighted"


def window_of(observation: dict, info: dict, game: Game, seat: Seat = Seat.BLIND) -> Observation:
    """A blind seat's window this turn as ``(cells, contents over .XO)``."""
    planes = observation["observation"].reshape(-1, 4)
    cells = tuple(int(c) for c in info.get("window", ()))
    own, opp = game.mark(seat), game.mark(seat.other)
    return cells, "".join(own if planes[c, 0] else opp if planes[c, 1] else "." for c in cells)


class PolicyBot(Bot):
    """A bot whose move is drawn from an explicit distribution, so it can be evaluated exactly.

    Blind subclasses implement ``blind_policy(history)``: probabilities over the cells given the
    blind history ``(obs_0, a_0, ..., obs_k)`` (see :mod:`rbt_arena.belief.exact`). Sighted subclasses
    implement ``policy(board)``. ``act`` draws the ``t``-th move of a game with the ``t``-th
    uniform of the bot's stream (``rng.stream``, :mod:`rbt_arena.rules.streams`); distributions are
    checked (non-negative, finite, summing to 1), and a bad one is an error that names the bot.

    Exact evaluation and the optimal solver walk the bot's *information states*: by default the
    history itself. A bot whose play depends on less (a belief, the board it knows) can override
    ``info_start``/``info_next``/``info_policy`` with a compact state, so that histories that
    lead to the same state are evaluated once. These methods must be pure functions of their
    arguments (they must not draw from ``self.rng``).
    """

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        super().reset(seat, rng, game)
        self.history: History = ()
        self.info = self.info_start()
        self.stream = rng.stream if isinstance(rng, Rng) else None
        self.sense_stream = rng.senses if isinstance(rng, Rng) else None

    def blind_policy(self, history: History) -> np.ndarray:
        raise NotImplementedError

    def info_start(self) -> Hashable:
        """The information state before the first window."""
        return ()

    def info_next(self, state: Any, action: int | None, obs: Observation) -> Hashable:
        """The state after the bot's ``action`` (None before its first turn) and the next window."""
        return state + ((obs,) if action is None else (action, obs))

    def info_policy(self, state: Any) -> np.ndarray:
        """The move distribution in an information state."""
        return self.blind_policy(state)

    def sense_policy(self, history: History) -> np.ndarray:
        """Chosen sensing: the probabilities of the window placements (in the order of
        ``game.placements``) after ``history``, which ends with the bot's last move (or is empty
        before its first window). By default uniform: the paper's random window."""
        n = len(self.game.placements)
        return np.full(n, 1.0 / n)

    def info_sense(self, state: Any, action: int | None) -> np.ndarray:
        """:meth:`sense_policy` in the information state ``state`` after the bot's ``action``
        (None before its first window). The default reads the history from ``state``, so a bot
        with compact information states that overrides :meth:`sense_policy` overrides this too."""
        if type(self).sense_policy is PolicyBot.sense_policy:
            return PolicyBot.sense_policy(self, ())
        return self.sense_policy(state if action is None else state + (action,))

    def batch_policy(self) -> Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None:
        """The bot's moves for a whole batch of games, if they depend only on the board it knows: a
        function from arrays of its own marks and of the opponent marks it knows (a sighted seat
        knows them all) to ``(table, rows)``, a table of cumulative move probabilities (each row
        ``np.cumsum`` of what ``info_policy`` or ``policy`` gives) and each game's row in it. The
        fast runner then plays the bot with no information-state tables (:mod:`bots.batch`).
        None, the default: no batch form."""
        return None

    def info_policies(self, states: list[Any]) -> np.ndarray | None:
        """:meth:`info_policy` of many information states at once, one row each, exactly the
        floats it gives one by one; None, the default, when the bot has no batch form (the fast
        runner then asks state by state). The fast runner asks it with no states once per game
        (whether there is a batch form: the answer is not None), then with the states a ply of a
        chunk meets for the first time."""
        return None

    def info_dynamics(self) -> Hashable | None:
        """What decides this bot's information states in its game and seat (:meth:`info_start`,
        :meth:`info_next`), when other bots' states move the same way: bots that give equal keys
        (and the same game and seat) meet the same states after the same steps, so the fast runner
        numbers them once for all of them (:class:`bots.batch.Transitions`). None, the default:
        the bot's states are its own."""
        return None

    def batch_info(self) -> Callable[[list, list, list, list], list] | None:
        """The batch form of :meth:`info_next`: a function from every game's state, last move
        (None before its first), next window and generator to the games' next states, each what
        ``info_next`` gives with ``self.rng`` that game's generator, drawing from it in the same
        order. For a bot whose information states are drawn (a sampled belief: not a table bot),
        the fast runner then plays the bot a ply of every game at a time
        (:class:`bots.batch.DrawnSeat`); a table bot's steps met for the first time in a ply are
        taken in one call (its generators are None: its states must not draw), when its moves are
        not timed one by one. None, the default: no batch form."""
        return None

    deterministic = True
    """Whether the move distribution is a pure function of the information state (as the fast
    runner and exact evaluation need). A bot that samples its belief is not."""

    def states_recur(self, game: Game) -> bool:
        """Whether this bot's information states in ``game`` come back often enough for the fast
        runner to memoise them (its memo would grow with every move of a belief bot beyond the 3x3
        board: those are played game by game instead). By default they do."""
        return True

    symmetric = False
    """Set to True in a class (subclasses must set it again: overriding a method can break it)
    whose play is unchanged by the board's symmetries: in the information state moved by a
    symmetry it plays the moved distribution. :meth:`info_image` must then map states."""

    def info_image(self, state: Any, g: tuple[int, ...]) -> Hashable:
        """The information state with every cell moved by the board symmetry ``g`` (cell c to
        g[c]); used by exact evaluation to evaluate symmetric states once (see ``symmetric``)."""
        raise NotImplementedError

    def info_of(self, history: History) -> Hashable:
        """Fold a history into its information state."""
        state, last = self.info_start(), None
        for item in history:
            if isinstance(item, tuple):
                state = self.info_next(state, last, item)
            else:
                last = item
        return state

    def _draw(self, probs: Any, where: Any) -> int:
        if self.stream is None:  # reset with a plain numpy Generator: take a stream from it
            self.stream = Stream(int(self.rng.integers(M64, dtype=np.uint64)))
        cdf = checked_cdf(probs, self.game.geometry.cells, self.spec or type(self).__name__, where)
        return draw(cdf, self.stream.uniform())

    def sense(self, observation: dict, info: dict) -> int:
        """Draws the window from :meth:`info_sense` with the bot's sense stream
        (:mod:`rbt_arena.rules.streams`)."""
        if self.sense_stream is None:  # reset with a plain numpy Generator: take a stream from it
            self.sense_stream = Stream(int(self.rng.integers(M64, dtype=np.uint64)))
        probs = self.info_sense(self.info, self.history[-1] if self.history else None)
        cdf = checked_cdf(probs, len(self.game.placements), self.spec or type(self).__name__, self.history,
                          "sense")
        return draw(cdf, self.sense_stream.uniform())

    def act(self, observation: dict, info: dict) -> int:
        if not self.game.is_blind(self.seat):
            board = board_of(observation, self.game)
            return self._draw(self.policy(board), board)
        obs = window_of(observation, info, self.game, self.seat)
        self.info = self.info_next(self.info, self.history[-1] if self.history else None, obs)
        self.history += (obs,)
        cell = self._draw(self.info_policy(self.info), self.history)
        self.history += (cell,)
        return cell


def marks_in(obs: Observation, mark: str) -> int:
    """The cells of a window observation that show ``mark``, as a bit mask."""
    cells, contents = obs
    return sum(1 << c for c, ch in zip(cells, contents) if ch == mark)


def next_known(own: int, seen: int, action: int | None, obs: Observation, game: Game,
               seat: Seat = Seat.BLIND) -> tuple[int, int]:
    """``(own, seen)`` after a blind seat's ``action`` (None before its first) and a window."""
    if action is not None:
        own |= 1 << action
    return own, seen | marks_in(obs, game.mark(seat.other))


def allowed_cells(own: int, seen: int, cells: int = 9) -> np.ndarray:
    """The cells not known to be occupied, as a boolean vector over the board's ``cells``
    (read-only on the 3x3 board, where it is a table look-up)."""
    if cells == 9:
        return ALLOWED[own | seen]
    return bits(own | seen, cells) == 0  # unsigned: cell 63 of an 8x8 board is a bit like any other


def known_image(own: int, seen: int, g: tuple[int, ...]) -> tuple[int, int]:
    """``(own, seen)`` with every cell moved by the board symmetry ``g``."""
    perm = mask_permutation(g)
    return perm[own], perm[seen]


def known_board(history: History, game: Game, seat: Seat = Seat.BLIND) -> tuple[int, int]:
    """``(own, seen)`` masks of a blind seat: its marks and the opponent marks it has seen."""
    own = sum(1 << a for a in history[1::2])
    opp = game.mark(seat.other)
    seen = 0
    for obs in history[0::2]:
        seen |= marks_in(obs, opp)
    return own, seen


def position(board: str) -> int:
    """The position number of a legal 3x3 text board (raises ValueError for an illegal one)."""
    try:
        return INDEX[board_from_text(board)]
    except KeyError:
        raise ValueError(f"{board!r} is not a reachable tic-tac-toe position") from None
