"""``rbt sensing``: what choosing where to look is worth, run end to end."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from tests.helpers import page, rbt_here
from tournaments.studies import sensing


@pytest.mark.slow  # 2.6 s: the study
def test_the_study_writes_its_tables_and_its_answers(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("sensing", "--windows", "3x2", "--out", "out", "--json", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    found = json.loads(out)
    rows = {r["opponent"]: r for r in found["rows"]}
    assert set(rows) == set(sensing.OPPONENTS)
    for r in rows.values():  # chosen sensing at random is the paper's game
        assert r["qmix:sense=random"] == r["qmix, random windows"]
    against_random = rows["random"]
    assert against_random["optimal, chosen"] == pytest.approx(0.99479166, abs=1e-6)
    for c in sensing.COLUMNS:  # nothing beats the optimal sense against the opponent it models
        assert against_random[c.label] <= against_random["optimal, chosen"] + 1e-12
    answer = next(a for a in found["answers"] if a["opponent"] == "random")
    worth = against_random["optimal, chosen"] - against_random["optimal, random windows"]
    assert answer["worth"] == pytest.approx(worth)
    assert 0 <= answer["shares"]["entropy"] <= 1 and answer["shares"]["voi"] == pytest.approx(1.0)
    files = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert files == ["sensing.csv", "sensing.json", "sensing.md"]
    assert json.loads((tmp_path / "out" / "sensing.json").read_text()) == found


@pytest.mark.parametrize("args, message", [
    (["--against", "sighted"], "unknown sighted seat 'sighted'"),
    (["--windows", "2x"], "window"),
])
def test_bad_study_input_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys, args, message):
    code, _, err = rbt_here("sensing", *args, "--out", "out", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_the_docs_show_the_whole_study_s_real_tables(tmp_path, monkeypatch, capsys):
    code, _, _ = rbt_here("sensing", "--out", "out", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    written = (tmp_path / "out" / "sensing.md").read_text().strip()
    docs = (Path(__file__).parents[1] / "docs" / "reproduction.md").read_text()
    shown = re.search(r"<!-- rbt sensing -->\n(.*?)\n<!-- /rbt sensing -->", docs, re.S)
    assert shown is not None, "docs/reproduction.md has no marked sensing table"
    assert shown.group(1).strip() == written


@pytest.mark.slow  # 4 s: the studies page's sensing commands
def test_the_docs_show_the_real_output_of_the_sensing_commands(tmp_path, monkeypatch, capsys):
    readme = page("docs/studies.md")
    section = readme[readme.index("## Choosing where to look, and both seats blind"):]
    commands = re.findall(r"^(rbt evaluate [^\n#]*?)\s*$", section, re.M)
    shown = re.search(r"The first two print:\n\n```\n(.*?)```", section, re.S)
    assert len(commands) == 2 and shown is not None
    out = ""
    for command in commands:
        code, printed, _ = rbt_here(*command.split()[1:], cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
        assert code == 0
        out += printed
    assert out == shown.group(1)


@pytest.mark.slow
def test_the_docs_show_the_real_both_blind_rows(tmp_path, monkeypatch, capsys):
    code, _, _ = rbt_here("sensing", "--windows", "3x2", "--against", "random", "--both-blind", "--out", "out",
                          cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    written = (tmp_path / "out" / "sensing.md").read_text()
    both = written[written.index("| window | blind_1 |"):]
    rows = [line for line in both.splitlines() if line.startswith("| 3x2 |")]
    docs = (Path(__file__).parents[1] / "docs" / "reproduction.md").read_text()
    shown = re.search(r"<!-- rbt sensing --both-blind -->\n(.*?)\n<!-- /rbt sensing --both-blind -->", docs, re.S)
    assert shown is not None and len(rows) == 3
    for row in rows:  # every 3x2 value is exact, so the docs show these very lines
        assert row in shown.group(1).splitlines()
