"""A person plays a bot (``rbt play``): the board as that seat sees it, a cell typed in.

The blind seat is shown this turn's window on the board and what it knows (``?`` where it knows
nothing), never the true board nor where the sighted seat played; the sighted seat sees the
whole board and the blind seat's last move. Under chosen sensing a blind person first types the
number of the window placement to look through; when both seats are blind, either seat is
played blind. A cell is ``0``–``8`` (row by row) or ``row,col``
(from 0). ``q`` or the end of input (Ctrl-D) abandons the game.

    >>> parse_cell("1,2", Game())
    (5, None)
    >>> parse_cell("9", Game())[1]
    'no cell 9 on the 3x3 board: type 0-8 or row,col'
"""

from __future__ import annotations

from collections.abc import Callable

from bots.base import Bot
from rbt_arena.envs.render import grids, status
from rbt_arena.rules.game import Game, Seat, State
from rbt_arena.rules.streams import Rng, bot_key

HUMAN = "human"
"""The name a person's seat has in records and stores."""


def parse_cell(text: str, game: Game) -> tuple[int | None, str | None]:
    """``(cell, None)`` for a valid cell, else ``(None, one line saying what is wrong)``."""
    rows, cols, last = game.rows, game.cols, game.geometry.cells - 1
    hint = f"type 0-{last} or row,col"
    text = text.strip()
    try:
        if "," in text:
            r, c = (int(part) for part in text.split(","))
            if not (0 <= r < rows and 0 <= c < cols):
                return None, f"no row,col {r},{c} on the {rows}x{cols} board: {hint}"
            return r * cols + c, None
        cell = int(text)
    except ValueError:
        return None, f"not a cell: {text!r}; {hint}"
    if not 0 <= cell <= last:
        return None, f"no cell {cell} on the {rows}x{cols} board: {hint}"
    return cell, None


def parse_placement(text: str, game: Game) -> tuple[int | None, str | None]:
    """Chosen sensing: ``(placement, None)`` for a valid window placement number, else ``(None,
    one line saying what is wrong)``."""
    last = len(game.placements) - 1
    text = text.strip()
    if not text.isdigit() or int(text) > last:
        return None, f"not a window: {text!r}; type a placement 0-{last}"
    return int(text), None


def placements_text(game: Game) -> str:
    """The window placements a person may choose, one line each."""
    return "\n".join(f"  {p}: cells {','.join(map(str, cells)) or '-'}" for p, cells in enumerate(game.placements))


def view(state: State, seat: Seat) -> str:
    """What ``seat`` sees now, as text (with the cell numbers beside it): for a blind seat its
    window (once it has been shown this turn's) and what it knows."""
    game = state.game
    cols = game.cols
    shown = grids(state)
    board, window, knows = shown[0], shown[1], shown[2] if seat is Seat.BLIND else shown[-1]
    if not game.is_blind(seat):
        panels: tuple[tuple[str, str], ...] = (("board", board),)
    elif state.needs_window:  # its window is not chosen yet; the last one shown may be the opponent's
        panels = (("you know", knows),)
    else:
        panels = (("window", window), ("you know", knows))
    numbers = "".join(str(c % 10) for c in range(game.geometry.cells))
    lines = ["   ".join(name.ljust(2 * cols - 1) for name, _ in panels) + "   cells"]
    for r in range(game.rows):
        row = [" ".join(g[cols * r: cols * r + cols]) for _, g in panels]
        lines.append("   ".join([*row, " ".join(numbers[cols * r: cols * r + cols])]))
    return "\n".join(lines)


def _answer(ask: Callable[[str], str | None], say: Callable[[str], None], prompt: str,
            parse: Callable[[str, Game], tuple[int | None, str | None]], game: Game) -> int | None:
    """Ask until ``parse`` takes the answer (saying why it did not); None if the person quits."""
    while True:
        text = ask(prompt)
        if text is None or text.strip().lower() in ("q", "quit"):
            return None
        value, why = parse(text, game)
        if value is not None:
            return value
        say(why or "")


def play(seat: Seat, bot: Bot, game: Game, seed: int, ask: Callable[[str], str | None],
         say: Callable[[str], None]) -> State | None:
    """Play one game of a person (``ask`` returns a line, None at the end of input) in ``seat``
    against ``bot`` with game seed ``seed``. The finished state, or None if the person quit."""
    from bots.play import name_of
    from rbt_arena.envs.aec import raw_env

    env = raw_env.for_game(game)
    env.reset(seed=seed)
    other = seat.other
    bot.reset(other, Rng(bot_key(seed, other.value, name_of(bot))), game)
    you = f"you ({seat.value}, {game.mark(seat)})"
    say(f"{you} against {name_of(bot)} ({other.value}, {game.mark(other)}), {game.describe()}")
    theirs, cells = game.agent(other), game.geometry.cells
    while env.game_state.outcome is None:
        state = env.game_state
        if game.seat_of(env.agent_selection) is other:
            if state.to_sense is other:
                env.step(cells + bot.sense(env.observe(theirs), dict(env.infos[theirs])))
                continue
            move = bot.act(env.observe(theirs), dict(env.infos[theirs]))
            env.step(move)
            say(f"{name_of(bot)} has moved" if game.is_blind(seat) else f"{name_of(bot)} played {move}")
            continue
        say(view(state, seat))
        sensing = state.to_sense is seat
        if sensing:
            say("choose your window:\n" + placements_text(game))
        answer = _answer(ask, say, "your window (a placement, or q to quit): " if sensing else
                         "your move (a cell, or q to quit): ", parse_placement if sensing else parse_cell, game)
        if answer is None:
            say("game abandoned")
            return None
        env.step(cells + answer if sensing else answer)
    state = env.game_state
    board = grids(state)[0]
    cols = game.cols
    say("\n".join(" ".join(board[cols * r: cols * r + cols]) for r in range(game.rows)))
    say(f"result: {status(state).removeprefix('game over: ')}")
    return state


__all__ = ["HUMAN", "parse_cell", "parse_placement", "placements_text", "play", "view"]
