"""report.html in a real browser: Debian's chromium driven by Playwright, no network."""

from __future__ import annotations

import json
import shutil

import pytest

from tests.helpers import rbt_quiet, serving_port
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
            checked += _check_plies(page, expected, belief=True)
    assert checked > 40
    page.screenshot(path=str(tournament / "report.png"), full_page=True)


def _check_plies(page, expected, belief=False):
    """From Home, the viewer steps through ``expected`` (the store's plies) one by one, showing
    each board and move and, with ``belief``, the blind seat's belief (its size and most
    probable boards) and what it knows. The number of plies checked."""
    page.keyboard.press("Home")
    for ply in expected:
        assert page.locator("#ply-label").get_attribute("data-ply") == str(ply.number)
        board = "".join((page.locator(f"#board .sq[data-cell='{c}']").inner_text() or ".") for c in range(9))
        assert board == ply.board
        assert page.locator("#move").get_attribute("data-move") == str(ply.move)
        if belief and ply.belief:
            assert page.locator("#belief-size").get_attribute("data-size") == str(len(ply.belief))
            top = sorted(ply.belief.items(), key=lambda kv: (-round(kv[1], 9), kv[0]))[:5]
            shown = page.locator("#belief-top li").all()
            assert [li.get_attribute("data-board") for li in shown] == [b for b, _ in top]
            assert ply.board in ply.belief  # the true board is never ruled out
            knows = "".join(page.locator(f"#knows .sq[data-cell='{c}']").inner_text() for c in range(9))
            assert knows == ply.knows
        page.keyboard.press("ArrowRight")
    return len(expected)


def _play(page, base, token, seat):
    """Sign in on the play page and play ``seat`` to the end, always the first allowed cell and
    the last window; at each turn, check that the page shows what the turn frame says and
    nothing more. The cells and the placements clicked."""
    turns: dict[int, dict] = {}  # the frames the page is sent, by ply

    def received(frame):
        msg = json.loads(frame if isinstance(frame, str) else frame.decode())
        if msg["op"] == "turn":
            turns[msg["ply"]] = msg

    page.on("websocket", lambda ws: ws.on("framereceived", received))
    page.goto(f"{base}/play")
    page.fill("#token", token)
    page.select_option("#seat", seat)
    page.click("#play")
    clicked, senses = [], []
    while True:
        page.wait_for_selector("#board button.sq.allowed, #placements button, #result[data-result]")
        if page.locator("#result[data-result]").count():
            return clicked, senses
        turn = turns[int(page.locator("#board").get_attribute("data-ply") or -1)]
        if turn["act"] == "sense":
            button = page.locator("#placements button").last
            senses.append(int(button.get_attribute("data-placement") or -1))
            button.click()
            continue
        shown = [page.locator(f"#board .sq[data-cell='{c}']").inner_text() for c in range(9)]
        if "board" in turn:  # a sighted seat sees the board
            assert shown == [("" if ch == "." else ch) for ch in turn["board"]]
        else:
            for c, ch in zip(turn["window"], turn["shows"]):  # the window as it is now
                assert shown[c] == ("" if ch == "." else ch)
            assert all(shown[c] in "?XO" and shown[c] for c in range(9) if c not in turn["window"])  # else unknown
        assert sorted(int(b.get_attribute("data-cell") or -1)
                      for b in page.locator("#board button.sq.allowed").all()) == turn["allowed"]
        cell = page.locator("#board button.sq.allowed").first
        clicked.append(int(cell.get_attribute("data-cell") or -1))
        cell.click()


@pytest.mark.slow  # a server, four bots and Chromium
def test_the_arenas_pages_show_the_ladder_and_a_person_plays_a_game_on_it(tmp_path, browser):
    """``rbt serve`` with three ``rbt connect`` bots playing a ladder until Ctrl-C: the
    leaderboard shows the API's standings, a bot's page lists its games, a game page replays
    every ply as stored (with beliefs); then a person signs in on the play page, plays a whole
    game as the blind seat against a fourth bot, and the game is stored with the moves clicked.
    Nothing is fetched but the server's own pages."""
    pytest.importorskip("uvicorn", reason="the server extra: pip install -e '.[server]'")
    import signal
    import subprocess
    import threading
    import urllib.request

    from tests.helpers import RBT, rbt

    names = ("alpha", "beta", "gamma", "delta", "human")
    tokens = {name: rbt("serve", "--db", "ladder.sqlite", "--add-bot", name, cwd=tmp_path).stdout.strip()
              for name in names}
    server = subprocess.Popen([*RBT, "serve", "--db", "ladder.sqlite", "--port", "0"], cwd=tmp_path,
                              stderr=subprocess.PIPE, text=True)

    def api(path):
        with urllib.request.urlopen(f"{base}{path}") as reply:
            return json.loads(reply.read())

    try:
        port = serving_port(server)
        base = f"http://127.0.0.1:{port}"

        def connect(spec, name, *more):
            return subprocess.Popen([*RBT, "connect", spec, "--server", f"ws://127.0.0.1:{port}", "--token",
                                     tokens[name], *more], cwd=tmp_path, stderr=subprocess.PIPE, text=True)

        # The ladder: three bots play until Ctrl-C (each finishes the game it is in, and exits 0).
        ladder = [connect("qmix", "alpha"), connect("random", "beta"), connect("minimax", "gamma")]
        logs: list[list[str]] = [[], [], []]
        played = [threading.Event() for _ in ladder]

        def read(k):  # a client's lines, until it exits; played[k] once it has finished 3 games
            for line in ladder[k].stderr:
                logs[k].append(line)
                if sum(x.startswith("game ") for x in logs[k]) >= 3:
                    played[k].set()

        readers = [threading.Thread(target=read, args=(k,)) for k in range(3)]
        for r in readers:
            r.start()
        assert all(e.wait(120) for e in played), logs
        for client in ladder:
            client.send_signal(signal.SIGINT)
        assert [c.wait(timeout=120) for c in ladder] == [0, 0, 0], logs
        for r in readers:
            r.join()
        standings = api("/api/standings")["standings"]
        assert {s["bot"] for s in standings} == {"alpha", "beta", "gamma"}, logs

        page = browser.new_page(viewport={"width": 1100, "height": 1300})
        fetched: list[str] = []
        problems: list[str] = []
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.route("**/*", lambda route: route.continue_() if route.request.url.startswith(f"{base}/")
                   and route.request.resource_type == "document"
                   else (fetched.append(route.request.url), route.abort()))
        page.goto(f"{base}/")
        rows = {r.split("\t")[1]: r.split("\t") for r in page.locator("#standings tr").all_inner_texts()[1:]}
        for s in standings:
            assert rows[s["bot"]][2] == f"{s['elo']:.0f}" and int(rows[s["bot"]][4]) == s["games"]

        # A bot's page: its games, newest first, as the API lists them; each opens its game page.
        page.locator("#standings a", has_text="beta").click()
        page.wait_for_url(f"{base}/bots/beta")
        listed = [int(t) for t in page.locator("#games tr td:first-child").all_inner_texts()]
        assert listed == [g["id"] for g in api("/api/games?bot=beta")] and len(listed) >= 3
        game_id = listed[-1]
        page.locator(f"#games a[href='/games/{game_id}']").click()
        page.wait_for_url(f"{base}/games/{game_id}")
        assert page.locator("#viewer").is_visible() and not page.locator("#ladder").is_visible()
        _check_plies(page, plies(GameHistory.from_dict(api(f"/api/games/{game_id}"))), belief=True)

        # The play page: a person plays the blind seat against delta, a random sighted bot.
        opponent = connect("random", "delta", "--seats", "sighted", "--games", "1")
        clicked, senses = _play(page, base, tokens["human"], "blind")
        assert senses == []  # random windows: none to choose
        result = page.locator("#result").get_attribute("data-result")
        played_id = int(page.locator("#result").get_attribute("data-game") or -1)
        assert opponent.wait(timeout=60) == 0
        stored = api(f"/api/games/{played_id}")
        assert (stored["blind"], stored["sighted"]) == ("human", "delta")
        assert stored["moves"][::2] == clicked  # the blind seat moves first
        blind_return = {"win": 1, "draw": 0, "loss": -1}[result or ""]
        assert api("/api/games?bot=human") == [{"id": played_id, "blind": "human", "sighted": "delta",
                                                "reason": stored["reason"], "winner": stored["winner"],
                                                "blind_return": blind_return}]
        page.locator("#result a").click()  # the game just played, in the viewer
        page.wait_for_url(f"{base}/games/{played_id}")
        _check_plies(page, plies(GameHistory.from_dict(stored)))
        page.close()
        assert fetched == [] and problems == []
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=30)


@pytest.mark.slow  # a server, a bot and Chromium
def test_a_person_chooses_the_windows_as_the_blind_seat_and_plays_the_sighted_one(tmp_path, browser):
    """Under chosen sensing the play page offers the placements; a person plays one game in
    each seat against a random bot, and each game is stored with the clicks."""
    pytest.importorskip("uvicorn", reason="the server extra: pip install -e '.[server]'")
    import signal
    import subprocess
    import urllib.request

    from tests.helpers import RBT, rbt

    game = ["--sensing", "chosen"]
    tokens = {name: rbt("serve", "--db", "l.sqlite", *game, "--add-bot", name, cwd=tmp_path).stdout.strip()
              for name in ("human", "bot")}
    server = subprocess.Popen([*RBT, "serve", "--db", "l.sqlite", *game, "--port", "0"], cwd=tmp_path,
                              stderr=subprocess.PIPE, text=True)
    try:
        port = serving_port(server)
        base = f"http://127.0.0.1:{port}"
        opponent = subprocess.Popen([*RBT, "connect", "random", "--server", f"ws://127.0.0.1:{port}", "--token",
                                     tokens["bot"], "--games", "2"], cwd=tmp_path, stderr=subprocess.DEVNULL)
        page = browser.new_page()
        played = []
        for seat in ("blind", "sighted"):
            clicked, senses = _play(page, base, tokens["human"], seat)
            game_id = int(page.locator("#result").get_attribute("data-game") or -1)
            with urllib.request.urlopen(f"{base}/api/games/{game_id}") as reply:
                stored = json.loads(reply.read())
            assert stored[seat] == "human"
            assert stored["moves"][0 if seat == "blind" else 1::2] == clicked
            if seat == "blind":  # each window it chose is the last placement, as clicked
                assert len(senses) == len(stored["windows"]) and len(set(senses)) == 1
                last = [list(w) for w in stored["windows"]]
                assert all(w == last[0] for w in last)
            else:
                assert senses == []
            played.append(game_id)
        assert opponent.wait(timeout=60) == 0 and len(set(played)) == 2
        page.close()
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=30)
