"""The arena's HTML pages other than the leaderboard: a bot's page and the play page.

Each page is one self-contained document: its styles and script are inline and it fetches
nothing (the app serves it under a Content-Security-Policy that forbids fetching; the play page
may open one WebSocket, to this server). A bot's page is built here from the store's rows; the
game page is the tournament report's viewer (:func:`tournaments.reports.html.page` with one game
open).

    >>> "&lt;b&gt;" in bot_page("<b>", None, [])
    True
"""

from __future__ import annotations

from html import escape
from typing import Any

from tournaments.reports.tables import STANDINGS_HEADER

_STYLE = """body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222;max-width:1100px}
table{border-collapse:collapse;margin:.5em 0 1.5em}th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}
th{background:#f3f3f3}.muted{color:#777}"""


def _result(blind_return: float) -> str:
    return "1-0" if blind_return > 0 else "0-1" if blind_return < 0 else "½-½"


def bot_page(name: str, standing: list[str] | None, games: list[dict[str, Any]]) -> str:
    """A bot's page: its row of the standings (None before it has played), and its finished
    games, newest first, each linking to its game page."""
    rows = "".join(
        f'<tr><td><a href="/games/{g["id"]}">{g["id"]}</a></td><td>{escape(g["blind"])}</td>'
        f'<td>{escape(g["sighted"])}</td><td>{_result(g["blind_return"])}</td><td>{escape(g["reason"])}</td></tr>'
        for g in games)
    if standing is None:
        ladder = "<p>Not on the ladder yet: no finished game against another bot.</p>"
    else:
        head = "".join(f"<th>{escape(h)}</th>" for h in STANDINGS_HEADER)
        cells = "".join(f"<td>{escape(v)}</td>" for v in standing)
        ladder = f'<table id="standing"><tr>{head}</tr><tr>{cells}</tr></table>'
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{escape(name)} · RBT Arena</title><style>{_STYLE}</style></head>
<body><p><a href="/">the ladder</a></p><h1>{escape(name)}</h1>{ladder}
<h2>Games</h2><p class="muted">{len(games)} finished game{"" if len(games) == 1 else "s"}, newest first
(result: blind seat first).</p>
<table id="games"><tr><th>game</th><th>blind</th><th>sighted</th><th>result</th><th>reason</th></tr>{rows}</table>
</body></html>"""


def play_page() -> str:
    """The play page: a person signs in with an account's token, picks a seat and plays one
    game against the ladder's bots, seeing what that seat observes and nothing more."""
    return _PLAY


_PLAY = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Play · RBT Arena</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222;max-width:900px}
.grid{display:grid;gap:2px;margin:.6em 0}
.sq{width:48px;height:48px;display:flex;align-items:center;justify-content:center;font:bold 26px monospace;
border:1px solid #999;background:#fff;padding:0}
.sq.hidden{background:#ddd;color:#777}.sq.win{background:#fff1b8}
button.sq.allowed{cursor:pointer;outline:2px solid #6a6}
.X{color:#2851c8}.O{color:#c83232}.muted{color:#777}
#placements button{font:12px monospace;margin:.2em}
</style></head><body>
<p><a href="/">the ladder</a></p>
<h1>Play a game</h1>
<p class="muted">Sign in with your account's token (the organiser makes it: <code>rbt serve --add-bot NAME</code>).
You play one game against a bot of the ladder; the game is stored and rated like any other.</p>
<form id="signin"><label>token <input id="token" type="password" autocomplete="off" size="48"></label>
<label>seat <select id="seat"><option value="blind">blind</option>
<option value="sighted">sighted</option></select></label>
<button id="play" type="submit">play</button></form>
<p id="status"></p>
<div id="placements"></div>
<div id="board" class="grid"></div>
<p id="result"></p>
<script>
"use strict";
const $ = id => document.getElementById(id);
let ws = null, start = null, turn = null, known = [], over = false;
const status = text => { $("status").textContent = text; };
$("signin").onsubmit = e => {
  e.preventDefault();
  if (ws) ws.close();
  over = false; turn = null; $("result").textContent = ""; delete $("result").dataset.result;
  $("board").textContent = ""; $("placements").textContent = "";
  ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/play/ws");
  ws.onopen = () => ws.send(JSON.stringify({op: "auth", token: $("token").value}));
  ws.onmessage = e => receive(JSON.parse(e.data));
  ws.onclose = e => { if (!over) status(e.code === 4401 ? "the token was refused" : e.code === 4409 ?
    "this account is connected elsewhere" : "the connection closed"); };
};
const send = msg => ws.send(JSON.stringify(msg));
function receive(m) {
  if (m.op === "welcome") { status(`signed in as ${m.bot}; waiting for an opponent`);
    send({op: "join", seats: [$("seat").value]}); }
  else if (m.op === "start") {
    start = m; known = Array(m.rows * m.cols).fill("?");
    send({op: "leave"});  // one game: then no other
    status(`game ${m.game}: you are the ${m.seat} seat (${m.mark}) against ${m.opponent}`);
  }
  else if (m.op === "turn") { turn = m; draw(); }
  else if (m.op === "over") {
    over = true; turn = null; draw();
    const r = $("result"); r.dataset.result = m.result; r.dataset.game = m.game; r.textContent = "";
    r.append(`You ${m.result === "draw" ? "drew" : m.result === "win" ? "won" : "lost"} (${m.reason}` +
             (m.error ? `: ${m.error}` : "") + "). ");
    const a = document.createElement("a"); a.href = `/games/${m.game}`; a.textContent = "replay the game"; r.append(a);
    ws.close();
  }
  else if (m.op === "error") status(`refused: ${m.message}`);
}
// What the seat sees: a sighted seat the board; a blind seat its own marks and the marks its
// windows showed (the window's cells as they are now), every other cell unknown.
function draw() {
  const cells = start.rows * start.cols, board = $("board"), t = turn;
  if (t && t.window !== undefined) {  // a cell seen empty before may have been taken since
    known = known.map(ch => ch === "." ? "?" : ch); t.window.forEach((c, i) => { known[c] = t.shows[i]; }); }
  const view = t && t.board !== undefined ? t.board.split("") : known;
  const allowed = new Set(t && t.act === "move" ? t.allowed : []), win = new Set(t && t.window ? t.window : []);
  board.textContent = ""; board.style.gridTemplateColumns = `repeat(${start.cols}, 48px)`;
  board.dataset.ply = t ? t.ply : "";
  for (let c = 0; c < cells; c++) {
    const ch = view[c], b = document.createElement(allowed.has(c) ? "button" : "div");
    b.className = "sq" + (ch === "?" ? " hidden" : "") + (win.has(c) ? " win" : "") +
      (allowed.has(c) ? " allowed" : "");
    b.textContent = ch === "." ? "" : ch; if (ch === "X" || ch === "O") b.classList.add(ch);
    b.dataset.cell = c;
    if (allowed.has(c)) b.onclick = () => move(c);
    board.appendChild(b);
  }
  const places = $("placements"); places.textContent = "";
  if (t && t.act === "sense") {
    status("choose where to look");
    start.placements.forEach((cellsOf, p) => { const b = document.createElement("button");
      b.textContent = `window ${cellsOf.join(",")}`; b.dataset.placement = p;
      b.onclick = () => { turn = null; draw(); send({op: "sense", game: t.game, ply: t.ply, placement: p}); };
      places.appendChild(b); });
  } else if (t) status(`your move (game ${t.game}, ply ${t.ply})`);
  else if (!over) status("the opponent is to move");
}
function move(cell) {
  const t = turn; turn = null;
  if (t.window !== undefined && known[cell] !== "X" && known[cell] !== "O") known[cell] = start.mark;
  draw(); send({op: "move", game: t.game, ply: t.ply, cell});
}
</script></body></html>
"""


__all__ = ["bot_page", "play_page"]
