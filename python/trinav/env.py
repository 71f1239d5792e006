"""Gymnasium environments over the Rust navigation environment.

``NavEnv`` is one environment (``gymnasium.Env``); ``VecNavEnv`` is N of them stepped in
Rust in one call (``gymnasium.vector.VectorEnv``, same-step autoreset). Both sit on
``trinav._native.VecEnvCore``, which is the vectorised runner the Rust PPO trainer collects
its rollouts with, so the observations, rewards and episode ends are the training ones.
"""

from __future__ import annotations

import inspect
from typing import Any, Optional

import numpy as np
import gymnasium as gym
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native

__all__ = ["NavEnv", "VecNavEnv", "check_actions"]


class _Buffers:
    """The arrays one native step writes into, allocated once."""

    def __init__(self, n: int, obs_dim: int) -> None:
        self.obs = np.zeros((n, obs_dim), dtype=np.float32)
        self.terminal_obs = np.zeros((n, obs_dim), dtype=np.float32)
        self.rewards = np.zeros(n, dtype=np.float32)
        self.terminated = np.zeros(n, dtype=np.bool_)
        self.truncated = np.zeros(n, dtype=np.bool_)
        self.success = np.zeros(n, dtype=np.int8)
        self.ep_return = np.zeros(n, dtype=np.float64)
        self.ep_len = np.zeros(n, dtype=np.int64)

    def step(self, core: "_native.VecEnvCore", actions: np.ndarray) -> None:
        core.step(
            actions,
            self.obs,
            self.rewards,
            self.terminated,
            self.truncated,
            self.terminal_obs,
            self.success,
            self.ep_return,
            self.ep_len,
        )


def check_actions(actions: Any, num_envs: int, act_dim: int) -> np.ndarray:
    """``actions`` as a C-contiguous float32 array of shape (num_envs, act_dim).

    Accepts any real numeric array-like of that shape, or of shape (num_envs,) when
    act_dim is 1. Raises TypeError for other dtypes and ValueError for other shapes;
    non-finite values are refused by the native step (which names the environment).
    """
    a = np.asarray(actions)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"actions must be a real numeric array (float32 preferred), got dtype {a.dtype}")
    if a.shape == (num_envs,) and act_dim == 1:
        a = a.reshape(num_envs, 1)
    if a.shape != (num_envs, act_dim):
        raise ValueError(f"actions must have shape ({num_envs}, {act_dim}), got {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float32)


def _spaces(core: "_native.VecEnvCore") -> tuple[spaces.Box, spaces.Box]:
    obs = spaces.Box(
        low=np.asarray(core.obs_low, dtype=np.float32),
        high=np.asarray(core.obs_high, dtype=np.float32),
        dtype=np.float32,
    )
    act = spaces.Box(
        low=np.asarray(core.action_low, dtype=np.float32),
        high=np.asarray(core.action_high, dtype=np.float32),
        dtype=np.float32,
    )
    return obs, act


class NavEnv(gym.Env):
    """One navigation environment: the state and reward of a trinav preset (SPEC 8).

    Observation: float32, 10 entries without the map (l, Psi, l(t-1), Psi(t-1), the three
    normalised ranges at t and t-1), 68 with it (64 grid features first). Action: the
    yaw-rate command, float32 of shape (1,) in [-1, 1] rad/s (clipped to the bounds).
    Episodes end on success, collision or exit (``terminated``) or after 512 steps
    (``truncated``); ``info["is_success"]`` is set on the last step.

    Args:
        preset: a training preset (``trinav.PRESETS``), e.g. ``"paper-nomap"``.
        suite: the scenario suite the training worlds come from (``trinav.SUITES``).
        seed: seed of the first ``reset()`` when it is given none.
        env_overrides: nested dict of ``NavEnvConfig`` fields applied to the preset's
            environment, e.g. ``{"reward": {"r_bar": 10.0}}``.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        preset: str = "paper-nomap",
        suite: str = "paper",
        seed: Optional[int] = None,
        env_overrides: Optional[dict] = None,
        render_mode: Optional[str] = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError("NavEnv has no render modes; use trinav.Scenario.render for pictures")
        self._core = _native.VecEnvCore(preset, suite, 1, seed or 0, env_overrides, "never")
        self.observation_space, self.action_space = _spaces(self._core)
        self.render_mode = None
        self._buf = _Buffers(1, self._core.obs_dim)
        self._initial_seed = seed
        self._needs_reset = True

    @property
    def preset(self) -> str:
        return self._core.preset

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None and self._initial_seed is not None:
            seed, self._initial_seed = self._initial_seed, None
        else:
            self._initial_seed = None
        self._core.reset(self._buf.obs, seed)
        self._needs_reset = False
        return self._buf.obs[0].copy(), {}

    def step(self, action):
        if self._core.closed:
            raise RuntimeError("this environment is closed; make a new one")
        if self._needs_reset:
            raise RuntimeError("call reset() first: the environment has not been reset since it was made or its episode ended")
        a = np.asarray(action)
        if a.dtype.kind not in "fiu":
            raise TypeError(f"action must be a real numeric array (float32 preferred), got dtype {a.dtype}")
        if a.shape not in ((1,), ()):
            raise ValueError(f"action must have shape (1,) (the yaw rate, rad/s), got {a.shape}")
        a = np.ascontiguousarray(a.reshape(1, 1), dtype=np.float32)
        b = self._buf
        b.step(self._core, a)
        terminated, truncated = bool(b.terminated[0]), bool(b.truncated[0])
        info: dict[str, Any] = {}
        if terminated or truncated:
            # The native core has already started the next episode; its terminal
            # observation is the one Gymnasium returns here.
            obs = b.terminal_obs[0].copy()
            self._needs_reset = True
            if b.success[0] >= 0:
                info["is_success"] = bool(b.success[0])
        else:
            obs = b.obs[0].copy()
        return obs, float(b.rewards[0]), terminated, truncated, info

    def close(self) -> None:
        self._core.close()
        super().close()


class VecNavEnv(VectorEnv):
    """N navigation environments stepped in Rust in one call (``gymnasium.vector.VectorEnv``).

    Autoreset mode: ``AutoresetMode.SAME_STEP`` (declared in ``metadata``): an environment
    whose episode ends is reset within the same ``step``; the returned observation is the
    new episode's first, and ``infos["final_obs"][i]`` (mask ``infos["_final_obs"]``) is
    the terminal one. ``infos["final_info"]["is_success"]`` and ``infos["episode"]``
    (``r``, ``l``, as ``RecordEpisodeStatistics``) describe the episodes that ended.

    Env i draws its episodes from ChaCha8 stream i + 1 of the seed, as in ``trinav
    train``; ``reset(seed=s)`` restarts every stream from ``s``.

    Args:
        num_envs: number of environments.
        preset, suite, env_overrides: as for ``NavEnv``.
        seed: seed used by the first ``reset()`` when it is given none.
        parallel: ``"auto"`` (rayon only when an env step costs more than 20 us, i.e.
            with the map), ``"always"`` or ``"never"``.
        copy: return fresh arrays from ``reset``/``step`` (default). With ``copy=False``
            they are the env's own buffers, written in place by Rust: two sets are
            alternated, so an array stays valid until the step after the next one.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 8,
        preset: str = "paper-nomap",
        suite: str = "paper",
        seed: Optional[int] = None,
        env_overrides: Optional[dict] = None,
        parallel: str = "auto",
        copy: bool = True,
    ) -> None:
        self._core = _native.VecEnvCore(preset, suite, num_envs, seed or 0, env_overrides, parallel)
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = _spaces(self._core)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.render_mode = None
        self._copy = copy
        self._bufs = [_Buffers(num_envs, self._core.obs_dim) for _ in range(1 if copy else 2)]
        self._k = 0
        self._initial_seed = seed
        self._act_dim = self._core.act_dim

    @property
    def preset(self) -> str:
        return self._core.preset

    def _next(self) -> _Buffers:
        self._k = (self._k + 1) % len(self._bufs)
        return self._bufs[self._k]

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise TypeError(
                "VecNavEnv.reset takes one int seed (env i uses stream i + 1 of it), "
                f"got {type(seed).__name__}"
            )
        super().reset(seed=None if seed is None else int(seed))
        if seed is None and self._initial_seed is not None:
            seed = self._initial_seed
        self._initial_seed = None
        b = self._next()
        self._core.reset(b.obs, None if seed is None else int(seed))
        return (b.obs.copy() if self._copy else b.obs), {}

    def step(self, actions):
        a = check_actions(actions, self.num_envs, self._act_dim)
        b = self._next()
        b.step(self._core, a)
        done = b.terminated | b.truncated
        infos: dict[str, Any] = {}
        if done.any():
            infos["final_obs"] = b.terminal_obs.copy()
            infos["_final_obs"] = done
            infos["final_info"] = {"is_success": b.success == 1, "_is_success": done & (b.success >= 0)}
            infos["_final_info"] = done
            infos["episode"] = {
                "r": np.where(done, b.ep_return, 0.0),
                "l": np.where(done, b.ep_len, 0),
                "_r": done,
                "_l": done,
            }
            infos["_episode"] = done
        if self._copy:
            return b.obs.copy(), b.rewards.copy(), b.terminated.copy(), b.truncated.copy(), infos
        return b.obs, b.rewards, b.terminated, b.truncated, infos

    def close_extras(self, **kwargs: Any) -> None:
        self._core.close()


def _vec_env_args(num_envs: int, **kwargs: Any) -> dict[str, Any]:
    """``VecNavEnv``'s arguments, checked against its signature and completed with its
    defaults, so that ``SB3VecNavEnv`` takes exactly the same ones (but ``copy``)."""
    if "copy" in kwargs:
        raise TypeError("SB3VecNavEnv takes no 'copy' argument: SB3 keeps the arrays it is given")
    bound = inspect.signature(VecNavEnv.__init__).bind(None, num_envs, **kwargs)
    bound.apply_defaults()
    return dict(bound.arguments)
