"""The Stable-Baselines3 path: train a MaskablePPO model, play it as ``ppo:model=PATH``, evaluate it exactly."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import skip_without  # noqa: E402

skip_without("rl")

import bots  # noqa: E402
from bots.loading import BotLoadError  # noqa: E402
from rbt_arena.exact.evaluation import evaluate  # noqa: E402
from rbt_arena.rules.game import Game, Seat  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.xdist_group("rl")  # one worker trains the model they share


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> tuple[Path, str]:
    """A model trained for a few thousand steps by the example script, and what it printed."""
    where = tmp_path_factory.mktemp("ppo")
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "train_ppo.py"), "--window", "3x2", "--steps", "2048",
                          "--envs", "4", "--out", "model.zip"], cwd=where, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return where / "model.zip", out.stdout


@pytest.mark.slow
def test_training_on_the_batched_vector_env(tmp_path):
    """``--num-envs``: MaskablePPO on the vector env through the SB3 adapter, saved and evaluated."""
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "train_ppo.py"), "--window", "3x2", "--steps", "2048",
                          "--num-envs", "64", "--out", "vec.zip"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    assert "2,048 steps in 64 batched envs" in out.stdout and (tmp_path / "vec.zip").is_file()
    printed = float(re.search(r"exact value against random: expected return ([+-][0-9.]+)", out.stdout).group(1))
    value = evaluate(bots.load(f"ppo:model={tmp_path / 'vec.zip'}"), bots.load("random"), Game(window=(3, 2)))
    assert round(value.expected_return, 4) == printed


def test_the_sb3_adapter_steps_the_vector_env_with_sb3s_conventions():
    from sb3_contrib.common.maskable.utils import get_action_masks, is_masking_supported
    from stable_baselines3.common.env_checker import check_env  # noqa: F401  (SB3 importable)

    from bots.vector import VectorEnv
    from bots.vector_sb3 import SB3VecEnv

    vec = SB3VecEnv(VectorEnv(5, window="2x2"), seed=3)
    obs = vec.reset()
    same = VectorEnv(5, window="2x2", autoreset_mode="same_step")
    expect, _ = same.reset(seed=3)
    assert all((obs[k] == expect[k]).all() for k in obs)
    assert is_masking_supported(vec) and (get_action_masks(vec) == same.action_masks()).all()
    done_any = False
    for _ in range(12):
        actions = get_action_masks(vec).argmax(axis=1)
        obs, rewards, dones, infos = vec.step(actions)
        expect, expect_rewards, terminated, _, extra = same.step(actions)
        assert (dones == terminated).all() and (rewards == expect_rewards).all()
        for i in range(5):
            if dones[i]:
                done_any = True
                final = infos[i]["terminal_observation"]
                assert (final["observation"] == extra["final_obs"][i]["observation"]).all()
    assert done_any


def _rbt(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tournaments.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


@pytest.mark.slow
def test_training_shows_progress_saves_the_model_and_prints_its_exact_value(model):
    path, printed = model
    assert path.is_file()
    assert re.search(r"steps +2,048/2,048 +mean return", printed)
    assert "saved model.zip  (play it as ppo:model=model.zip)" in printed
    printed_value = float(re.search(r"exact value against random: expected return ([+-][0-9.]+)", printed).group(1))
    value = evaluate(bots.load(f"ppo:model={path}"), bots.load("random"), Game(window=(3, 2))).expected_return
    assert round(value, 4) == printed_value


@pytest.mark.slow
def test_the_saved_model_plays_matches_and_rbt_evaluate_evaluates_it(model):
    path, _ = model
    match = _rbt("match", f"ppo:model={path}", "random", "--games", "20", "--window", "3x2", "--json", cwd=path.parent)
    assert match.returncode == 0, match.stderr
    summary = json.loads(match.stdout)
    assert summary["games"] == 20 and summary["forfeit"] == 0
    assert summary["win"] + summary["draw"] + summary["loss"] + summary["illegal"] == 20
    wrong_seat = _rbt("match", "random", f"ppo:model={path}", "--games", "2", cwd=path.parent)
    assert wrong_seat.returncode == 2 and "cannot sit sighted; it plays blind" in wrong_seat.stderr
    evaluated = _rbt("evaluate", f"ppo:model={path}", "random", "--window", "3x2", "--json", cwd=path.parent)
    assert evaluated.returncode == 0, evaluated.stderr
    exact = json.loads(evaluated.stdout)["expected_return"]
    bot = bots.load(f"ppo:model={path}")
    assert exact == pytest.approx(evaluate(bot, bots.load("random"), Game(window=(3, 2))).expected_return, abs=1e-12)


@pytest.mark.slow
def test_the_bot_plays_what_the_model_predicts(model):
    path, _ = model
    bot = bots.load(f"ppo:model={path}")
    env = bots.SingleAgentEnv(seat="blind", opponent="random", window="3x2", observation="history")
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        bot.reset(Seat.BLIND, __import__("numpy").random.default_rng(seed), env.game)
        done = False
        while not done:
            expected, _ = bot.model.predict(obs, action_masks=env.action_masks(), deterministic=True)
            planes = env.aec.observe_as("blind_0", "planes")
            assert bot.act(planes, env.aec.infos["blind_0"]) == int(expected)
            obs, _, done, _, _ = env.step(int(expected))


@pytest.mark.slow  # 2 s: the checks import torch
def test_bad_ppo_specs_are_one_line_errors(tmp_path):
    with pytest.raises(BotLoadError, match="give the model file: ppo:model=PATH"):
        bots.load("ppo")
    with pytest.raises(BotLoadError, match="model file not found: 'nowhere.zip'"):
        bots.load("ppo:model=nowhere.zip")
    broken = tmp_path / "broken.zip"
    broken.write_text("not a model")
    with pytest.raises(BotLoadError, match="'broken.zip' is not a saved MaskablePPO model"):
        bots.load(f"ppo:model={broken}")


@pytest.mark.slow
def test_the_committed_models_have_the_exact_values_docs_reproduction_gives():
    """models/ppo_blind_<window>.zip (shipped: found from any folder) are the runs of
    docs/reproduction.md's PPO table."""
    section = (ROOT / "docs" / "reproduction.md").read_text().split("## A learned policy: MaskablePPO")[1]
    table = section.split("\n## ")[0]
    rows = re.findall(r"^\| (\dx\d) \| \+[0-9.]+ \| ([+-][0-9.]+) \|", table, re.M)
    assert [w for w, _ in rows] == ["1x1", "2x1", "2x2", "3x1", "3x2"]
    for window, shown in rows:
        bot = bots.load(f"ppo:model=models/ppo_blind_{window}.zip")
        value = evaluate(bot, bots.load("random"), Game.make(window=window)).expected_return
        assert f"{value:+.3f}" == shown, window


@pytest.mark.slow
def test_train_q_trains_saves_plots_and_measures_a_q_network(tmp_path):
    """examples/train_q.py for a few seconds on 3x3: a model that loads as the board's, its
    learning curve, the share of exact best moves; ``qmix:q=net`` plays it."""
    command = [sys.executable, str(ROOT / "examples" / "train_q.py"), "--board", "3x3", "--minutes", "0.03",
               "--num-envs", "8", "--every", "2000", "--check", "--out", "q.npz", "--checkpoint", "run.zip"]
    first = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    steps = int(re.search(r"after ([0-9,]+) steps", first.stdout).group(1).replace(",", ""))
    out = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=600)  # the next session's
    assert out.returncode == 0, out.stderr
    assert f"continuing run.zip after {steps:,} steps" in out.stdout
    assert "saved a Q network for 3x3 k=3 against uniform to q.npz" in out.stdout
    share = float(re.search(r"best move agrees with exact Q's on ([0-9.]+)% of 2,423 positions", out.stdout).group(1))
    assert 0 <= share <= 100 and (tmp_path / "q.png").is_file()
    record = bots.play_game(bots.load(f"qmix:q=net:model={tmp_path / 'q.npz'}"), bots.load("random"), Game(), 0)
    assert record.error is None
    large = subprocess.run([sys.executable, str(ROOT / "examples" / "train_q.py"), "--board", "5x5", "--k", "4",
                            "--minutes", "0.02", "--num-envs", "4", "--opening", "3", "--check", "--check-games", "4",
                            "--out", "q5.npz"],
                           cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert large.returncode == 0, large.stderr
    found = re.search(r"greedy with the board in view against random, 4 games: learned Q scores ([0-9.]+), "
                      r"the search Q ([0-9.]+)", large.stdout)
    assert found and all(0 <= float(v) <= 1 for v in found.groups()), large.stdout
