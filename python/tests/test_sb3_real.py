"""With stable-baselines3 installed (the SB3 comparison's environment, not CI): SB3's own
environment checker, PPO training on SB3VecNavEnv, and the exported policy flown by
trinav's Rust code giving SB3's deterministic actions."""

import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3", reason="SB3 and torch are not installed in CI (python/requirements-sb3.txt)")

import trinav  # noqa: E402
from trinav.sb3 import SB3VecNavEnv, export_sb3_policy  # noqa: E402


def test_sb3_env_checker_accepts_nav_env():
    from stable_baselines3.common.env_checker import check_env

    check_env(trinav.NavEnv("paper-nomap", seed=1), warn=True)


def test_ppo_trains_on_the_vec_env_and_the_export_acts_like_sb3(tmp_path):
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecEnv, VecNormalize

    env = SB3VecNavEnv(4, preset="paper-nomap", seed=1)
    assert isinstance(env, VecEnv)
    venv = VecNormalize(env, clip_obs=10.0)
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=64, n_epochs=2, seed=1, device="cpu",
                policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=torch.nn.Tanh))
    model.learn(2048)
    assert len(model.ep_info_buffer) > 0, "episode statistics reach SB3's logger"
    export_sb3_policy(model, venv, str(tmp_path / "p"), "paper-nomap")
    obs = np.stack([venv.get_original_obs()[i] for i in range(4)]).astype(np.float32)
    want, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    got = trinav._native.policy_act(str(tmp_path / "p"), obs)
    np.testing.assert_allclose(got, np.clip(want, -1, 1), atol=1e-5)
    rows = trinav.evaluate([f"policy:{tmp_path / 'p'}"], sizes=[5], levels=["low"], layouts=2)
    assert len(rows) == 8
