"""``rbt scale``: the study of the paper's method on every board, run small, end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rbt_arena.rules.game import Game
from tests.helpers import rbt_here

SMALL = ["scale", "--boards", "3x4:3,5x4:4", "--windows", "2x2", "--bots", "qmix,maxbelief,random",
         "--against", "random,minimax", "--games", "6", "--ns", "4,16", "--jobs", "2", "--json", "--out", "o"]


@pytest.mark.slow  # 1.3 s: the study twice
def test_the_study_writes_its_rows_and_files_and_resumes_to_the_same_rows(tmp_path, monkeypatch, capsys):
    code, out, err = rbt_here(*SMALL, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0, err
    rows = json.loads(out)
    required = {"board", "k", "window", "blind", "sighted", "games", "score", "ci95"}
    assert all(required <= set(r) for r in rows)
    main = [r for r in rows if not r["blind"].startswith("qmix:belief=")]
    assert {(r["board"], r["k"], r["blind"], r["sighted"]) for r in main} == {
        (b, k, blind, s) for b, k in (("3x4", 3), ("5x4", 4)) for blind in ("qmix", "maxbelief", "random")
        for s in ("random", "minimax")}
    for r in rows:
        assert r["games"] == 6 and r["ci95"][0] <= r["score"] <= r["ci95"][1] and 0 <= r["score"] <= 1
    assert any(r["blind"] == "qmix:belief=particles:n=16" for r in rows)  # the particle count, where it fits
    assert next(r for r in main if r["blind"] == "qmix")["ms_per_move"] > 0  # played game by game: timed
    for name in ("scale.csv", "scale.md", "scale.json", "scale.png"):
        assert (tmp_path / "o" / name).stat().st_size > 0
    md = (tmp_path / "o" / "scale.md").read_text()
    assert "smallest n within 0.01" in md and "| qmix − maxbelief | qmix − random |" in md
    code, again, err = rbt_here(*SMALL, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0 and json.loads(again) == rows  # a second run plays nothing and reads the stores


@pytest.mark.slow  # 0.8 s
def test_the_paired_games_share_their_windows(tmp_path, monkeypatch, capsys):
    import sqlite3

    rbt_here(*SMALL, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    conn = sqlite3.connect(tmp_path / "o" / "stores" / "3x4-k3-2x2.sqlite")
    seeds = {}
    for index, seed in conn.execute("SELECT game_index, seed FROM games WHERE sighted = 'random'"):
        seeds.setdefault(index, set()).add(seed)
    assert all(len(s) == 1 for s in seeds.values())  # game i: one seed for every blind bot


@pytest.mark.parametrize("args, message", [
    (["--boards", "9x9:3"], "the board must have 3 to 8 rows and columns, got 9x9"),
    (["--boards", "4x4"], "a board of the study is RxC:k"),
    (["--boards", "4x4:5"], "k must be 3 to 4 on a 4x4 board, got 5"),
    (["--boards", "3x3:3", "--windows", "4x2"], "window 4x2 does not fit the 3x3 board"),
    (["--bots", "nobody"], "unknown bot 'nobody'"),
    (["--bots", "optimal,qmix", "--boards", "4x4:3"], "cannot play window 2x2, board 4x4 k=3: optimal ("),
    (["--against", "qmix"], "qmix (it cannot sit sighted)"),
    (["--ns", "0"], "a particle count is a whole number of at least 1"),
])
def test_bad_study_input_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys, args, message):
    code, _, err = rbt_here("scale", "--games", "1", "--out", "o", *args, cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o" / "stores").exists() or not any((tmp_path / "o" / "stores").iterdir())


def test_the_margins_pair_the_games_by_index():
    """The first blind bot minus each other one, game by game (an oracle with the statistics
    module), per board, window and opponent; the particle study's rows are left out."""
    import statistics

    from tournaments.studies.scale import Row, margins

    def row(blind, sighted, scores):
        return Row("4x4", 3, "2x2", blind, sighted, len(scores), 0.0, (0.0, 0.0), None, tuple(scores))

    rows = [row("qmix", "random", [1, 0, 0.5, 1]), row("maxbelief", "random", [0, 0, 1, 1]),
            row("qmix:belief=exact", "random", [0, 0, 0, 0]), row("pomcp", "random", [1, 1, 1, 1]),
            row("qmix", "minimax", [0.5, 0.5, 0.5, 0.5]), row("maxbelief", "minimax", [0, 0.5, 0.5, 0.5])]
    found = {(m.sighted, m.other): m for m in margins(rows)}
    assert set(found) == {("random", "maxbelief"), ("random", "pomcp"), ("minimax", "maxbelief")}
    diffs = [1, 0, -0.5, 0]
    m = found[("random", "maxbelief")]
    half = 1.959963984540054 * statistics.stdev(diffs) / len(diffs) ** 0.5
    assert m.reference == "qmix" and m.games == 4 and m.difference == pytest.approx(statistics.mean(diffs))
    assert m.ci95 == pytest.approx((statistics.mean(diffs) - half, statistics.mean(diffs) + half))
    assert found[("random", "pomcp")].difference == pytest.approx(-0.375)
    assert found[("minimax", "maxbelief")].difference == pytest.approx(0.125)


def test_the_particle_study_plays_its_own_number_of_games(tmp_path, monkeypatch, capsys):
    args = ["scale", "--boards", "3x4:3", "--windows", "3x3", "--bots", "qmix,random", "--against", "random",
            "--games", "4", "--particle-games", "9", "--ns", "4", "--jobs", "1", "--json", "--out", "o"]
    code, out, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0, err
    games = {r["blind"]: r["games"] for r in json.loads(out)}
    assert games == {"qmix": 4, "random": 4, "qmix:belief=exact": 9, "qmix:belief=particles:n=4": 9}


@pytest.mark.slow
def test_the_docs_show_the_real_output_of_the_small_study(tmp_path):
    """The studies page's ``rbt scale`` example, run as shown: the same tables, but for the times."""
    import re
    import shlex

    from tests.helpers import page, rbt

    readme = page("docs/studies.md")
    command = re.search(r"\(`(rbt scale --boards 4x4:3 [^`]*)`", readme.replace("\n", " ")).group(1)
    shown = readme.split("20 s) prints (ms/move varies with the machine):\n\n```\n")[1].split("```")[0]
    proc = rbt(*shlex.split(command)[1:], "--jobs", "2", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr

    def untimed(text: str) -> str:  # the last column of the first table: ms per move
        return re.sub(r"│ +(\d+\.\d+|batch) │\n", "│ ms │\n", text)

    assert untimed(proc.stdout) == untimed(shown)
    assert (tmp_path / "results" / "scale-4x4" / "scale.json").exists()


def test_with_q_net_the_q_bots_take_each_board_s_learned_model(tmp_path, monkeypatch, capsys):
    """``--q net``: qmix, maxbelief and pomcp:leaf=q name the board's model (models/ of the folder
    it runs in, else the shipped ones); the others are left alone; a board without one is refused."""
    from rbt_arena.fully_observable.network import QNetwork
    from tournaments.studies.scale import with_q

    game = Game.make(board="3x4", k=3, window="2x2")
    assert with_q(game, ["qmix", "maxbelief:ties=sample", "pomcp:leaf=q", "pomcp", "random", "qmix:q=minimax"],
                  "net") == ["qmix:q=net:model=models/q_3x4_k3.npz",
                             "maxbelief:ties=sample,q=net:model=models/q_3x4_k3.npz",
                             "pomcp:leaf=q,q=net:model=models/q_3x4_k3.npz", "pomcp", "random", "qmix:q=minimax"]
    assert with_q(game, ["qmix", "pomcp", "pomcp:sense=voi", "random"], ["search", "net"]) == [
        "qmix", "pomcp", "pomcp:sense=voi", "random", "qmix:q=net:model=models/q_3x4_k3.npz",
        "pomcp:sense=voi,q=net:model=models/q_3x4_k3.npz"]  # each Q bot in both forms, the others once
    rng = np.random.default_rng(0)
    layers = ((rng.normal(size=(24, 8)).astype(np.float32), np.zeros(8, np.float32)),
              (rng.normal(size=(8, 12)).astype(np.float32), np.zeros(12, np.float32)))
    (tmp_path / "models").mkdir()
    QNetwork(3, 4, 3, "uniform", True, layers).save(tmp_path / "models" / "q_3x4_k3.npz")
    args = ["scale", "--boards", "3x4:3", "--windows", "2x2", "--bots", "qmix,random", "--against", "random",
            "--games", "3", "--ns", "none", "--q", "net", "--out", "o", "--json"]
    code, out, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0, err
    assert {r["blind"] for r in json.loads(out)} == {"qmix:q=net:model=models/q_3x4_k3.npz", "random"}
    args[args.index("net")] = "search,net"
    code, out, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0, err
    assert [r["blind"] for r in json.loads(out)] == ["qmix", "random", "qmix:q=net:model=models/q_3x4_k3.npz"]
    assert "| qmix − qmix:q=net |" in (tmp_path / "o" / "scale.md").read_text()  # paired: one column, any board
    args[args.index("search,net")] = "learned"
    code, out, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "unknown q 'learned'; choose one of: search, net" in err, err
    args[args.index("learned")] = "net"
    args[2] = "5x5:4"  # no model here, none shipped
    code, out, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "no Q network at" in err and "q_5x5_k4.npz" in err, err
