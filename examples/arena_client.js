// A minimal arena client in JavaScript: a bot that plays random allowed moves on an `rbt serve`
// server, to show that a bot needs only a WebSocket and JSON (the protocol: docs/server.md).
//
//   node examples/arena_client.js ws://127.0.0.1:8000 TOKEN [GAMES] [SEATS]
//
// Node 22 and later have a WebSocket client built in; Node 20 and 21 need the flag
// --experimental-websocket (node --experimental-websocket examples/arena_client.js ...).
// It prints one line per game ("game 17: win (win)") and exits 0 after GAMES games (default 1);
// SEATS is "blind", "sighted" or "blind,sighted" (the default).
"use strict";

const [url, token, games = "1", seats = "blind,sighted"] = process.argv.slice(2);
if (!url || !token || typeof WebSocket !== "function") {
  console.error(typeof WebSocket !== "function"
    ? "this Node.js has no WebSocket client: use Node 22+, or node --experimental-websocket"
    : "usage: node arena_client.js ws://HOST:PORT TOKEN [GAMES] [SEATS]");
  process.exit(2);
}
const wanted = Number(games);
const pick = list => list[Math.floor(Math.random() * list.length)];
const ws = new WebSocket(url.replace(/\/$/, "") + "/bot");
const send = msg => ws.send(JSON.stringify(msg));
let started = 0, played = 0, placements = 0;

ws.onopen = () => send({op: "auth", token});
ws.onmessage = event => {
  const m = JSON.parse(event.data);
  if (m.op === "welcome") send({op: "join", seats: seats.split(",")});
  else if (m.op === "start") {
    started += 1;
    placements = m.placements ? m.placements.length : 0;
    if (started === wanted) send({op: "leave"});  // this game is the last: finish it, get no other
  } else if (m.op === "turn") {
    if (m.act === "sense") send({op: "sense", game: m.game, ply: m.ply, placement: Math.floor(Math.random() * placements)});
    else send({op: "move", game: m.game, ply: m.ply, cell: pick(m.allowed)});
  } else if (m.op === "over") {
    played += 1;
    console.log(`game ${m.game}: ${m.result} (${m.reason})`);
    if (played === wanted) ws.close();
  } else if (m.op === "error") {
    console.error(`server: ${m.code}: ${m.message}`);
    if (m.code === "unauthorized") process.exitCode = 2;
  }
};
ws.onclose = () => process.exit(process.exitCode ?? (played === wanted ? 0 : 1));
