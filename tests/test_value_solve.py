"""``rbt value`` at the paper's windows: the shipped strategies certified again, ``--solve`` with
its checkpoint, ``--resume`` and ``--save``, and the mistakes it refuses."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rbt_arena.equilibrium import folded, strategies
from rbt_arena.equilibrium.solve import SOLVED, shipped_name
from rbt_arena.rules.game import Game
from tests.helpers import rbt_here

SHIPPED = {Game(window=(2, 2)): (-0.0918, -0.0916), Game(window=(2, 2), blind_first=False): (-0.5122, -0.5120),
           Game(window=(3, 1)): (-0.1531, -0.1529), Game(window=(3, 1), blind_first=False): (-0.67609, -0.67606),
           Game(window=(3, 2)): (-1e-5, 1e-5), Game(window=(2, 1), blind_first=False): (-0.8107, -0.8097),
           Game(window=(1, 1)): (-0.5636, -0.5626), Game(window=(2, 1)): (-0.3407, -0.3396),
           Game(window=(1, 1), blind_first=False): (-0.9122, -0.9113)}
"""The shipped strategies' certified brackets (docs/reproduction.md), rounded outwards."""


def test_every_shipped_file_is_a_paper_game_and_small():
    names = sorted(p.name for p in SOLVED.glob("*.npz"))
    assert set(names) >= {shipped_name(g) for g in SHIPPED}
    assert sum(p.stat().st_size for p in SOLVED.glob("*.npz")) <= 50 * 2**20  # the budget: 50 MB in all


def test_every_shipped_file_claims_a_gap_below_1e_3_around_the_known_values():
    """Each shipped file's bracket (as written with it; rbt value certifies it again) is at most
    1e-3 wide, and holds the values known otherwise: 0 at 3x2 (the bots prove it), -1/4 at 3x2
    sighted first (the LP)."""
    known = {"3x2-blindfirst.npz": 0.0, "3x2-sightedfirst.npz": -0.25}
    for path in SOLVED.glob("*.npz"):
        lower, upper, note = strategies.claimed(path)
        assert lower <= upper <= lower + 1e-3 and note.startswith("PCFR+, "), path.name
        if path.name in known:
            assert lower - 1e-12 <= known[path.name] <= upper + 1e-12, path.name
    for game, (low, high) in SHIPPED.items():  # the values docs/reproduction.md gives
        lower, upper, _ = strategies.claimed(SOLVED / shipped_name(game))
        assert low <= lower <= upper <= high, game


KNOWN = {("0x0", True): -97 / 113, ("0x0", False): -0.977011, ("3x2", False): -0.25, ("3x3", True): 0.0,
         ("3x3", False): 0.0}
"""Values the LP gives exactly (docs/reproduction.md; 0x0 sighted first to its 6 decimals)."""
WIDER = [("0x0", "1x1"), ("1x1", "2x1"), ("2x1", "2x2"), ("2x1", "3x1"), ("2x2", "3x2"), ("3x1", "3x2"),
         ("3x2", "3x3")]
"""Pairs (smaller, larger) where the larger window can show what the smaller one shows: draw one
of its placements, then one of the smaller window's placements inside it (with the chances that
make the smaller one uniform: 2x2 holds the 1x1 centre in all four placements, so it picks the
centre with 1/9 and a corner with 4/9). So the larger window is worth at least as much to the
blind seat, whoever moves first."""


def test_the_values_grow_with_what_the_window_shows():
    """An independent check of every shipped bracket: V(smaller) <= V(larger) must be possible for
    each pair of :data:`WIDER`, in both orders."""
    def bracket(window: str, blind_first: bool) -> tuple[float, float]:
        if (window, blind_first) in KNOWN:
            v = KNOWN[(window, blind_first)]
            return v - 1e-6, v + 1e-6
        path = SOLVED / f"{window}-{'blind' if blind_first else 'sighted'}first.npz"
        lower, upper, _ = strategies.claimed(path)
        return lower, upper

    for blind_first in (True, False):
        for small, large in WIDER:
            assert bracket(small, blind_first)[0] <= bracket(large, blind_first)[1], (small, large, blind_first)


@pytest.mark.slow  # about a minute: the folded tree of 90 million terminal histories, and the bots' best responses
def test_rbt_value_certifies_the_shipped_strategies(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("value", "--window", "2x2", "--sighted-first", "--json", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    data = json.loads(out)
    low, high = SHIPPED[Game(window=(2, 2), blind_first=False)]
    assert code == 0 and low <= data["lower"] <= data["upper"] <= high and data["upper"] - data["lower"] <= 1e-3
    assert data["lower_by"] == "equilibrium (blind)" and data["upper_by"] == "equilibrium (sighted)"
    assert data["equilibrium"]["method"].endswith(", shipped")


@pytest.mark.slow  # 10-20 s: the bots' best responses on 3x3, three times
def test_solve_checkpoints_resumes_and_saves(tmp_path, monkeypatch, capsys):
    run = ("value", "--window", "3x3", "--solve", "--checkpoint", "ck.npz", "--json")
    code, out, _ = rbt_here(*run, "--target", "1e-2", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    first = json.loads(out)["equilibrium"]
    assert code == 0 and first["exploitability"] <= 1e-2 and (tmp_path / "ck.npz").exists()
    code, _, err = rbt_here(*run, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code != 0 and "ck.npz holds a solve already: --resume continues it" in err
    code, out, _ = rbt_here(*run, "--resume", "--target", "1e-4", "--save", "s.npz", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    again = json.loads(out)["equilibrium"]
    before, after = (int(m["method"].split(", ")[1].split()[0].replace(",", "")) for m in (first, again))
    assert code == 0 and after > before and again["exploitability"] <= 1e-4  # continued, not restarted
    tree = folded.build(Game(window=(3, 3)))
    assert strategies.certify(tree, *strategies.load(tmp_path / "s.npz", tree)) == pytest.approx(
        (again["lower"], again["upper"]), abs=1e-12)


@pytest.mark.parametrize("extra, message", [
    (("--resume",), "--checkpoint, --resume and --save go with --solve"),
    (("--save", "x.npz"), "--checkpoint, --resume and --save go with --solve"),
    (("--solve", "--resume"), "--resume continues the solve saved at --checkpoint PATH"),
    (("--solve", "--target", "0"), "a gap is a number above 0"),
    (("--solve", "--method", "cfr"), "invalid choice: 'cfr'"),
])
def test_mistakes_are_named_before_any_work(tmp_path, monkeypatch, capsys, extra, message):
    code, _, err = rbt_here("value", "--window", "3x3", *extra, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code != 0 and message in err and not list(tmp_path.iterdir())


def test_nothing_to_resume_is_an_error(tmp_path):
    from rbt_arena.equilibrium.solve import solve_cfr
    from rbt_arena.errors import InvalidValue

    with pytest.raises(InvalidValue, match="nothing to resume"):
        solve_cfr(Game(window=(3, 3)), checkpoint=tmp_path / "none.npz", resume=True)
    assert np.isfinite(solve_cfr(Game(window=(3, 3)), target=1e-2).exploitability)


def test_solving_without_compiled_kernels_names_the_extra(monkeypatch):
    from rbt_arena import jit
    from rbt_arena.equilibrium.solve import solve_cfr
    from rbt_arena.errors import UnsupportedGame

    monkeypatch.setattr(jit, "AVAILABLE", False)
    with pytest.raises(UnsupportedGame, match=r"PCFR\+ on compiled passes\) needs compiled kernels .*\[numba\]"):
        solve_cfr(Game(window=(3, 3)))
