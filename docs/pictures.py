"""The site's picture of a game, made by the project's own render: ``docs/img/game.png``.

    python docs/pictures.py        # needs matplotlib (the plots extra) to write the PNG

One game of ``qmix`` (blind) against ``random`` (sighted), 2x2 window, seed 5, left to right: each
blind turn once its window is shown, then the end, each the env's ``rgb_array`` render (the
board, the window tinted, what the blind seat knows with unknown cells grey). The report's
screenshot (``docs/img/report.png``) is taken as ``tests/test_browser.py`` takes it, and the scale
plot (``docs/img/scale.png``) is ``rbt scale``'s. ``tests/test_docs.py`` checks that the committed
picture is what this script makes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import bots
from rbt_arena import Game, Seat
from rbt_arena.envs.render import rgb
from rbt_arena.rules.state import replay

OUT = Path(__file__).resolve().parent / "img" / "game.png"


def game_strip(blind: str = "qmix", sighted: str = "random", seed: int = 5) -> np.ndarray:
    """The picture: the render at each blind decision and at the end, side by side."""
    game = Game()
    record = bots.play_game(bots.load(blind), bots.load(sighted), game, seed)
    states = list(replay(game, record.moves, record.windows))
    shown = [s for s in states if s.to_move is Seat.BLIND and not s.needs_window]
    frames = [rgb(state) for state in [*shown, states[-1]]]
    gap = np.full((frames[0].shape[0], 24, 3), 255, dtype=np.uint8)
    return np.concatenate([part for frame in frames for part in (frame, gap)][:-1], axis=1)


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    OUT.parent.mkdir(exist_ok=True)
    plt.imsave(OUT, game_strip())
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
