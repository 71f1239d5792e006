"""trinav.train: the Rust trainer from Python, metrics per update, early stop, exact resume."""

import json

import pytest

import trinav

STEPS = 4096  # two updates of 2,048 samples


def digest(run_dir) -> str:
    return json.loads((run_dir / "checkpoints" / "last" / "model.json").read_text())["weights_sha256"]


def test_train_reports_sb3_metrics_and_matches_a_resumed_run(tmp_path):
    seen = []
    full = trinav.train("paper-nomap", seed=3, steps=STEPS, out=str(tmp_path / "full"), eval_freq=0,
                        callback=lambda m: seen.append(m))
    assert full["total_timesteps"] == STEPS and len(full["updates"]) == 2 == len(seen)
    assert [m["time/total_timesteps"] for m in seen] == [2048, 4096]
    for k in ("time/iterations", "rollout/ep_rew_mean", "train/approx_kl", "train/clip_fraction",
              "train/explained_variance", "train/std", "train/learning_rate", "train/n_updates"):
        assert k in seen[-1], k
    assert (tmp_path / "full" / "progress.csv").exists()

    # Stop after the first update (callback returns False), then resume to the end.
    part = trinav.train("paper-nomap", seed=3, steps=STEPS, out=str(tmp_path / "part"), eval_freq=0,
                        callback=lambda m: False)
    assert part["total_timesteps"] == 2048
    rest = trinav.train("paper-nomap", steps=STEPS, out=str(tmp_path / "part"), eval_freq=0,
                        resume=str(tmp_path / "part" / "checkpoints" / "last"))
    assert rest["total_timesteps"] == STEPS
    assert digest(tmp_path / "part") == digest(tmp_path / "full")


def test_overrides_reach_the_trainer_and_bad_ones_name_the_field(tmp_path):
    cfg = trinav.preset_config("paper-nomap", env_overrides={"reward.c1": 0.8}, ppo_overrides={"ent_coef": 0.0})
    assert cfg["env"]["reward"]["c1"] == 0.8 and cfg["ppo"]["ent_coef"] == 0.0
    a = trinav.train("paper-nomap", seed=1, steps=2048, eval_freq=0)
    b = trinav.train("paper-nomap", seed=1, steps=2048, eval_freq=0, ppo_overrides={"ent_coef": 0.0})
    assert a["updates"][0]["train/loss"] != b["updates"][0]["train/loss"]
    with pytest.raises(ValueError, match="learning_rate"):
        trinav.train("paper-nomap", steps=2048, ppo_overrides={"learning_rate": -1.0})
    with pytest.raises(ValueError, match="unknown field `lr`"):
        trinav.train("paper-nomap", steps=2048, ppo_overrides={"lr": 1e-3})
    with pytest.raises(ValueError, match="unknown preset"):
        trinav.train("pendulum-ish", steps=2048)


def test_callback_errors_propagate_and_resume_checks_the_environment(tmp_path):
    def boom(m):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        trinav.train("paper-nomap", seed=1, steps=STEPS, out=str(tmp_path / "a"), eval_freq=0, callback=boom)
    last = str(tmp_path / "a" / "checkpoints" / "last")
    with pytest.raises(ValueError, match="another environment"):
        trinav.train("paper-nomap", steps=STEPS, out=str(tmp_path / "b"), resume=last,
                     env_overrides={"signed_bearing": True})
    with pytest.raises(ValueError, match="no-such"):
        trinav.train("paper-nomap", steps=STEPS, resume=str(tmp_path / "no-such"))


def test_the_suite_decides_the_training_worlds():
    # A preset's suite worlds follow the suite given; `dense` is the CLI preset's own.
    assert trinav.SUITES == ("paper", "paper-v1", "dense", "forest", "walls", "arena", "traffic", "mixed")
    assert trinav.preset_config("paper-nomap")["env"]["world"]["suite"] == "paper"
    assert trinav.preset_config("paper-nomap", suite="dense")["env"]["world"]["suite"] == "dense"
    a = trinav.train("paper-nomap", seed=1, steps=2048, eval_freq=0, suite="paper")
    b = trinav.train("paper-nomap", seed=1, steps=2048, eval_freq=0, suite="dense")
    assert a["updates"][0]["train/loss"] != b["updates"][0]["train/loss"]
    with pytest.raises(ValueError, match="unknown suite `sparse`; known suites: paper, paper-v1, dense, forest, walls, arena, traffic, mixed"):
        trinav.preset_config("paper-nomap", suite="sparse")
