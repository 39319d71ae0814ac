"""Training recipes (baselines/recipes/*.yaml): validation, and a tiny-budget run of each."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "baselines"))

from recipe import RecipeError, list_recipes, load_recipe, parse_recipe  # noqa: E402

from auv_capture_env.scenarios import list_scenarios  # noqa: E402

RECIPES = list_recipes()


def test_required_recipes_exist():
    for name in ("ippo_random_easy", "ippo_random_medium", "ippo_paper_static_current"):
        assert name in RECIPES


@pytest.mark.parametrize("name", RECIPES)
def test_recipe_is_valid(name):
    recipe = load_recipe(name)
    assert recipe.scenario in list_scenarios()
    assert len(recipe.seeds) >= 3 and recipe.total_steps > 0
    for phase in recipe.curriculum:
        assert phase.scenario in list_scenarios()


def test_recipe_errors_name_the_key():
    base = {"scenario": "random_easy"}
    with pytest.raises(RecipeError, match="x: bad: unknown key"):
        parse_recipe({**base, "bad": 1}, "r", "x")
    with pytest.raises(RecipeError, match=r"ppo\.lr: unknown key"):
        parse_recipe({**base, "ppo": {"lr": 1e-3}}, "r", "x")
    with pytest.raises(RecipeError, match=r"ppo\.n_steps: expected int"):
        parse_recipe({**base, "ppo": {"n_steps": "many"}}, "r", "x")
    with pytest.raises(RecipeError, match="scenario: required"):
        parse_recipe({"seeds": [0]}, "r", "x")
    with pytest.raises(RecipeError, match="algo"):
        parse_recipe({**base, "algo": "qmix"}, "r", "x")
    with pytest.raises(RecipeError, match="curriculum: phase steps sum"):
        parse_recipe({**base, "total_steps": 10, "curriculum": [{"scenario": "random_easy", "steps": 5}]}, "r", "x")
    with pytest.raises(RecipeError, match=r"curriculum\[0\]: missing keys"):
        parse_recipe({**base, "curriculum": [{"scenario": "random_easy"}]}, "r", "x")
    assert parse_recipe({**base, "ppo": {"learning_rate": "3e-4"}}, "r", "x").ppo.learning_rate == 3e-4
    with pytest.raises(RecipeError, match="frame_stack: must be positive"):
        parse_recipe({**base, "frame_stack": 0}, "r", "x")
    with pytest.raises(RecipeError, match="frame_stack: stacked frames are for the IPPO"):
        parse_recipe({**base, "algo": "mappo", "frame_stack": 4}, "r", "x")
    assert parse_recipe({**base, "frame_stack": 4}, "r", "x").frame_stack == 4
    with pytest.raises(RecipeError, match=r"ppo\.learning_rate_schedule: expected one of"):
        parse_recipe({**base, "ppo": {"learning_rate_schedule": "cosine"}}, "r", "x")
    with pytest.raises(RecipeError, match=r"ppo\.learning_rate_schedule: a schedule over a curriculum"):
        phases = [{"scenario": "random_easy", "steps": 4_000_000}]
        parse_recipe({**base, "ppo": {"learning_rate_schedule": "linear"}, "curriculum": phases}, "r", "x")
    with pytest.raises(RecipeError, match=r"normalize\.obs_var_floor: must be finite and >= 0"):
        parse_recipe({**base, "normalize": {"obs": True, "obs_var_floor": -0.1}}, "r", "x")
    assert parse_recipe({**base, "normalize": {"obs": True, "obs_var_floor": 0}}, "r", "x").normalize.obs_var_floor == 0
    with pytest.raises(RecipeError, match="family: families are for IPPO on their own"):
        parse_recipe({**base, "algo": "mappo", "family": "easy_family"}, "r", "x")


def test_linear_learning_rate_falls_to_zero_over_the_run():
    pytest.importorskip("stable_baselines3")
    import train_sb3

    args = train_sb3.parse_args(["--recipe", "ippo_lr_linear_random_medium", "--n-envs", "2"])
    assert args.lr_schedule == "linear" and args.learning_rate == 3e-4
    config = train_sb3.resolve_config(args)
    env = train_sb3.make_env(args, config)
    try:
        model = train_sb3.make_model(args, env, None)
        rates = [model.lr_schedule(p) for p in (1.0, 0.5, 0.0)]
    finally:
        env.close()
    assert rates == pytest.approx([3e-4, 1.5e-4, 0.0])
    assert train_sb3.parse_args(["--recipe", "ippo_random_medium"]).lr_schedule == "constant"


@pytest.mark.slow
@pytest.mark.parametrize("name", RECIPES)
def test_recipe_trains_for_a_tiny_budget(name, tmp_path):
    pytest.importorskip("stable_baselines3")
    import train_sb3  # in process: the script's command line runs in a subprocess in test_rl_scripts.py

    from auv_capture_env import auv_capture_v1
    from auv_capture_env.cli import parse_overrides
    from auv_capture_env.policies.pretrained import load_weights, spec_mismatches

    assert train_sb3.main([
        "--recipe", name, "--total-steps", "512", "--n-envs", "2", "--n-steps", "32",
        "--batch-size", "64", "--eval-every", "256", "--eval-seeds", "1", "--checkpoint-every", "256",
        "--set", "max_steps=25", "--demo-episodes", "2", "--no-progress", "--out", str(tmp_path),
    ]) == 0  # fmt: skip
    run_dir = tmp_path / f"{name}_seed{load_recipe(name).seeds[0]}"
    args = json.loads((run_dir / "args.json").read_text())
    assert args["recipe"] == name
    weights = load_weights(run_dir / "model.npz")
    assert weights.metadata["recipe"] == name and weights.metadata["timesteps"] >= 512
    recipe = load_recipe(name)
    if recipe.normalize.obs:  # the floor the recipe trained under is the one the file applies
        assert weights.obs_var_floor == recipe.normalize.obs_var_floor
    # The exported actor is the one evaluated last (the shipping rule reads that evaluation).
    assert weights.metadata["eval"]["timesteps"] == weights.metadata["timesteps"]
    env = auv_capture_v1.parallel_env(scenario=recipe.scenario, **parse_overrides(recipe.set))
    assert spec_mismatches(weights, env.config, env.observation_spec) == []


@pytest.mark.slow
def test_checkpoint_curve_scores_every_checkpoint_on_held_out_seeds(tmp_path):
    pytest.importorskip("stable_baselines3")
    from test_rl_scripts import run

    name = "ippo_random_easy"
    run(
        "baselines/train_sb3.py", "--recipe", name, "--total-steps", "512", "--n-envs", "2", "--n-steps", "32",
        "--batch-size", "64", "--eval-every", "0", "--eval-seeds", "1", "--checkpoint-every", "256",
        "--no-progress", "--out", str(tmp_path),
    )  # fmt: skip
    out = tmp_path / "curve.png"
    proc = run(
        "baselines/checkpoint_curve.py", "--recipe", name, "--runs", str(tmp_path), "--seeds", "2",
        "--seed-start", "6000", "--out", str(out),
    )  # fmt: skip
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(out.with_suffix(".json").read_text())
    points = data["curves"][name]["0"]
    assert [step for step, _ in points] == sorted(step for step, _ in points) and len(points) >= 2
    assert all(0.0 <= value <= 1.0 for _, value in points)
    assert data["seeds"] == [6000, 6001] and 0.0 <= data["bnwn"]["random_easy"] <= 1.0
    assert f"| `{name}` | 0 |" in proc.stdout


def test_speed_figure_draws_reached_and_missed_levels(tmp_path):
    pytest.importorskip("stable_baselines3")
    import learning_curve

    speed = {
        "ippo_random_easy": {0: {"to_greedy_s": 60.0, "to_bnwn_s": 300.0}, 1: {"to_greedy_s": 90.0, "to_bnwn_s": None}}
    }
    ends = {"ippo_random_easy": {0: 600.0, 1: 620.0}}
    out = tmp_path / "speed.png"
    learning_curve.plot_speed(speed, ends, out, "test machine")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
