"""The arena's server under load (benchmarks/server_load.py): 50 bots at once play 2,000 games,
and every game is stored exactly once."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from tests.helpers import skip_without  # noqa: E402

skip_without("server")


@pytest.mark.slow
def test_fifty_bots_play_two_thousand_games_and_none_is_lost_or_stored_twice(tmp_path):
    spec = importlib.util.spec_from_file_location("server_load", Path(__file__).parents[1] / "benchmarks" /
                                                  "server_load.py")
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    r = bench.load(clients=50, games=2000, concurrency=25, db=tmp_path / "load.sqlite")
    assert r["failures"] == []
    assert r["stored"] >= 2000 and r["stored"] == r["distinct_ids"] == r["distinct_keys"] == r["ended"]
    assert r["moves"] > 0 and r["rtt"]["load"]["pings"] > 0  # both latencies were measured (never asserted)
    print(f"server per move p50 {r['p50_ms']:.2f} ms, p99 {r['p99_ms']:.2f} ms; ping round trip under the load "
          f"p50 {r['rtt']['load']['p50']:.2f} ms, p99 {r['rtt']['load']['p99']:.2f} ms")
