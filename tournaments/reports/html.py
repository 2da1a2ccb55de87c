"""``report.html``: a tournament's report as one self-contained page, with a replay viewer.

The page holds its data as JSON and its script inline: nothing is fetched, from the network or
anywhere else. It shows the crosstable and standings of ``report.md``; a crosstable cell opens
that pairing's games (the first :data:`PER_PAIRING` of each), and a game opens the viewer: the
board before each ply, the window the blind seat was shown, what it knows, its exact belief
(uniform opponent model: size, and the most probable boards) and the move with its result.
Keys: ← and → step, Home and End jump. Boards of equal probability are listed by their text. Boards and what the blind seat knows are computed by the
page from the moves and windows; beliefs, which would cost the page an engine, are embedded.

    >>> "<script" not in _json({"x": "</script><script>"})
    True
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from rbt_arena.rules.game import SETTINGS, Game, Seat, replay
from tournaments.reports import tables

PER_PAIRING = 100
"""Games of each pairing the page holds (the first, by index)."""
TOP = 5
"""Boards of each belief the page lists."""


def _json(data: Any) -> str:
    """JSON that is safe inside a <script> element."""
    return json.dumps(data, separators=(",", ":")).replace("<", "\\u003c").replace(">", "\\u003e")


def game_data(games: list[dict[str, Any]], game: Game) -> list[dict[str, Any]]:
    """The records the page embeds: each stored game, with the blind seat's belief at each of its
    plies (on the 3x3 board)."""
    from rbt_arena.belief.nodes import tracker
    from rbt_arena.rules.positions import POSITIONS, board_to_text
    from tournaments.reports.replay import deciding

    track = tracker("uniform", game.blind_first) if game.is_classic and not game.both_blind else None
    out = []
    for g in games:
        beliefs: dict[str, Any] = {}
        if track is not None:
            try:
                for state in replay(game, g["moves"], g["windows"]):
                    if deciding(state):
                        belief = track.belief(state.blind_history())
                        boards = [(board_to_text(*POSITIONS[int(s)]), float(q)) for s, q in zip(belief.states, belief.probs)]
                        boards.sort(key=lambda bq: (-round(bq[1], 9), bq[0]))  # ties by the board's text
                        beliefs[str(len(state.moves) + 1)] = {"size": len(belief),
                                                              "top": [[b, round(q, 6)] for b, q in boards[:TOP]]}
            except ValueError:  # a record that stops mid-turn (a forfeit): no belief past it
                pass
        out.append({"id": g["id"], "blind": g["blind"], "sighted": g["sighted"], "index": g["game_index"],
                    "seed": str(g["seed"]), "moves": g["moves"], "windows": g["windows"], "reason": g["reason"],
                    "winner": g["winner"], "blind_return": g["blind_return"], "error": g["error"],
                    "beliefs": beliefs})
    return out


def write(results: dict[str, Any], games: list[dict[str, Any]], path: Path) -> Path:
    """Write the page for ``results`` (``results.json``'s content) and stored ``games``."""
    path.write_text(page(results, games))
    return path


def page(results: dict[str, Any], games: list[dict[str, Any]], open_game: int | None = None,
         bot_links: bool = False) -> str:
    """The page for ``results`` and stored ``games``, as text (``write`` saves it; the arena's
    server serves it as its leaderboard). ``open_game``: the page of that one game (its viewer
    open, the tables hidden); ``bot_links``: bot names link to ``/bots/NAME`` (the arena's pages)."""
    config = results["config"]
    game = Game.from_dict({k: config[k] for k in SETTINGS if k in config})
    title = tables.title(results)
    names = {"blind": "blind_0", "sighted": "blind_1"} if game.both_blind else {"blind": "blind", "sighted": "sighted"}
    data = {"title": title, "blind_mark": game.mark(Seat.BLIND), "sighted_mark": game.mark(Seat.SIGHTED),
            "both_blind": game.both_blind, "chosen": game.chosen, "names": names,
            "rows": game.rows, "cols": game.cols, "crosstable": tables.crosstable_rows(results),
            "pairings": [{"blind": p["blind"], "sighted": p["sighted"]} for p in results["pairings"]],
            "standings_header": tables.STANDINGS_HEADER, "standings": tables.standings_rows(results),
            "seat_note": tables.seat_note(results),
            "per_pairing": PER_PAIRING, "games": game_data(games, game), "open": open_game, "bot_links": bot_links}
    return _PAGE.replace("__DATA__", _json(data)).replace("__TITLE__", _escape(title))


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>__TITLE__</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222;max-width:1100px}
table{border-collapse:collapse;margin:.5em 0 1.5em}th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}
th:first-child,td:first-child{text-align:left}#standings td:nth-child(2){text-align:left}th{background:#f3f3f3}
td.cell button{font:inherit;border:0;background:none;color:#0645ad;cursor:pointer;text-decoration:underline}
#pairing ul{list-style:none;padding:0;display:flex;flex-wrap:wrap;gap:.3em}
#pairing button{font:12px monospace;padding:.2em .5em;cursor:pointer}
#pairing button.sel{background:#ffe9a8}
.grids{display:flex;gap:2em;align-items:flex-start}
.grid{display:grid;gap:2px;margin-top:.3em}
.sq{width:38px;height:38px;display:flex;align-items:center;justify-content:center;font:bold 22px monospace;
border:1px solid #999;background:#fff}
.sq.win{background:#fff1b8}.sq.hidden{background:#ddd;color:#777}.sq.last{outline:3px solid #6a6}
.X{color:#2851c8}.O{color:#c83232}
#belief ol{font:13px monospace;padding-left:1.5em;margin:.3em 0}
#controls button{font:inherit;margin-right:.3em}
.muted{color:#777}
</style></head><body>
<h1 id="title"></h1>
<section id="ladder"><h2>Crosstable</h2><p class="muted">Rows: blind bot; columns: sighted bot; cells: blind wins-draws-losses and
blind score. Click a cell for its games.</p><table id="crosstable"></table>
<h2>Standings</h2><p class="muted">Self-play games are left out. Elo: a Bradley–Terry fit with a blind-seat
term; ± is a 95 % interval.</p><p id="seat-note"></p><table id="standings"></table></section>
<section id="pairing" hidden><h2 id="pairing-title"></h2><p class="muted" id="pairing-note"></p><ul id="games"></ul></section>
<section id="viewer" hidden>
<h2 id="game-title"></h2>
<div id="controls"><button id="first">Home</button><button id="prev">← back</button>
<button id="next">forward →</button><button id="last">End</button> <span id="ply-label"></span></div>
<div class="grids">
<div><b>board before the move</b><div id="board" class="grid"></div></div>
<div><b id="knows-title">the blind seat knows</b><div id="knows" class="grid"></div></div>
<div id="belief"><b>belief</b> <span id="belief-size"></span><ol id="belief-top"></ol></div>
</div>
<p id="move"></p><p id="window"></p><p id="outcome"></p>
<p class="muted" id="moves"></p>
</section>
<script id="data" type="application/json">__DATA__</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
if (D.both_blind) document.getElementById("knows-title").textContent = "what the seat to move knows";
const $ = id => document.getElementById(id);
const el = (tag, text, cls) => { const e = document.createElement(tag); if (text !== undefined) e.textContent = text;
  if (cls) e.className = cls; return e; };
$("title").textContent = D.title;
function table(t, header, rows, cellFor) {
  const head = el("tr"); header.forEach(h => head.appendChild(el("th", h))); t.appendChild(head);
  rows.forEach((r, i) => { const tr = el("tr"); r.forEach((v, j) => tr.appendChild(cellFor ? cellFor(i, j, v) : el("td", v)));
    t.appendChild(tr); });
}
const X = D.crosstable;
table($("crosstable"), X[0], X.slice(1), (i, j, v) => {
  if (j === 0 || v === "") return el(j === 0 ? "th" : "td", v);
  const td = el("td", undefined, "cell"), b = el("button", v);
  td.dataset.blind = X[i + 1][0]; td.dataset.sighted = X[0][j]; b.onclick = () => openPairing(td.dataset.blind, td.dataset.sighted);
  td.appendChild(b); return td;
});
$("seat-note").textContent = D.seat_note;
table($("standings"), D.standings_header, D.standings, (i, j, v) => {
  if (j !== 1 || !D.bot_links) return el("td", v);
  const td = el("td"), a = el("a", v); a.href = "/bots/" + encodeURIComponent(v); td.appendChild(a); return td;
});
let current = null, ply = 1;
function openPairing(blind, sighted) {
  const games = D.games.filter(g => g.blind === blind && g.sighted === sighted);
  $("pairing").hidden = false;
  $("pairing-title").textContent = `${blind} (blind) vs ${sighted} (sighted)`;
  $("pairing-note").textContent = `${games.length} games here (the first ${D.per_pairing} of each pairing)`;
  const ul = $("games"); ul.textContent = "";
  games.forEach(g => { const li = el("li"), b = el("button", `#${g.index} ${resultText(g)}`);
    b.className = "game"; b.dataset.id = g.id; b.onclick = () => openGame(g.id); li.appendChild(b); ul.appendChild(li); });
}
function resultText(g) { return g.blind_return > 0 ? "1-0" : g.blind_return < 0 ? "0-1" : (g.reason ? "½" : "?"); }
function openGame(id) {
  current = D.games.find(g => g.id === id); ply = 1;
  document.querySelectorAll("#games button").forEach(b => b.classList.toggle("sel", Number(b.dataset.id) === id));
  $("viewer").hidden = false;
  $("game-title").textContent = `game ${current.id}: ${current.blind} (blind, ${D.blind_mark}) vs ${current.sighted} ` +
    `(${D.names.sighted}, ${D.sighted_mark}), index ${current.index}, seed ${current.seed}`;
  $("moves").textContent = "moves: " + current.moves.join(" ") + " · windows: " + current.windows.map(w => w.join(",")).join(" | ");
  show();
}
// The game up to ply n: the board before move n, whose move it is, and what the blind seat (both
// blind: the seat to move) knows. Every blind turn has a window, in order.
function replay(g, n) {
  const cells = D.rows * D.cols, board = Array(cells).fill(".");
  const known = { blind: Array(cells).fill("?"), sighted: Array(cells).fill("?") };
  const blind = s => s === "blind" || D.both_blind;
  const first = D.blind_mark === "X" ? "blind" : "sighted";
  let seat = first, w = -1;
  for (let k = 0; k < n; k++) {
    const mover = seat;
    if (blind(mover)) { w += 1; for (const c of g.windows[w]) if (board[c] !== ".") known[mover][c] = board[c]; }
    if (k === n - 1) return { board, known: known[blind(mover) ? mover : "blind"], mover,
                              window: blind(mover) ? g.windows[w] : null };
    const mark = mover === "blind" ? D.blind_mark : D.sighted_mark, cell = g.moves[k];
    if (board[cell] === ".") board[cell] = mark;
    if (blind(mover)) known[mover][cell] = mark;
    seat = mover === "blind" ? "sighted" : "blind";
  }
  return { board, known: known.blind, mover: seat, window: null };
}
function grid(node, text, classes) {
  node.textContent = ""; node.style.gridTemplateColumns = `repeat(${D.cols}, 38px)`;
  text.forEach((ch, c) => { const s = el("div", ch === "." ? "" : ch, "sq " + (classes[c] || ""));
    if (ch === "X" || ch === "O") s.classList.add(ch); s.dataset.cell = c; node.appendChild(s); });
}
function show() {
  const g = current, n = g.moves.length, r = replay(g, ply), move = g.moves[ply - 1];
  const win = new Set(r.window || []);
  grid($("board"), r.board, r.board.map((_, c) => (win.has(c) ? "win" : "") + (c === move ? " last" : "")));
  grid($("knows"), r.known, r.known.map(ch => ch === "?" ? "hidden" : ""));
  $("ply-label").textContent = `ply ${ply} of ${n}`;
  $("ply-label").dataset.ply = ply;
  $("move").textContent = `${D.names[r.mover]} (${r.mover === "blind" ? D.blind_mark : D.sighted_mark}) plays ${move}`;
  $("move").dataset.move = move;
  $("window").textContent = r.window ? `${D.chosen ? "chosen window" : "window"} at ${r.window.join(",")}` : "";
  const b = g.beliefs[String(ply)], top = $("belief-top"); top.textContent = "";
  $("belief").hidden = !b;
  if (b) { $("belief-size").textContent = `${b.size} board${b.size === 1 ? "" : "s"}`; $("belief-size").dataset.size = b.size;
    b.top.forEach(([board, p]) => { const li = el("li", `${board} ${p.toFixed(3)}`); li.dataset.board = board; top.appendChild(li); }); }
  $("outcome").textContent = ply === n ? `result: ${g.reason || "unfinished"}${g.winner ? ", " + g.winner + " wins" : ""}` +
    (g.error ? ` (${g.error})` : "") : "";
}
function step(to) { if (!current) return; ply = Math.max(1, Math.min(current.moves.length, to)); show(); }
$("first").onclick = () => step(1); $("prev").onclick = () => step(ply - 1);
$("next").onclick = () => step(ply + 1); $("last").onclick = () => step(Infinity);
if (D.open !== null) { $("ladder").hidden = true; openGame(D.open); }
document.addEventListener("keydown", e => {
  const to = { ArrowLeft: ply - 1, ArrowRight: ply + 1, Home: 1, End: Infinity }[e.key];
  if (to !== undefined && current) { e.preventDefault(); step(to); }
});
</script></body></html>
"""


__all__ = ["PER_PAIRING", "game_data", "write"]
