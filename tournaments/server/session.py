"""One game on the arena's server: the referee between two remote seats, with no I/O.

A :class:`Session` holds a :class:`~rbt_arena.rules.game.State` (the one rule book) and turns
the frames of :mod:`tournaments.server.protocol` into its two calls. It draws the random windows
from the game's chance stream exactly as the env does, so a server game of seed ``s`` whose
seats make the moves of ``bots.play_game(..., s)`` is that game. Each call returns the frames to
send, as :class:`Out` (a seat and a frame); the transport (the ASGI app) only delivers them and
keeps the clock.

    >>> from rbt_arena.rules.game import Game
    >>> from tournaments.server.protocol import Move
    >>> s = Session(1, Game(), seed=3, names={Seat.BLIND: "a", Seat.SIGHTED: "b"})
    >>> [o.seat.value for o in s.start()], s.waiting_for
    (['blind', 'sighted', 'blind'], <Seat.BLIND: 'blind'>)
    >>> s.handle(Seat.SIGHTED, Move(1, 0, 4))[0].text
    '{"op":"error","code":"not-your-turn","message":"game 1 waits for the blind seat"}'

What each seat is told is what its seat observes and nothing more: a blind seat gets the cells
of its window and what they show, and the cells it may choose (those neither its own nor a mark
it has been shown); a sighted seat gets the board and every move so far. A game's end says who
won and why; the whole record is the server's to publish once the game is over. A ``resign``
forfeits the sender's game at once. A frame that is not the seat's to send now (out of turn, a
stale ply, another game's, a cell or placement out of range, a move when a window is to be
chosen) is refused with one error frame to its sender, and the game is unchanged.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from bots.play import GameRecord
from rbt_arena.rules.game import SEATS, Game, Outcome, Seat
from rbt_arena.rules.streams import Stream, chance_key
from tournaments.server.protocol import Message, Move, Resign, Sense, ServerOp, error, frame


@dataclass(frozen=True)
class Out:
    """A frame for one seat, and its op."""

    seat: Seat
    text: str
    op: ServerOp = ServerOp.TURN


class Session:
    """A game ``game_id`` of ``game`` with ``seed`` between the bots ``names[seat]``."""

    def __init__(self, game_id: int, game: Game, seed: int, names: Mapping[Seat, str]) -> None:
        self.id, self.game, self.seed = game_id, game, seed
        self.names = {Seat.parse(seat): name for seat, name in names.items()}
        self.state = game.new_state()
        self._chance = {seat: Stream(chance_key(seed, seat.value)) for seat in SEATS if game.is_blind(seat)}
        self.error: str | None = None  # a forfeit's reason

    # --- the game ----------------------------------------------------------------------------

    def start(self) -> list[Out]:
        """The frames that begin the game: ``start`` to each seat, then the first ``turn``."""
        game = self.game
        board = {"settings": game.to_dict(), "rows": game.rows, "cols": game.cols,
                 **({"placements": [list(p) for p in game.placements]} if game.chosen else {})}
        outs = [Out(seat, frame(ServerOp.START, game=self.id, seat=seat.value, opponent=self.names[seat.other],
                                mark=game.mark(seat), **board), ServerOp.START) for seat in SEATS]
        return outs + self._advance()

    @property
    def waiting_for(self) -> Seat | None:
        """The seat whose frame the game waits for (None once it is over)."""
        return self.state.to_move

    @property
    def over(self) -> bool:
        return self.state.outcome is not None

    def handle(self, seat: Seat, message: Message) -> list[Out]:
        """The frames that answer ``message`` from ``seat``: the next turn or the game's end, or
        one error frame to ``seat`` (the game unchanged)."""
        refusal = self._refusal(seat, message)
        if refusal is not None:
            return [Out(seat, error(*refusal), ServerOp.ERROR)]
        if isinstance(message, Resign):
            return self.forfeit(seat, f"{seat.value} bot resigned: {message.reason[:200]}")
        state = self.state
        if isinstance(message, Sense):
            state.sense(message.placement)
            return [Out(seat, self._turn(seat))]
        assert isinstance(message, Move)
        state.move(message.cell)
        return self._advance()

    def accepts(self, seat: Seat, message: Message) -> bool:
        """Whether :meth:`handle` would apply ``message`` from ``seat`` now (not refuse it)."""
        return self._refusal(seat, message) is None

    def forfeit(self, seat: Seat, reason: str) -> list[Out]:
        """``seat`` forfeits (its clock ran out, it left, it broke the rules of the arena)."""
        if self.over:
            return []
        self.error = reason
        self.state.forfeit(seat)
        return self._over()

    def record(self, duration: float = 0.0, move_times: list[float] | None = None) -> GameRecord:
        """The finished game as the store keeps it."""
        state = self.state
        if state.outcome is None:
            raise ValueError(f"game {self.id} is not over")
        return GameRecord(self.names[Seat.BLIND], self.names[Seat.SIGHTED], self.seed, list(state.moves),
                          [list(w) for w in state.windows], state.outcome, self.error, duration, move_times)

    # --- inside ------------------------------------------------------------------------------

    def _refusal(self, seat: Seat, message: Message) -> tuple[str, str] | None:
        """Why ``message`` from ``seat`` cannot be applied now, as (code, message); None if it can."""
        state = self.state
        if not isinstance(message, (Move, Sense, Resign)):
            return "not-in-game", f"{type(message).__name__.lower()} is not a game frame"
        if message.game != self.id:
            return "wrong-game", f"this seat plays game {self.id}, not {message.game}"
        if state.outcome is not None:
            return "game-over", f"game {self.id} is over"
        if isinstance(message, Resign):  # either seat, at any time
            return None
        waiting = state.to_move
        assert waiting is not None  # the game goes on
        if seat is not waiting:
            return "not-your-turn", f"game {self.id} waits for the {waiting.value} seat"
        if message.ply != len(state.moves):
            return "stale", f"game {self.id} is at ply {len(state.moves)}, not {message.ply}"
        if isinstance(message, Sense):
            if state.to_sense is None:
                return "not-sensing", "a move is due, not a window"
            if message.placement >= len(self.game.placements):
                return "bad-placement", f"placement must be 0..{len(self.game.placements) - 1}"
            return None
        if state.needs_window:
            return "sense-first", "choose the window first (sense)"
        if message.cell >= self.game.geometry.cells:
            return "bad-cell", f"a move is a cell 0..{self.game.geometry.cells - 1}"
        return None

    def _advance(self) -> list[Out]:
        """Draw the chance windows due, then the next turn's frame (or the game's end)."""
        state = self.state
        while state.outcome is None and state.is_chance():
            seat = state.to_move
            assert seat is not None
            state.sense(self._chance[seat].below(len(self.game.placements)))
        if state.outcome is not None:
            return self._over()
        seat = state.to_move
        assert seat is not None
        return [Out(seat, self._turn(seat))]

    def _turn(self, seat: Seat) -> str:
        """The ``turn`` frame: what ``seat`` observes now, and what it is to send."""
        state, cells = self.state, self.game.geometry.cells
        fields: dict = {"game": self.id, "ply": len(state.moves), "act": "sense" if state.to_sense else "move"}
        if self.game.is_blind(seat):
            if not state.needs_window:
                fields["window"], fields["shows"] = list(state.window), state.window_contents()
        else:
            fields["board"], fields["moves"] = state.board_text(), list(state.moves)  # a sighted seat sees all
        allowed = state.allowed(seat)
        fields["allowed"] = [c for c in range(cells) if allowed >> c & 1]
        return frame(ServerOp.TURN, **fields)

    def _over(self) -> list[Out]:
        outcome = self.state.outcome
        assert outcome is not None
        return [Out(seat, frame(ServerOp.OVER, game=self.id, result=_result(outcome, seat),
                                reason=outcome.reason.value, **({"error": self.error} if self.error else {})),
                    ServerOp.OVER) for seat in SEATS]


def _result(outcome: Outcome, seat: Seat) -> str:
    r = outcome.returns(seat)
    return "win" if r > 0 else "loss" if r < 0 else "draw"


__all__ = ["Out", "Session"]
