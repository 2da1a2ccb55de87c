"""The consoles and progress displays of the commands (rich is imported when one is drawn: a
command that draws none starts quicker)."""

from __future__ import annotations

import sys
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
