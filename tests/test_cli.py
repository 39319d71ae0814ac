"""End-to-end smoke runs of the command line and the scripts, each in a fresh interpreter."""

from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from auv_capture_env.cli import main
from auv_capture_env.core.config import config_from_dict, config_to_dict
from auv_capture_env.core.files import read_journal
from auv_capture_env.scenarios import list_scenarios, load_scenario

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str, cwd: Path = ROOT, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run ``python *args`` from the checkout (no install needed), capturing text output."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    env["MPLBACKEND"] = "Agg"
    return subprocess.run(
        [sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )


def cli(*args: str, cwd: Path = ROOT, separate: bool = False, **kwargs) -> subprocess.CompletedProcess[str]:
    """``auv-capture *args``: in this process (fast), or in a fresh one with ``separate=True``.

    In this process, what ``main`` prints to stdout and stderr is captured and
    its exit status returned, as a subprocess would give them; an exception
    that escapes ``main`` (a traceback on the command line) fails the test.
    """
    if separate:
        return run("-m", "auv_capture_env.cli", *args, cwd=cwd, **kwargs)
    out, err = io.StringIO(), io.StringIO()
    before = os.getcwd()
    try:
        os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(list(args))
    finally:
        os.chdir(before)
    return subprocess.CompletedProcess(["auv-capture", *args], code, out.getvalue(), err.getvalue())


def assert_ok(proc: subprocess.CompletedProcess[str]) -> None:
    assert proc.returncode == 0, f"exit {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"


def assert_usage_error(proc: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert proc.returncode == 2, f"exit {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("auv-capture: error: "), proc.stderr
    for fragment in fragments:
        assert fragment in lines[0]


# ------------------------------------------------------------------ run


def test_run_one_episode_prints_table_and_summary():
    proc = cli("run", "--episodes", "1", "--seed", "0")
    assert_ok(proc)
    out = proc.stdout
    for column in (
        "seed",
        "success",
        "steps",
        "capture",
        "path length per AUV",
        "turns per AUV",
        "energy",
        "collisions",
    ):
        assert column in out
    assert "success rate" in out and "mean total path length" in out


def test_run_json_prints_one_object_per_episode():
    proc = cli("run", "--json", "--episodes", "2", "--seed", "3")
    assert_ok(proc)
    records = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [r["seed"] for r in records] == [3, 4]
    for r in records:
        assert r["policy"] == "greedy" and r["scenario"] == "default"
        assert {"success", "steps", "capture_time", "path_length", "turns", "energy", "collisions"} <= set(r)
        assert len(r["path_length"]) == len(r["turns"]) == len(r["energy"]) == 4
        assert abs(sum(r["path_length"]) - r["path_length_total"]) < 1e-9


def test_run_with_overrides():
    proc = cli("run", "--set", "auv.count=5", "--set", "max_steps=20", "--json")
    assert_ok(proc)
    record = json.loads(proc.stdout.splitlines()[0])
    assert len(record["path_length"]) == 5
    assert record["steps"] <= 20


def test_run_with_config_file(tmp_path):
    path = tmp_path / "scenario.yaml"
    path.write_text("description: test\nauv: {count: 6}\nmax_steps: 15\n", encoding="utf-8")
    proc = cli("run", "--config", str(path), "--json")
    assert_ok(proc)
    record = json.loads(proc.stdout.splitlines()[0])
    assert len(record["path_length"]) == 6
    assert record["steps"] <= 15


def test_run_with_a_shipped_scenario_name():
    proc = cli("run", "--config", "paper_default", "--set", "max_steps=10", "--json")
    assert_ok(proc)
    assert json.loads(proc.stdout.splitlines()[0])["steps"] <= 10


def test_unknown_scenario_name():
    assert_usage_error(cli("run", "--config", "no_such_scenario"), "no_such_scenario")


@pytest.mark.slow
def test_run_video_writes_an_animated_gif(tmp_path):
    iio = pytest.importorskip("imageio.v3")
    path = tmp_path / "episode.gif"
    proc = cli("run", "--video", str(path), "--set", "max_steps=10", cwd=tmp_path)
    assert_ok(proc)
    assert path.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    frames = iio.imread(path, index=None)
    assert frames.ndim == 4 and frames.shape[0] > 1 and frames.shape[-1] == 3


def test_run_video_rejects_unknown_format(tmp_path):
    assert_usage_error(cli("run", "--video", str(tmp_path / "x.avi")), ".gif or .mp4")
    assert_usage_error(cli("run", "--render", str(tmp_path / "x.avi")), "--render", ".gif or .mp4")
    assert_usage_error(cli("run", "--plot", str(tmp_path / "x.jpg")), "--plot", ".png")


def test_scenarios_lists_every_shipped_scenario():
    proc = cli("scenarios")
    assert_ok(proc)
    names = {line.split()[0] for line in proc.stdout.splitlines()}
    assert {"paper_no_current", "paper_static_current", "paper_dynamic_current", "paper_comparison"} <= names
    assert {"random_easy", "random_medium", "random_hard"} <= names
    assert all(len(line.split(None, 1)) == 2 for line in proc.stdout.splitlines())  # a description each


@pytest.mark.slow
def test_run_scenario_writes_plot_and_json_records(tmp_path):
    plot, records = tmp_path / "final.png", tmp_path / "runs.json"
    proc = cli(
        "run", "--scenario", "paper_static_current", "--episodes", "2", "--seed", "5",
        "--set", "max_steps=15", "--plot", str(plot), "--json", str(records),
    )  # fmt: skip
    assert_ok(proc)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = [json.loads(line) for line in records.read_text().splitlines()]
    assert [r["seed"] for r in rows] == [5, 6]
    assert all(r["scenario"] == "paper_static_current" for r in rows)
    assert "path length per AUV" in proc.stdout  # the table is still printed


# ------------------------------------------------------------ policies, config


def test_policies_lists_the_registry():
    proc = cli("policies")
    assert_ok(proc)
    names = [line.split()[0] for line in proc.stdout.splitlines()]
    assert {"greedy", "random"} <= set(names)


def test_config_prints_every_default_as_yaml():
    proc = cli("config")
    assert_ok(proc)
    data = yaml.safe_load(proc.stdout)
    assert data["auv"]["count"] == 4
    assert data["workspace"] == {"width": 300.0, "height": 300.0}
    assert list(data)[:2] == ["workspace", "auv"]  # the config's order, not sorted


def test_config_output_reads_back_as_a_config_file(tmp_path):
    proc = cli("config", "--set", "auv.count=6", "--set", "current.kind=vortex")
    assert_ok(proc)
    path = tmp_path / "resolved.yaml"
    path.write_text(proc.stdout, encoding="utf-8")
    again = cli("config", "--config", str(path))
    assert_ok(again)
    assert again.stdout == proc.stdout


def test_config_of_a_scenario_with_hand_placed_moving_obstacles():
    proc = cli("config", "--scenario", "paper_no_current")
    assert_ok(proc)
    assert yaml.safe_load(proc.stdout)["moving_obstacles"]["obstacles"][0]["motion"]


@pytest.mark.parametrize("name", list_scenarios())
def test_every_scenario_dumps_as_yaml_and_reads_back_as_the_same_config(name):
    config = load_scenario(name)
    text = yaml.safe_dump(config_to_dict(config), sort_keys=False)
    assert config_from_dict(yaml.safe_load(text)) == config


def test_version():
    proc = cli("--version", separate=True)  # also: python -m auv_capture_env.cli runs as a program
    assert_ok(proc)
    assert proc.stdout.startswith("auv-capture ")


# ---------------------------------------------------------------- errors


def test_a_layout_that_cannot_be_drawn_is_one_line_not_a_traceback():
    proc = cli("run", "--set", "static_obstacles.clearance=400", "--episodes", "1", separate=True)
    assert_usage_error(proc, "could not place 20 static obstacles")


def test_config_out_of_range_names_the_key():
    assert_usage_error(cli("config", "--set", "auv.count=0"), "auv.count")


def test_unknown_policy():
    assert_usage_error(cli("run", "--policy", "nope"), "nope", "greedy")


def test_bad_set_syntax():
    assert_usage_error(cli("run", "--set", "badsyntax"), "badsyntax")


def test_missing_config_file(tmp_path):
    missing = tmp_path / "missing.yaml"
    assert_usage_error(cli("run", "--config", str(missing)), str(missing))


def test_config_file_that_is_not_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n", encoding="utf-8")
    assert_usage_error(cli("run", "--config", str(path)), str(path), "mapping")


def test_main_returns_the_status_without_exiting():
    from auv_capture_env.cli import main

    assert main(["config", "--set", "auv.count=0"]) == 2
    assert main(["--version"]) == 0


# ------------------------------------------------------------ scripts


@pytest.mark.slow
def test_step_rate_benchmark_runs():
    assert_ok(run(str(ROOT / "benchmarks" / "step_rate.py"), "--steps", "200", "--repeats", "1"))


@pytest.mark.slow
def test_soak_runs():
    proc = run(str(ROOT / "benchmarks" / "soak.py"), "--steps", "500")
    assert_ok(proc)
    assert "growth after warm-up" in proc.stdout
    vector = run(str(ROOT / "benchmarks" / "soak.py"), "--num-envs", "4", "--scenario", "random_easy", "--steps", "200")
    assert_ok(vector)
    assert "4 worlds of random_easy" in vector.stdout and "steps:       200" in vector.stdout


@pytest.mark.slow
def test_make_frame_runs(tmp_path):
    out = tmp_path / "frame.png"
    assert_ok(run(str(ROOT / "docs" / "make_frame.py"), "--out", str(out)))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_make_table4_figure_runs(tmp_path):
    out = tmp_path / "table4.png"
    proc = run(str(ROOT / "docs" / "make_table4_figure.py"), "--policies", "bnwn,apf", "--out", str(out))
    assert_ok(proc)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_make_pursuit_limits_figure_runs(tmp_path):
    out = tmp_path / "limits.png"
    proc = run(
        str(ROOT / "docs" / "make_pursuit_limits_figure.py"),
        "--seeds", "1", "--scenarios", "pursuit_constant", "--out", str(out),
    )  # fmt: skip
    assert_ok(proc)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| `pursuit_constant` |" in proc.stdout


@pytest.mark.slow
def test_decision_time_benchmark_runs():
    proc = run(str(ROOT / "benchmarks" / "decision_time.py"), "--quick", "--scenarios", "paper_comparison")
    assert_ok(proc)
    assert "| paper_comparison | bnwn |" in proc.stdout


@pytest.mark.slow
def test_run_bnwn_plot_writes_the_trajectory_and_grid_figures(tmp_path):
    out = tmp_path / "bnwn.png"
    assert_ok(
        run(
            "-m", "auv_capture_env.cli", "run", "--scenario", "paper_comparison", "--policy", "bnwn", "--plot", str(out)
        )
    )
    assert out.stat().st_size > 10_000
    assert (tmp_path / "bnwn_grid.png").stat().st_size > 10_000


# ------------------------------------------------------------ no result lost


def test_run_json_does_not_truncate_an_old_file_when_the_policy_fails(tmp_path):
    old = tmp_path / "k.jsonl"
    old.write_text('{"kept": true}\n', encoding="utf-8")
    proc = cli("run", "--policy", f"sb3:{tmp_path / 'missing.zip'}", "--json", str(old))
    assert proc.returncode == 2
    assert old.read_text(encoding="utf-8") == '{"kept": true}\n'


def test_output_folders_are_checked_before_any_episode(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert_usage_error(cli("run", "--json", str(blocker / "k.jsonl")), "--json", "does not exist")
    assert_usage_error(cli("compare", "--policies", "greedy", "--seeds", "1", "--out", str(blocker / "out")), "--out")


def test_compare_journals_each_record_and_keeps_them_when_interrupted(tmp_path, monkeypatch, capsys):
    import auv_capture_env.cli as cli_module

    def interrupted(*args, on_record=None, **kwargs):  # two episodes finish, then Ctrl-C
        for seed in (0, 1):
            on_record({"policy": "greedy", "seed": seed, "success": True})
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_module, "compare_policies", interrupted)
    out = tmp_path / "out"
    assert cli_module.main(["compare", "--policies", "greedy", "--seeds", "3", "--out", str(out)]) == 130
    lines = (out / "results.jsonl").read_text(encoding="utf-8").splitlines()
    assert json.loads(lines[0])["journal"] == "auv-capture compare"  # the header: what the journal is of
    assert [json.loads(line)["seed"] for line in lines[1:]] == [0, 1]
    assert "results.jsonl" in capsys.readouterr().err


def test_compare_out_writes_results_json_and_the_journal(tmp_path):
    out = tmp_path / "out"
    assert_ok(cli("compare", "--policies", "greedy", "--seeds", "2", "--out", str(out), "--no-figures"))
    records = json.loads((out / "results.json").read_text(encoding="utf-8"))
    journal = read_journal(out / "results.jsonl", header_key="journal")
    assert journal.header is not None and not journal.truncated
    assert sorted(r["seed"] for r in journal.records) == sorted(r["seed"] for r in records) == [0, 1]
    assert not list(out.glob(".*partial*"))


def test_compare_set_overrides_the_scenario_for_every_episode(tmp_path):
    out = tmp_path / "out"
    args = ("compare", "--scenario", "random_easy", "--policies", "greedy", "--seeds", "1", "--no-figures")
    assert_ok(cli(*args, "--set", "max_steps=7", "--out", str(out)))
    (record,) = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert record["steps"] <= 7
    bad = cli(*args, "--set", "observation.nearest_static=-2")
    assert bad.returncode == 2 and "observation.nearest_static" in bad.stderr
