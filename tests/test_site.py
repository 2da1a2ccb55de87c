"""The documentation site: ``mkdocs build --strict`` builds it with no warning, the API reference
covers the three packages' public names, and in a real browser the pages fetch nothing from
elsewhere (Debian's chromium; skipped without it, as the report's browser tests are)."""

from __future__ import annotations

import functools
import http.server
import os
import shutil
import subprocess
import sys
import threading
import zlib
from pathlib import Path

import pytest

from tests.helpers import ROOT

pytest.importorskip("mkdocs", reason="the docs extra is not installed (pip install -e '.[docs]')")
pytestmark = pytest.mark.slow  # the build takes 15 s

QUIET = {"NO_MKDOCS_2_WARNING": "1", "DISABLE_MKDOCS_2_WARNING": "true"}  # two plugins' notices about MkDocs 2


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=600, env={**os.environ, **QUIET})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "WARNING" not in proc.stderr
    return out


def inventory(site: Path) -> set[str]:
    """The names mkdocstrings documented (objects.inv: four header lines, then zlib)."""
    data = (site / "objects.inv").read_bytes()
    body = zlib.decompress(data.split(b"\n", 4)[4]).decode()
    return {line.split(" ", 1)[0] for line in body.splitlines()}


def test_the_site_builds_strictly_with_every_page(site):
    for page in ("index.html", "getting-started/index.html", "environment/index.html", "rules/index.html",
                 "writing-a-bot/index.html", "tournaments/index.html", "watching/index.html", "server/index.html",
                 "exact/index.html", "studies/index.html", "rl/index.html", "openspiel/index.html",
                 "ray/index.html", "performance/index.html", "architecture/index.html",
                 "contributing/index.html", "changelog/index.html"):
        assert (site / page).stat().st_size > 0, page
    home = (site / "index.html").read_text()
    assert 'href="getting-started/"' in home and "docs/getting-started.md" not in home  # README's links, the site's


def test_the_api_reference_covers_the_public_names(site):
    names = inventory(site)
    for name in ("rbt_arena.Game", "rbt_arena.State", "rbt_arena.rules.game.Game", "bots.Bot", "bots.PolicyBot",
                 "bots.base.PolicyBot.blind_policy", "tournaments.config.TournamentConfig",
                 "tournaments.tournament.run_tournament", "bots.vector.VectorEnv", "rbt_arena.envs.aec.raw_env"):
        assert name in names, name
    # A docstring's Sphinx role became a link to the object it names.
    game = (site / "api" / "rbt_arena" / "rules" / "game" / "index.html").read_text()
    assert ':class:' not in game and 'href="../state/#rbt_arena.rules.state.State"' in game


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def test_in_a_browser_the_pages_fetch_nothing_from_elsewhere(site):
    playwright = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    if CHROMIUM is None:
        pytest.skip("browser tests: no chromium executable (apt-get install chromium)")
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    elsewhere: list[str] = []
    try:
        with playwright.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_page()
            page.route("**/*", lambda route: route.continue_() if route.request.url.startswith(base)
                       else (elsewhere.append(route.request.url), route.abort()))
            for path in ("", "environment/", "api/rbt_arena/rules/game/", "studies/"):
                page.goto(base + path, wait_until="networkidle")
                assert page.title()
            browser.close()
    finally:
        server.shutdown()
    assert elsewhere == []
