"""Ray Tune sweeps on a local instance with a tiny budget: metrics per update, and a
failed trial restarted from its checkpoint continues exactly where it was."""

import json
import subprocess
import sys

import pytest

ray = pytest.importorskip("ray", reason="ray[tune] is installed by .ci/run (python/requirements-ci.txt)")

from trinav.tune import param_space, run  # noqa: E402

STEPS = 4096  # two updates of 2,048 samples


def weights_digest(result) -> str:
    with result.checkpoint.as_directory() as d:
        with open(f"{d}/model.json") as f:
            return json.load(f)["weights_sha256"]


def test_local_sweep_reports_sb3_metrics_and_restarts_from_checkpoints(tmp_path):
    space = param_space(
        "paper-nomap",
        seeds=[1],
        steps=STEPS,
        grid={"reward.r_bar": [50.0], "fail_after_updates": [None, 1]},
        eval_freq=0,
    )
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        results = run(space, "ci-sweep", str(tmp_path), max_failures=1)
    finally:
        ray.shutdown()
    assert len(results) == 2 and not results.errors
    by_fail = {r.config["fail_after_updates"]: r for r in results}
    clean, failed = by_fail[None], by_fail[1]
    for r in (clean, failed):
        assert r.metrics["time/total_timesteps"] == STEPS
        for k in ("rollout/ep_rew_mean", "train/approx_kl", "train/value_loss", "train/learning_rate", "time/fps"):
            assert k in r.metrics, k
        steps_seen = r.metrics_dataframe["time/total_timesteps"].tolist()
        assert steps_seen[-1] == STEPS
    # Every update is reported. Only the clean trial's history is checked for it: the
    # failed trial raises right after its first report, and Ray may drop a result still in
    # flight when its trial fails (its checkpoint is kept, which the resume below shows).
    assert 2048 in clean.metrics_dataframe["time/total_timesteps"].tolist()
    assert clean.metrics["resumed"] is False
    assert failed.metrics["resumed"] is True
    # The restarted trial resumed from the checkpoint of its first update and ended with
    # the uninterrupted trial's weights, bit for bit.
    assert weights_digest(failed) == weights_digest(clean)


def test_cli_refuses_an_unknown_field_before_starting_ray():
    p = subprocess.run(
        [sys.executable, "-m", "trinav.tune", "--grid", "reward.c9=0.1,0.2", "--steps", "2048"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2
    assert "reward.c9" in p.stderr


def test_cli_help_lists_the_options():
    p = subprocess.run([sys.executable, "-m", "trinav.tune", "--help"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0
    for opt in ("--address", "--storage", "--resume", "--grid", "--seeds"):
        assert opt in p.stdout
