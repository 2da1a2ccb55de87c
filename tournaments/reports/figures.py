"""Figures shared by the reports and the studies: matplotlib without a screen, and the Fig.
1-style belief strip (the observations of a blind history, then the belief's boards).

matplotlib is the ``plots`` extra; the callers say so when it is missing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (files only: no display is needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def belief_strip(history: Any, true_board: str, belief: dict[str, float], path: Path, title: str,
                 most: int = 16) -> Path:
    """The observations of a blind ``history`` with their windows, then the belief's boards (its
    ``most`` most probable) with their probabilities; the true board is marked."""
    plt = pyplot()
    from matplotlib.patches import Rectangle

    observations = history[0::2]
    ranked = sorted(belief.items(), key=lambda kv: (-kv[1], kv[0]))[:most]
    boards = sorted(ranked, key=lambda kv: (kv[1], kv[0]))
    n = len(observations) + len(boards)
    fig, axes = plt.subplots(1, n, figsize=(1.45 * n, 2.1), squeeze=False)
    axes = axes[0]

    def draw(ax, text, title, window=()):
        ax.set_xlim(0, 3)
        ax.set_ylim(3, 0)
        ax.set_aspect("equal")
        ax.axis("off")
        for i in (1, 2):
            ax.plot([i, i], [0, 3], color="black", lw=1)
            ax.plot([0, 3], [i, i], color="black", lw=1)
        for c, ch in enumerate(text):
            if ch != ".":
                ax.text(c % 3 + 0.5, c // 3 + 0.55, ch, ha="center", va="center", fontsize=14,
                        color="tab:blue" if ch == "X" else "tab:red")
        if window:
            rows, cols = [c // 3 for c in window], [c % 3 for c in window]
            ax.add_patch(Rectangle((min(cols) + 0.05, min(rows) + 0.05), max(cols) - min(cols) + 0.9,
                                   max(rows) - min(rows) + 0.9, fill=False, ec="grey", lw=2.5, alpha=0.8))
        ax.set_title(title, fontsize=8)

    own = true_board  # the blind seat's own marks are known: take their letter from the true board
    for k, (cells, contents) in enumerate(observations):
        shown = ["."] * 9
        for c in history[1 : 2 * k : 2]:  # blind's own moves so far
            shown[c] = own[c]
        for c, ch in zip(cells, contents):
            shown[c] = ch
        draw(axes[k], "".join(shown), f"o_{k}", cells)
    for j, (board, p) in enumerate(boards):
        label = f"{p:.3f}" + ("\n(true)" if board == true_board else "")
        draw(axes[len(observations) + j], board, label)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
