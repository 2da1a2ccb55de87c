"""The paper's Table, Fig. 2 and Fig. 3 and a Fig. 1-style belief (``rbt reproduce``).

For every paper window and policy against the uniform-random sighted bot: Monte Carlo over N
seeded episodes (the paper used 1000), the exact expected return, and the paper's number.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

import bots
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.game import Game, size_text
from tournaments.reports.figures import belief_strip, pyplot
from tournaments.statistics.stats import mean_ci
from tournaments.studies.experiments import StepMetrics, monte_carlo_many, paper_metrics

WINDOWS = [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)]
POLICIES = ["qmix", "maxbelief", "maxbelief:ties=sample"]
BEYOND = ["optimal"]  # the Bayes-optimal blind bot (off with --no-optimal; solves in ≈ 3 s the first time)
OPPONENT = "random"
# The paper's Table (average returns ± 95 % CI over 1000 episodes): Q-mixture, alternative policy.
PAPER = {
    "1x1": ((0.215, 0.06), (-0.197, 0.06)),
    "2x1": ((0.316, 0.06), (0.019, 0.06)),
    "2x2": ((0.532, 0.06), (0.279, 0.06)),
    "3x1": ((0.592, 0.06), (0.2, 0.06)),
    "3x2": ((0.813, 0.05), (0.632, 0.05)),
}
COLUMNS = ["window", "policy", "episodes", "mc_mean", "mc_ci95", "exact", "exact_win", "exact_draw",
           "exact_loss", "exact_illegal", "paper", "paper_ci95"]


def paper_value(window: str, policy: str) -> tuple[float, float] | tuple[str, str]:
    """The paper's number for a policy: Q-mixture column for qmix, alternative for maxbelief;
    ``("n/a", "n/a")`` for a policy the paper did not run."""
    name = policy.split(":")[0]
    if name not in ("qmix", "maxbelief"):
        return "n/a", "n/a"
    return PAPER[window][0 if name == "qmix" else 1]


def _paper_text(r: dict[str, Any]) -> str:
    return "—" if r["paper"] == "n/a" else f"{r['paper']:+.3f} ± {r['paper_ci95']:.2f}"


def exact_value(policy: str, game: Game) -> dict[str, float]:
    """The exact evaluation of ``policy`` against the sighted opponent (run in a worker)."""
    return evaluate(as_blind_policy(bots.load(policy)), bots.load(OPPONENT), game).to_dict()


def _solve(policy: str, game: Game) -> None:
    bots.load(policy).prepare(game)  # solves and fills the disk cache


def _solve_ahead(policies: list[str], rotate: bool, jobs: int) -> None:
    """Solve the optimal bots' tables in parallel; later runs load them from the disk cache."""
    if policies:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for future in [pool.submit(_solve, p, Game(w, rotate)) for w in WINDOWS for p in policies]:
                future.result()


def steps(episodes: int, policies: list[str]) -> int:
    """The number of steps :func:`run_experiments` reports to ``advance``."""
    return len(WINDOWS) * len(policies) * (episodes + 1)


def run_experiments(episodes: int, seed: int, rotate: bool, jobs: int, policies: list[str] | None = None,
                    advance: Callable[[int], None] | None = None) -> tuple[list[dict[str, Any]], dict[str, list]]:
    """The table rows, and the Monte Carlo games of each (window, policy) for the figures;
    ``advance(n)`` is told of each ``n`` steps done (see :func:`steps`)."""
    policies = policies or POLICIES
    advance = advance or (lambda n: None)
    combos = [(w, p) for w in WINDOWS for p in policies]
    _solve_ahead([p for p in policies if p.split(":")[0] == "optimal"], rotate, jobs)
    games = {}
    for window in WINDOWS:  # one run of the workers per window, all policies in it
        played = monte_carlo_many(policies, OPPONENT, Game(window, rotate), episodes, seed, jobs=jobs, on_done=advance)
        games.update({(window, policy): rows for policy, rows in played.items()})
    exact = {}
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        # Small windows and sampled tie-breaks have the most information states: start them first.
        # (The optimal bot's tables were solved and cached on disk by _solve_ahead.)
        order = sorted(combos, key=lambda c: (c[0][0] * c[0][1], "sample" not in c[1]))
        futures = {pool.submit(exact_value, p, Game(w, rotate)): (w, p) for w, p in order}
        for future in as_completed(futures):
            exact[futures[future]] = future.result()
            advance(1)
    rows = []
    for window, policy in combos:
        w = size_text(window)
        mean, half = mean_ci([g["blind_return"] for g in games[(window, policy)]])
        ev = exact[(window, policy)]
        paper, paper_ci = paper_value(w, policy)
        rows.append({"window": w, "policy": policy, "episodes": episodes, "mc_mean": mean, "mc_ci95": half,
                     "exact": ev["expected_return"], "exact_win": ev["win"], "exact_draw": ev["draw"],
                     "exact_loss": ev["loss"], "exact_illegal": ev["illegal"], "paper": paper,
                     "paper_ci95": paper_ci})
    return rows, {f"{size_text(w)}|{p}": g for (w, p), g in games.items()}


def write_table(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    csv_path, md_path = out / "table.csv", out / "table.md"
    with csv_path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (f"{v:.12g}" if isinstance(v, float) else v) for k, v in r.items()})
    lines = ["| window | policy | Monte Carlo (N={}) | exact | paper |".format(rows[0]["episodes"]),
             "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['window']} | `{r['policy']}` | {r['mc_mean']:+.3f} ± {r['mc_ci95']:.3f} | "
                     f"{r['exact']:+.3f} | {_paper_text(r)} |")
    md_path.write_text("\n".join(lines) + "\n")
    return [csv_path, md_path]


def print_table(rows: list[dict[str, Any]], console: Console) -> None:
    t = Table(title=f"Average blind return against {OPPONENT} (mean ± 95% CI)", title_justify="left")
    for head in ("window", "policy", f"Monte Carlo (N={rows[0]['episodes']})", "exact", "paper"):
        t.add_column(head, justify="left" if head in ("window", "policy") else "right")
    for r in rows:
        t.add_row(r["window"], r["policy"], f"{r['mc_mean']:+.3f} ± {r['mc_ci95']:.3f}", f"{r['exact']:+.3f}",
                  _paper_text(r))
    console.print(t)


def plot_returns(rows: list[dict[str, Any]], path: Path) -> Path:
    """Fig. 2: returns against window, Monte Carlo with error bars, exact and paper marked."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    labels = [size_text(w) for w in WINDOWS]
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    for k, policy in enumerate(policies):
        mine = [next(r for r in rows if r["policy"] == policy and r["window"] == w) for w in labels]
        x = [i + (k - (len(policies) - 1) / 2) * 0.12 for i in range(len(labels))]
        line = ax.errorbar(x, [r["mc_mean"] for r in mine], yerr=[r["mc_ci95"] for r in mine], fmt="o-",
                           capsize=3, label=f"{policy} (Monte Carlo)")
        ax.plot(x, [r["exact"] for r in mine], "x", color=line[0].get_color(), markersize=9,
                label=f"{policy} (exact)")
    for col, name in ((0, "paper: Q-mixture"), (1, "paper: alternative")):
        ax.errorbar(range(len(labels)), [PAPER[w][col][0] for w in labels], yerr=[PAPER[w][col][1] for w in labels],
                    fmt="s--", mfc="none", color="grey" if col else "black", capsize=3, alpha=0.7, label=name)
    ax.set_xticks(range(len(labels)), labels)
    ax.set_xlabel("sensing window")
    ax.set_ylabel(f"average return against {OPPONENT}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.14))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_metrics(metrics: list[StepMetrics], path: Path) -> Path:
    """Fig. 3: IoU of A_mix and A_max, and M_alt, per timestep (window 2x2)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.6))
    ts = [m.t for m in metrics]
    ax.plot(ts, [m.iou for m in metrics], "o-", label="IoU(A_mix, A_max)")
    ax.plot(ts, [m.m_alt for m in metrics], "s-", label="M_alt")
    for m in metrics:
        ax.annotate(f"n={m.episodes}", (m.t, m.iou), textcoords="offset points", xytext=(0, 6), fontsize=7, ha="center")
    ax.set_xlabel("blind timestep t")
    ax.set_xticks(ts)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("qmix against random, window 2x2", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def pick_belief(games: list[dict[str, Any]], t: int = 2):
    """A game whose belief at blind step ``t`` is multimodal but small enough to draw."""
    from rbt_arena.belief.nodes import tracker
    from tournaments.studies.experiments import blind_histories

    track = tracker("uniform", True)
    best = None
    for row in games:
        turns = list(blind_histories(row))
        if len(turns) > t:
            history, board = turns[t]
            belief = track.belief(history)
            score = (len(set(belief.probs.round(9))) > 1, -abs(len(belief) - 5))
            if best is None or score > best[0]:
                best = (score, history, board, belief)
    return best[1:] if best else None


def plot_belief(games: list[dict[str, Any]], path: Path) -> Path | None:
    """A Fig. 1-style picture of a multimodal belief of ``games`` (see :func:`belief_strip`)."""
    picked = pick_belief(games)
    if picked is None:
        return None
    history, true_board, belief = picked
    title = f"belief after {2 * (len(history[0::2]) - 1)} plies (qmix vs random, window 2x2)"
    return belief_strip(history, true_board, belief.as_dict(), path, title)


def write_figures(rows: list[dict[str, Any]], games: dict[str, list],
                  out: Path) -> tuple[list[Path], list[StepMetrics]]:
    """Fig. 2, Fig. 3 and a Fig. 1-style belief into ``out`` (needs matplotlib)."""
    written = [plot_returns(rows, out / "returns.png")]
    metrics = paper_metrics(games["2x2|qmix"])
    written.append(plot_metrics(metrics, out / "metrics.png"))
    belief = plot_belief(games["2x2|qmix"], out / "belief.png")
    return written + ([belief] if belief else []), metrics
