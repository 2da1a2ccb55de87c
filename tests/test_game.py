"""The game model: the rule of a move against an independent oracle, placements, the state's
steps and text forms, seats and outcomes."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rbt_arena.errors import IllegalAction, InvalidGame
from rbt_arena.rules.game import Game, Outcome, Reason, Seat, State, blind_history, geometry, replay
from tests.helpers import examples


def brute_lines(rows: int, cols: int, k: int) -> set[frozenset[int]]:
    """Every k in a row, column or diagonal, found by walking the board cell by cell."""
    found = set()
    for r in range(rows):
        for c in range(cols):
            for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
                cells = [(r + i * dr, c + i * dc) for i in range(k)]
                if all(0 <= y < rows and 0 <= x < cols for y, x in cells):
                    found.add(frozenset(y * cols + x for y, x in cells))
    return found


def brute_won(mask: int, rows: int, cols: int, k: int) -> bool:
    """Whether the marks in ``mask`` hold k in a line: a scan of every run along the 4 directions."""
    def at(y: int, x: int) -> bool:
        return 0 <= y < rows and 0 <= x < cols and bool(mask >> (y * cols + x) & 1)

    for y in range(rows):
        for x in range(cols):
            for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
                if all(at(y + i * dy, x + i * dx) for i in range(k)):
                    return True
    return False


GEOMETRIES = [(3, 3, 3), (4, 4, 3), (4, 4, 4), (3, 5, 4), (6, 6, 5), (5, 3, 3), (3, 6, 6), (6, 4, 6), (8, 8, 5),
              (7, 8, 4), (8, 3, 3)]


def masks_of(n: int) -> st.SearchStrategy[int]:
    """Masks of an n-cell board: dense ones (any bits) and sparse ones (a few cells, the high
    cells often among them), so that the large boards' boards of play are drawn too."""
    cells = st.one_of(st.integers(0, n - 1), st.integers(max(0, n - 4), n - 1))
    return st.one_of(st.integers(0, 2**n - 1), st.sets(cells, max_size=10).map(lambda cs: sum(1 << c for c in cs)))


@pytest.mark.parametrize("rows, cols, k", GEOMETRIES)
def test_lines_are_every_k_in_a_row(rows, cols, k):
    lines = {frozenset(c for c in range(rows * cols) if line >> c & 1) for line in geometry(rows, cols, k).lines}
    assert lines == brute_lines(rows, cols, k)
    assert len(lines) == len(geometry(rows, cols, k).lines)


@examples(400)
@given(st.sampled_from(GEOMETRIES), st.data())
def test_a_move_wins_draws_or_loses_as_the_oracle_says(geo, data):
    rows, cols, k = geo
    n = rows * cols
    cells = data.draw(st.permutations(range(n)))
    split = data.draw(st.integers(0, n - 1))
    own = sum(1 << c for c in cells[:split] if c % 2 == 0)
    other = sum(1 << c for c in cells[:split] if c % 2 == 1)
    cell = data.draw(st.integers(0, n - 1))
    after, reason = Game(rows=rows, cols=cols, k=k).place(own, other, cell)
    if (own | other) >> cell & 1:
        assert (after, reason) == (own, Reason.ILLEGAL)
        return
    assert after == own | 1 << cell
    if brute_won(after, rows, cols, k) and not brute_won(own, rows, cols, k):
        assert reason is Reason.WIN
    elif not brute_won(after, rows, cols, k):
        assert reason is (Reason.DRAW if after | other == (1 << n) - 1 else None)


@pytest.mark.parametrize("rows, cols", [(3, 3), (4, 5), (6, 6), (3, 6)])
@pytest.mark.parametrize("window", [(0, 0), (1, 1), (2, 1), (1, 3), (3, 2), (3, 3)])
@pytest.mark.parametrize("rotate", [False, True])
def test_placements_are_every_rectangle_inside_the_board(rows, cols, window, rotate):
    h, w = window
    sizes = [(h, w)] + ([(w, h)] if rotate and h != w else [])
    if any(a > rows or b > cols for a, b in sizes):
        with pytest.raises(InvalidGame, match="does not fit"):
            Game(window, rotate, rows=rows, cols=cols)
        return
    game = Game(window, rotate, rows=rows, cols=cols)
    expected = []
    for a, b in sizes:
        for top in range(rows - a + 1):
            for left in range(cols - b + 1):
                expected.append(tuple(sorted((top + i) * cols + left + j for i in range(a) for j in range(b))))
    assert list(game.placements) == expected
    assert len(game.placements) == sum((rows - a + 1) * (cols - b + 1) for a, b in sizes)


def _random_game(game: Game, data: st.DataObject) -> State:
    state = game.new_state()
    n = game.geometry.cells
    for _ in range(data.draw(st.integers(0, 2 * n))):
        if state.over:
            break
        if state.is_chance():
            state.sense(data.draw(st.integers(0, len(game.placements) - 1)))
        else:
            state.move(data.draw(st.integers(0, n - 1)))
    return state


game_strategy = st.builds(
    lambda geo, window, rotate, first: Game(window, rotate, first, *geo),
    st.sampled_from(GEOMETRIES), st.sampled_from([(0, 0), (1, 1), (2, 1), (2, 2), (3, 1), (1, 3)]),
    st.booleans(), st.booleans())


@examples(300)
@given(game_strategy, st.data())
def test_the_text_forms_round_trip(game, data):
    assert Game.from_text(game.to_text()) == game == Game.from_dict(game.to_dict())
    state = _random_game(game, data)
    again = State.from_text(game, state.to_text())
    assert again.to_text() == state.to_text() and again.board_text() == state.board_text()
    assert (again.outcome, again.to_move, again.seen, again.visible) == (state.outcome, state.to_move, state.seen,
                                                                          state.visible)
    replayed = State.replay(game, state.moves, state.windows)
    assert replayed.to_text() == state.to_text()
    states = list(replay(game, state.moves, state.windows))
    assert len(states) == len(state.moves) + len(state.windows)
    for before, after in zip(states, states[1:]):  # each state is the one before plus one step
        assert after.to_text().split()[:-1] == before.to_text().split()
    if states:
        assert states[-1].to_text() == state.to_text()


@examples(300)
@given(game_strategy, st.data())
def test_the_blind_history_is_what_its_windows_showed(game, data):
    state = _random_game(game, data)
    history = state.blind_history()
    assert list(history[1::2]) == [m for i, m in enumerate(state.moves) if (i % 2 == 0) == game.blind_first]
    shown = [s for s in replay(game, state.moves, state.windows) if s.to_move is Seat.BLIND and not s.needs_window]
    assert list(history[0::2]) == [(s.window, s.window_contents()) for s in shown]
    for s in shown:
        board = s.board_text()
        assert s.window_contents() == "".join(board[c] for c in s.window)
    assert blind_history(game, state.moves, state.windows) == history


def test_the_state_refuses_steps_out_of_turn():
    state = Game().new_state()
    with pytest.raises(IllegalAction, match="sense"):
        state.move(4)
    state.sense(0)
    with pytest.raises(IllegalAction, match="no window is due"):
        state.sense(1)
    with pytest.raises(IllegalAction, match="a move is a cell 0..8"):
        state.move(9)
    state.move(4)
    assert state.move(4) is Outcome.SIGHTED_ILLEGAL  # the sighted seat plays onto the blind mark
    with pytest.raises(IllegalAction, match="over"):
        state.move(0)
    with pytest.raises(IllegalAction, match="not a window placement"):
        State.from_text(Game(), "w0,1")
    with pytest.raises(IllegalAction, match="bad token"):
        State.from_text(Game(), "w0,1,3,4 x")


def test_outcomes_name_their_reason_winner_and_returns():
    for outcome in Outcome:
        assert Outcome.of(outcome.reason.value, None if outcome.winner is None else outcome.winner.value) is outcome
        assert outcome.returns(Seat.BLIND) == -outcome.returns(Seat.SIGHTED) == outcome.blind_return
    assert Outcome.after_move(Seat.BLIND, Reason.ILLEGAL) is Outcome.BLIND_ILLEGAL
    assert Outcome.after_move(Seat.SIGHTED, Reason.WIN) is Outcome.SIGHTED_WINS
    assert Outcome.after_move(Seat.SIGHTED, Reason.DRAW) is Outcome.DRAW
    assert Outcome.forfeit(Seat.SIGHTED).winner is Seat.BLIND
    assert Seat.parse("blind_0") is Seat.BLIND and Seat.BLIND == "blind" and str(Seat.SIGHTED) == "sighted"
    with pytest.raises(ValueError, match="a seat is 'blind' or 'sighted'"):
        Seat.parse("Blind ")


def test_the_paper_example_as_a_state():
    state = State.from_text(Game(), "w0,1,3,4 4 6 w0,1,3,4 1")
    assert state.board_text() == ".X..X.O.."
    assert state.to_move is Seat.SIGHTED
    assert state.allowed(Seat.BLIND) == 0b111101101  # its own marks are known, the O is not
    assert state.allowed(Seat.SIGHTED) == 0b110101101


@examples(200)
@given(st.sampled_from(GEOMETRIES), st.data())
def test_the_vectorised_rule_is_the_rule(geo, data):
    from rbt_arena.rules.game import MOVE_RESULTS

    game = Game(rows=geo[0], cols=geo[1], k=geo[2])
    n = game.geometry.cells
    boards = data.draw(st.lists(st.tuples(masks_of(n), masks_of(n), st.integers(0, n - 1)), min_size=1, max_size=30))
    boards = [(a & ~b, b, c) for a, b, c in boards]  # boards of play: neither side already holds a line
    boards = [(a, b, c) for a, b, c in boards if not brute_won(a, *geo) and not brute_won(b, *geo)] or [(0, 0, 0)]
    own = [a for a, _, _ in boards]
    other = [b for _, b, _ in boards]
    cells = [c for _, _, c in boards]
    after, code = game.geometry.place_many(own, other, cells)
    for i in range(len(boards)):
        assert (int(after[i]), MOVE_RESULTS[int(code[i])]) == game.place(own[i], other[i], cells[i])


def test_the_position_tables_are_a_plain_search_with_the_rule():
    """A breadth-first search that plays Game.place one move at a time finds the same positions,
    in the same order, with the same children and results."""
    from rbt_arena.rules import positions as P
    from rbt_arena.rules.game import MOVE_RESULTS

    game = Game()
    index, boards, child, result = {(0, 0): 0}, [(0, 0)], [], []
    for x, o in boards:
        kids, codes = [-1] * 9, [MOVE_RESULTS.index(Reason.ILLEGAL)] * 9
        over = brute_won(x, 3, 3, 3) or brute_won(o, 3, 3, 3) or x | o == 511
        x_moves = bin(x).count("1") == bin(o).count("1")
        for c in range(9) if not over else ():
            after, reason = game.place(*((x, o) if x_moves else (o, x)), c)
            codes[c] = MOVE_RESULTS.index(reason)
            if reason is not Reason.ILLEGAL:
                board = (after, o) if x_moves else (x, after)
                kids[c] = index.setdefault(board, len(boards))
                if kids[c] == len(boards):
                    boards.append(board)
        child.append(kids)
        result.append(codes)
    assert list(P.POSITIONS) == boards and len(boards) == 5478
    assert P.CHILD.tolist() == child and P.RESULT.tolist() == result
