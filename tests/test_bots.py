"""The bot interface, the built-in bots, loading by spec string, and the game runner ."""

from __future__ import annotations

import functools
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bots
import rbt_arena
from bots.batch import play_games
from bots.builtin.simple import KnownBoardBot
from bots.play import play_game
from rbt_arena.fully_observable.qvalues import maximisers, q_table
from rbt_arena.rules.game import Game, geometry, parse_size
from rbt_arena.rules.positions import INDEX, board_from_text
from rbt_arena.rules.streams import Rng, bot_key
from tests.helpers import BOT_FILES, examples, page_bot
from tournaments.running.schedule import game_seed

ROOT = Path(__file__).resolve().parents[1]


def page_bot_file(tmp_path: Path, name: str) -> Path:
    """A bot file the pages have the reader save (README's ``my_bot.py``, the tutorial's
    ``corner_bot.py``), written to a file as a user would."""
    path = tmp_path / name
    path.write_text(page_bot(name))
    return path


def test_the_pages_bots_are_short_and_load(tmp_path):
    for name in BOT_FILES:
        path = page_bot_file(tmp_path, name)
        lines = [ln for ln in path.read_text().splitlines() if ln.strip()]
        assert len(lines) <= 20
        bot = bots.load(str(path))
        assert isinstance(bot, bots.Bot) and bot.seats == ("blind", "sighted")
    assert bots.load(f"{tmp_path / 'corner_bot.py'}:shuffle=true").shuffle is True


SPECS = ["random", "minimax", "qmix", "maxbelief", "maxbelief:ties=sample", "qmix:opponent_model=epsilon:0.2,q=minimax"]


@pytest.mark.slow
@pytest.mark.parametrize("spec", SPECS + list(BOT_FILES))
def test_every_bot_plays_1000_games_in_each_seat(spec, tmp_path):
    if spec in BOT_FILES:
        spec = str(page_bot_file(tmp_path, spec))
    bot = bots.load(spec)
    for seat in bot.seats:
        other = bots.load("random")
        for i in range(1000):
            game = Game(((1, 1), (2, 1), (2, 2), (3, 1), (3, 2))[i % 5], i % 3 == 0, i % 2 == 0)
            pair = (bot, other) if seat == "blind" else (other, bot)
            rec = play_game(*pair, game, seed=i)
            assert rec.reason in ("win", "draw", "illegal"), rec.error
            assert rec.error is None


@examples(400)
@given(seed=st.integers(0, 2**40), window=st.sampled_from(["0x0", "1x1", "2x2", "3x3"]), blind_first=st.booleans())
def test_minimax_never_loses_tic_tac_toe(seed, window, blind_first):
    game = Game(parse_size(window), False, blind_first)
    for blind in ("random", "minimax"):
        rec = play_game(bots.load(blind), bots.load("minimax"), game, seed)
        assert rec.winner != "blind"


def test_minimax_scores_every_board_as_the_recursive_search_does():
    """The retrograde table against the definition, searched recursively, on all 19,171 boards
    (disjoint masks, not full), legal positions or not."""

    from rbt_arena.fully_observable import minimax

    board = geometry(3, 3, 3)
    FULL, IS_LINE = board.full, [board.has_line(m) for m in range(512)]

    @functools.cache
    def move_scores(mine, theirs):
        empty = 8 - bin(mine | theirs).count("1")  # after the move
        out = {}
        for c in (c for c in range(9) if not (mine | theirs) >> c & 1):
            after = mine | 1 << c
            if IS_LINE[after]:
                out[c] = 1 + empty
            else:
                out[c] = 0 if after | theirs == FULL else -max(move_scores(theirs, after).values())
        return out

    table, boards = minimax.scores(), 0
    for mine in range(512):
        for theirs in range(512):
            if mine & theirs or mine | theirs == FULL:
                continue
            boards += 1
            row = table[mine, theirs]
            assert {c: int(row[c]) for c in range(9) if row[c] != minimax.OCCUPIED} == move_scores(mine, theirs)
    assert boards == 19171
    with pytest.raises(ValueError, match="no empty cell"):
        minimax.best_moves(0b101010101, 0b010101010)


def test_minimax_prefers_quick_wins_and_blocks():
    bot = bots.load("minimax")
    p = bot.policy("XX.OO....")  # X... as sighted O to move? counts equal means X to move
    assert list(np.flatnonzero(p)) == [2]
    p = bot.policy("XX.O.....")  # O to move: must block at 2
    assert list(np.flatnonzero(p)) == [2]
    with pytest.raises(ValueError, match="reachable"):
        bot.policy("XXX......")


@pytest.mark.parametrize("spec", ["qmix", "maxbelief", "maxbelief:ties=sample"])
def test_belief_bots_with_a_full_window_play_the_fully_observable_optimum(spec):
    Q = q_table("uniform")
    env = rbt_arena.raw_env(window="3x3")
    bot, opp = bots.load(spec), bots.load("random")
    for game_no in range(300):
        env.reset(seed=game_no)
        game = env.game
        bot.reset("blind", Rng(game_no), game)
        opp.reset("sighted", Rng(game_no + 1), game)
        while env.outcome is None:
            agent = env.agent_selection
            obs, info = env.observe(agent), dict(env.infos[agent])
            if agent == "blind_0":
                state = INDEX[board_from_text(env.board)]
                move = bot.act(obs, info)
                chosen = set(np.flatnonzero(bot.blind_policy(bot.history[:-1])))
                assert chosen == set(maximisers(Q[state], obs["action_mask"].astype(bool)))
            else:
                move = opp.act(obs, info)
            env.step(move)


def test_maxbelief_ties_average_versus_sample_on_a_hand_made_belief():
    """Two equally likely states; ``average`` takes the argmax of the mean, ``sample`` mixes the
    two greedy choices."""
    Q = q_table("uniform")
    a, b = INDEX[board_from_text("XX.OO....")], INDEX[board_from_text("XO.XO....")]
    states, probs = np.array([a, b]), np.array([0.5, 0.5])
    allowed = np.ones(9, dtype=bool)
    avg = bots.load("maxbelief").decide(states, probs, allowed)
    smp = bots.load("maxbelief:ties=sample").decide(states, probs, allowed)
    mean = (Q[a] + Q[b]) / 2
    assert set(np.flatnonzero(avg)) == set(maximisers(mean))
    assert smp[2] == 0.5 and smp[6] == 0.5  # a wins at 2, b wins at 6
    qmix = bots.load("qmix").decide(states, probs, allowed)
    assert np.allclose(qmix, avg)  # with only maximal states, the two agree


# --- the runner ----------------------------------------------------------------------------


def _wrapped_record(blind_spec, sighted_spec, game: Game, seed: int):
    """The game as a user plays it through the wrapped env, each bot given its stream of ``seed``."""
    env = rbt_arena.env(window=game.window, rotate=game.rotate, blind_first=game.blind_first)
    env.reset(seed=seed)
    players = {"blind_0": bots.load(blind_spec), "sighted_0": bots.load(sighted_spec)}
    for agent, bot in players.items():
        seat = agent.removesuffix("_0")
        bot.reset(seat, Rng(bot_key(seed, seat, bot.spec)), game)
    for agent in env.agent_iter():
        obs, _, term, trunc, info = env.last()
        env.step(None if term or trunc else players[agent].act(obs, info))
    raw = env.unwrapped
    return raw.game_state.moves, [list(w) for w in raw.game_state.windows], raw.outcome.reason.value


def same_records(a, b) -> bool:
    """Records equal in everything but their durations."""
    return [{**r.to_dict(), "duration": 0, "move_times": None} for r in a] == [
        {**r.to_dict(), "duration": 0, "move_times": None} for r in b]


@pytest.mark.slow  # 2.2 s: every runner game by game
@pytest.mark.parametrize("pair", [("qmix", "random"), ("random", "minimax"), ("maxbelief:ties=sample", "random")])
def test_runners_match_the_wrapped_env(pair, request):
    """play_game (raw env) and play_games (the game model, batch draws) play the wrapped env's games."""
    for i in range(1000 if request.config.getoption("-m") != "not slow" else 150):
        game = Game(((1, 1), (2, 2), (3, 2))[i % 3], i % 4 == 0, i % 5 != 0)
        rec = play_game(bots.load(pair[0]), bots.load(pair[1]), game, seed=i)
        assert (rec.moves, rec.windows, rec.reason) == _wrapped_record(*pair, game, i)
        assert same_records([rec], play_games(bots.load(pair[0]), bots.load(pair[1]), game, [i]))


GAMES = [Game(w, r, f) for w in ((0, 0), (1, 1), (2, 1), (2, 2), (3, 1), (3, 2), (3, 3))
         for r in (False, True) for f in (True, False)]


@pytest.mark.slow
@pytest.mark.parametrize("blind", ["random", "minimax", "qmix", "maxbelief", "maxbelief:ties=sample",
                                   "qmix:opponent_model=epsilon:0.2,q=minimax"])
def test_play_games_plays_play_games_games(blind):
    """Every built-in blind bot against both sighted built-ins, in every window, rotation and
    move order: 1,736 games each, one play_games batch per setting (bots reused across the
    batch), each game against play_game with fresh bots."""
    b, s = bots.load(blind), {name: bots.load(name) for name in ("random", "minimax")}
    for game in GAMES:
        for sighted in s:
            seeds = [game_seed(len(blind), i) for i in range(30)] + [2**127 + 1]
            fast = play_games(b, s[sighted], game, seeds)
            slow = [play_game(bots.load(blind), bots.load(sighted), game, seed) for seed in seeds]
            assert same_records(fast, slow)


@settings(max_examples=12, deadline=None)
@given(rows=st.integers(3, 6), cols=st.integers(3, 6), data=st.data())
def test_the_batched_runner_plays_play_games_games_on_any_board(rows, cols, data):
    """random (its batch form) on any board, window, rotation and move order, and minimax (its
    tables) on 3x3, in both seats: the records of play_game, game by game."""
    k = data.draw(st.integers(3, min(4, max(rows, cols))))
    window = (data.draw(st.integers(0, min(rows, cols))), data.draw(st.integers(0, min(rows, cols))))
    game = Game(window, data.draw(st.booleans()), data.draw(st.booleans()), rows, cols, k)
    pairs = [("random", "random")] + ([("minimax", "random"), ("random", "minimax")] if rows * cols == 9 else [])
    blind, sighted = data.draw(st.sampled_from(pairs))  # (minimax beyond 3x3: its search's start-up is seconds)
    seeds = data.draw(st.lists(st.integers(0, 2**64 - 1), min_size=1, max_size=12))
    fast = play_games(bots.load(blind), bots.load(sighted), game, seeds)
    assert same_records(fast, [play_game(bots.load(blind), bots.load(sighted), game, s) for s in seeds])


@pytest.mark.parametrize("blind, sighted, game", [
    ("random", "random", Game()), ("qmix", "minimax", Game((2, 1), rotate=True)),
    ("maxbelief", "random", Game((2, 2), blind_first=False)), ("minimax", "random", Game((1, 1)))])
def test_the_numpy_runner_plays_the_compiled_runners_games(blind, sighted, game, monkeypatch):
    """bots.batch on numpy (as without numba) and on the compiled kernels: the same records."""
    import bots.batch

    monkeypatch.setattr(bots.batch, "COMPILE_AT", 0)  # compiled whenever numba is installed
    compiled = play_games(bots.load(blind), bots.load(sighted), game, range(400))
    monkeypatch.setattr(bots.batch, "COMPILED", False)
    assert same_records(compiled, play_games(bots.load(blind), bots.load(sighted), game, range(400)))


def test_play_games_batches_and_repeats_give_the_same_games():
    blind, sighted = bots.load("qmix"), bots.load("random")
    seeds = list(range(500))
    whole = play_games(blind, sighted, Game(), seeds)
    assert same_records(whole, play_games(blind, sighted, Game(), seeds))
    pieces = [r for i in range(0, 500, 7) for r in play_games(blind, sighted, Game(), seeds[i : i + 7])]
    assert same_records(whole, pieces)


class Picky(KnownBoardBot):
    """Random play, with a fault on some boards (the centre taken, the corner 0 free, three or
    more marks): raises, or takes too long."""

    symmetric = False

    def __init__(self, fault: str = "raise"):
        self.fault = fault

    def _check(self, occupied: int) -> None:
        if occupied >> 4 & 1 and not occupied & 1 and bin(occupied).count("1") >= 3:
            if self.fault == "raise":
                raise ValueError(f"no idea what to do on {occupied:09b}")
            import time

            time.sleep(0.3)

    def info_policy(self, state):
        self._check(state[0] | state[1])
        return bots.base.uniform_over([c for c in range(9) if not (state[0] | state[1]) >> c & 1])

    def policy(self, board):
        self._check(sum(1 << c for c in range(9) if board[c] != "."))
        return bots.base.uniform_over([c for c in range(9) if board[c] == "."])


@pytest.mark.parametrize("fault", ["raise", "sleep"])
@pytest.mark.parametrize("seat", ["blind", "sighted"])
def test_play_games_forfeits_as_play_game_does(fault, seat):
    picky, other = Picky(fault), bots.load("random")
    pair = (picky, other) if seat == "blind" else (other, picky)
    seeds = list(range(8 if fault == "sleep" else 200))
    fast = play_games(*pair, Game((2, 2)), seeds, move_timeout=0.05)
    slow = [play_game(*pair, Game((2, 2)), s, move_timeout=0.05) for s in seeds]
    assert same_records(fast, slow)
    assert any(r.reason == "forfeit" for r in fast) and any(r.reason != "forfeit" for r in fast)
    text = "ValueError: no idea" if fault == "raise" else "time limit of 0.05 s"
    assert all(text in r.error and r.winner != seat for r in fast if r.reason == "forfeit")


def test_play_games_plays_other_bots_with_play_game(tmp_path):
    corner = bots.load(str(page_bot_file(tmp_path, "corner_bot.py")) + ":shuffle=true")
    for pair in ((corner, bots.load("minimax")), (bots.load("qmix"), corner), (Raiser(), bots.load("random"))):
        assert same_records(play_games(*pair, Game(), range(50)),
                            [play_game(*pair, Game(), s) for s in range(50)])


class Windowed(bots.PolicyBot):
    """A user bot on the default information state (the whole history), in both seats: blind, it
    prefers free cells it has seen least often in its windows; sighted, the two lowest empty cells."""

    def blind_policy(self, history):
        mine = "X" if self.game.blind_first else "O"
        own = set(history[1::2])
        seen = {c for cells, text in history[0::2] for c, ch in zip(cells, text) if ch not in (".", mine)}
        free = [c for c in range(9) if c not in own | seen]
        looks = [sum(c in cells for cells, _ in history[0::2]) for c in free]
        probs = np.zeros(9)
        probs[[c for c, n in zip(free, looks) if n == min(looks)]] = 1.0
        return probs / probs.sum()

    def policy(self, board):
        probs = np.zeros(9)
        probs[[i for i, ch in enumerate(board) if ch == "."][:2]] = 1.0
        return probs / probs.sum()


@pytest.mark.parametrize("pair", [("user", "random"), ("qmix", "user"), ("user", "user")])
def test_play_games_plays_a_users_history_policy_bot_exactly(pair):
    load = lambda spec: Windowed() if spec == "user" else bots.load(spec)  # noqa: E731
    blind, sighted = load(pair[0]), load(pair[1])
    for game in GAMES[::3]:
        fast = play_games(blind, sighted, game, range(40))
        assert same_records(fast, [play_game(load(pair[0]), load(pair[1]), game, s) for s in range(40)])


class Dicey(KnownBoardBot):
    symmetric = False

    def info_policy(self, state):
        return bots.base.uniform_over([int(self.rng.integers(9))])


def test_a_policy_bot_that_draws_its_own_numbers_is_told_why_it_forfeits():
    (rec,) = play_games(Dicey(), bots.load("random"), Game(), [1])
    assert rec.reason == "forfeit" and "must not use self.rng" in rec.error


def test_same_seed_same_game_and_different_seeds_differ():
    game = Game()
    a = [play_game(bots.load("qmix"), bots.load("random"), game, s).moves for s in range(20)]
    b = [play_game(bots.load("qmix"), bots.load("random"), game, s).moves for s in range(20)]
    assert a == b and len({tuple(m) for m in a}) > 5


class Raiser(bots.Bot):
    def act(self, observation, info):
        raise RuntimeError("boom")


class FortyTwo(bots.Bot):
    def act(self, observation, info):
        return 42


class Sleeper(bots.Bot):
    def act(self, observation, info):
        import time

        time.sleep(5)
        return 0


@pytest.mark.parametrize("bot, text", [(Raiser(), "RuntimeError: boom"), (FortyTwo(), "42"), (Sleeper(), "time limit")])
def test_faulty_bots_forfeit(bot, text):
    for seat in ("blind", "sighted"):
        pair = (bot, bots.load("random")) if seat == "blind" else (bots.load("random"), bot)
        rec = play_game(*pair, Game(), seed=1, move_timeout=0.2)
        assert rec.reason == "forfeit" and rec.winner != seat and text in rec.error


# --- loading -------------------------------------------------------------------------------


def test_available_lists_the_builtins():
    assert bots.available()[:4] == ["random", "minimax", "qmix", "maxbelief"]


def test_parameters_are_converted_and_specs_kept():
    bot = bots.load("qmix:opponent_model=epsilon:0.2,q=minimax")
    spec = "qmix:opponent_model=epsilon:0.2,q=minimax"
    assert (bot.opponent_model, bot.q, bot.spec) == ("epsilon:0.2", "minimax", spec)
    assert bots.load("random") is not bots.load("random")


@pytest.mark.parametrize(
    "spec, message",
    [
        ("nobody", r"unknown bot 'nobody'; available: random, minimax, qmix, maxbelief"),
        ("maxbelief:ties=coin", r"unknown ties 'coin'; choose one of: average, sample"),
        ("qmix:opponent_model=smart", r"unknown opponent model 'smart'; choose one of: uniform, minimax"),
        ("qmix:q=deep", r"unknown q 'deep'; choose one of: expectimax, minimax"),
        ("qmix:width=3",
         r"bot 'qmix' has no parameter 'width' \(parameters: opponent_model, q, belief, depth, sense\)"),
        ("qmix:sense=look", r"unknown sense 'look'; choose one of: random, entropy, voi"),
        ("qmix:fast", r"bad parameter 'fast'"),
        ("missing/file.py", r"bot file not found"),
        ("json:JSONDecoder", r"'json:JSONDecoder' is not a bot"),
        ("json:Nope", r"'json' has no attribute 'Nope'"),
        ("no_such_module_xyz:Bot", r"cannot import module 'no_such_module_xyz'"),
        ("", r"non-empty string"),
    ],
)
def test_loading_errors_say_what_is_wrong(spec, message):
    with pytest.raises(bots.BotLoadError, match=message):
        bots.load(spec)


def test_file_errors(tmp_path):
    two = tmp_path / "two.py"
    two.write_text("from bots import Bot\nclass A(Bot): pass\nclass B(Bot): pass\n")
    with pytest.raises(bots.BotLoadError, match="exactly one Bot subclass.*A, B"):
        bots.load(str(two))
    assert type(bots.load(f"{two}:B")).__name__ == "B"
    broken = tmp_path / "broken.py"
    broken.write_text("this is not python\n")
    with pytest.raises(bots.BotLoadError, match="could not import bot file"):
        bots.load(str(broken))
    typed = tmp_path / "typed.py"
    typed.write_text("from bots import Bot\nclass T(Bot):\n"
                     "    def __init__(self, depth: int = 2, on: bool = False):\n"
                     "        self.depth, self.on = depth, on\n")
    bot = bots.load(f"{typed}:depth=5,on=yes")
    assert (bot.depth, bot.on) == (5, True)
    with pytest.raises(bots.BotLoadError, match="depth='x'.*must be a whole number"):
        bots.load(f"{typed}:depth=x")


def test_entry_point_plugins_and_module_class(tmp_path):
    pkg = tmp_path / "rbt_plugin_demo"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from bots import Bot\nclass Demo(Bot):\n"
                                     "    def act(self, o, i):\n        return 4\n")
    dist = tmp_path / "rbt_plugin_demo-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: rbt-plugin-demo\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[rbt_arena.bots]\ndemo = rbt_plugin_demo:Demo\n")
    code = textwrap.dedent(
        """
        import bots
        print(bots.available())
        print(type(bots.load("demo")).__name__, type(bots.load("rbt_plugin_demo:Demo")).__name__)
        """
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         env={**__import__("os").environ, "PYTHONPATH": str(tmp_path)})
    assert out.returncode == 0, out.stderr
    assert "'demo'" in out.stdout and "Demo Demo" in out.stdout


@given(st.lists(st.floats(0, 1), min_size=9, max_size=9).filter(lambda p: sum(p) > 0), st.integers(0, 2**32))
def test_sample_draws_a_cell_with_positive_probability_like_cumsum_and_searchsorted(probs, seed):
    """The game runner's one draw per move: the first cell whose cumulative probability exceeds a
    uniform number scaled to the total, so seeded games stay the same whatever implements it."""
    from bots.base import sample

    probs = np.array(probs)
    cell = sample(probs, np.random.default_rng(seed))
    cdf = np.cumsum(probs)
    assert cell == min(int(np.searchsorted(cdf, np.random.default_rng(seed).random() * cdf[-1], side="right")), 8)
    assert probs[cell] > 0 or cell == 8 and probs[8] == 0 and cdf[-1] == cdf[7]
