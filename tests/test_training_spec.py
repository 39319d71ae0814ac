"""The warning of a trained policy run on a config unlike its training config, and how to read a file's metadata."""

from __future__ import annotations

import json
import warnings

import pytest

from auv_capture_env import auv_capture_v1, make_policy, run_episode
from auv_capture_env.cli import main as cli_main
from auv_capture_env.policies.training_spec import (
    TrainingSpecWarning,
    config_differences,
    training_config,
    warn_if_unlike_training,
)
from auv_capture_env.scenarios import load_scenario


def test_a_shipped_policy_on_its_own_scenario_does_not_warn():
    env = auv_capture_v1.parallel_env(scenario="random_crossing")  # max_steps too: it sets the time-left field
    with warnings.catch_warnings():
        warnings.simplefilter("error", TrainingSpecWarning)
        run_episode(env, make_policy("pretrained:ippo_random_crossing"), seed=0)


def test_a_shipped_policy_on_another_scenario_warns_naming_the_differences():
    """The issue's case: ippo_random_crossing on paper_dynamic_current runs (no error) and says what differs."""
    env = auv_capture_v1.parallel_env(scenario="paper_dynamic_current", max_steps=5)
    with pytest.warns(TrainingSpecWarning) as caught:
        result = run_episode(env, make_policy("pretrained:ippo_random_crossing"), seed=0)
    assert result["steps"] >= 1
    message = str(caught[0].message)
    assert "pretrained:ippo_random_crossing was trained on scenario 'random_crossing'" in message
    assert "auv.max_speed: trained on 5.0, this env 6.6" in message  # the paper scenarios' faster AUVs
    assert "more" in message  # more than six keys differ; the rest are counted


def test_overrides_in_the_metadata_are_part_of_the_training_config():
    metadata = {"scenario": "random_easy", "scenario_overrides": ["auv.count=6", "current.kind=none"]}
    trained = training_config(metadata)
    assert trained == load_scenario("random_easy", auv={"count": 6}, current={"kind": "none"})
    with warnings.catch_warnings():
        warnings.simplefilter("error", TrainingSpecWarning)
        warn_if_unlike_training("p", metadata, trained)
    with pytest.warns(
        TrainingSpecWarning, match=r"--set auv.count=6 --set current.kind=none.*auv.count: trained on 6, this env 4"
    ):
        warn_if_unlike_training("p", metadata, load_scenario("random_easy", current={"kind": "none"}))


@pytest.mark.parametrize("metadata", [{}, {"scenario": "no_such_scenario"}, {"scenario": 3}])
def test_metadata_without_a_loadable_scenario_gives_no_warning(metadata):
    assert training_config(metadata) is None
    with warnings.catch_warnings():
        warnings.simplefilter("error", TrainingSpecWarning)
        warn_if_unlike_training("p", metadata, load_scenario("random_easy"))


def test_config_differences_names_each_dotted_key_once():
    a, b = load_scenario("random_easy"), load_scenario("random_easy", max_steps=77, auv={"max_speed": 4.0})
    assert config_differences(a, a) == []
    assert config_differences(a, b) == [
        "auv.max_speed: trained on 5.0, this env 4.0",
        f"max_steps: trained on {a.max_steps}, this env 77",
    ]


def test_cli_prints_a_weight_files_metadata(capsys):
    assert cli_main(["policies"]) == 0
    listing = capsys.readouterr().out
    assert "auv-capture policies --metadata pretrained:ippo_random_easy" in listing
    assert cli_main(["policies", "--metadata", "pretrained:ippo_random_easy"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["metadata"]["scenario"] == "random_easy" and shown["spec"]["auv.count"] == 4


@pytest.mark.parametrize(
    ("arg", "pattern"), [("greedy", "pretrained:NAME or npz:PATH"), ("pretrained:nope", "no weight file")]
)
def test_cli_metadata_of_a_bad_name_is_a_usage_error(arg, pattern, capsys):
    assert cli_main(["policies", "--metadata", arg]) == 2
    assert pattern in capsys.readouterr().err
