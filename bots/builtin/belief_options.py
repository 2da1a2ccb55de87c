"""The options of the belief bots (:mod:`bots.builtin.belief_bots`): which belief they keep
(``belief=auto|exact|particles``, with its ``n``), and their opponent models beyond the named
ones: a sighted bot (``bot:<spec>``, its table registered per game) and, both seats blind, a blind
bot whose belief the bot tracks.

    >>> _belief_kind("auto:n=512"), _belief_kind("exact")
    (('auto', 512), ('exact', None))
"""

from __future__ import annotations

from typing import Any, cast

from bots.base import Bot, PolicyBot
from bots.loading import load
from rbt_arena import memo
from rbt_arena.belief.blind_opponent import BlindOpponentTracker
from rbt_arena.errors import UnsupportedGame
from rbt_arena.fully_observable.opponents import register, sighted_table
from rbt_arena.policies import reset_for_engine
from rbt_arena.rules.game import Game, Seat

BELIEFS = {"auto": 256, "exact": None, "particles": 64}
"""Each belief and its default N (see the module docstring)."""


def _belief_kind(text: str) -> tuple[str, int | None]:
    """``("exact", None)``, or ``("auto" | "particles", N)`` from ``auto[:n=N]`` / ``particles[:n=N]``."""
    if text == "exact":
        return text, None
    name, _, option = text.partition(":")
    if name in ("auto", "particles"):
        n_text = option.removeprefix("n=") if option.startswith("n=") or not option else None
        if n_text is None:
            raise ValueError(f"belief {name} takes n=N, got {option!r}")
        try:
            n = int(n_text) if n_text else BELIEFS[name]
        except ValueError:
            n = 0
        if n is None or n < 1:
            raise ValueError(f"belief {name} needs n, a whole number of boards of at least 1, got {n_text!r}")
        return name, n
    raise ValueError(f"unknown belief {text!r}; choose auto[:n=N], exact or particles[:n=N]")


# (opponent model, game, seat) -> the tracker of a blind opponent (both seats blind)
_BLIND_OPPONENTS: dict[tuple, BlindOpponentTracker] = memo.table("blind opponent trackers")


_BLIND_MODELS = {"uniform": "random", "minimax": "minimax"}
"""The named opponent models that have a blind bot to play them."""


def blind_opponent(model: str, game: Game, seat: Seat) -> BlindOpponentTracker:
    """The tracker of a blind opponent played by the model ``model`` (``uniform``: the ``random``
    bot; ``minimax``; ``bot:<spec>``: a blind PolicyBot), one per process."""
    key = (model, game, seat)
    found = _BLIND_OPPONENTS.get(key)
    if found is None:
        spec = model.removeprefix("bot:") if model.startswith("bot:") else _BLIND_MODELS.get(model)
        if spec is None:
            raise UnsupportedGame(f"opponent model {model!r} is a sighted one; in a both-blind game choose uniform, "
                                  "minimax or bot:<spec> with a blind PolicyBot")
        bot = load(spec)
        if "blind" not in bot.seats or not isinstance(bot, PolicyBot):
            raise UnsupportedGame(f"opponent model {model!r} needs a blind PolicyBot in a both-blind game")
        uniform = None if spec == "random" else cast(PolicyBot, load("random"))
        found = _BLIND_OPPONENTS[key] = BlindOpponentTracker(game, seat, bot, uniform)
    return found


# (sighted spec, game) -> registered model name
_MODELS: dict[tuple[str, Game], str] = memo.table("bot opponent models")


def model_bot(name: str) -> Any:
    """The sighted bot of an opponent model ``bot:<spec>`` (None for the named models)."""
    if not (isinstance(name, str) and name.startswith("bot:")):
        return None
    bot = load(name.removeprefix("bot:"))
    if "sighted" not in bot.seats or type(bot).policy is Bot.policy:
        raise ValueError(f"opponent model {name!r} needs a sighted bot with a policy(board) (a bots.PolicyBot)")
    return bot


def model_for(bot: Bot, game: Game) -> str:
    """The registered opponent model of a sighted bot in ``game`` (its table built once)."""
    key = (bot.spec, game)
    found = _MODELS.get(key)
    if found is None:
        reset_for_engine(bot, Seat.SIGHTED, game)
        found = _MODELS[key] = register(sighted_table(bot.policy, game, bot.spec))
    return found


__all__ = ["BELIEFS", "blind_opponent", "model_bot", "model_for"]
