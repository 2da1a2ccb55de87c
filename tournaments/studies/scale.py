"""Does the Q-mixture survive at scale? The study behind ``rbt scale``.

For every board (``RxC:k``) and window, each blind bot plays each sighted opponent ``games``
games, paired on the same seeds: game ``i`` of every pairing has seed ``game_seed(seed, i)``, so
every blind bot meets the same windows and the same sighted draws. The games go to a store per
board and window (``<out>/stores/``), so a study that is stopped and run again plays only the
games it lacks, and its tables are those of an uninterrupted run.

Each row is a pairing: the blind seat's mean score (win 1, draw ½, loss 0) with its 95 %
interval, and the blind bot's mean time per move (``move_times``: a game played in a batch of
games gives each of its moves its share of the batch's time for that ply; table bots' batches
time no single move). The margins pair the first blind bot (``qmix``) with each other one game by
game on the same seeds (the same windows and opponent draws): the mean score difference and its
95 % interval.

**The particle count.** Where the exact belief fits (in random play its set never holds more than
:data:`FITS` boards), ``qmix:belief=exact`` and ``qmix:belief=particles:n=N`` for each N of ``ns``
play the first opponent on the same seeds (``particle_games`` of them: at 200 games a score's 95 %
interval is ±0.04 or so, wider than the criterion); the answer is the smallest N whose mean score
is within 0.01 of the exact belief's.

    >>> settings = parse_boards("4x4:3,5x5:4")
    >>> [s[2] for s in settings]
    [3, 4]
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import bots
from rbt_arena.belief.sets import SetTracker
from rbt_arena.errors import InvalidGame, InvalidValue, UnsupportedGame
from rbt_arena.rules.game import Game, Seat, parse_size, replay, size_text
from rbt_arena.rules.streams import game_seed
from tournaments.reports.figures import pyplot
from tournaments.running import runner
from tournaments.running.players import Referee
from tournaments.running.schedule import Games
from tournaments.statistics.stats import mean_ci
from tournaments.storage.store import Store, store_identity
from tournaments.studies.settings import AGAINST, BOARDS, BOTS, NS, WINDOWS

FITS = 4096
"""The largest exact set (in random play) for which the particle count is studied."""
EXACT = "qmix:belief=exact"


@dataclass(frozen=True)
class Row:
    """One pairing of the study (the ``--json`` rows)."""

    board: str
    k: int
    window: str
    blind: str
    sighted: str
    games: int
    score: float
    ci95: tuple[float, float]
    ms_per_move: float | None
    """The blind bot's mean time per move; None where its games were played in batches (the fast
    runner times no single move: those bots take microseconds)."""
    scores: tuple[float, ...] = field(default=(), repr=False, compare=False)
    """The blind seat's score in each game, by game index (for the paired margins; not in
    :meth:`to_dict`)."""

    def to_dict(self) -> dict[str, Any]:
        """The row as JSON-ready values (the ``--json`` rows; the per-game scores left out)."""
        data = asdict(self)
        del data["scores"]
        return data


@dataclass(frozen=True)
class Margin:
    """The reference bot's score minus another blind bot's, paired game by game on the same seeds,
    with the 95 % interval of the mean paired difference."""

    board: str
    k: int
    window: str
    sighted: str
    reference: str
    other: str
    games: int
    difference: float
    ci95: tuple[float, float]


def parse_boards(text: str) -> list[tuple[int, int, int]]:
    """``"4x4:3,5x5:4"`` as ``[(rows, cols, k), ...]``; each board checked by :class:`Game`."""
    out = []
    for item in filter(None, (t.strip() for t in text.split(","))):
        board, colon, k = item.partition(":")
        if not colon or not k.isdigit():
            raise InvalidGame(f"a board of the study is RxC:k (for example 4x4:3), got {item!r}")
        rows, cols = parse_size(board, "board")
        Game(rows=rows, cols=cols, k=int(k), window=(0, 0))  # the board and k are valid
        out.append((rows, cols, int(k)))
    if not out:
        raise InvalidGame("name at least one board (RxC:k)")
    return out


def settings(boards: Sequence[tuple[int, int, int]], windows: Sequence[tuple[int, int]]) -> list[Game]:
    """Every game of the study (every window fits every board, or the study is refused)."""
    return [Game(window=w, rows=r, cols=c, k=k) for r, c, k in boards for w in windows]


def label(game: Game) -> str:
    return f"{game.rows}x{game.cols}-k{game.k}-{size_text(game.window)}"


def exact_fits(game: Game, probe_games: int = 20, seed: int = 0) -> bool:
    """Whether the exact belief stays within :data:`FITS` boards in ``probe_games`` random games."""
    sets = SetTracker(game)
    probes = bots.play_games(bots.load("random"), bots.load("random"), game,
                             [game_seed(seed, i) for i in range(probe_games)])
    for rec in probes:
        belief = None
        for state in replay(game, rec.moves, rec.windows):
            if state.to_move is Seat.BLIND and not state.needs_window:
                history = state.blind_history()
                belief = sets.start(history[-1]) if belief is None else sets.update(belief, history[-2], history[-1])
                if len(belief) > FITS:
                    return False
    return True


def pairings(game: Game, blind: Sequence[str], against: Sequence[str],
             ns: Sequence[int]) -> list[tuple[str, str]]:
    """The study's pairings in ``game``: every blind bot against every opponent, and the particle
    count's where the exact belief fits."""
    pairs = [(b, s) for b in blind for s in against]
    if ns and exact_fits(game):
        pairs += [(spec, against[0]) for spec in (EXACT, *(f"qmix:belief=particles:n={n}" for n in ns))
                  if (spec, against[0]) not in pairs]
    return pairs


QS = ("search", "net")
"""Where the study's Q comes from (``rbt scale --q``): the engines (exact tables, then the search)
or the learned models of ``models/`` (:func:`with_q`)."""


def model_path(game: Game) -> str:
    """The learned Q a study uses on ``game``'s board: ``models/q_<R>x<C>_k<k>.npz``."""
    return _model_file(f"{game.rows}x{game.cols}", game.k)


def _model_file(board: str, k: int) -> str:
    return f"models/q_{board}_k{k}.npz"


def with_q(game: Game, blind: Sequence[str], q: str | Sequence[str]) -> list[str]:
    """The blind specs of ``game`` under ``rbt scale --q``: with ``net`` every bot that mixes a Q
    and names none (``qmix``, ``maxbelief``, ``pomcp:leaf=q``, ``pomcp:sense=voi``) takes the
    board's learned one. With both (``search,net``) each such bot plays in both forms, the search's
    first, so the margins pair them on the same seeds; a bot without a Q plays once."""
    kinds = [q] if isinstance(q, str) else list(q)
    for kind in kinds:
        if kind not in QS:
            raise InvalidValue(f"unknown q {kind!r}; choose one of: {', '.join(QS)}")
    out: list[str] = []
    for kind in kinds:
        for spec in blind:
            bot = bots.load(spec)
            takes = kind == "net" and isinstance(getattr(bot, "q", None), str) \
                and getattr(bot, "needs_q", getattr(bot, "uses_q", True)) and ":q=" not in spec and ",q=" not in spec
            found = f"{spec}{',' if ':' in spec else ':'}q=net:model={model_path(game)}" if takes else spec
            if found not in out:
                out.append(found)
    return out


def check_bots(game: Game, blind: Sequence[str], against: Sequence[str]) -> None:
    """Every bot can take its seat in ``game``; else one error naming every refusal."""
    refused = []
    for specs, seat in ((blind, "blind"), (against, "sighted")):
        for spec in specs:
            bot = bots.load(spec)
            if seat not in bot.seats:
                refused.append(f"{spec} (it cannot sit {seat})")
                continue
            try:
                bot.check(game)
            except UnsupportedGame as exc:
                refused.append(f"{spec} ({exc})")
    if refused:
        raise UnsupportedGame(f"{len(refused)} bot(s) cannot play {game.describe()}: " + "; ".join(refused))


def _row(game: Game, blind: str, sighted: str, stored: list[dict[str, Any]]) -> Row:
    stored = sorted(stored, key=lambda g: g["game_index"])
    scores = [1.0 if g["winner"] == "blind" else 0.5 if g["winner"] is None else 0.0 for g in stored]
    mean, half = mean_ci(scores)
    seconds = moves = 0.0
    for g in stored:
        if g["move_times"] is not None:  # a table bots' batch times no single move
            mine = g["move_times"][0 if game.blind_first else 1::2]
            seconds, moves = seconds + sum(mine), moves + len(mine)
    return Row(f"{game.rows}x{game.cols}", game.k, size_text(game.window), blind, sighted, len(stored), mean,
               (max(0.0, mean - half), min(1.0, mean + half)), 1000 * seconds / moves if moves else None,
               tuple(scores))


def margins(rows: Sequence[Row]) -> list[Margin]:
    """Per board, window and opponent: the first blind bot's score minus each other blind bot's
    (the particle study's rows aside), paired on the games both played."""
    out = []
    main = [r for r in rows if not r.blind.startswith("qmix:belief=")]
    for board, k, window, sighted in dict.fromkeys((r.board, r.k, r.window, r.sighted) for r in main):
        mine = [r for r in main if (r.board, r.k, r.window, r.sighted) == (board, k, window, sighted)]
        reference = mine[0]
        for other in mine[1:]:
            n = min(len(reference.scores), len(other.scores))
            mean, half = mean_ci([a - b for a, b in zip(reference.scores[:n], other.scores[:n])])
            out.append(Margin(board, k, window, sighted, reference.blind, other.blind, n, mean,
                              (mean - half, mean + half)))
    return out


def _column(m: Margin) -> str:
    """The other bot of a margin as its column names it: a board's own learned model (``rbt scale
    --q net``) shown as ``q=net``, so one column holds every board's."""
    return m.other.replace(f"q=net:model={_model_file(m.board, m.k)}", "q=net")


def margin_table(found: Sequence[Margin]) -> list[list[str]]:
    """Header and rows of the margins' Markdown table: a row per board, window and opponent."""
    if not found:
        return []
    others = list(dict.fromkeys(_column(m) for m in found))
    header = ["board", "window", "vs", *[f"{found[0].reference} − {o}" for o in others]]
    out = [header]
    for board, k, window, sighted in dict.fromkeys((m.board, m.k, m.window, m.sighted) for m in found):
        mine = {_column(m): m for m in found if (m.board, m.k, m.window, m.sighted) == (board, k, window, sighted)}
        out.append([f"{board} k={k}", window, sighted, *[
            f"{mine[o].difference:+.3f} [{mine[o].ci95[0]:+.3f}, {mine[o].ci95[1]:+.3f}]" if o in mine else ""
            for o in others]])
    return out


def run(games_of: Sequence[Game], blind: Sequence[str], against: Sequence[str], games: int, seed: int, jobs: int,
        out: Path, ns: Sequence[int] = NS, on_played: Callable[[int], None] | None = None,
        on_setting: Callable[[str, int], None] | None = None, particle_games: int | None = None,
        q: str | Sequence[str] = "search") -> list[Row]:
    """Play what the stores lack and return every pairing's row (see the module docstring); the
    particle count's pairings play ``particle_games`` games (default ``games``); ``q``: where
    the bots' Q comes from (:data:`QS`, :func:`with_q`)."""
    blind_of = {game: with_q(game, blind, q) for game in games_of}
    for game in games_of:
        check_bots(game, blind_of[game], against)
    rows: list[Row] = []
    (out / "stores").mkdir(parents=True, exist_ok=True)
    referee = Referee(move_timeout=None)
    for game in games_of:
        mine = blind_of[game]
        pairs = pairings(game, mine, against, ns)
        count = {p: games if p[0] in mine else particle_games or games for p in pairs}
        path = out / "stores" / f"{label(game)}.sqlite"
        store = Store.open(path, store_identity(game, seed, None))
        try:
            pending = [Games(b, s, store.missing(b, s, count[(b, s)]), seed) for b, s in pairs]
            if on_setting:
                on_setting(game.describe(), sum(len(g) for g in pending))
            runner.run(pending, game, referee, jobs, (lambda keys: on_played(len(keys))) if on_played else
                       (lambda keys: None), store=path)
            stored = store.games(pairs, max(count.values()))
        finally:
            store.close()
        by_pair: dict[tuple[str, str], list[dict[str, Any]]] = {p: [] for p in pairs}
        for g in stored:
            pair = (g["blind"], g["sighted"])
            if g["game_index"] < count[pair]:
                by_pair[pair].append(g)
        rows += [_row(game, b, s, by_pair[(b, s)]) for b, s in pairs]
    return rows


def particle_answers(rows: Sequence[Row]) -> list[dict[str, Any]]:
    """Per board and window where the particle count was studied: each N's score, its difference
    from the exact belief's paired on the games (mean and 95 % half-width), and the smallest N
    within 0.01 of the exact belief's score (None if none is)."""
    out = []
    settings_seen = dict.fromkeys((r.board, r.k, r.window) for r in rows)
    for board, k, window in settings_seen:
        mine = [r for r in rows if (r.board, r.k, r.window) == (board, k, window)]
        exact = next((r for r in mine if r.blind == EXACT), None)
        if exact is None:
            continue
        particles = sorted((int(r.blind.rsplit("=", 1)[1]), r) for r in mine if r.blind.startswith(
            "qmix:belief=particles:n=") and r.sighted == exact.sighted)
        counts = [(n, r.score) for n, r in particles]
        smallest = next((n for n, score in counts if abs(score - exact.score) <= 0.01), None)
        paired = {n: mean_ci([a - b for a, b in zip(r.scores, exact.scores)]) for n, r in particles}
        out.append({"board": board, "k": k, "window": window, "games": exact.games, "exact": exact.score,
                    "scores": dict(counts), "paired": paired, "smallest_n": smallest})
    return out


def table(rows: Sequence[Row]) -> list[list[str]]:
    """Header and rows of the Markdown table: a row per board, window and blind bot."""
    opponents = list(dict.fromkeys(r.sighted for r in rows))
    header = ["board", "window", "blind", *[f"vs {s}" for s in opponents], "ms/move"]
    out = [header]
    keys = dict.fromkeys((r.board, r.k, r.window, r.blind) for r in rows)
    for board, k, window, blind in keys:
        mine = {r.sighted: r for r in rows if (r.board, r.k, r.window, r.blind) == (board, k, window, blind)}
        cells = [f"{mine[s].score:.3f} [{mine[s].ci95[0]:.3f}, {mine[s].ci95[1]:.3f}]" if s in mine else ""
                 for s in opponents]
        timed = [r.ms_per_move for r in mine.values() if r.ms_per_move is not None]
        out.append([f"{board} k={k}", window, f"`{blind}`", *cells, f"{np.mean(timed):.2f}" if timed else "batch"])
    return out


def write(rows: Sequence[Row], out: Path) -> list[Path]:
    """``scale.csv``, ``scale.md``, ``scale.json`` and, with matplotlib, ``scale.png``."""
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "scale.csv", out / "scale.md", out / "scale.json"]
    with written[0].open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["board", "k", "window", "blind", "sighted", "games", "score", "ci95_lo", "ci95_hi", "ms_per_move"])
        for r in rows:
            w.writerow([r.board, r.k, r.window, r.blind, r.sighted, r.games, f"{r.score:.6f}", f"{r.ci95[0]:.6f}",
                        f"{r.ci95[1]:.6f}", "" if r.ms_per_move is None else f"{r.ms_per_move:.4f}"])
    lines = ["| " + " | ".join(row) + " |" for row in table(rows)]
    lines.insert(1, "|" + "---|" * len(table(rows)[0]))
    paired = margin_table(margins(rows))
    if paired:
        lines += ["", "| " + " | ".join(paired[0]) + " |", "|" + "---|" * len(paired[0])]
        lines += ["| " + " | ".join(row) + " |" for row in paired[1:]]
    answers = particle_answers(rows)
    if answers:
        lines += ["", "| board | window | games | exact belief | " + " | ".join(
            f"n={n} (paired difference)" for n in answers[0]["scores"]) + " | smallest n within 0.01 |",
            "|" + "---|" * (5 + len(answers[0]["scores"]))]
        for a in answers:
            lines.append(f"| {a['board']} k={a['k']} | {a['window']} | {a['games']} | {a['exact']:.3f} | "
                         + " | ".join(f"{v:.3f} ({a['paired'][n][0]:+.3f} ± {a['paired'][n][1]:.3f})"
                                      for n, v in a["scores"].items())
                         + f" | {a['smallest_n'] if a['smallest_n'] is not None else 'none'} |")
    written[1].write_text("\n".join(lines) + "\n")
    written[2].write_text(json.dumps([r.to_dict() for r in rows], indent=1) + "\n")
    try:
        written.append(_plot(rows, out / "scale.png"))
    except ImportError:
        pass
    return written


def _plot(rows: Sequence[Row], path: Path) -> Path:
    """Blind score (95 % interval) per board and window for each bot against each opponent, and
    time per move."""
    plt = pyplot()
    main = [r for r in rows if not r.blind.startswith("qmix:belief=")]
    settings_ = list(dict.fromkeys((r.board, r.k, r.window) for r in main))
    blind = list(dict.fromkeys(r.blind for r in main))
    opponents = list(dict.fromkeys(r.sighted for r in main))
    fig, axes = plt.subplots(len(opponents) + 1, 1, figsize=(max(7, 1.3 * len(settings_)), 3.2 * (len(opponents) + 1)),
                             squeeze=False)
    x = np.arange(len(settings_))
    width = 0.8 / max(len(blind), 1)
    for panel, sighted in enumerate(opponents):
        ax = axes[panel][0]
        for j, b in enumerate(blind):
            got = [next((r for r in main if (r.board, r.k, r.window) == s and r.blind == b and r.sighted == sighted),
                        None) for s in settings_]
            ys = [r.score if r else np.nan for r in got]
            err = [[r.score - r.ci95[0] if r else 0 for r in got], [r.ci95[1] - r.score if r else 0 for r in got]]
            ax.bar(x + (j - (len(blind) - 1) / 2) * width, ys, width, yerr=err, capsize=2, label=b)
        ax.set_ylabel(f"blind score vs {sighted}")
        ax.set_ylim(0, 1)
        ax.set_xticks(x, [f"{b} k={k}\n{w}" for b, k, w in settings_], fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    ax = axes[-1][0]
    for j, b in enumerate(blind):
        ms = [np.mean([r.ms_per_move for r in main if (r.board, r.k, r.window) == s and r.blind == b
                       and r.ms_per_move is not None] or [np.nan]) for s in settings_]
        ax.bar(x + (j - (len(blind) - 1) / 2) * width, ms, width, label=b)
    ax.set_yscale("log")
    ax.set_ylabel("ms per blind move")
    ax.set_xticks(x, [f"{b} k={k}\n{w}" for b, k, w in settings_], fontsize=8)
    handles, labels = axes[0][0].get_legend_handles_labels()  # above the panels: bars fill them
    fig.legend(handles, labels, loc="upper center", ncol=min(len(blind), 6), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


__all__ = ["AGAINST", "BOARDS", "BOTS", "FITS", "NS", "QS", "WINDOWS", "Margin", "Row", "check_bots", "exact_fits",
           "label", "margin_table", "margins", "model_path", "pairings", "parse_boards", "particle_answers", "run",
           "settings", "table", "with_q", "write"]
