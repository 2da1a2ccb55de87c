"""Spec strings: one name for a bot everywhere (CLI, configs, Python).

``NAME[:key=value,...]`` where NAME is a built-in name, an entry point of group
``rbt_arena.bots``, ``package.module:Class`` or ``path/to/file.py[:Class]``.

    >>> load("maxbelief:ties=sample").ties
    'sample'
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any

from bots.base import Bot
from rbt_arena import memo
from rbt_arena.errors import RBTError

BUILTIN: dict[str, str] = {
    "random": "bots.builtin.simple:RandomBot",
    "minimax": "bots.builtin.simple:MinimaxBot",
    "qmix": "bots.builtin.belief_bots:QMixBot",
    "maxbelief": "bots.builtin.belief_bots:MaxBeliefBot",
    "fib": "bots.builtin.fib:FIBBot",
    "optimal": "bots.builtin.optimal:OptimalBot",
    "bestresponse": "bots.builtin.best_response:BestResponseBot",
    "equilibrium": "bots.builtin.equilibrium:EquilibriumBot",
    "pomcp": "bots.builtin.pomcp:POMCPBot",
    "ppo": "bots.adapters.ppo:PPOBot",
    "openspiel": "bots.adapters.openspiel:OpenSpielBot",
}
"""Each built-in bot's name and its class (``module:Class``, imported when first loaded: a bot
that is never used costs nothing, and bot modules may load nested specs without a cycle)."""
GROUP = "rbt_arena.bots"


class BotLoadError(RBTError, ValueError):
    """A spec string that does not name a loadable bot; the message says why."""


@lru_cache(maxsize=1)
def _plugins() -> dict[str, Any]:
    from importlib.metadata import entry_points  # 30 ms: only when a name is not built in

    return {ep.name: ep for ep in entry_points(group=GROUP)}


def available() -> list[str]:
    """Names usable as NAME: built-ins first, then installed entry points."""
    return list(BUILTIN) + sorted(set(_plugins()) - set(BUILTIN))


def _split(spec: str) -> tuple[str, str]:
    """``"pkg.mod:Cls:k=v"`` → ``("pkg.mod:Cls", "k=v")``; a segment without '=' is a class name."""
    head, _, rest = spec.partition(":")
    if rest and head not in BUILTIN and head not in _plugins():
        first, _, params = rest.partition(":")
        if "=" not in first:
            return f"{head}:{first}", params
    return head, rest


def _parse_params(text: str, spec: str) -> dict[str, str]:
    params = {}
    for item in filter(None, (p.strip() for p in text.split(","))):
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise BotLoadError(f"bad parameter {item!r} in bot spec {spec!r}: expected key=value")
        params[key.strip()] = value.strip()
    return params


def _from_file(path_text: str, cls_name: str | None, spec: str) -> type:
    path = Path(path_text)
    if not path.is_file():
        raise BotLoadError(f"bot file not found: {path_text!r} (in spec {spec!r})")
    module_name = f"rbt_user_bot_{abs(hash(str(path.resolve())))}"
    module = sys.modules.get(module_name)
    if module is None:
        loader_spec = importlib.util.spec_from_file_location(module_name, path)
        if loader_spec is None or loader_spec.loader is None:
            raise BotLoadError(f"cannot import bot file {path_text!r} (in spec {spec!r}): not a Python file")
        module = importlib.util.module_from_spec(loader_spec)
        try:
            loader_spec.loader.exec_module(module)
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # SystemExit too: a bot file must not end the program
            detail = (f"it called sys.exit({exc.code!r})" if isinstance(exc, SystemExit)
                      else f"{type(exc).__name__}: {exc}")
            raise BotLoadError(f"could not import bot file {path_text!r}: {detail}") from None
        sys.modules[module_name] = module
    if cls_name:
        if not hasattr(module, cls_name):
            raise BotLoadError(f"bot file {path_text!r} has no class {cls_name!r} (in spec {spec!r})")
        return getattr(module, cls_name)
    found = [
        obj
        for obj in vars(module).values()
        if inspect.isclass(obj) and issubclass(obj, Bot) and obj.__module__ == module.__name__
    ]
    if len(found) != 1:
        names = ", ".join(c.__name__ for c in found) or "none"
        raise BotLoadError(
            f"bot file {path_text!r} must define exactly one Bot subclass or name one with "
            f"'{path_text}:Class' (found: {names})"
        )
    return found[0]


def _attr(module: Any, name: str, spec: str) -> Any:
    try:
        return getattr(module, name)
    except AttributeError:
        raise BotLoadError(f"{module.__name__!r} has no attribute {name!r} (in spec {spec!r})") from None


def builtin_class(name: str) -> type[Bot]:
    """The class of the built-in bot ``name``.

        >>> builtin_class("qmix").__name__
        'QMixBot'
    """
    module, _, cls = BUILTIN[name].partition(":")
    return getattr(importlib.import_module(module), cls)


def is_builtin_bot(bot: object) -> bool:
    """Whether ``bot`` is an instance of a built-in bot's own class (not of a subclass)."""
    cls = type(bot)
    return f"{cls.__module__}:{cls.__qualname__}" in _BUILTIN_CLASSES


_BUILTIN_CLASSES = frozenset(BUILTIN.values())


def _resolve(name: str, spec: str) -> type:
    if name in BUILTIN:
        return builtin_class(name)
    plugins = _plugins()
    if name in plugins:
        try:
            return plugins[name].load()
        except Exception as exc:
            raise BotLoadError(f"entry point {name!r} failed to load: {exc}") from exc
    path_part, _, cls_name = name.partition(":")
    if path_part.endswith(".py"):
        return _from_file(path_part, cls_name or None, spec)
    if cls_name:
        try:
            module = importlib.import_module(path_part)
        except ImportError as exc:
            raise BotLoadError(f"cannot import module {path_part!r} (in spec {spec!r}): {exc}") from exc
        return _attr(module, cls_name, spec)
    raise BotLoadError(
        f"unknown bot {name!r}; available: {', '.join(available())}, "
        "or package.module:Class, or path/to/file.py[:Class]"
    )


def _convert(value: str, default: Any, key: str, spec: str) -> Any:
    try:
        if isinstance(default, bool):
            if value.lower() in ("1", "true", "yes", "on"):
                return True
            if value.lower() in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if isinstance(default, int):
            return int(value)
        if isinstance(default, float):
            return float(value)
    except ValueError:
        kind = {bool: "true or false", int: "a whole number", float: "a number"}[type(default)]
        raise BotLoadError(f"parameter {key}={value!r} of bot spec {spec!r} must be {kind}") from None
    return value


def load(spec: str) -> Bot:
    """A fresh bot from its spec string, e.g. ``"qmix:opponent_model=epsilon:0.2"``."""
    if not isinstance(spec, str) or not spec.strip():
        raise BotLoadError(f"a bot spec must be a non-empty string, got {spec!r}")
    spec = spec.strip()
    cls, kwargs = _resolve_spec(spec)
    try:
        bot = cls(**dict(kwargs))
    except (ValueError, TypeError) as exc:
        raise BotLoadError(f"bad parameter for bot {_split(spec)[0]!r}: {exc}") from None
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # a constructor that fails is a bot that does not load
        raise BotLoadError(f"bot {spec!r} failed to load: {type(exc).__name__}: {exc}") from None
    bot.spec = spec
    _check_seats(bot, spec)
    return bot


def _check_seats(bot: Bot, spec: str) -> None:
    seats = bot.seats
    if isinstance(seats, str) or not isinstance(seats, (tuple, list)) or not seats:
        raise BotLoadError(f"bot {spec!r} can sit no seat: its seats must be 'blind' and/or 'sighted', got {seats!r}")
    wrong = [s for s in seats if s not in ("blind", "sighted")]
    if wrong:
        raise BotLoadError(f"bot {spec!r} declares seats {tuple(seats)!r}: each must be 'blind' or 'sighted', "
                           f"not {', '.join(map(repr, wrong))}")


def check_spec(spec: str) -> None:
    """Check what can be checked of ``spec`` without running code that is not ours: a built-in
    name and its parameters, an installed entry point's name, a bot file that exists. (Loading an
    external bot is left to the process it runs isolated in.)"""
    if not isinstance(spec, str) or not spec.strip():
        raise BotLoadError(f"a bot spec must be a non-empty string, got {spec!r}")
    name, params = _split(spec.strip())
    if name in BUILTIN:
        _resolve_spec(spec.strip())
        return
    _parse_params(params, spec)
    path, _, cls_name = name.partition(":")
    if name in _plugins() or (cls_name and not path.endswith(".py")):
        return  # an entry point or package.module:Class: importing it would run it
    if path.endswith(".py"):
        if not Path(path).is_file():
            raise BotLoadError(f"bot file not found: {path!r} (in spec {spec!r})")
        return
    raise BotLoadError(f"unknown bot {name!r}; available: {', '.join(available())}, "
                       "or package.module:Class, or path/to/file.py[:Class]")


def bot_file(spec: str) -> str | None:
    """The bot file a spec names (``my_bot.py:Cls:k=v`` names ``my_bot.py``), or None.

        >>> bot_file("my_bot.py:Cls:k=v"), bot_file("qmix")
        ('my_bot.py', None)
    """
    path = _split(spec.strip())[0].partition(":")[0]
    return path if path.endswith(".py") else None


def is_builtin(spec: str) -> bool:
    """Whether ``spec`` names a built-in bot (``qmix:q=minimax`` is; ``my_bot.py`` is not)."""
    return _split(spec.strip())[0] in BUILTIN


def split_specs(text: str) -> list[str]:
    """A comma-separated list of bot specs, where an item ``key=value`` (its first ``=`` before
    any ``:``) continues the parameters of the spec before it:

        >>> split_specs("qmix:opponent_model=minimax,q=minimax,random")
        ['qmix:opponent_model=minimax,q=minimax', 'random']

    A spec's name never holds ``=``, so the list cannot be read two ways."""
    specs: list[str] = []
    for item in (i.strip() for i in text.split(",")):
        if not item:
            raise BotLoadError(f"empty bot spec in the list {text!r}")
        eq, colon = item.find("="), item.find(":")
        if eq >= 0 and (colon < 0 or eq < colon):  # key=value: a parameter of the previous spec
            if not specs:
                raise BotLoadError(f"the list {text!r} starts with a parameter ({item!r}), not a bot")
            specs[-1] += ("," if _split(specs[-1])[1] else ":") + item
        else:
            specs.append(item)
    return specs


@memo.function("bot specs")
def _resolve_spec(spec: str) -> tuple[type, tuple[tuple[str, Any], ...]]:
    """The class and converted parameters of a spec (cached: tournaments load bots per game)."""
    name, param_text = _split(spec)
    cls = _resolve(name, spec)
    if not (inspect.isclass(cls) and issubclass(cls, Bot)):
        raise BotLoadError(f"{name!r} is not a bot: it must be a subclass of bots.Bot")
    positional = getattr(cls, "positional", None)  # openspiel:ismcts:k=v is openspiel:bot=ismcts,k=v
    first, colon, rest = param_text.partition(":")
    if positional and first and "=" not in first:
        param_text = f"{positional}={first}" + (f",{rest}" if colon else "")
    params = _parse_params(param_text, spec)
    allowed = {}
    if cls.__init__ is not object.__init__:  # whose signature inspect parses from text (~15 ms)
        allowed = {
            p.name: p.default
            for p in list(inspect.signature(cls.__init__).parameters.values())[1:]
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
        }
    for key in params:
        if key not in allowed:
            names = ", ".join(allowed) or "none"
            raise BotLoadError(f"bot {name!r} has no parameter {key!r} (parameters: {names})")
    return cls, tuple((k, _convert(v, allowed[k], k, spec)) for k, v in params.items())


def seats_of(spec: str) -> tuple[str, ...]:
    """The seats the bot named by ``spec`` can play."""
    return tuple(load(spec).seats)
