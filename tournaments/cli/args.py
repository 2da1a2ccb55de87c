"""Argument types shared by the commands: each turns bad text into one clear line (exit 2)."""

from __future__ import annotations

import argparse
import math
from typing import NoReturn

from rbt_arena.errors import InvalidGame
from rbt_arena.rules.game import parse_size

VALUE_OPTIONS = ("--window", "--board", "--seed")
"""Options whose value may start with '-' (``--window -1x2`` is a bad window, not a flag)."""


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, status 2, as for every other user error
        self.exit(2, f"{self.prog}: error: {message}\n")


def join_dash_values(argv: list[str]) -> list[str]:
    """``["--window", "-1x2"]`` as ``["--window=-1x2"]``, so that argparse reads the value."""
    out: list[str] = []
    it = iter(argv)
    for arg in it:
        if arg in VALUE_OPTIONS:
            value = next(it, None)
            out.append(arg if value is None else f"{arg}={value}")
        else:
            out.append(arg)
    return out


def size(text: str) -> tuple[int, int]:
    try:
        return parse_size(text)
    except InvalidGame as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number of at least 1, got {value}")
    return value


def whole(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None


def seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive, finite number of seconds, got {text!r}")
    return value


def number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def nonempty(text: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    return text
