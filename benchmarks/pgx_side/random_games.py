"""Random games/s of pgx's ``tic_tac_toe`` on the CPU, vmapped: run in pgx's own environment.

    python -m venv /tmp/pgxenv && /tmp/pgxenv/bin/pip install pgx jax jaxlib
    /tmp/pgxenv/bin/python benchmarks/pgx_side/random_games.py --batches 1024,8192,65536

pgx and JAX are never dependencies of rbt-arena: this script runs in an environment of its own
(``benchmarks/batch_throughput.py --pgx-python PATH`` starts it). For each batch size it jits
one function that plays a whole batch of games to the end (nine plies, each a uniformly random
legal move per game, ``jax.lax.fori_loop``), compiles it, then times ``--games`` games' worth of
calls (``block_until_ready``), and prints one JSON line: ``{"batch": games_per_second, ...}``.
"""

from __future__ import annotations

import argparse
import json
import time

import jax
import jax.numpy as jnp
import pgx


def playout(env: pgx.Env, batch: int):
    init, step = jax.vmap(env.init), jax.vmap(env.step)

    @jax.jit
    def play(key: jax.Array) -> jax.Array:
        key, sub = jax.random.split(key)
        state = init(jax.random.split(sub, batch))

        def ply(i: int, carry: tuple) -> tuple:
            state, key = carry
            key, sub = jax.random.split(key)
            logits = jnp.where(state.legal_action_mask, 0.0, -jnp.inf)
            action = jax.random.categorical(sub, logits, axis=-1)
            return step(state, action), key

        state, _ = jax.lax.fori_loop(0, 9, ply, (state, key))
        return state.terminated.sum()

    return play


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", default="1024,8192,65536")
    parser.add_argument("--games", type=int, default=1_000_000, help="games timed per batch size")
    args = parser.parse_args()
    env = pgx.make("tic_tac_toe")
    out = {}
    for batch in (int(b) for b in args.batches.split(",")):
        play = playout(env, batch)
        key = jax.random.PRNGKey(0)
        assert int(play(key).block_until_ready()) == batch  # compiled, and every game ended
        calls = max(1, args.games // batch)
        start = time.perf_counter()
        for i in range(calls):
            play(jax.random.PRNGKey(i + 1)).block_until_ready()
        out[batch] = calls * batch / (time.perf_counter() - start)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
