"""Tournament configuration: defaults, TOML files, and command-line overrides.

    name = "paper"
    bots = ["qmix", "maxbelief", "random", "minimax"]
    window = "2x2"
    games = 100

Keys: ``name``, ``bots``, ``window``, ``rotate``, ``blind_first``, ``board``, ``k``, ``sensing``
(``"random"``, the default, or ``"chosen"``), ``both_blind``, ``games``,
``seed``, ``move_timeout``, ``load_timeout``, ``isolate``, ``jobs``, ``db``, ``out``, ``gauntlet``,
``backend`` (``"local"``, the default, or ``"ray"``) and ``address`` (a Ray cluster's, with
``backend = "ray"``; without it a local Ray instance is started).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from bots.isolation.isolated import LOAD_TIMEOUT
from rbt_arena.errors import InvalidGame, RBTError
from rbt_arena.rules.game import Game, size_text
from tournaments.running.players import Isolation
from tournaments.storage.store import store_identity

DEFAULT_BOTS = ("random", "minimax", "qmix", "maxbelief")
GAME_KEYS = ("window", "rotate", "blind_first", "board", "k", "sensing", "both_blind")
BACKENDS = ("local", "ray")
MAX_MOVE_TIMEOUT = 86400.0
"""The longest move time limit accepted: one day."""


class ConfigError(RBTError, ValueError):
    """A configuration file or value that cannot be used; the message says which and why."""


@dataclass
class TournamentConfig:
    """Everything that defines a tournament. ``game`` holds the board and window settings."""

    name: str = "default"
    bots: list[str] = field(default_factory=lambda: list(DEFAULT_BOTS))
    game: Game = field(default_factory=Game)
    games: int = 100
    seed: int = 0
    move_timeout: float = 5.0
    load_timeout: float = LOAD_TIMEOUT
    isolate: Isolation = Isolation.EXTERNAL
    jobs: int | None = None
    db: str | None = None
    out: str | None = None
    gauntlet: str | None = None
    """A bot of ``bots`` that plays every other; the others do not meet each other."""
    backend: str = "local"
    """Who plays the games: ``"local"`` worker processes or ``"ray"`` tasks (the same games)."""
    address: str | None = None
    """The Ray cluster to join (``"auto"`` or ``HOST:PORT``); None starts a local Ray instance."""

    def describe(self) -> dict[str, Any]:
        """The whole configuration that decides the tables (as written to ``results.json``)."""
        out = {"name": self.name, "bots": self.bots, **self.game.to_dict(), "games": self.games,
               "seed": self.seed, "move_timeout": self.move_timeout}
        return out if self.gauntlet is None else {**out, "gauntlet": self.gauntlet}

    def identity(self) -> dict[str, Any]:
        """What decides every game's result besides its bots and index: a store is for exactly
        one identity. The bots and the number of games are not part of it (a game's seed depends
        only on the tournament seed and its index), so a store can grow: more games, more bots."""
        return store_identity(self.game, self.seed, self.move_timeout)

    def settings_name(self) -> str:
        """The name of a tournament given none: ``"default"`` for the default settings, else the
        settings that differ from them, so that each setting has a store of its own.

            >>> TournamentConfig(game=Game.make(board="5x5", k=4)).settings_name(), TournamentConfig().settings_name()
            ('board5x5-k4', 'default')
        """
        game, usual, parts = self.game, TournamentConfig(), []
        paper = usual.game
        if game.window != paper.window:
            parts.append(f"window{size_text(game.window)}")
        if game.rotate:
            parts.append("rotate")
        if not game.blind_first:
            parts.append("sighted-first")
        if (game.rows, game.cols) != (paper.rows, paper.cols):
            parts.append(f"board{size_text((game.rows, game.cols))}")
        if game.k != paper.k:
            parts.append(f"k{game.k}")
        if game.sensing is not paper.sensing:
            parts.append(game.sensing.value)
        if game.both_blind:
            parts.append("both-blind")
        if self.seed != usual.seed:
            parts.append(f"seed{self.seed}")
        if self.move_timeout != usual.move_timeout:
            parts.append(f"timeout{self.move_timeout:g}")
        return "-".join(parts) or "default"

    @property
    def db_path(self) -> Path:
        return Path(self.db) if self.db is not None else Path("results") / f"{self.name}.sqlite"

    @property
    def out_dir(self) -> Path:
        return Path(self.out) if self.out is not None else Path("results") / self.name


_TYPES: dict[str, Any] = {"name": str, "bots": list, "window": str, "rotate": bool, "blind_first": bool,
                          "board": str, "k": int, "sensing": str, "both_blind": bool, "games": int, "seed": int,
                          "move_timeout": (int, float), "load_timeout": (int, float), "isolate": str, "jobs": int,
                          "db": str, "out": str, "gauntlet": str, "backend": str, "address": str}
KEYS = tuple(_TYPES)


def _checked(key: str, value: Any, where: str) -> Any:
    expected = _TYPES[key]
    if isinstance(value, bool) and expected in (int, (int, float)) or not isinstance(value, expected):
        kind = {(int, float): "number", list: "list of bot specs"}.get(expected, getattr(expected, "__name__", ""))
        raise ConfigError(f"{where}: '{key}' must be a {kind}, got {value!r}")
    if key == "bots":
        if not value or not all(isinstance(b, str) and b.strip() for b in value):
            raise ConfigError(f"{where}: 'bots' must be a non-empty list of bot spec strings")
        value = [b.strip() for b in value]
        if len(set(value)) != len(value):
            raise ConfigError(f"{where}: 'bots' names a bot twice: {value}")
    elif key in ("games", "jobs") and value < 1:
        raise ConfigError(f"{where}: '{key}' must be at least 1, got {value}")
    elif key in ("move_timeout", "load_timeout"):
        value = float(value)
        if not (math.isfinite(value) and 0 < value <= MAX_MOVE_TIMEOUT):
            raise ConfigError(f"{where}: '{key}' must be a number of seconds above 0 and at most "
                              f"{MAX_MOVE_TIMEOUT:g}, got {value!r}")
    elif key == "isolate":
        try:
            value = Isolation.parse(value)
        except ValueError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    elif key == "backend" and value not in BACKENDS:
        raise ConfigError(f"{where}: 'backend' must be one of {', '.join(BACKENDS)}, got {value!r}")
    elif key in ("name", "db", "out", "gauntlet", "address") and not value.strip():
        raise ConfigError(f"{where}: '{key}' must not be empty")
    return value


def load(path: str | None, overrides: dict[str, Any]) -> TournamentConfig:
    """Defaults, then the TOML file at ``path`` (if any), then the non-None ``overrides``
    (the same keys; ``window`` and ``board`` may also be ``(rows, cols)`` pairs)."""
    settings: dict[str, Any] = {}
    name = None
    if path is not None:
        try:
            data = tomllib.loads(Path(path).read_text())
        except FileNotFoundError:
            raise ConfigError(f"config file not found: {path}") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"cannot read config {path}: {exc}") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"config {path} is not valid TOML: {exc}") from None
        unknown = sorted(set(data) - set(KEYS))
        if unknown:
            raise ConfigError(f"config {path}: unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(KEYS))}")
        name = Path(path).stem
        settings.update({k: _checked(k, v, f"config {path}") for k, v in data.items()})
    for key, value in overrides.items():
        if value is None:
            continue
        if key in ("window", "board") and isinstance(value, tuple):
            settings[key] = value
        else:
            settings[key] = _checked(key, value, "command line")
    game_settings = {k: settings.pop(k) for k in GAME_KEYS if k in settings}
    try:
        game = Game.make(**game_settings)
    except InvalidGame as exc:
        raise ConfigError(str(exc)) from None
    config = replace(TournamentConfig(game=game), **settings)
    if "name" not in settings:  # a config file's name, else the settings' own (one store per setting)
        config.name = name or config.settings_name()
    if config.address is not None and config.backend != "ray":
        raise ConfigError("an address is for the ray backend: add --backend ray (backend = \"ray\")")
    if config.gauntlet is not None:
        config.gauntlet = config.gauntlet.strip()
        if config.gauntlet not in config.bots:  # the bot under test joins the field
            config.bots = [config.gauntlet, *config.bots]
        if len(config.bots) < 2:
            raise ConfigError(f"a gauntlet needs other bots than {config.gauntlet!r} (give them with --bots)")
    return config


__all__ = ["ConfigError", "TournamentConfig", "load"]
