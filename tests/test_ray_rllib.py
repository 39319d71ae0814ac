"""RLlib training (save, resume), RLlib checkpoints as policies, and ``compare --backend ray``, on a local Ray.

One local Ray of 2 CPUs serves the whole module. Training runs in this
process on a tiny budget (64 env steps an iteration).
"""

from __future__ import annotations

import importlib.util
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ray = pytest.importorskip("ray")
pytest.importorskip("ray.rllib")

from auv_capture_env import auv_capture_v1, make_policy, run_episode  # noqa: E402
from auv_capture_env.cli import main as cli_main  # noqa: E402
from auv_capture_env.compare import WALL_CLOCK_FIELDS, CompareError, compare_policies  # noqa: E402
from auv_capture_env.rl.rllib_policy import evaluate_modules, load_modules  # noqa: E402

pytestmark = [
    pytest.mark.ray,
    pytest.mark.filterwarnings("ignore:.*Overriding environment rllib-multi-agent-env-v0"),  # RLlib re-registers it
]

ROOT = Path(__file__).resolve().parents[1]
TINY = [
    "--scenario", "random_easy", "--set", "max_steps=40", "--train-batch-size", "64", "--minibatch-size", "32",
    "--num-epochs", "1", "--eval-seeds", "2", "--eval-every", "1", "--hidden", "16",
]  # fmt: skip


@pytest.fixture(scope="module")
def local_ray() -> Iterator[None]:
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def train_rllib() -> ModuleType:
    spec = importlib.util.spec_from_file_location("train_rllib", ROOT / "baselines" / "train_rllib.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["train_rllib"] = module  # its dataclass needs its module registered
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def trained(local_ray: None, train_rllib: ModuleType, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run trained for one iteration (one env runner), then resumed for a second one; its folder."""
    out = tmp_path_factory.mktemp("rllib")
    args = [*TINY, "--num-env-runners", "1", "--seed", "3", "--out", str(out)]
    train_rllib.train(train_rllib.parse_args([*args, "--iterations", "1"]))
    return out / "rllib_ppo_random_easy_seed3"


def _without_wall_clock(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: v for k, v in r.items() if k not in WALL_CLOCK_FIELDS} for r in records]


def test_training_saves_each_iteration_and_resumes(trained: Path, train_rllib: ModuleType) -> None:
    first = trained / "checkpoints" / "iter_00001"
    assert (first / "learner_group" / "learner" / "rl_module" / "shared").is_dir()
    assert (trained / "final" / "rllib_checkpoint.json").is_file()
    evals = train_rllib.read_eval(trained / "eval.jsonl")
    assert [e["iteration"] for e in evals] == [0, 1]
    assert evals[1]["env_steps"] >= 64 and evals[1]["episodes"] == 2
    # The evaluation ran the trained weights: the saved learner's modules give the same episodes.
    config = train_rllib.resolve_env_config(train_rllib.env_config(train_rllib.parse_args(TINY)))
    again = evaluate_modules(load_modules(trained / "final"), [1000, 1001], config=config)
    same = train_rllib.summarize_eval(again, evals[1]["iteration"], evals[1]["env_steps"], evals[1]["wall_s"])
    assert same == evals[1]

    with pytest.raises(SystemExit, match="--resume"):  # a second run into the same folder must ask for --resume
        train_rllib.train(train_rllib.parse_args([*TINY, "--seed", "3", "--out", str(trained.parent)]))

    args = [*TINY, "--num-env-runners", "0", "--seed", "3", "--out", str(trained.parent), "--iterations", "2"]
    train_rllib.train(train_rllib.parse_args([*args, "--resume"]))
    evals = train_rllib.read_eval(trained / "eval.jsonl")
    assert [e["iteration"] for e in evals] == [0, 1, 2]  # went on from iteration 1, not from scratch
    assert evals[2]["env_steps"] >= evals[1]["env_steps"] + 64  # the sample counter was restored too
    assert sorted(p.name for p in (trained / "checkpoints").iterdir()) == ["iter_00001", "iter_00002"]


def test_policy_per_agent_checkpoint_drives_each_auv_with_its_module(
    local_ray: None, train_rllib: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    args = [*TINY, "--num-env-runners", "0", "--policy-per-agent", "--iterations", "1", "--out", str(tmp_path)]
    final = train_rllib.train(train_rllib.parse_args(args))
    assert train_rllib.compare_command(train_rllib.parse_args(args), final) in capsys.readouterr().out
    policy = make_policy(f"rllib:{final}")
    env = auv_capture_v1.parallel_env(scenario="random_easy", max_steps=40)
    result = run_episode(env, policy, seed=5)
    assert policy._module_of == ["auv_0", "auv_1", "auv_2", "auv_3"]  # type: ignore[attr-defined]
    assert 1 <= result["steps"] <= 40


def test_checkpoint_through_compare_ray_backend_equals_local(trained: Path, capsys: pytest.CaptureFixture) -> None:
    checkpoint = f"rllib:{trained / 'final'}"
    policies = ["greedy", "apf", checkpoint]
    seeds = [0, 1, 2]
    local = compare_policies("random_easy", policies, seeds)
    on_ray = compare_policies("random_easy", policies, seeds, backend="ray")
    assert [(r["policy"], r["seed"]) for r in on_ray] == [(p, s) for p in policies for s in seeds]
    assert _without_wall_clock(on_ray) == _without_wall_clock(local)  # record for record
    assert all(r["decision_time_ms"] > 0 for r in on_ray)

    out = trained.parent / "compare"
    code = cli_main(
        [
            *("compare", "--scenario", "random_easy", "--policies", f"greedy,{checkpoint}", "--seeds", "2"),
            *("--backend", "ray", "--out", str(out), "--no-figures"),
        ]
    )
    assert code == 0
    written = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert _without_wall_clock(written) == _without_wall_clock(
        [r for r in local if r["seed"] < 2 and r["policy"] != "apf"]
    )
    assert checkpoint in capsys.readouterr().out


def test_a_failing_task_is_reported_with_its_seed_and_the_others_are_kept(local_ray: None, tmp_path: Path) -> None:
    missing = f"rllib:{tmp_path / 'no_checkpoint'}"
    with pytest.raises(CompareError) as info:
        compare_policies("random_easy", ["greedy", missing], [4, 5], backend="ray")
    failures = info.value.failures
    assert [(f["policy"], f["seed"]) for f in failures] == [(missing, 4), (missing, 5)]
    assert all("FileNotFoundError" in f["error"] and "no_checkpoint" in f["error"] for f in failures)
    assert _without_wall_clock(info.value.records) == _without_wall_clock(
        compare_policies("random_easy", ["greedy"], [4, 5])
    )
    assert "2 of 4 episodes failed" in str(info.value)


def test_printed_compare_command_scores_on_the_training_config(train_rllib: ModuleType, tmp_path: Path) -> None:
    """The follow-up command the script prints carries --scenario and every --set (a 6-AUV run included)."""
    import shlex

    from auv_capture_env.cli import build_parser, config_from_args

    argv = ["--scenario", "random_easy", "--set", "auv.count=6", "--set", "current.kind=none", "--out", str(tmp_path)]
    args = train_rllib.parse_args(argv)
    final = tmp_path / "a run" / "final"  # a space in the path survives the quoting
    words = shlex.split(train_rllib.compare_command(args, final))
    assert words[:2] == ["auv-capture", "compare"]
    parsed = build_parser().parse_args(words[1:])
    assert config_from_args(parsed) == train_rllib.resolve_env_config(train_rllib.env_config(args))
    assert config_from_args(parsed).auv.count == 6
    assert parsed.policies == f"bnwn,rllib:{final}"
