"""A recorded game ply by ply, with what the blind seat saw and its exact belief (``rbt replay``).

    >>> from rbt_arena import Game
    >>> from tournaments.storage.history import GameHistory
    >>> g = GameHistory.from_dict({"format": "rbt-arena-game", "version": 1, "game": Game().to_dict(),
    ...     "blind": "qmix", "sighted": "random", "seed": 0, "moves": [4, 0], "windows": [[0, 1, 3, 4]],
    ...     "reason": "", "winner": None, "blind_return": 0})
    >>> [p.seat.value for p in plies(g)]
    ['blind', 'sighted']
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from rbt_arena.belief.exact import Belief, advance, initial, observe
from rbt_arena.envs.render import grids
from rbt_arena.rules.game import Seat, State, replay
from tournaments.reports.figures import belief_strip
from tournaments.storage.history import GameHistory, ReplayError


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
    name = None if winner is None else state.game.agent(winner) if state.game.both_blind else winner.value
    return f"{state.outcome.reason.value}" + (f": {name} wins" if name else "")


def plies(history: GameHistory) -> list[Ply]:
    """Every move of the game with what the blind seat saw and believed before its own."""
    from rbt_arena.fully_observable.qvalues import mixture_values, q_table

    game = history.game
    exact = game.is_classic and not game.both_blind  # the belief against a sighted opponent
    state, out = State(game), []
    windows = iter(history.windows)
    belief: Belief | None = initial("uniform", game.blind_first) if exact else None
    last_blind: int | None = None
    for n, move in enumerate(history.moves):
        seat = state.to_move or Seat.BLIND
        ply = Ply(n + 1, seat, state.board_text(), move, "")
        if game.is_blind(seat):
            cells = tuple(next(windows))
            state.sense(game.placements.index(cells))
            ply.window, ply.contents = cells, state.window_contents()
            ply.knows = grids(state)[2 if seat is Seat.BLIND else 3]
            if belief is not None and seat is Seat.BLIND:
                prior = belief if last_blind is None else advance(belief, last_blind)
                belief = observe(prior, list(cells), ply.contents)
                ply.belief, ply.prior_size = belief.as_dict(), len(prior)
                ply.qmix = mixture_values(belief.states, belief.probs, q_table("uniform")).tolist()
            if seat is Seat.BLIND:
                last_blind = move
        state.move(move)
        ply.result = _result(state)
        out.append(ply)
    return out


def text(history: GameHistory, top: int = 5) -> str:
    """The replay as the terminal shows it (``rbt replay``)."""
    g = history.game
    first, second = ("blind_0", "blind_1") if g.both_blind else ("blind", "sighted")
    lines = [f"game {history.id if history.id is not None else '-'}: {history.blind} ({first}, {g.mark(Seat.BLIND)}) "
             f"vs {history.sighted} ({second}, {g.mark(Seat.SIGHTED)}), {g.describe()}, seed {history.seed}"
             + (f", index {history.index}" if history.index is not None else "")]
    cols = g.cols
    looked = "its chosen window" if g.chosen else "window"
    for p in plies(history):
        who = f"{g.agent(p.seat) if g.both_blind else p.seat.value} ({g.mark(p.seat)})"
        if not g.is_blind(p.seat):
            lines.append(f"ply {p.number}: {who} plays {p.move} -> {p.result}")
            continue
        lines.append(f"ply {p.number}: {who}, {looked} at {','.join(map(str, p.window))} shows {p.contents!r}")
        shown = "".join(p.board[c] if c in p.window else "#" for c in range(len(p.board)))
        lines.append(_header(["board", "window", "knows"] + (["Q-mixture"] if p.qmix else []), 2 * cols - 1))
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


def _header(labels: list[str], width: int) -> str:
    """Column labels, each starting where its grid does (grids ``width`` wide, 3 spaces apart)."""
    line = " "
    for i, label in enumerate(labels):
        line = line.ljust(2 + i * (width + 3) - 1) + " " + label
    return line


def belief_png(history: GameHistory, path: Path, ply: int | None = None) -> Path:
    """A Fig. 1-style strip (observations, then the belief's boards) before blind ply ``ply``
    (a ply number as :func:`text` prints it; default: the last blind ply)."""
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


__all__ = ["Ply", "belief_png", "deciding", "plies", "text"]
