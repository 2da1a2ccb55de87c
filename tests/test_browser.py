"""report.html in a real browser: Debian's chromium driven by Playwright, no network."""

from __future__ import annotations

import json
import shutil

import pytest

from tests.helpers import rbt_quiet
from tournaments.reports.replay import plies
from tournaments.storage.history import GameHistory, read

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
playwright = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
if CHROMIUM is None:  # one clear line in the test report, never a silent pass
    pytest.skip("browser tests: no chromium executable (apt-get install chromium)", allow_module_level=True)

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def tournament(tmp_path_factory):
    here = tmp_path_factory.mktemp("report")
    rbt_quiet("tournament", "--bots", "qmix,random,minimax", "--games", "6", "--window", "2x2", "--db", "t.sqlite",
              "--out", "out", "--jobs", "1", cwd=here)
    return here


@pytest.fixture(scope="module")
def browser():
    with playwright.sync_playwright() as p:  # one per module: Playwright's sync API runs one at a time
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def page(tournament, browser):
    page = browser.new_page(viewport={"width": 1100, "height": 1300})
    problems: list[str] = []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type in ("error", "warning")
            else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.route("**/*", lambda route: route.continue_() if route.request.url.startswith("file:")
               else (problems.append(f"fetched {route.request.url}"), route.abort()))
    page.goto((tournament / "out" / "report.html").as_uri())
    page.problems = problems
    yield page
    assert problems == []
    page.close()


@pytest.mark.slow  # Chromium takes 2 s to start; CI runs both browser tests
def test_the_tables_are_those_of_results_json(page, tournament):
    results = json.loads((tournament / "out" / "results.json").read_text())
    rows = page.locator("#standings tr").all_inner_texts()[1:]
    shown = {r.split("\t")[1]: r.split("\t") for r in rows}
    for s in results["standings"]:
        cells = shown[s["bot"]]
        assert [int(cells[i]) for i in (4, 5, 6, 7, 8, 9)] == \
            [s["games"], s["wins"], s["draws"], s["losses"], s["illegal"], s["forfeits"]]
        assert cells[2] == f"{s['elo']:.0f}"
    for p in results["pairings"]:
        cell = page.locator(f"#crosstable td.cell[data-blind='{p['blind']}'][data-sighted='{p['sighted']}']")
        assert cell.inner_text().startswith(f"{p['blind_wins']}-{p['draws']}-{p['sighted_wins']}")


@pytest.mark.slow  # 6 s of clicks; the quick tier checks the tables
def test_every_ply_of_several_games_shows_what_the_store_holds(page, tournament):
    store = tournament / "t.sqlite"
    checked = 0
    for blind, sighted in [("qmix", "random"), ("qmix", "minimax"), ("random", "random"), ("minimax", "qmix")]:
        cell = page.locator(f"#crosstable td.cell[data-blind='{blind}'][data-sighted='{sighted}'] button")
        if not cell.count():
            continue
        cell.click()
        buttons = page.locator("#games button.game")
        assert buttons.count() == 6
        for k in (0, 3, 5):
            button = buttons.nth(k)
            game_id = int(button.get_attribute("data-id") or -1)
            button.click()
            expected = plies(read(store, game_id=game_id))
            page.keyboard.press("End")
            assert page.locator("#ply-label").get_attribute("data-ply") == str(len(expected))
            assert page.locator("#outcome").inner_text().startswith("result:")
            page.keyboard.press("Home")
            for ply in expected:
                assert page.locator("#ply-label").get_attribute("data-ply") == str(ply.number)
                board = "".join((page.locator(f"#board .sq[data-cell='{c}']").inner_text() or ".") for c in range(9))
                assert board == ply.board
                assert page.locator("#move").get_attribute("data-move") == str(ply.move)
                if ply.belief:
                    assert page.locator("#belief-size").get_attribute("data-size") == str(len(ply.belief))
                    top = sorted(ply.belief.items(), key=lambda kv: (-round(kv[1], 9), kv[0]))[:5]
                    shown = page.locator("#belief-top li").all()
                    assert [li.get_attribute("data-board") for li in shown] == [b for b, _ in top]
                    assert ply.board in ply.belief  # the true board is never ruled out
                    knows = "".join(page.locator(f"#knows .sq[data-cell='{c}']").inner_text() for c in range(9))
                    assert knows == ply.knows
                page.keyboard.press("ArrowRight")
                checked += 1
    assert checked > 40
    page.screenshot(path=str(tournament / "report.png"), full_page=True)


@pytest.mark.slow  # a server, two bots and Chromium
def test_the_arenas_leaderboard_shows_the_ladder_and_replays_its_games(tmp_path, browser):
    """``rbt serve`` with two ``rbt connect`` bots: its page (/) shows the API's standings, and a
    game of the ladder replays ply by ply as stored; nothing is fetched but the page."""
    pytest.importorskip("uvicorn", reason="the server extra: pip install -e '.[server]'")
    import signal
    import subprocess
    import urllib.request

    from tests.helpers import RBT, rbt

    tokens = [rbt("serve", "--db", "ladder.sqlite", "--add-bot", name, cwd=tmp_path).stdout.strip()
              for name in ("alpha", "beta")]
    server = subprocess.Popen([*RBT, "serve", "--db", "ladder.sqlite", "--port", "0"], cwd=tmp_path,
                              stderr=subprocess.PIPE, text=True)
    try:
        assert server.stderr is not None
        port = next(int(line.rsplit(":", 1)[1].split()[0]) for line in server.stderr if "Uvicorn running on" in line)
        base = f"http://127.0.0.1:{port}"
        clients = [subprocess.Popen([*RBT, "connect", spec, "--server", f"ws://127.0.0.1:{port}", "--token", token,
                                     "--games", "4"], cwd=tmp_path, stderr=subprocess.DEVNULL)
                   for spec, token in (("qmix", tokens[0]), ("random", tokens[1]))]
        assert [c.wait(timeout=120) for c in clients] == [0, 0]
        with urllib.request.urlopen(f"{base}/api/standings") as reply:
            standings = json.loads(reply.read())["standings"]
        page = browser.new_page(viewport={"width": 1100, "height": 1300})
        fetched: list[str] = []
        page.route("**/*", lambda route: route.continue_() if route.request.url == f"{base}/"
                   else (fetched.append(route.request.url), route.abort()))
        page.goto(f"{base}/")
        rows = {r.split("\t")[1]: r.split("\t") for r in page.locator("#standings tr").all_inner_texts()[1:]}
        for s in standings:
            assert rows[s["bot"]][2] == f"{s['elo']:.0f}" and int(rows[s["bot"]][4]) == s["games"]
        page.locator("#crosstable td.cell[data-blind='alpha'][data-sighted='beta'] button").click()
        button = page.locator("#games button.game").first
        game_id = int(button.get_attribute("data-id") or -1)
        button.click()
        with urllib.request.urlopen(f"{base}/api/games/{game_id}") as reply:  # the store, as the server has it
            expected = plies(GameHistory.from_dict(json.loads(reply.read())))
        page.keyboard.press("Home")
        for ply in expected:
            board = "".join((page.locator(f"#board .sq[data-cell='{c}']").inner_text() or ".") for c in range(9))
            assert board == ply.board
            page.keyboard.press("ArrowRight")
        page.close()
        assert fetched == []
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=30)
