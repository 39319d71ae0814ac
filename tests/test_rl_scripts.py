"""End-to-end runs of the RL scripts and of sb3: models through the CLI, each in a fresh interpreter, tiny budgets."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[1]
FAST = ["--scenario", "random_easy", "--set", "max_steps=25"]
TINY_TRAIN = [
    *FAST, "--n-envs", "1", "--n-steps", "32", "--batch-size", "64", "--eval-seeds", "1", "--no-progress",
]  # fmt: skip


def run(*args: str, timeout: float = 180) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    env["MPLBACKEND"] = "Agg"
    proc = subprocess.run(
        [sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert proc.returncode == 0, f"exit {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    return proc


def eval_steps(run_dir: Path) -> list[int]:
    return [json.loads(line)["timesteps"] for line in (run_dir / "eval.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """Demos of the default expert, then PPO cloned from them and fine-tuned (checkpoints every 128 steps)."""
    out = tmp_path_factory.mktemp("rl")
    demos = out / "demos.npz"
    proc = run("baselines/collect_demos.py", *FAST, "--episodes", "2", "--out", str(demos))
    assert demos.exists() and "samples from" in proc.stdout
    proc = run(
        "baselines/train_sb3.py", *TINY_TRAIN, "--total-steps", "384", "--eval-every", "192",
        "--checkpoint-every", "128", "--init-from-demos", str(demos), "--bc-epochs", "2", "--out", str(out / "runs"),
    )  # fmt: skip
    assert "behaviour cloning on" in proc.stderr
    return out, out / "runs" / "ppo_random_easy_seed0_bc"


def test_train_writes_model_checkpoints_and_evaluations(trained):
    _, run_dir = trained
    assert (run_dir / "model.zip").exists() and json.loads((run_dir / "args.json").read_text())["seed"] == 0
    checkpoints = sorted(p.name for p in (run_dir / "checkpoints").glob("ckpt_*.zip"))
    assert checkpoints[:3] == ["ckpt_0000000128.zip", "ckpt_0000000256.zip", "ckpt_0000000384.zip"]
    assert eval_steps(run_dir) == [0, 192, 384]
    record = json.loads((run_dir / "eval.jsonl").read_text().splitlines()[-1])
    assert 0.0 <= record["success_rate"] <= 1.0 and record["episodes"] == 1


def test_the_exported_actor_carries_its_own_evaluation(tmp_path):
    """The last periodic evaluation (320) falls inside PPO's last rollout: the final actor (384) is evaluated too."""
    from auv_capture_env.policies.pretrained import load_weights

    run(
        "baselines/train_sb3.py", *TINY_TRAIN, "--total-steps", "384", "--eval-every", "320",
        "--checkpoint-every", "0", "--out", str(tmp_path),
    )  # fmt: skip
    run_dir = tmp_path / "ppo_random_easy_seed0"
    assert eval_steps(run_dir) == [0, 320, 384]
    meta = load_weights(run_dir / "model.npz").metadata
    assert meta["eval"]["timesteps"] == meta["timesteps"] == 384


def test_resume_continues_from_the_last_checkpoint(trained):
    out, run_dir = trained
    # Simulate an interruption after the 256-step checkpoint.
    (run_dir / "checkpoints" / "ckpt_0000000384.zip").unlink()
    proc = run(
        "baselines/train_sb3.py", *TINY_TRAIN, "--total-steps", "512", "--eval-every", "192",
        "--checkpoint-every", "128", "--init-from-demos", str(out / "demos.npz"), "--out", str(out / "runs"), "--resume",
    )  # fmt: skip
    assert "resuming ppo_random_easy_seed0_bc from ckpt_0000000256.zip at 256 steps" in proc.stderr
    assert "behaviour cloning" not in proc.stderr  # a resumed run does not clone again
    assert "512 steps" in proc.stdout
    assert eval_steps(run_dir) == [0, 192, 256, 384, 512]  # the records after the checkpoint were dropped
    assert (run_dir / "checkpoints" / "ckpt_0000000512.zip").exists()


def test_saved_model_runs_through_run_and_compare(trained, tmp_path):
    _, run_dir = trained
    model = f"sb3:{run_dir / 'model.zip'}"
    proc = run(
        "-m",
        "auv_capture_env.cli",
        "run",
        *FAST,
        "--policy",
        model,
        "--episodes",
        "2",
        "--json",
        str(tmp_path / "r.jsonl"),
    )
    rows = [json.loads(line) for line in (tmp_path / "r.jsonl").read_text().splitlines()]
    assert [r["policy"] for r in rows] == [model, model] and "success rate" in proc.stdout
    proc = run(
        "-m", "auv_capture_env.cli", "compare", "--scenario", "paper_default", "--policies", f"greedy,{model}",
        "--seeds", "2", "--out", str(tmp_path / "cmp"), "--no-figures",
    )  # fmt: skip
    records = json.loads((tmp_path / "cmp" / "results.json").read_text())
    assert sorted({r["policy"] for r in records}) == sorted(["greedy", model]) and len(records) == 4
    assert f"| {model} | 2 |" in proc.stdout


def test_off_policy_algorithms_train(tmp_path):
    # SAC through the script; TD3 through the same train() in this process (saves an interpreter start).
    proc = run(
        "baselines/train_sb3.py", *TINY_TRAIN, "--algo", "sac", "--total-steps", "200", "--eval-every", "0",
        "--checkpoint-every", "100", "--batch-size", "32", "--buffer-size", "2000", "--out", str(tmp_path),
    )  # fmt: skip
    assert "sac_random_easy_seed0: 2" in proc.stdout
    sys.path.insert(0, str(ROOT / "baselines"))
    try:
        import train_sb3
    finally:
        sys.path.remove(str(ROOT / "baselines"))
    args = train_sb3.parse_args([*TINY_TRAIN, "--algo", "td3", "--total-steps", "200", "--eval-every", "0",
                                 "--checkpoint-every", "100", "--batch-size", "32", "--buffer-size", "2000", "--out", str(tmp_path)])  # fmt: skip
    train_sb3.train(args)
    for algo in ("sac", "td3"):
        run_dir = tmp_path / f"{algo}_random_easy_seed0"
        assert (run_dir / "model.zip").exists() and (run_dir / "checkpoints" / "replay_buffer.pkl").exists()
        assert len(list((run_dir / "checkpoints").glob("ckpt_*.zip"))) >= 2


def test_learning_curve_and_ppo_rate_scripts(tmp_path):
    run(
        "baselines/learning_curve.py", *FAST, "--total-steps", "128", "--n-envs", "1", "--demo-episodes", "2",
        "--eval-every", "0", "--eval-seeds", "1", "--compare-seeds", "2", "--bc-epochs", "1", "--no-progress",
        "--out", str(tmp_path),
    )  # fmt: skip
    assert (tmp_path / "learning_curve.png").stat().st_size > 10_000
    table = (tmp_path / "table.md").read_text()
    for name in ("bnwn", "greedy", "random", "ppo", "ppo_bc"):
        assert f"| {name} | 2 |" in table
    proc = run("benchmarks/ppo_rate.py", "--worlds", "1", "--steps", "256", "--repeats", "1")
    assert "| adapter |" in proc.stdout and "| dummy |" in proc.stdout


def test_collect_demos_names_a_missing_expert(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "baselines/collect_demos.py", "--policy", "bnwm", "--out", str(tmp_path / "x.npz")],
        cwd=ROOT, env=env, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert proc.returncode == 2 and "unknown policy 'bnwm'" in proc.stderr


def test_behaviour_cloning_sees_the_observations_vecnormalize_gives_ppo():
    # Under VecNormalize, PPO's policy reads normalized observations: the demos must be cloned in the same units.
    from stable_baselines3.common.vec_env import VecNormalize

    from auv_capture_env import auv_capture_v1
    from auv_capture_env.rl.demos import collect_demos
    from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv

    sys.path.insert(0, str(ROOT / "baselines"))
    try:
        import train_sb3
    finally:
        sys.path.remove(str(ROOT / "baselines"))
    config = auv_capture_v1.parallel_env(scenario="random_easy", max_steps=20).config
    demos = collect_demos("greedy", [0, 1], config=config)
    norm = VecNormalize(AUVCaptureSB3VecEnv(2, config=config), norm_obs=True, norm_reward=True, gamma=0.9)
    seen, scale = train_sb3.normalized_demos(demos, norm, gamma=0.9)
    np.testing.assert_allclose(norm.obs_rms.mean, demos.observations.mean(axis=0), rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(seen.observations, norm.normalize_obs(demos.observations).astype(np.float32))
    assert not np.array_equal(seen.observations, demos.observations)
    np.testing.assert_array_equal(seen.actions, demos.actions)
    assert scale == pytest.approx(1.0 / np.sqrt(norm.ret_rms.var + norm.epsilon)) and scale != 1.0
    unchanged, one = train_sb3.normalized_demos(demos, None, gamma=0.9)
    assert unchanged is demos and one == 1.0
