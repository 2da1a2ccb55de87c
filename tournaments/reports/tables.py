"""Tournament tables: the crosstable and standings, as rows for the terminal, files and pages.

:func:`summarize` turns stored games into the ``results.json`` structure; everything else only
formats that structure, so every output shows the same numbers (:mod:`tournaments.reports.report`
writes the files, :mod:`tournaments.reports.html` the page).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from rbt_arena.rules.game import SETTINGS, Game, Outcome
from tournaments.statistics.stats import fit_elo, wilson


def summarize(tallies: dict[tuple[str, str], dict[Outcome, int]], pairs: Sequence[tuple[str, str]],
              config: dict[str, Any]) -> dict[str, Any]:
    """The results of a tournament from how many of each pairing's games ended in each outcome
    (:meth:`tournaments.storage.store.Store.tallies`).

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
    corner = "blind_0 \\ blind_1" if results.get("config", {}).get("both_blind") else "blind \\ sighted"
    table = [[corner, *cols]]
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


def title(results: dict[str, Any]) -> str:
    """``paper: window 2x2, 100 games per pairing, seed 0, 1600 games``; a ladder's (whose games
    are not per pairing, and whose seeds are its server's): ``ladder: window 2x2, 104 games since
    2026-12-22 07:40 UTC``."""
    c = results["config"]
    game = Game.from_dict({key: c[key] for key in SETTINGS if key in c})
    if c.get("ladder"):
        since = f" since {c['since'][:16]} UTC" if c.get("since") else ""
        return f"{c['name']}: {game.describe()}, {results['games']} games{since}"
    return f"{c['name']}: {game.describe()}, {c['games']} games per pairing, seed {c['seed']}, {results['games']} games"


def seat_note(results: dict[str, Any]) -> str:
    """One line on why the standings' order is not the win rates' order: the fit rates each game
    against the seat it was played in."""
    first, second = ("blind_0", "blind_1") if results["config"].get("both_blind") else ("blind", "sighted")
    adv = results["blind_advantage"]["elo"]
    return (f"Ranked by Elo, not by win rate: each game counts against the seat it was played in (here {first} "
            f"is worth {adv:+.0f} Elo against {second}), so a bot that wins few games in the harder seat can rank "
            f"above one that wins many in the easier.")


def print_tables(results: dict[str, Any], console: Any) -> None:
    """Rich tables: the crosstable, then the standings."""
    from rich.table import Table

    cross = crosstable_rows(results)
    console.print(f"[bold]{title(results)}[/bold]")
    named = "blind_0" if results["config"].get("both_blind") else "blind"
    t = Table(title=f"Crosstable: {named} W-D-L and {named} score", title_justify="left")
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
    seat = "first-seat (blind_0)" if results["config"].get("both_blind") else "blind-seat"
    console.print(f"{seat} term: {adv['elo']:+.0f} ± {1.96 * adv['elo_se']:.0f} Elo")


def markdown(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


