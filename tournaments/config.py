"""Tournament configuration: defaults, TOML files, and command-line overrides (SPEC §5).

    name = "paper"
    bots = ["qmix", "maxbelief", "random", "minimax"]
    window = "2x2"
    games = 100
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from rbt_arena.rules import parse_window, window_text

DEFAULT_BOTS = ("random", "minimax", "qmix", "maxbelief")


class ConfigError(ValueError):
    """A configuration file or value that cannot be used; the message says which and why."""


@dataclass
class TournamentConfig:
    name: str = "default"
    bots: list[str] = field(default_factory=lambda: list(DEFAULT_BOTS))
    window: tuple[int, int] = (2, 2)
    rotate: bool = False
    blind_first: bool = True
    games: int = 100
    seed: int = 0
    move_timeout: float = 5.0
    jobs: int | None = None
    db: str | None = None
    out: str | None = None

    def describe(self) -> dict[str, Any]:
        """The whole configuration that decides the tables (as written to ``results.json``)."""
        return {"name": self.name, "bots": self.bots, "window": window_text(self.window), "rotate": self.rotate,
                "blind_first": self.blind_first, "games": self.games, "seed": self.seed,
                "move_timeout": self.move_timeout}

    def identity(self) -> dict[str, Any]:
        """What decides every game's result besides its bots and index: a store is for exactly
        one identity. The bots and the number of games are not part of it — a game's seed depends
        only on its pairing and index — so a store can grow: more games, more bots."""
        described = self.describe()
        return {key: described[key] for key in IDENTITY}

    @property
    def db_path(self) -> Path:
        return Path(self.db) if self.db else Path("results") / f"{self.name}.sqlite"

    @property
    def out_dir(self) -> Path:
        return Path(self.out) if self.out else Path("results") / self.name


IDENTITY = ("window", "rotate", "blind_first", "seed", "move_timeout")

_TYPES = {"name": str, "bots": list, "window": str, "rotate": bool, "blind_first": bool, "games": int,
          "seed": int, "move_timeout": (int, float), "jobs": int, "db": str, "out": str}


def _set(config: TournamentConfig, key: str, value: Any, where: str) -> None:
    expected = _TYPES[key]
    if isinstance(value, bool) and expected in (int, (int, float)) or not isinstance(value, expected):
        kind = getattr(expected, "__name__", "number")
        raise ConfigError(f"{where}: '{key}' must be a {kind}, got {value!r}")
    if key == "window":
        try:
            value = parse_window(value)
        except ValueError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    elif key == "bots":
        if not value or not all(isinstance(b, str) and b.strip() for b in value):
            raise ConfigError(f"{where}: 'bots' must be a non-empty list of bot spec strings")
        value = [b.strip() for b in value]
        if len(set(value)) != len(value):
            raise ConfigError(f"{where}: 'bots' names a bot twice: {value}")
    elif key in ("games", "jobs") and value < 1:
        raise ConfigError(f"{where}: '{key}' must be at least 1, got {value}")
    elif key == "move_timeout":
        if value <= 0:
            raise ConfigError(f"{where}: 'move_timeout' must be positive, got {value}")
        value = float(value)
    setattr(config, key, value)


def load(path: str | None, overrides: dict[str, Any]) -> TournamentConfig:
    """Defaults, then the TOML file at ``path`` (if any), then the non-None ``overrides``."""
    config = TournamentConfig()
    if path is not None:
        try:
            data = tomllib.loads(Path(path).read_text())
        except FileNotFoundError:
            raise ConfigError(f"config file not found: {path}") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"cannot read config {path}: {exc}") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"config {path} is not valid TOML: {exc}") from None
        known = {f.name for f in fields(TournamentConfig)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"config {path}: unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        config.name = Path(path).stem
        for key, value in data.items():
            _set(config, key, value, f"config {path}")
    for key, value in overrides.items():
        if value is not None:
            if key == "window" and isinstance(value, tuple):
                config.window = value
            else:
                _set(config, key, value, "command line")
    return config
