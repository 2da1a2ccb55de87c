"""A tournament's files: ``results.json``, the tables as CSV and Markdown, ``report.html`` and
the crosstable's heat map (the rows are :mod:`tournaments.reports.tables`').
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

from tournaments.reports import html
from tournaments.reports.figures import pyplot
from tournaments.reports.tables import (
    STANDINGS_HEADER,
    _cell,
    _columns,
    crosstable_rows,
    markdown,
    standings_rows,
    title,
)


def write_outputs(results: dict[str, Any], out: Path, games: list[dict[str, Any]] | None = None) -> list[Path]:
    """``results.json``, ``standings.csv``, ``crosstable.csv``, ``report.md``, with ``games``
    (stored games, :meth:`tournaments.storage.store.Store.games`) ``report.html`` and, with matplotlib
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
        f"# {title(results)}\n\n## Crosstable\n\nRows: blind bot; columns: sighted bot; "
        f"cells: blind wins-draws-losses and blind score.\n\n"
        + markdown(crosstable_rows(results)[0], crosstable_rows(results)[1:])
        + "\n\n## Standings\n\nSelf-play games are left out of the standings. Elo: a Bradley–Terry "
        "fit with a blind-seat term; ± is a 95 % interval.\n\n"
        + markdown(STANDINGS_HEADER, standings_rows(results))
        + f"\n\nBlind-seat term: {adv['elo']:+.0f} ± {1.96 * adv['elo_se']:.0f} Elo.\n"
    )
    if games is not None:
        written.append(html.write(results, games, out / "report.html"))
    png = _heatmap(results, out / "crosstable.png")
    return written + ([png] if png else [])


def _heatmap(results: dict[str, Any], path: Path) -> Path | None:
    try:
        plt = pyplot()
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
    ax.set_title(title(results), fontsize=9)
    fig.savefig(path, dpi=120, bbox_inches="tight")  # room for long bot names
    plt.close(fig)
    return path
