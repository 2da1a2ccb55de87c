"""The arena's protocol and referee: bad frames cost one error frame and change nothing, a server
game is the env's game for the same seed and moves, and a blind seat is told nothing beyond its
window."""

from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
from bots.play import play_game
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import game_seed
from tests.helpers import examples
from tournaments.server.protocol import MAX_FRAME, Auth, Join, Move, Ping, ProtocolError, Sense, parse
from tournaments.server.session import Session

NAMES = {Seat.BLIND: "blind-bot", Seat.SIGHTED: "sighted-bot"}
GAMES = [Game((2, 2)), Game((1, 1), blind_first=False), Game.make(window="2x2", board="4x4"),
         Game.make(window="2x2", sensing="chosen"), Game((1, 1), both_blind=True),
         Game.make(window="3x3", board="8x8", k=5)]


@pytest.mark.parametrize("text, code", [
    ("{", "bad-json"), ("[1, 2]", "bad-json"), ('"move"', "bad-json"), ("{}", "unknown-op"),
    ('{"op": "concede"}', "unknown-op"), ('{"op": "resign", "game": 1}', "bad-field"),
    ('{"op": "move", "game": 1, "ply": 0}', "bad-field"),
    ('{"op": "move", "game": 1, "ply": 0, "cell": 4, "extra": 1}', "bad-field"),
    ('{"op": "move", "game": 1, "ply": 0, "cell": true}', "bad-field"),
    ('{"op": "move", "game": 1, "ply": 0, "cell": -1}', "bad-field"),
    ('{"op": "move", "game": 1, "ply": 0, "cell": 1.0}', "bad-field"),
    ('{"op": "auth", "token": ""}', "bad-field"), ('{"op": "join", "seats": ["blind", "blind"]}', "bad-field"),
    ('{"op": "join", "seats": []}', "bad-field"), ('{"op": "join", "seats": ["referee"]}', "bad-field"),
    ("x" * (MAX_FRAME + 1), "too-large"), (b"\xff\xfe", "bad-json")])
def test_a_bad_frame_is_one_error_that_names_it(text, code):
    with pytest.raises(ProtocolError) as caught:
        parse(text)
    assert caught.value.code == code and caught.value.message


def test_good_frames_parse_to_their_values():
    assert parse('{"op": "auth", "token": "t0k"}') == Auth("t0k")
    assert parse('{"op": "join", "seats": ["sighted", "blind"]}') == Join(("sighted", "blind"))
    assert parse('{"op": "sense", "game": 3, "ply": 0, "placement": 2}') == Sense(3, 0, 2)
    assert parse('{"op":"move","game":3,"ply":1,"cell":8}') == Move(3, 1, 8)
    assert parse('{"op": "ping"}') == Ping()


@examples(300)
@given(st.one_of(st.text(max_size=200), st.binary(max_size=200),
                 st.dictionaries(st.sampled_from(["op", "game", "ply", "cell", "token", "seats", "x"]),
                                 st.one_of(st.integers(-3, 10), st.text(max_size=5), st.booleans(), st.none(),
                                           st.lists(st.sampled_from(["blind", "sighted", "z"]), max_size=3),
                                           st.sampled_from(["move", "auth", "join", "sense", "ping"])))
                 .map(json.dumps)))
def test_no_frame_breaks_the_parser(text):
    try:
        parse(text)
    except ProtocolError:
        pass


def _play(game: Game, seed: int, blind: str = "random", sighted: str = "random") -> tuple[Session, list]:
    """A server game whose seats make the moves (and windows, under chosen sensing) of
    ``play_game``'s game of ``seed``; every frame sent, by seat."""
    rec = play_game(bots.load(blind), bots.load(sighted), game, seed)
    session = Session(9, game, seed, NAMES)
    sent = list(session.start())
    moves, windows = iter(rec.moves), iter(rec.windows)
    while not session.over:
        turn = json.loads(sent[-1].text)
        seat = sent[-1].seat
        assert turn["op"] == "turn" and seat is session.waiting_for
        if turn["act"] == "sense":
            placement = game.placements.index(tuple(next(windows)))
            sent += session.handle(seat, Sense(9, turn["ply"], placement))
        else:
            if game.is_blind(seat) and not game.chosen:
                next(windows)
            sent += session.handle(seat, Move(9, turn["ply"], next(moves)))
    return session, sent


@pytest.mark.parametrize("game", GAMES, ids=lambda g: g.describe())
def test_a_server_game_is_the_envs_game_for_the_same_seed_and_moves(game):
    for i in range(25):
        seed = game_seed(4, i)
        session, sent = _play(game, seed)
        rec = play_game(bots.load("random"), bots.load("random"), game, seed)
        mine = session.record()
        assert (mine.moves, mine.windows, mine.outcome) == (rec.moves, rec.windows, rec.outcome)
        over = [json.loads(o.text) for o in sent if json.loads(o.text)["op"] == "over"]
        assert {o["result"] for o in over} <= {"win", "loss", "draw"} and len(over) == 2


@pytest.mark.parametrize("game", GAMES[:3], ids=lambda g: g.describe())
def test_a_blind_seat_is_told_nothing_beyond_its_window(game):
    """Every frame to the blind seat: no board, the window's contents as the board was when it
    was shown, and as allowed cells only what it knows (its own marks and the marks shown)."""
    for i in range(40):
        session, sent = _play(game, game_seed(5, i), "qmix" if game.is_classic else "random")
        state = game.new_state()
        history = iter(session.state.moves)
        seen = own = 0
        for out in sent:
            msg = json.loads(out.text)
            if out.seat is Seat.BLIND and msg["op"] == "over":
                assert set(msg) <= {"op", "game", "result", "reason", "error"}  # no board, no moves
            if out.seat is not Seat.BLIND or msg["op"] != "turn":
                continue
            assert set(msg) == {"op", "game", "ply", "act", "window", "shows", "allowed"}
            while len(state.moves) < msg["ply"]:  # replay the true game to this turn
                if state.needs_window:
                    state.sense(game.placements.index(tuple(session.state.windows[len(state.windows)])))
                cell = next(history)
                if state.to_move is Seat.BLIND:
                    own |= 1 << cell
                state.move(cell)
            if state.needs_window:
                state.sense(game.placements.index(tuple(session.state.windows[len(state.windows)])))
            assert msg["window"] == list(state.window) and msg["shows"] == state.window_contents()
            seen |= state.visible
            assert msg["allowed"] == [c for c in range(game.geometry.cells) if not (own | seen) >> c & 1]


def _frames(game: Game):
    cells, places = game.geometry.cells, len(game.placements)
    return st.lists(st.tuples(st.sampled_from([Seat.BLIND, Seat.SIGHTED]), st.one_of(
        st.builds(Move, st.sampled_from([9, 9, 9, 8]), st.integers(0, 12), st.integers(0, cells + 2)),
        st.builds(Sense, st.sampled_from([9, 9, 8]), st.integers(0, 12), st.integers(0, places + 2)),
        st.just(Ping()), st.just(Auth("x")))), max_size=60)


@examples(150)
@given(data=st.data(), which=st.integers(0, len(GAMES) - 1), seed=st.integers(0, 2**62))
def test_any_frames_either_apply_or_cost_one_error_and_change_nothing(data, which, seed):
    game = GAMES[which]
    session = Session(9, game, seed, NAMES)
    session.start()
    for seat, message in data.draw(_frames(game)):
        before = session.state.to_text(), session.state.outcome
        outs = session.handle(seat, message)
        kinds = [json.loads(o.text)["op"] for o in outs]
        if kinds == ["error"]:
            assert outs[0].seat is seat and (session.state.to_text(), session.state.outcome) == before
        else:
            assert "error" not in kinds and session.state.to_text() != before[0]
    if not session.over:
        outs = session.forfeit(session.waiting_for, "the clock")
        assert session.over and session.record().error == "the clock" and len(outs) == 2
        assert session.state.outcome.winner is not None


def test_a_frame_sent_twice_is_stale_the_second_time():
    game = Game((2, 2))
    session = Session(9, game, 1, NAMES)
    turn = json.loads(session.start()[-1].text)
    move = Move(9, turn["ply"], turn["allowed"][0])
    first = session.handle(Seat.BLIND, move)
    assert json.loads(first[0].text)["op"] in ("turn", "over")
    if not session.over:
        again = session.handle(Seat.BLIND, move)
        assert [json.loads(o.text)["code"] for o in again] in (["not-your-turn"], ["stale"])


def test_an_unfinished_game_has_no_record():
    session = Session(9, Game(), 1, NAMES)
    session.start()
    with pytest.raises(ValueError, match="not over"):
        session.record()
