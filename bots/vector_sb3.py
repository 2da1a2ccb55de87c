"""The vector env as a Stable-Baselines3 ``VecEnv``, so ``MaskablePPO`` trains on it as is.

    >>> from sb3_contrib import MaskablePPO                               # doctest: +SKIP
    >>> model = MaskablePPO("MultiInputPolicy", SB3VecEnv(VectorEnv(1024)))  # doctest: +SKIP

Stable-Baselines3 has its own vector API (``step_async``/``step_wait``, the next game's first
observation returned at once, the last one in ``infos[i]["terminal_observation"]``) rather than
Gymnasium's. :class:`SB3VecEnv` runs a :class:`bots.vector.VectorEnv` in same-step autoreset
and translates, and ``env_method("action_masks")`` gives each env's mask, which is how
sb3-contrib's ``MaskablePPO`` asks. Wrap it in SB3's ``VecMonitor`` for episode statistics.
Needs the extra ``rbt-arena[rl]``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bots.vector import VectorEnv
from rbt_arena.extras import missing

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as exc:
    raise missing("rl", "bots.vector_sb3", exc) from None

__all__ = ["SB3VecEnv"]


class SB3VecEnv(VecEnv):
    """A :class:`bots.vector.VectorEnv` (made same-step) behind SB3's ``VecEnv`` API."""

    def __init__(self, envs: VectorEnv, seed: int | None = None) -> None:
        if envs.autoreset_mode.value != "SameStep":
            envs = VectorEnv(envs.num_envs, envs.seat.value, envs.opponent, envs.observation_mode, "same_step",
                             **envs.game.to_dict())
        self.envs, self.render_mode, self._seed = envs, None, seed
        super().__init__(envs.num_envs, envs.single_observation_space, envs.single_action_space)
        self._actions: np.ndarray | None = None

    def seed(self, seed: int | None = None) -> list[int | None]:
        self._seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def reset(self) -> dict[str, np.ndarray]:
        obs, _ = self.envs.reset(seed=self._seed)
        self._seed = None  # later resets go on with each env's own next games
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.int64).reshape(self.num_envs)

    def step_wait(self) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, list[dict]]:
        assert self._actions is not None, "step_async first"
        obs, rewards, terminated, truncated, infos = self.envs.step(self._actions)
        out: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(terminated | truncated).tolist():
            out[i] = {"terminal_observation": infos["final_obs"][i], "TimeLimit.truncated": False}
        return obs, rewards.astype(np.float32), terminated | truncated, out

    def action_masks(self) -> np.ndarray:
        return self.envs.action_masks()

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        if attr_name == "action_masks":
            return [self.action_masks for _ in self._indices(indices)]
        value = getattr(self.envs, attr_name)  # AttributeError, as SB3 expects, if there is none
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.envs, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        rows = self._indices(indices)
        if method_name == "action_masks":
            masks = self.action_masks()
            return [masks[i] for i in rows]
        result = getattr(self.envs, method_name)(*method_args, **method_kwargs)
        return [result for _ in rows]

    def env_is_wrapped(self, wrapper_class: Any, indices: Any = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def close(self) -> None:
        self.envs.close()
