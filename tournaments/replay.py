"""Recorded games: the game-history format, ply-by-ply replays with the exact belief, playback.

A game comes from a store (by id, or by pairing and index) or from a game-history file, the JSON
form of one game (``rbt replay STORE --game ID --json``):

    {"format": "rbt-arena-game", "version": 1,
     "game": {"window": "2x2", "rotate": false, "blind_first": true, "board": "3x3", "k": 3},
     "blind": "qmix", "sighted": "random", "seed": 123, "index": 7, "id": 8, "streams": null,
     "moves": [4, 0, 2], "windows": [[0, 1, 3, 4], [1, 2, 4, 5]],
     "reason": "win", "winner": "blind", "blind_return": 1, "error": null}

``moves`` are the cells in play order, ``windows[i]`` the cells shown before the blind seat's
i-th move; ``reason``/``winner`` as stored (:class:`rbt_arena.game.Outcome`); ``streams`` is the
name the bots' draws were keyed by (null: each its own spec; see :mod:`tournaments.paired`).

    >>> g = GameHistory.from_dict({"format": "rbt-arena-game", "version": 1, "game": Game().to_dict(),
    ...     "blind": "qmix", "sighted": "random", "seed": 0, "moves": [4, 0], "windows": [[0, 1, 3, 4]],
    ...     "reason": "", "winner": None, "blind_return": 0})
    >>> [p.seat.value for p in plies(g)]
    ['blind', 'sighted']
"""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rbt_arena.belief import Belief, advance, initial, observe
from rbt_arena.errors import RBTError
from rbt_arena.game import Game, Outcome, Seat, State, replay
from rbt_arena.render import grids
from tournaments.store import Store, StoreError

FORMAT, VERSION = "rbt-arena-game", 1


class ReplayError(RBTError):
    """A game that cannot be found or read; the message says which and why."""


@dataclass(frozen=True)
class GameHistory:
    """One recorded game (the game-history format of the module's docstring)."""

    game: Game
    blind: str
    sighted: str
    seed: int
    moves: list[int]
    windows: list[list[int]]
    outcome: Outcome | None
    error: str | None = None
    index: int | None = None
    id: int | None = None
    streams: str | None = None

    def to_dict(self) -> dict[str, Any]:
        reason, winner = ("", None) if self.outcome is None else (
            self.outcome.reason.value, None if self.outcome.winner is None else self.outcome.winner.value)
        return {"format": FORMAT, "version": VERSION, "game": self.game.to_dict(), "blind": self.blind,
                "sighted": self.sighted, "seed": self.seed, "index": self.index, "id": self.id,
                "streams": self.streams, "moves": list(self.moves), "windows": [list(w) for w in self.windows],
                "reason": reason, "winner": winner,
                "blind_return": 0 if self.outcome is None else self.outcome.blind_return, "error": self.error}

    @classmethod
    def from_dict(cls, data: Any, where: str = "the game") -> GameHistory:
        """Read and check a game history: every field, and every move and window by the rules."""
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise ReplayError(f"{where} is not an RBT Arena game history (no \"format\": \"{FORMAT}\")")
        if data.get("version") != VERSION:
            raise ReplayError(f"{where} is a game history of version {data.get('version')!r}; this rbt reads {VERSION}")
        try:
            game = Game.from_dict(data["game"])
            moves = [int(m) for m in data["moves"]]
            windows = [[int(c) for c in w] for w in data["windows"]]
            outcome = Outcome.of(data["reason"], data["winner"]) if data.get("reason") else None
            history = cls(game, str(data["blind"]), str(data["sighted"]), int(data["seed"]), moves, windows, outcome,
                          data.get("error"), data.get("index"), data.get("id"), data.get("streams"))
        except (KeyError, TypeError, ValueError) as exc:
            raise ReplayError(f"{where} is not a readable game history: {type(exc).__name__}: {exc}") from None
        try:
            State.replay(game, moves, windows)
        except (RBTError, ValueError) as exc:
            raise ReplayError(f"{where} does not follow the rules: {exc}") from None
        return history


def read_json(path: str | Path) -> GameHistory:
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ReplayError(f"game file not found: {path}") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ReplayError(f"cannot read {path} as a game history: {exc}") from None
    return GameHistory.from_dict(data, str(path))


def read_store(path: str | Path, game_id: int | None = None, pairing: tuple[str, str] | None = None,
               index: int | None = None) -> GameHistory:
    """A game of a store, by id or by ``(blind, sighted)`` and index; the store is only read."""
    store = Store.read(path)
    try:
        args: tuple[Any, ...]
        if game_id is not None:
            where, args, what = "id = ?", (game_id,), f"id {game_id}"
        elif pairing is not None and index is not None:
            where, args = "blind = ? AND sighted = ? AND game_index = ?", (*pairing, index)
            what = f"{pairing[0]} (blind) vs {pairing[1]} (sighted) with index {index}"
        else:
            raise ReplayError("name a game: --game ID, or --pairing BLIND,SIGHTED with --index I")
        try:
            row = store.conn.execute(f"SELECT id, blind, sighted, game_index, seed, moves, windows, reason, winner, "
                                     f"blind_return, error FROM games WHERE {where}", args).fetchone()
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"{path} cannot be read as a store ({exc}); it may be damaged") from None
    finally:
        store.close()
    if row is None:
        raise ReplayError(f"{path} has no game {what}")
    gid, blind, sighted, idx, seed, moves, windows, reason, winner, blind_return, error = row
    config = store.config
    data = {"format": FORMAT, "version": VERSION, "game": {k: config[k] for k in Game().to_dict()},
            "blind": blind, "sighted": sighted, "seed": seed, "index": idx, "id": gid,
            "streams": config.get("streams"), "reason": reason, "winner": winner, "blind_return": blind_return,
            "error": error}
    try:
        data["moves"], data["windows"] = json.loads(moves), json.loads(windows)
    except (TypeError, ValueError):
        raise StoreError(f"{path} is damaged: game id {gid} has unreadable moves or windows") from None
    return GameHistory.from_dict(data, f"game id {gid} of {path}")


def read(source: str | Path, game_id: int | None = None, pairing: tuple[str, str] | None = None,
         index: int | None = None) -> GameHistory:
    """A game from a store or a game-history file (told apart by their first bytes)."""
    path = Path(source)
    if not path.exists():
        raise ReplayError(f"no such store or game file: {path}")
    try:
        with path.open("rb") as fh:  # a store may be large: look at its first bytes only
            head = fh.read(16)
    except OSError as exc:
        raise ReplayError(f"cannot read {path}: {exc.strerror or exc}") from None
    if head.lstrip().startswith(b"{"):
        return read_json(path)
    return read_store(path, game_id, pairing, index)


@dataclass
class Ply:
    """One move of a replay and what the blind seat knew before it (beliefs on the 3x3 board)."""

    number: int
    seat: Seat
    board: str
    """The true board before the move."""
    move: int
    result: str
    """"goes on", or how the game ended."""
    window: tuple[int, ...] = ()
    contents: str = ""
    knows: str = ""
    belief: dict[str, float] = field(default_factory=dict)
    """The exact posterior (uniform opponent model) after this window, before the move."""
    prior_size: int = 0
    """The belief's size before this window (after the last blind move and the reply)."""
    qmix: list[float] = field(default_factory=list)
    """The Q-mixture value of each cell under the belief."""


def deciding(state: State) -> bool:
    """Whether the blind seat is about to move in ``state``, its window shown."""
    return state.to_move is Seat.BLIND and not state.needs_window and state.outcome is None


def _result(state: State) -> str:
    if state.outcome is None:
        return "goes on"
    winner = state.outcome.winner
    return f"{state.outcome.reason.value}" + (f": {winner.value} wins" if winner else "")


def plies(history: GameHistory) -> list[Ply]:
    """Every move of the game with what the blind seat saw and believed before its own."""
    from rbt_arena.qvalues import mixture_values, q_table

    game = history.game
    exact = game.is_classic
    state, out = State(game), []
    windows = iter(history.windows)
    belief: Belief | None = initial("uniform", game.blind_first) if exact else None
    last_blind: int | None = None
    for n, move in enumerate(history.moves):
        ply = Ply(n + 1, state.to_move or Seat.BLIND, state.board_text(), move, "")
        if state.to_move is Seat.BLIND:
            cells = tuple(next(windows))
            state.sense(game.placements.index(cells))
            ply.window, ply.contents = cells, state.window_contents()
            ply.knows = grids(state)[2]
            if belief is not None:
                prior = belief if last_blind is None else advance(belief, last_blind)
                belief = observe(prior, list(cells), ply.contents)
                ply.belief, ply.prior_size = belief.as_dict(), len(prior)
                ply.qmix = mixture_values(belief.states, belief.probs, q_table("uniform")).tolist()
            last_blind = move
        state.move(move)
        ply.result = _result(state)
        out.append(ply)
    return out


def text(history: GameHistory, top: int = 5) -> str:
    """The replay as the terminal shows it (``rbt replay``)."""
    g = history.game
    lines = [f"game {history.id if history.id is not None else '-'}: {history.blind} (blind, {g.mark(Seat.BLIND)}) "
             f"vs {history.sighted} (sighted, {g.mark(Seat.SIGHTED)}), {g.describe()}, seed {history.seed}"
             + (f", index {history.index}" if history.index is not None else "")]
    cols = g.cols
    for p in plies(history):
        who = f"{p.seat.value} ({g.mark(p.seat)})"
        if p.seat is Seat.SIGHTED:
            lines.append(f"ply {p.number}: {who} plays {p.move} -> {p.result}")
            continue
        lines.append(f"ply {p.number}: {who}, window at {','.join(map(str, p.window))} shows {p.contents!r}")
        shown = "".join(p.board[c] if c in p.window else "#" for c in range(len(p.board)))
        lines.append("  board   window  knows" + ("   Q-mixture" if p.qmix else ""))
        for r in range(g.rows):
            row = [" ".join(grid[cols * r: cols * r + cols]) for grid in (p.board, shown, p.knows)]
            if p.qmix:
                row.append(" ".join(f"{v:+.2f}" for v in p.qmix[cols * r: cols * r + cols]))
            lines.append("  " + "   ".join(row))
        if p.belief:
            ranked = sorted(p.belief.items(), key=lambda kv: (-kv[1], kv[0]))
            size = f"{len(p.belief)} board{'s' if len(p.belief) != 1 else ''}"
            lines.append(f"  belief: {size} (before this window {p.prior_size}); most probable: "
                         + ", ".join(f"{b} {q:.3f}" for b, q in ranked[:top])
                         + ("" if p.board in p.belief else "  [true board missing!]"))
        lines.append(f"  plays {p.move} -> {p.result}")
    if history.error:
        lines.append(f"error: {history.error}")
    return "\n".join(lines)


def belief_png(history: GameHistory, path: Path, ply: int | None = None) -> Path:
    """A Fig. 1-style strip (observations, then the belief's boards) before blind ply ``ply``
    (a ply number as :func:`text` prints it; default: the last blind ply)."""
    from tournaments.reproduce import belief_strip

    blind = [p for p in plies(history) if p.seat is Seat.BLIND and p.belief]
    if not blind:
        raise ReplayError("this game has no blind ply with a belief to draw (beliefs need the 3x3 board)")
    chosen = blind[-1] if ply is None else next((p for p in blind if p.number == ply), None)
    if chosen is None:
        raise ReplayError(f"ply {ply} is not a blind ply of this game; blind plies: "
                          + ", ".join(str(p.number) for p in blind))
    state = next(s for s in replay(history.game, history.moves, history.windows)
                 if deciding(s) and len(s.moves) == chosen.number - 1)
    title = f"before ply {chosen.number}: {history.blind} vs {history.sighted}, {history.game.describe()}"
    return belief_strip(state.blind_history(), chosen.board, chosen.belief, path, title)





@dataclass(frozen=True)
class Difference:
    """A ply where a bot now plays otherwise than the recorded game."""

    ply: int
    recorded: int
    now: int | None
    error: str | None = None

    def __str__(self) -> str:
        now = f"raises {self.error}" if self.error else f"plays {self.now}"
        return f"ply {self.ply}: recorded {self.recorded}, now {now}"


def playback(history: GameHistory, bot: Any, seat: Seat) -> list[Difference]:
    """Feed the recorded game to ``bot`` in ``seat``: at each of its turns it is asked for a move
    with exactly the observation it would have had, and the recorded move is played whatever it
    answers. It draws the numbers the recorded bot drew (the stream of the recorded spec and seat,
    or the store's paired one), so a new version of a bot is compared under the same luck."""
    from rbt_arena.environment import raw_env
    from rbt_arena.streams import Rng, bot_key

    game = history.game
    env = raw_env.for_game(game)
    env.reset(seed=history.seed)
    recorded = history.blind if seat is Seat.BLIND else history.sighted
    bot.reset(seat, Rng(bot_key(history.seed, seat.value, history.streams or recorded)), game)
    out = []
    for n, move in enumerate(history.moves):
        shown = [list(w) for w in env.game_state.windows]
        if shown != history.windows[: len(shown)]:
            raise ReplayError(f"the recorded game does not replay from its seed: window {len(shown)} was "
                              f"{history.windows[len(shown) - 1]} in the record, {shown[-1]} now")
        if Seat.parse(env.agent_selection) is seat:
            obs, info = env.observe(seat.agent), dict(env.infos[seat.agent])
            try:
                now = bot.act(obs, info)
            except Exception as exc:  # a changed bot that now fails is a difference, not a crash
                out.append(Difference(n + 1, move, None, f"{type(exc).__name__}: {exc}"))
            else:
                if now != move:
                    out.append(Difference(n + 1, move, now))
        env.step(move)
    return out


__all__ = ["FORMAT", "Difference", "GameHistory", "Ply", "ReplayError", "VERSION", "belief_png", "playback", "plies",
           "read", "text"]
