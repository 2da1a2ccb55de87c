"""The consoles and progress displays of the commands (rich is imported when one is drawn: a
command that draws none starts quicker)."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rich.console import Console
    from rich.progress import Progress


def stderr() -> Console:
    from rich.console import Console

    return Console(stderr=True, soft_wrap=True)


def spinner(text: str, console: Console) -> Progress:
    """A transient spinner showing ``text`` (fields of the task in braces) and the time so far."""
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    return Progress(SpinnerColumn(), TextColumn(text), TimeElapsedColumn(), console=console, transient=True)


def progress_bar(label: str, console: Console) -> Progress:
    """A transient progress bar: ``label``, done of total, time so far and time left."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn(),
                    console=console, transient=True)


def stdout(width: int | None = None) -> Console:
    """The tables' console: a reader that goes away (``rbt ... | head``) raises BrokenPipeError,
    which the command line ends quietly (rich would exit with status 1)."""
    from rich.console import Console

    class Stdout(Console):
        def on_broken_pipe(self) -> None:
            raise BrokenPipeError

    return Stdout(file=sys.stdout, width=width)


def memory() -> int:
    """This process's resident memory in bytes (0 where the system does not say)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def _gb(n: float) -> str:
    return f"{n / 1e9:.2f} GB"


@contextmanager
def walk_progress(what: str, limit: int, console: Console, every: float = 10.0) -> Iterator[Callable[[int], None]]:
    """A ``progress(nodes)`` for a long exact walk that stops at ``limit`` nodes: a live line on a
    terminal, else a line at most every ``every`` seconds, each with the memory held and what it
    comes to at the limit (from the memory per node so far)."""
    start, base = time.perf_counter(), memory()
    last = start  # the last line printed (not on a terminal)
    bar = spinner("{task.description}", console)

    def line(nodes: int) -> str:
        held = memory()
        per_node = max(held - base, 0) / max(nodes, 1)
        return f"{what}: {nodes:,} of at most {limit:,} nodes, {_gb(held)} ({_gb(base + per_node * limit)} at most)"

    task = bar.add_task(what)

    def progress(nodes: int) -> None:
        nonlocal last
        now = time.perf_counter()
        if console.is_terminal:
            bar.update(task, description=line(nodes))
        elif now - last >= every:
            last = now
            console.print(line(nodes), soft_wrap=True)

    if not console.is_terminal:
        yield progress
        return
    bar.start()
    try:
        yield progress
    finally:
        bar.stop()
