"""The studies: ``reproduce`` (the paper), ``samples`` (the particle count), ``scale`` (the
paper's method on every board) and ``sensing`` (choosing where to look)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from rbt_arena.rules.game import Game
from tournaments.cli import args as types
from tournaments.cli.args import Command
from tournaments.cli.console import progress_bar, stderr, stdout
from tournaments.storage.paths import check_writable_dir

# --- rbt reproduce -----------------------------------------------------------------------


def _add_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument("--episodes", type=types.positive, default=1000,
                   help="Monte Carlo games per window and policy (default 1000, as the paper)")
    p.add_argument("--seed", type=types.whole, default=0, help="episode i has seed game_seed(SEED, i) (default 0)")
    p.add_argument("--out", type=types.nonempty, default="results/reproduce",
                   help="directory for the table and figures (default results/reproduce)")
    p.add_argument("--rotate", action="store_true", help="also draw the rotated window placements")
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count)")
    p.add_argument("--no-optimal", action="store_true",
                   help="leave out the optimal bot's rows (the paper's policies only; skips the solves)")


def _reproduce(args: argparse.Namespace) -> int:
    from tournaments.running import runner
    from tournaments.studies import reproduce

    out = Path(args.out)
    check_writable_dir(out, "the output")  # before minutes of work
    if not args.no_optimal:
        from rbt_arena.cache import check_writable

        check_writable()
    err = stderr()
    jobs = args.jobs or runner.default_jobs()
    start = time.perf_counter()
    policies = reproduce.POLICIES + ([] if args.no_optimal else reproduce.BEYOND)
    with progress_bar("reproduce", err) as progress:
        bar = progress.add_task("reproduce", total=reproduce.steps(args.episodes, policies))
        rows, games = reproduce.run_experiments(args.episodes, args.seed, args.rotate, jobs, policies,
                                                lambda n: progress.advance(bar, n))
    written = reproduce.write_table(rows, out)
    reproduce.print_table(rows, stdout(120))
    try:
        figures, metrics = reproduce.write_figures(rows, games, out)
        written += figures
        print("per-step metrics, qmix vs random, window 2x2: "
              + "; ".join(f"t={m.t}: IoU {m.iou:.3f}, M_alt {m.m_alt:.3f}" for m in metrics))
    except ImportError:
        err.print("figures need matplotlib: pip install 'rbt-arena[plots]'")
    err.print(f"done in {time.perf_counter() - start:.1f} s; wrote " + ", ".join(str(p) for p in written))
    return 0



# --- rbt samples -------------------------------------------------------------------------


def _add_samples(p: argparse.ArgumentParser) -> None:
    p.add_argument("--window", type=types.size, action="append",
                   help="a window to study (repeat for more; default: the five paper windows)")
    p.add_argument("--n", type=types.positive, action="append",
                   help="a number of particles (repeat for more; default 1, 2, 4, ..., 1024)")
    p.add_argument("--episodes", type=types.positive, default=1000, help="games per window and n (default 1000)")
    p.add_argument("--seed", type=types.whole, default=0, help="episode i has seed game_seed(SEED, i) (default 0)")
    p.add_argument("--out", type=types.nonempty, default="results/samples",
                   help="directory for samples.csv, samples.md and the plots (default results/samples)")
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count)")


def _samples(args: argparse.Namespace) -> int:
    from tournaments.running import runner
    from tournaments.studies import samples

    out = Path(args.out)
    check_writable_dir(out, "the output")
    windows = args.window or samples.WINDOWS
    for window in windows:
        Game(window)  # a window that does not fit is an error before any game
    ns = sorted(set(args.n or samples.NS))
    err = stderr()
    start = time.perf_counter()
    with progress_bar("samples", err) as progress:
        bar = progress.add_task("samples", total=len(windows) * len(ns))
        rows = samples.study(windows, ns, args.episodes, args.seed, args.jobs or runner.default_jobs(),
                             lambda: progress.advance(bar))
    written = samples.write(rows, out)
    console = stdout(140)
    for line in samples.answer_lines(rows):
        console.print(line)
    err.print(f"done in {time.perf_counter() - start:.1f} s; wrote " + ", ".join(str(p) for p in written))
    return 0


# --- rbt scale ---------------------------------------------------------------------------


def _add_scale(p: argparse.ArgumentParser) -> None:
    from tournaments.studies import settings as scale

    p.add_argument("--boards", type=types.nonempty, default=scale.BOARDS,
                   help=f"boards RxC:k, comma separated (default {scale.BOARDS})")
    p.add_argument("--windows", type=types.nonempty, default=scale.WINDOWS,
                   help=f"windows, comma separated (default {scale.WINDOWS})")
    p.add_argument("--bots", type=types.nonempty, default=scale.BOTS,
                   help=f"blind bots, comma separated (default {scale.BOTS})")
    p.add_argument("--against", type=types.nonempty, default=scale.AGAINST,
                   help=f"sighted opponents, comma separated (default {scale.AGAINST})")
    p.add_argument("--games", type=types.positive, default=200, help="games per pairing (default 200)")
    p.add_argument("--particle-games", type=types.positive,
                   help="games per pairing of the particle study (default: --games)")
    p.add_argument("--ns", type=types.nonempty, default=",".join(map(str, scale.NS)),
                   help="particle counts of the particle study, comma separated; 'none' skips it "
                        f"(default {','.join(map(str, scale.NS))})")
    p.add_argument("--seed", type=types.whole, default=0, help="game i has seed game_seed(SEED, i) (default 0)")
    p.add_argument("--jobs", type=types.positive, help="worker processes (default: CPU count)")
    p.add_argument("--out", type=types.nonempty, default="results/scale",
                   help="directory for the stores, scale.csv, scale.md, scale.json and scale.png "
                        "(default results/scale)")
    p.add_argument("--q", type=types.nonempty, default="search",
                   help="the bots' Q: search (the engines: exact tables, then the search), net (each board's "
                        "learned model models/q_<R>x<C>_k<k>.npz), or search,net (each Q bot in both forms, "
                        "paired) (default search)")
    p.add_argument("--json", action="store_true", help="print the rows as one JSON list")


def _scale(args: argparse.Namespace) -> int:
    import json

    from rich.table import Table

    from bots.loading import split_specs
    from tournaments.running import runner
    from tournaments.studies import scale

    out = Path(args.out)
    check_writable_dir(out, "the output")
    windows = [_window(w) for w in args.windows.split(",") if w.strip()]
    games = scale.settings(scale.parse_boards(args.boards), windows)
    ns = [] if args.ns.strip() == "none" else [_count(n) for n in args.ns.split(",") if n.strip()]
    err = stderr()
    start = time.perf_counter()
    with progress_bar("{task.description}", err) as progress:
        bar = progress.add_task("scale", total=None)

        def on_setting(what: str, to_play: int) -> None:
            progress.update(bar, description=f"scale: {what}", total=to_play, completed=0)

        rows = scale.run(games, split_specs(args.bots), split_specs(args.against), args.games, args.seed,
                         args.jobs or runner.default_jobs(), out, ns, lambda n: progress.advance(bar, n), on_setting,
                         args.particle_games, args.q.split(","))
    written = scale.write(rows, out)
    if args.json:
        print(json.dumps([r.to_dict() for r in rows]))
    else:
        cells = scale.table(rows)
        t = Table(title=f"blind score [95% CI] over {args.games} games per pairing", title_justify="left")
        for i, head in enumerate(cells[0]):
            t.add_column(head, justify="left" if i < 3 else "right")
        for row in cells[1:]:
            t.add_row(*(c.strip("`") for c in row))
        console = stdout(160)
        console.print(t)
        paired = scale.margin_table(scale.margins(rows))
        if paired:
            t = Table(title="paired margins: score difference [95% CI] on the same seeds", title_justify="left")
            for i, head in enumerate(paired[0]):
                t.add_column(head, justify="left" if i < 3 else "right")
            for row in paired[1:]:
                t.add_row(*row)
            console.print(t)
        for a in scale.particle_answers(rows):
            found = a["smallest_n"]
            console.print(f"{a['board']} k={a['k']}, window {a['window']}: exact belief {a['exact']:.3f}; "
                          + ("no particle count" if found is None else f"{found} particles")
                          + " within 0.01 (" + ", ".join(f"n={n}: {v:.3f}" for n, v in a["scores"].items())
                          + f"; {a['games']} games)")
    err.print(f"done in {time.perf_counter() - start:.1f} s; wrote " + ", ".join(str(p) for p in written))
    return 0


def _window(text: str) -> tuple[int, int]:
    from rbt_arena.rules.game import parse_size

    return parse_size(text.strip())


def _count(text: str) -> int:
    from rbt_arena.errors import InvalidValue

    if not text.strip().isdigit() or int(text) < 1:
        raise InvalidValue(f"a particle count is a whole number of at least 1, got {text!r}")
    return int(text)


# --- rbt sensing -------------------------------------------------------------------------


def _add_sensing(p: argparse.ArgumentParser) -> None:
    p.add_argument("--windows", default="1x1,2x1,2x2,3x1,3x2",
                   help="windows, comma separated (default: the paper's five)")
    p.add_argument("--against", default="random,minimax,best response",
                   help="sighted seats, comma separated: random, minimax, best response (default all three)")
    p.add_argument("--out", type=types.nonempty, default="results/sensing",
                   help="directory for sensing.csv, sensing.md and sensing.json (default results/sensing)")
    p.add_argument("--both-blind", action="store_true",
                   help="add the both-blind table (qmix's columns against blind random, minimax and qmix; "
                        "about 10 minutes for the five windows)")
    p.add_argument("--games", type=types.positive, default=2000,
                   help="games per both-blind value where the exact walk does not fit (default 2000)")
    p.add_argument("--seed", type=types.whole, default=0, help="game i has seed game_seed(SEED, i) (default 0)")
    p.add_argument("--json", action="store_true", help="print the rows and answers as one JSON object")


def _sensing(args: argparse.Namespace) -> int:
    import json

    from rich.table import Table

    from rbt_arena.cache import check_writable
    from rbt_arena.errors import InvalidValue
    from tournaments.studies import sensing

    out = Path(args.out)
    check_writable_dir(out, "the output")
    check_writable()  # the optimal bot's solves are cached
    windows = [_window(w) for w in args.windows.split(",") if w.strip()]
    against = [a.strip() for a in args.against.split(",") if a.strip()]
    for a in against:
        if a not in sensing.OPPONENTS:
            raise InvalidValue(f"unknown sighted seat {a!r} for the sensing study; choose from: "
                               + ", ".join(sensing.OPPONENTS))
    err = stderr()
    start = time.perf_counter()
    with progress_bar("{task.description}", err) as progress:
        bar = progress.add_task("sensing", total=len(windows) * (len(against) + (3 if args.both_blind else 0)))

        def on_step(what: str) -> None:
            progress.update(bar, description=f"sensing: {what}")
            progress.advance(bar)

        rows = sensing.run(windows, against, on_step)
        both = sensing.run_both_blind(windows, games=args.games, seed=args.seed, on_step=on_step) \
            if args.both_blind else []
    written = sensing.write(rows, out, both)
    found = sensing.answers(rows)
    if args.json:
        data = {"rows": [r.to_dict() for r in rows], "answers": [a.to_dict() for a in found]}
        if both:
            data["both_blind"] = [r.to_dict() for r in both]
        print(json.dumps(data))
    else:
        console = stdout(200)
        tables = [("the blind seat's exact expected return", sensing.table(rows)),
                  ("what choosing where to look is worth, and what each rule recovers", sensing.answer_table(found))]
        if both:
            tables.append((f"both blind: blind_0's expected return (exact; ± : {args.games} games, 95% CI)",
                           sensing.both_table(both)))
        for title, cells in tables:
            t = Table(title=title, title_justify="left")
            for i, head in enumerate(cells[0]):
                t.add_column(head, justify="left" if i < 2 else "right")
            for row in cells[1:]:
                t.add_row(*row)
            console.print(t)
    err.print(f"done in {time.perf_counter() - start:.1f} s; wrote " + ", ".join(str(p) for p in written))
    return 0


COMMANDS: dict[str, Command] = {
    "reproduce": ("reproduce the paper's table and figures", _add_reproduce, _reproduce),
    "samples": ("how many particles does the Q-mixture need? (a study)", _add_samples, _samples),
    "scale": ("the paper's method on every board: does the Q-mixture survive? (a study)", _add_scale, _scale),
    "sensing": ("what is choosing where to look worth? (a study, exact)", _add_sensing, _sensing),
}
