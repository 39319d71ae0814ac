"""Scenario files and --set values: plain data only, no aliases, no duplicate keys, bounded size, UTF-8."""

from __future__ import annotations

import pytest

from auv_capture_env.cli import CLIError, parse_overrides
from auv_capture_env.scenarios import ScenarioError, load_scenario
from auv_capture_env.scenarios.yaml_io import MAX_YAML_BYTES, YAMLInputError, parse_yaml

BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [*{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}]\n"
    for i in range(8)
)


def test_plain_yaml_reads_as_safe_load_would():
    assert parse_yaml("auv: {count: 6}\nmax_steps: 50\nxs: [1, 2.5, null, true]\n") == {
        "auv": {"count": 6},
        "max_steps": 50,
        "xs": [1, 2.5, None, True],
    }


def test_an_alias_bomb_is_refused_at_once(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text("auv:\n  count: *i\n" + BOMB.replace("a: &a", "z: &a"), encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"aliases .* are not accepted"):
        load_scenario(str(path))
    with pytest.raises(CLIError, match="aliases"):
        parse_overrides(["auv.count=[&a [1, 2], *a]"])


def test_a_duplicate_key_is_refused_with_its_line(tmp_path):
    path = tmp_path / "twice.yaml"
    path.write_text("max_steps: 50\nauv: {count: 4}\nmax_steps: 80\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"duplicate key 'max_steps' \(line 3"):
        load_scenario(str(path))
    with pytest.raises(YAMLInputError, match="duplicate key 'count'"):
        parse_yaml("auv: {count: 4, count: 5}")


def test_a_file_that_is_not_utf8_is_a_clear_error(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes('description: "pr\xe9vu"\n'.encode("latin-1"))
    with pytest.raises(ScenarioError, match=r"not UTF-8 text \(byte 16 is 0xe9\)"):
        load_scenario(str(path))


def test_a_huge_file_is_refused_before_parsing(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_text("# " + "x" * MAX_YAML_BYTES + "\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="larger than"):
        load_scenario(str(path))


def test_yaml_errors_are_one_line():
    with pytest.raises(YAMLInputError) as caught:
        parse_yaml("auv: {count: [1, 2}\n")
    assert "\n" not in str(caught.value) and "line 1" in str(caught.value)


def test_an_error_about_a_huge_nested_value_is_short_and_fast():
    from auv_capture_env.core.config import config_from_dict
    from auv_capture_env.core.params import ConfigError

    value: list = ["x"] * 9
    for _ in range(12):  # 9**13 leaves if printed in full
        value = [value] * 9
    with pytest.raises(ConfigError, match=r"auv\.count: must be an integer, got \[\[\[\.\.\.\]") as caught:
        config_from_dict({"auv": {"count": value}})
    assert len(str(caught.value)) < 400
