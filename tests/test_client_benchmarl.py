"""BenchMARL trains on ``auv_capture_v1`` through the task of ``auv_capture_env.rl.benchmarl_task`` (issue 15).

One iteration of MAPPO on a tiny budget, through ``baselines/train_benchmarl.py``
in this process (BenchMARL's import alone takes seconds), plus the task's
specs and seeds without training; IPPO (discrete, dynamic current) and MASAC
(6 AUVs for 4 points, agents leaving) are the slow ones.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("torchrl")
pytest.importorskip("benchmarl")

import torch

from auv_capture_env import auv_capture_v1
from auv_capture_env.core.params import ConfigError
from auv_capture_env.env.infos import INFO_KEYS
from auv_capture_env.rl.benchmarl_task import (
    AUVCaptureBatchedTask,
    AUVCaptureBatchedTaskClass,
    AUVCaptureTask,
    AUVCaptureTaskClass,
    auv_capture_batched_task,
    auv_capture_task,
)
from auv_capture_env.rl.torchrl_env import AUVCaptureTorchRLEnv

pytestmark = [
    pytest.mark.benchmarl,
    pytest.mark.filterwarnings("ignore:PettingZoo in TorchRL is tested:UserWarning"),
    pytest.mark.filterwarnings("ignore::DeprecationWarning"),  # torchrl's SyncDataCollector, BenchMARL's own
    pytest.mark.filterwarnings("ignore:No episode terminated this iteration:UserWarning"),
]

ROOT = Path(__file__).resolve().parents[1]
TINY = [
    "--max-frames", "100", "--frames-per-batch", "100", "--n-envs", "2", "--minibatch-size", "50",
    "--minibatch-iters", "1", "--optimizer-steps", "2", "--train-batch-size", "32", "--memory-size", "400",
    "--eval-episodes", "1", "--hidden", "32,32", "--set", "max_steps=60",
]  # fmt: skip


@pytest.fixture(scope="module")
def script():
    sys.path.insert(0, str(ROOT / "baselines"))
    try:
        import train_benchmarl
    finally:
        sys.path.remove(str(ROOT / "baselines"))
    return train_benchmarl


def run_script(script, tmp_path: Path, *args: str):
    argv = [*TINY, *args, "--out", str(tmp_path)]
    experiment = script.train(script.parse_args(argv))
    assert experiment.n_iters_performed == 1
    assert experiment.total_frames == 100
    runs = list(tmp_path.glob("*/*.json"))
    assert len(runs) == 1
    return experiment, json.loads(runs[0].read_text())


def scalar_names(experiment) -> set[str]:
    return {p.stem for p in Path(experiment.folder_name).rglob("scalars/*.csv")}


@pytest.mark.parametrize("task", ["batched", "pettingzoo"])
def test_mappo_one_iteration(script, tmp_path, task):
    extra = ["--pettingzoo"] if task == "pettingzoo" else []
    experiment, _ = run_script(script, tmp_path, "--algorithm", "mappo", "--scenario", "paper_default", *extra)
    batched = isinstance(experiment.test_env.base_env, AUVCaptureTorchRLEnv)
    assert batched == (task == "batched")
    if batched:  # one env of n_envs worlds, as BenchMARL runs VMAS
        assert experiment.test_env.batch_size == (1,) and experiment.env_func().batch_size == (2,)
    assert experiment.continuous_actions
    assert experiment.group_map == {"auv": [f"auv_{i}" for i in range(4)]}
    assert experiment.state_spec is not None  # MAPPO's critic reads the env's global state
    names = scalar_names(experiment)
    assert {f"collection_auv_info_{k}" for k in INFO_KEYS} <= names
    assert "collection_auv_capture_success_rate" in names
    assert "train_auv_loss_objective" in names


@pytest.mark.slow
def test_ippo_discrete_dynamic_current(script, tmp_path):
    experiment, _ = run_script(
        script, tmp_path, "--algorithm", "ippo", "--scenario", "paper_dynamic_current", "--discrete"
    )
    assert not experiment.continuous_actions
    assert experiment.test_env.base_env.vector_env.config.action_mode == "discrete"


@pytest.mark.slow
def test_masac_six_auvs_done_on_all(script, tmp_path):
    experiment, _ = run_script(
        script, tmp_path, "--algorithm", "masac", "--set", "auv.count=6", "--pettingzoo", "--done-on-all",
        "--scenario", "random_easy",
    )  # fmt: skip
    assert experiment.group_map == {"auv": [f"auv_{i}" for i in range(6)]}
    assert "train_auv_loss_qvalue" in scalar_names(experiment)


def test_task_specs_seeds_and_config():
    task = auv_capture_task("random_easy", max_steps=50, auv={"count": 6})
    assert isinstance(task, AUVCaptureTaskClass)
    assert task.env_name() == "auv_capture"
    assert task.supports_continuous_actions() and task.supports_discrete_actions()
    make = task.get_env_fun(num_envs=2, continuous_actions=True, seed=7, device="cpu")
    first, second = make(), make()
    assert task.max_steps(first) == 50
    assert task.group_map(first) == {"auv": [f"auv_{i}" for i in range(6)]}
    assert task.observation_spec(first)["auv", "observation"].shape[0] == 6
    assert set(task.info_spec(first)["auv", "info"].keys()) == set(INFO_KEYS)
    assert task.state_spec(first) is not None
    assert task.action_mask_spec(first) is None
    # Each env of the factory gets its own seed: the two worlds start from different layouts.
    a, b = first.reset(), second.reset()
    assert not (a["auv", "observation"] == b["auv", "observation"]).all()
    again = task.get_env_fun(num_envs=1, continuous_actions=True, seed=7, device="cpu")().reset()
    assert (again["auv", "observation"] == a["auv", "observation"]).all()
    discrete = task.get_env_fun(num_envs=1, continuous_actions=False, seed=0, device="cpu")()
    assert discrete._env.config.action_mode == "discrete"
    # The default task and the enum's YAML-less default agree.
    assert AUVCaptureTask.AUV_CAPTURE.get_from_yaml().env_kwargs() == {}
    assert AUVCaptureTask.AUV_CAPTURE.get_from_yaml().env_kwargs(continuous_actions=False) == {
        "action_mode": "discrete"
    }
    with pytest.raises(ConfigError):
        auv_capture_task(auv={"count": 0})
    with pytest.raises(TypeError):
        AUVCaptureTask.AUV_CAPTURE.get_task(config={"no_such_key": 1}).env_kwargs()


def test_batched_task_has_the_pettingzoo_tasks_specs_and_passes_torchrls_check():
    from torchrl.envs.utils import check_env_specs

    batched = auv_capture_batched_task("random_easy", max_steps=50, auv={"count": 6})
    assert isinstance(batched, AUVCaptureBatchedTaskClass) and batched.env_name() == "auv_capture"
    wrapped = auv_capture_task("random_easy", max_steps=50, auv={"count": 6})
    env = batched.get_env_fun(num_envs=5, continuous_actions=True, seed=7, device="cpu")()
    lone = wrapped.get_env_fun(num_envs=1, continuous_actions=True, seed=7, device="cpu")()
    assert env.batch_size == (5,) and batched.max_steps(env) == 50 and not batched.has_render(env)
    assert batched.group_map(env) == wrapped.group_map(lone) == {"auv": [f"auv_{i}" for i in range(6)]}
    for spec in ("observation_spec", "info_spec", "state_spec", "action_spec"):
        ours, theirs = getattr(batched, spec)(env), getattr(wrapped, spec)(lone)
        assert set(ours.keys(True, True)) == set(theirs.keys(True, True)), spec
        for key in theirs.keys(True, True):
            assert ours[key].shape == theirs[key].shape, (spec, key)  # BenchMARL reads them unbatched
    assert batched.action_mask_spec(env) is None
    # World b of the batched env starts as parallel_env reset with seed + b.
    first = env.reset()["auv", "observation"]
    for world in (0, 4):
        obs, _ = auv_capture_v1.parallel_env(**batched.env_kwargs()).reset(seed=7 + world)
        assert torch.equal(first[world], torch.as_tensor(np.stack([obs[a] for a in sorted(obs)])))
    check_env_specs(env)
    discrete = batched.get_env_fun(num_envs=2, continuous_actions=False, seed=0, device="cpu")()
    assert discrete.vector_env.config.action_mode == "discrete"
    check_env_specs(discrete)
    assert AUVCaptureBatchedTask.AUV_CAPTURE_BATCHED.get_from_yaml().env_kwargs() == {}
    with pytest.raises(ConfigError):
        auv_capture_batched_task(auv={"count": 0})
    with pytest.raises(ValueError, match="threads"):
        auv_capture_batched_task(threads=0)


def test_the_script_refuses_done_on_all_for_the_batched_task(script):
    with pytest.raises(SystemExit):
        script.parse_args(["--done-on-all"])
    assert script.parse_args([]).n_envs == 60 and script.parse_args(["--pettingzoo"]).n_envs == 4


def test_import_does_not_pull_benchmarl():
    code = "import sys, auv_capture_env; print(any(m.split('.')[0] in ('torch', 'benchmarl', 'torchrl') for m in sys.modules))"
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "False"
