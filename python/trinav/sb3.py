"""``SB3VecNavEnv``: the vectorised navigation environment as a Stable-Baselines3 ``VecEnv``.

Semantics are SB3's: ``step_wait`` returns ``(obs, rewards, dones, infos)`` with
``dones = terminated | truncated``; an environment whose episode ended is reset at once
and ``infos[i]["terminal_observation"]`` holds its last observation;
``infos[i]["TimeLimit.truncated"]`` is True when the episode was cut by the 512-step
limit rather than ended; ``infos[i]["episode"]`` (``r``, ``l``, ``t``, as SB3's
``Monitor``) and ``infos[i]["is_success"]`` describe it.

When stable-baselines3 is installed the class derives from its ``VecEnv`` (so
``PPO("MlpPolicy", SB3VecNavEnv(...))`` uses it directly, without ``DummyVecEnv``);
without it, it is a plain class with the same protocol, so it needs no torch.
"""

from __future__ import annotations

import time
from typing import Any, Iterable, Optional, Sequence

import numpy as np

from . import _native
from .env import _Buffers, _spaces, _vec_env_args, check_actions

try:  # stable-baselines3 imports torch; only use it when it is there
    from stable_baselines3.common.vec_env import VecEnv as _Base  # type: ignore

    HAVE_SB3 = True
except ImportError:  # pragma: no cover - depends on the installation
    _Base = object
    HAVE_SB3 = False

__all__ = ["SB3VecNavEnv", "HAVE_SB3", "export_sb3_policy"]


class SB3VecNavEnv(_Base):  # type: ignore[misc, valid-type]
    """N navigation environments stepped in Rust, with SB3's ``VecEnv`` protocol.

    Args: as ``trinav.VecNavEnv`` (``num_envs``, then by keyword ``preset``, ``suite``,
    ``seed``, ``env_overrides``, ``parallel``; not ``copy``). ``seed(s)`` sets the seed of
    the next ``reset()`` (env i then uses ChaCha8 stream i + 1 of ``s``).
    """

    def __init__(self, num_envs: int = 8, **kwargs: Any) -> None:
        a = _vec_env_args(num_envs, **kwargs)
        seed = a["seed"]
        self._core = _native.VecEnvCore(
            a["preset"], a["suite"], num_envs, seed or 0, a["env_overrides"], a["parallel"]
        )
        obs_space, act_space = _spaces(self._core)
        self.render_mode = None  # read by SB3's VecEnv.__init__
        if HAVE_SB3:
            super().__init__(num_envs, obs_space, act_space)
        else:
            self.num_envs = num_envs
            self.observation_space = obs_space
            self.action_space = act_space
            self.reset_infos: list[dict[str, Any]] = [{} for _ in range(num_envs)]
            self._seeds: list[Optional[int]] = [None for _ in range(num_envs)]
            self._options: list[dict[str, Any]] = [{} for _ in range(num_envs)]
        self.render_mode = None
        self._buf = _Buffers(num_envs, self._core.obs_dim)
        self._pending_seed = seed
        self._actions: Optional[np.ndarray] = None
        self._t0 = np.full(num_envs, time.perf_counter())

    # --- VecEnv protocol -------------------------------------------------------------

    def reset(self) -> np.ndarray:
        seed, self._pending_seed = self._pending_seed, None
        self._core.reset(self._buf.obs, seed)
        self._t0[:] = time.perf_counter()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self._seeds = [None for _ in range(self.num_envs)]
        return self._buf.obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = check_actions(actions, self.num_envs, self._core.act_dim)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        a, self._actions = self._actions, None
        b = self._buf
        b.step(self._core, a)
        dones = b.terminated | b.truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            now = time.perf_counter()
            for i in np.flatnonzero(dones):
                info = infos[i]
                info["terminal_observation"] = b.terminal_obs[i].copy()
                info["TimeLimit.truncated"] = bool(b.truncated[i] and not b.terminated[i])
                info["episode"] = {"r": float(b.ep_return[i]), "l": int(b.ep_len[i]), "t": round(now - self._t0[i], 6)}
                if b.success[i] >= 0:
                    info["is_success"] = bool(b.success[i])
                self._t0[i] = now
        return b.obs.copy(), b.rewards.copy(), dones, infos

    def step(self, actions: np.ndarray):
        self.step_async(actions)
        return self.step_wait()

    def seed(self, seed: Optional[int] = None) -> Sequence[Optional[int]]:
        """Seeds the next ``reset()``; returns the seed for each environment."""
        self._pending_seed = None if seed is None else int(seed)
        return [self._pending_seed] * self.num_envs

    def close(self) -> None:
        self._core.close()

    def _indices(self, indices: Any) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return list(indices)

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The attribute of the (shared) environment description, once per index."""
        return [getattr(self, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        return [getattr(self, method_name)(*method_args, **method_kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        # The Rust environments record episode statistics themselves (``info["episode"]``),
        # as SB3's Monitor would; they are not Gymnasium wrappers.
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[Optional[np.ndarray]]:
        return [None for _ in range(self.num_envs)]

    def render(self, mode: Optional[str] = None) -> Optional[np.ndarray]:
        return None


def export_sb3_policy(model: Any, vec_normalize: Any, path: str, preset: str, suite: str = "paper",
                      env_overrides: Optional[dict] = None) -> None:
    """Writes an SB3 ``PPO`` model trained on this environment as a trinav checkpoint.

    The actor, ``log_std`` and critic of SB3's ``MlpPolicy`` (separate ``pi`` / ``vf``
    networks, as the paper's settings) are stored in trinav's layout with the
    ``VecNormalize`` observation statistics, so ``trinav.evaluate(["policy:" + path])``
    and ``trinav eval --methods policy:PATH`` fly it with the same Rust code as the
    policies trinav trains. ``vec_normalize`` is None when observations were not
    normalised.
    """
    from .env import _native as native

    sd = {k: v.detach().cpu().numpy().astype(np.float32) for k, v in model.policy.state_dict().items()}

    def linears(prefix: str) -> list[str]:
        idx = sorted({int(k[len(prefix):].split(".")[0]) for k in sd if k.startswith(prefix)})
        return [f"{prefix}{i}" for i in idx]

    actor = linears("mlp_extractor.policy_net.") + ["action_net"]
    critic = linears("mlp_extractor.value_net.") + ["value_net"]
    parts: list[np.ndarray] = []
    for layer in actor:
        parts += [sd[f"{layer}.weight"].ravel(), sd[f"{layer}.bias"].ravel()]
    parts.append(sd["log_std"].ravel())
    for layer in critic:
        parts += [sd[f"{layer}.weight"].ravel(), sd[f"{layer}.bias"].ravel()]
    pi = [sd[f"{layer}.weight"].shape[0] for layer in actor[:-1]]
    vf = [sd[f"{layer}.weight"].shape[0] for layer in critic[:-1]]
    act = getattr(model.policy.activation_fn, "__name__", type(model.policy.activation_fn).__name__).lower()
    if act not in ("tanh", "relu"):
        raise ValueError(f"activation {act} has no trinav equivalent (tanh or relu)")
    ppo = {"net_arch": {"pi": pi, "vf": vf}, "activation": act, "normalize_obs": vec_normalize is not None}
    if vec_normalize is not None:
        ppo["clip_obs"] = float(vec_normalize.clip_obs)
        ppo["norm_epsilon"] = float(vec_normalize.epsilon)
        mean, var = vec_normalize.obs_rms.mean, vec_normalize.obs_rms.var
    else:
        n = sd[f"{actor[0]}.weight"].shape[1]
        mean, var = np.zeros(n), np.ones(n)
    native.export_policy(
        str(path), preset, np.concatenate(parts).tolist(), [float(x) for x in mean], [float(x) for x in var],
        suite=suite, env_overrides=env_overrides, ppo_overrides=ppo,
    )
