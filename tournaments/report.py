"""Tournament tables: the crosstable and standings, for the terminal and for files.

:func:`summarize` turns stored games into the ``results.json`` structure; everything else only
formats that structure, so every output shows the same numbers.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rbt_arena.game import Game, Outcome
from tournaments.stats import fit_elo, wilson


def summarize(tallies: dict[tuple[str, str], dict[Outcome, int]], pairs: Sequence[tuple[str, str]],
              config: dict[str, Any]) -> dict[str, Any]:
    """The results of a tournament from how many of each pairing's games ended in each outcome
    (:meth:`tournaments.store.Store.tallies`).

    Standings leave out self-play games (a bot meeting itself), which count only in the crosstable
    and in the blind-seat term of the rating.
    """
    bots = list(dict.fromkeys([b for p in pairs for b in p]))
    per_bot: dict[str, dict[str, Any]] = {
        b: {"bot": b, "games": 0, "wins": 0, "draws": 0, "losses": 0, "illegal": 0, "forfeits": 0} for b in bots}
    pairings: list[dict[str, Any]] = []
    for blind, sighted in pairs:
        n = tallies.get((blind, sighted), {})

        def count(*outcomes: Outcome, n: dict[Outcome, int] = n) -> int:
            return sum(n.get(o, 0) for o in outcomes)
        blind_wins = count(Outcome.BLIND_WINS, Outcome.SIGHTED_ILLEGAL, Outcome.SIGHTED_FORFEITS)
        sighted_wins = count(Outcome.SIGHTED_WINS, Outcome.BLIND_ILLEGAL, Outcome.BLIND_FORFEITS)
        draws = count(Outcome.DRAW)
        games = blind_wins + sighted_wins + draws
        pairings.append({"blind": blind, "sighted": sighted, "games": games, "blind_wins": blind_wins,
                         "draws": draws, "sighted_wins": sighted_wins,
                         "illegal": count(Outcome.BLIND_ILLEGAL, Outcome.SIGHTED_ILLEGAL),
                         "forfeits": count(Outcome.BLIND_FORFEITS, Outcome.SIGHTED_FORFEITS),
                         "blind_score": (blind_wins + draws / 2) / games if games else 0.0})
        if blind == sighted:
            continue
        for bot, won, lost, illegal, forfeit in (
                (blind, blind_wins, sighted_wins, Outcome.BLIND_ILLEGAL, Outcome.BLIND_FORFEITS),
                (sighted, sighted_wins, blind_wins, Outcome.SIGHTED_ILLEGAL, Outcome.SIGHTED_FORFEITS)):
            row = per_bot[bot]
            row["games"] += games
            row["wins"] += won
            row["draws"] += draws
            row["losses"] += lost
            row["illegal"] += count(illegal)
            row["forfeits"] += count(forfeit)
    fit = fit_elo([(c["blind"], c["sighted"], c["games"], c["blind_score"] * c["games"]) for c in pairings], bots)
    standings = []
    for b in bots:
        row = per_bot[b]
        n_games = row["games"]
        row["win_rate"] = row["wins"] / n_games if n_games else 0.0
        row["win_rate_ci95"] = list(wilson(row["wins"], n_games))
        row["score"] = row["wins"] + row["draws"] / 2
        row["elo"], row["elo_se"] = fit.elo[b], fit.elo_se[b]
        standings.append(row)
    standings.sort(key=lambda r: (-r["elo"], r["bot"]))
    return {
        "config": config,
        "pairings": pairings,
        "standings": standings,
        "blind_advantage": {"elo": fit.blind_advantage, "elo_se": fit.blind_advantage_se},
        "games": sum(c["games"] for c in pairings),
    }


def _columns(results: dict[str, Any]) -> tuple[list[str], list[str]]:
    rows = list(dict.fromkeys(p["blind"] for p in results["pairings"]))
    cols = list(dict.fromkeys(p["sighted"] for p in results["pairings"]))
    return rows, cols


def _cell(p: dict[str, Any]) -> str:
    return f"{p['blind_wins']}-{p['draws']}-{p['sighted_wins']} {100 * p['blind_score']:.0f}%"


def crosstable_rows(results: dict[str, Any]) -> list[list[str]]:
    """Header and rows: blind bots down, sighted bots across, blind W-D-L and score."""
    rows, cols = _columns(results)
    cells = {(p["blind"], p["sighted"]): p for p in results["pairings"]}
    table = [["blind \\ sighted", *cols]]
    for b in rows:
        table.append([b, *(_cell(cells[(b, s)]) if (b, s) in cells else "" for s in cols)])
    return table


STANDINGS_HEADER = ["#", "bot", "Elo", "±", "games", "W", "D", "L", "illegal", "forfeit",
                    "win rate [95% CI]", "score"]


def standings_rows(results: dict[str, Any]) -> list[list[str]]:
    out = []
    for rank, r in enumerate(results["standings"], 1):
        lo, hi = r["win_rate_ci95"]
        out.append([str(rank), r["bot"], f"{r['elo']:.0f}", f"{1.96 * r['elo_se']:.0f}", str(r["games"]),
                    str(r["wins"]), str(r["draws"]), str(r["losses"]), str(r["illegal"]), str(r["forfeits"]),
                    f"{r['win_rate']:.3f} [{lo:.3f}, {hi:.3f}]", f"{r['score']:g}"])
    return out


def _title(results: dict[str, Any]) -> str:
    c = results["config"]
    game = Game.from_dict({key: c[key] for key in ("window", "rotate", "blind_first", "board", "k")})
    return f"{c['name']}: {game.describe()}, {c['games']} games per pairing, seed {c['seed']}, {results['games']} games"


def print_tables(results: dict[str, Any], console: Any) -> None:
    """Rich tables: the crosstable, then the standings."""
    from rich.table import Table

    cross = crosstable_rows(results)
    console.print(f"[bold]{_title(results)}[/bold]")
    t = Table(title="Crosstable: blind W-D-L and blind score", title_justify="left")
    for i, head in enumerate(cross[0]):
        t.add_column(head, justify="left" if i == 0 else "right", overflow="fold")
    for row in cross[1:]:
        t.add_row(*row)
    console.print(t)
    s = Table(title="Standings (self-play excluded; Elo ± is a 95% interval)", title_justify="left")
    for head in STANDINGS_HEADER:
        s.add_column(head, justify="left" if head == "bot" else "right",
                     no_wrap=head != "bot", overflow="fold")
    for row in standings_rows(results):
        s.add_row(*row)
    console.print(s)
    adv = results["blind_advantage"]
    console.print(f"blind-seat term: {adv['elo']:+.0f} ± {1.96 * adv['elo_se']:.0f} Elo")


def _markdown(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def write_outputs(results: dict[str, Any], out: Path, games: list[dict[str, Any]] | None = None) -> list[Path]:
    """``results.json``, ``standings.csv``, ``crosstable.csv``, ``report.md``, with ``games``
    (stored games, :meth:`tournaments.store.Store.games`) ``report.html`` and, with matplotlib
    installed, ``crosstable.png``. Returns the paths written."""
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "results.json", out / "standings.csv", out / "crosstable.csv", out / "report.md"]
    written[0].write_text(json.dumps(results, indent=2) + "\n")
    keys = ["bot", "games", "wins", "draws", "losses", "illegal", "forfeits", "win_rate", "win_rate_ci95",
            "score", "elo", "elo_se"]
    with written[1].open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys[:9] + ["win_rate_lo", "win_rate_hi"] + keys[9:])
        for r in results["standings"]:
            w.writerow([r[k] for k in keys[:8]] + [f"{r['win_rate']:.6f}"] + [f"{v:.6f}" for v in r["win_rate_ci95"]]
                       + [r["score"], f"{r['elo']:.2f}", f"{r['elo_se']:.2f}"])
    with written[2].open("w", newline="") as fh:
        csv.writer(fh).writerows(crosstable_rows(results))
    adv = results["blind_advantage"]
    written[3].write_text(
        f"# {_title(results)}\n\n## Crosstable\n\nRows: blind bot; columns: sighted bot; "
        f"cells: blind wins-draws-losses and blind score.\n\n"
        + _markdown(crosstable_rows(results)[0], crosstable_rows(results)[1:])
        + "\n\n## Standings\n\nSelf-play games are left out of the standings. Elo: a Bradley–Terry "
        "fit with a blind-seat term; ± is a 95 % interval.\n\n"
        + _markdown(STANDINGS_HEADER, standings_rows(results))
        + f"\n\nBlind-seat term: {adv['elo']:+.0f} ± {1.96 * adv['elo_se']:.0f} Elo.\n"
    )
    if games is not None:
        from tournaments import html

        written.append(html.write(results, games, out / "report.html"))
    png = _heatmap(results, out / "crosstable.png")
    return written + ([png] if png else [])


def _heatmap(results: dict[str, Any], path: Path) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    rows, cols = _columns(results)
    cells = {(p["blind"], p["sighted"]): p for p in results["pairings"]}
    grid = [[cells[(b, s)]["blind_score"] if (b, s) in cells else float("nan") for s in cols] for b in rows]
    fig, ax = plt.subplots(figsize=(1.6 + 1.4 * len(cols), 1.0 + 0.6 * len(rows)))
    im = ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
    ax.set_xticks(range(len(cols)), cols, rotation=20, ha="right")
    ax.set_yticks(range(len(rows)), rows)
    ax.set_xlabel("sighted")
    ax.set_ylabel("blind")
    for i, b in enumerate(rows):
        for j, s in enumerate(cols):
            if (b, s) in cells:
                ax.text(j, i, _cell(cells[(b, s)]), ha="center", va="center", fontsize=8)
    fig.colorbar(im, ax=ax, label="blind score")
    ax.set_title(_title(results), fontsize=9)
    fig.savefig(path, dpi=120, bbox_inches="tight")  # room for long bot names
    plt.close(fig)
    return path
