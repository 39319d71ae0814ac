"""Hostile conditions around the env: write failures, interrupt and resume, a killed parent, huge requests.

Each case drives the real command line (in a subprocess where a limit or a
signal is involved) and checks the promise of issue 36: one line on stderr
and a non-zero status instead of a traceback, no file that looks complete
but is not, a resumed run byte-identical to an uninterrupted one outside
the wall-clock fields, no orphan worker, and a refusal with the limit in the
message before anything large is allocated.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from auv_capture_env import AUVCaptureVectorEnv, auv_capture_v1
from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.files import Journal, atomic_path, read_journal
from auv_capture_env.core.params import ConfigError
from auv_capture_env.policies import make_policy
from auv_capture_env.rollout import run_episode

ROOT = Path(__file__).resolve().parents[1]
COMPARE = ["compare", "--policies", "greedy,apf", "--seeds", "3", "--set", "max_steps=30", "--no-figures"]
LINUX = sys.platform.startswith("linux")


def cli(*args: str, limit_bytes: int | None = None, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """``auv-capture ARGS`` in a subprocess, optionally under a file-size limit (RLIMIT_FSIZE)."""

    def limit() -> None:
        if limit_bytes is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, "-m", "auv_capture_env.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        preexec_fn=limit,  # only setrlimit in the child
        check=False,
    )


def assert_one_line_error(proc: subprocess.CompletedProcess[str], *needles: str) -> None:
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "Exception ignored" not in proc.stderr, proc.stderr
    assert err and err[-1].startswith("auv-capture: error:"), proc.stderr
    for needle in needles:
        assert needle in err[-1], err[-1]


def no_partials(folder: Path) -> bool:
    return not list(folder.glob(".*partial*"))


def blank_wall_clock(path: Path) -> str:
    """``results.json`` with the fields its records name as wall-clock set to null, as text."""
    records = json.loads(path.read_text(encoding="utf-8"))
    for r in records:
        for key in r["wall_clock_fields"]:
            r[key] = None
    return json.dumps(records, indent=1)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("full")
    proc = cli(*COMPARE, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    return out


# --------------------------------------------------------------- write failures
@pytest.mark.skipif(not LINUX, reason="RLIMIT_FSIZE behaviour is Linux's")
def test_a_file_size_limit_is_one_line_and_leaves_a_journal_of_whole_records(uninterrupted, tmp_path):
    lines = (uninterrupted / "results.jsonl").read_bytes().splitlines(keepends=True)
    out = tmp_path / "out"
    proc = cli(*COMPARE, "--out", str(out), limit_bytes=len(lines[0]) + len(lines[1]) + len(lines[2]) // 2)
    assert_one_line_error(proc, "results.jsonl", "resume")
    journal = read_journal(out / "results.jsonl", header_key="journal")
    assert not journal.truncated and len(journal.records) == 1  # cut back to the last whole record
    assert not (out / "results.json").exists() and no_partials(out)
    # The same command without the limit resumes and gives the uninterrupted results.
    assert cli(*COMPARE, "--out", str(out)).returncode == 0
    assert blank_wall_clock(out / "results.json") == blank_wall_clock(uninterrupted / "results.json")


@pytest.mark.skipif(not LINUX, reason="RLIMIT_FSIZE behaviour is Linux's")
def test_a_file_size_limit_on_results_json_leaves_no_partial_file(uninterrupted, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    journal = (uninterrupted / "results.jsonl").read_bytes()
    (out / "results.jsonl").write_bytes(journal)  # every episode done: only the outputs are left to write
    proc = cli(*COMPARE, "--out", str(out), limit_bytes=2000)
    assert_one_line_error(proc, "--out")
    assert not (out / "results.json").exists() and no_partials(out)
    assert (out / "results.jsonl").read_bytes() == journal


@pytest.mark.skipif(not LINUX, reason="RLIMIT_FSIZE behaviour is Linux's")
@pytest.mark.parametrize(("option", "name"), [("--render", "episode.gif"), ("--plot", "final.png")])
def test_a_picture_beyond_a_file_size_limit_is_one_line_and_leaves_nothing(tmp_path, option, name):
    proc = cli("run", "--set", "max_steps=10", option, str(tmp_path / name), limit_bytes=100_000)
    assert_one_line_error(proc, "cannot write picture")
    assert list(tmp_path.iterdir()) == []


def test_unwritable_targets_are_one_line_errors(tmp_path):
    assert_one_line_error(cli("run", "--json", "/dev/full", "--set", "max_steps=5"), "--json")
    assert_one_line_error(cli("run", "--json", str(tmp_path), "--set", "max_steps=5"), "is a folder")
    out = tmp_path / "out"
    (out / "results.json").mkdir(parents=True)  # results.json is a folder
    proc = cli(
        "compare", "--policies", "greedy", "--seeds", "1", "--set", "max_steps=5", "--no-figures", "--out", str(out)
    )
    assert_one_line_error(proc, "--out")
    assert no_partials(out)
    if os.geteuid() != 0:  # root writes anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        assert_one_line_error(cli("compare", "--policies", "greedy", "--seeds", "1", "--out", str(locked)), "--out")


def test_an_interrupted_picture_leaves_the_old_file_and_no_partial(tmp_path):
    target = tmp_path / "plot.png"
    target.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt), atomic_path(target) as partial:
        partial.write_bytes(b"half a png")
        raise KeyboardInterrupt
    assert target.read_bytes() == b"old" and no_partials(tmp_path)


def test_a_failed_journal_write_is_cut_back_to_the_last_whole_record(tmp_path, monkeypatch):
    path = tmp_path / "j.jsonl"
    journal = Journal(path)
    journal.append({"a": 1})
    monkeypatch.setattr(os, "write", _fail_after_part(os.write))
    with pytest.raises(OSError, match="No space"):
        journal.append({"b": "x" * 100})
    monkeypatch.undo()
    journal.append({"c": 3})
    journal.close()
    assert read_journal(path).records == [{"a": 1}, {"c": 3}]


def _fail_after_part(real):  # type: ignore[no-untyped-def]
    calls = []

    def write(fd: int, data: bytes) -> int:
        if not calls:
            calls.append(1)
            return real(fd, bytes(data[:7]))  # a short write, then the disk is full
        raise OSError(28, "No space left on device")

    return write


def test_a_truncated_last_line_is_skipped_and_reported_another_bad_line_is_an_error(tmp_path):
    path = tmp_path / "j.jsonl"
    path.write_text('{"a": 1}\n{"b": 2}\n{"c": 3', encoding="utf-8")
    contents = read_journal(path)
    assert contents.records == [{"a": 1}, {"b": 2}] and contents.truncated and contents.size == 18
    path.write_text('{"a": 1}\nnot json\n{"c": 3}\n', encoding="utf-8")
    with pytest.raises(ValueError, match="line 2"):
        read_journal(path)


# --------------------------------------------------------------- interrupt and resume
def test_compare_resumes_a_killed_run_byte_for_byte_outside_the_wall_clock_fields(uninterrupted, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    whole = (uninterrupted / "results.jsonl").read_bytes()
    lines = whole.splitlines(keepends=True)
    (out / "results.jsonl").write_bytes(b"".join(lines[:3]) + lines[3][:40])  # killed in the middle of a write
    proc = cli(*COMPARE, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "resuming: 2 finished episode(s)" in proc.stderr and "truncated last record" in proc.stderr
    assert blank_wall_clock(out / "results.json") == blank_wall_clock(uninterrupted / "results.json")
    assert read_journal(out / "results.jsonl", header_key="journal").records[:2] == [json.loads(x) for x in lines[1:3]]
    # Another comparison in the same folder starts over instead of mixing records.
    other = cli(*[a if a != "max_steps=30" else "max_steps=31" for a in COMPARE], "--out", str(out))
    assert other.returncode == 0 and "another comparison" in other.stderr


def test_run_json_flushes_every_record_and_exits_130_on_ctrl_c(tmp_path):
    path = tmp_path / "r.jsonl"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    args = [sys.executable, "-m", "auv_capture_env.cli", "run", "--episodes", "500", "--set", "max_steps=20"]
    proc = subprocess.Popen([*args, "--json", str(path)], stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not path.exists() or path.read_bytes().count(b"\n") < 2):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    contents = read_journal(path)
    assert len(contents.records) >= 2 and not contents.truncated


# --------------------------------------------------------------- parent kill
def _children(pid: int) -> set[int]:
    out: set[int] = set()
    for task in Path(f"/proc/{pid}/task").glob("*"):
        text = (task / "children").read_text() if (task / "children").exists() else ""
        out |= {int(c) for c in text.split()}
    return out


def _alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "State:\tZ" not in status


@pytest.mark.skipif(not LINUX, reason="reads /proc")
@pytest.mark.parametrize("how", ["prctl", "poll"])
def test_workers_die_when_their_parent_is_killed(tmp_path, how):
    script = (
        "import auv_capture_env.workers as w\n"
        + ("w._kernel_death_signal = lambda: False\n" if how == "poll" else "")
        + "from auv_capture_env.compare import compare_policies\n"
        "compare_policies('paper_default', ['greedy'], range(10000), workers=2, overrides={'max_steps': 200})\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    parent = subprocess.Popen([sys.executable, "-c", script], env=env)
    deadline = time.monotonic() + 60
    workers: set[int] = set()
    while time.monotonic() < deadline and len(workers) < 2:
        workers = _children(parent.pid)
        time.sleep(0.1)
    assert len(workers) >= 2, "the workers did not start"
    time.sleep(0.5)  # past the workers' start (where die_with_parent runs)
    parent.send_signal(signal.SIGKILL)
    parent.wait(timeout=10)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    left = [w for w in workers if _alive(w)]
    for w in left:  # do not leave them behind if the test fails
        os.kill(w, signal.SIGKILL)
    assert not left, f"orphan workers {left}"


# --------------------------------------------------------------- huge requests
PEAK = """
import resource, runpy, sys
sys.argv = ["auv-capture", *sys.argv[1:]]
try:
    runpy.run_module("auv_capture_env.cli", run_name="__main__")
except SystemExit as exc:
    print("peak-kib", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)
    raise
"""


def peak_mib_of_a_refusal(*args: str) -> float:
    """The peak RSS of ``auv-capture ARGS`` refused with a usage error, in MiB (Linux reports KiB)."""
    proc = subprocess.run(
        [sys.executable, "-c", PEAK, *args], capture_output=True, text=True, timeout=120, check=False,
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
    )  # fmt: skip
    assert proc.returncode == 2 and "at most" in proc.stderr, proc.stderr
    return int(proc.stderr.split("peak-kib")[-1]) / 1024


def test_huge_requests_are_refused_with_the_limit_before_allocating():
    assert_one_line_error(cli("compare", "--policies", "greedy", "--seeds", "1000000000"), "at most 100000")
    assert_one_line_error(cli("compare", "--policies", "greedy", "--workers", "200"), "at most 64")
    assert_one_line_error(cli("run", "--episodes", "1000000000"), "at most 100000")
    last = str(2**62 - 1)
    assert_one_line_error(cli("compare", "--policies", "greedy", "--seed", last, "--seeds", "2"), "2**62 - 1")
    assert_one_line_error(cli("run", "--seed", str(2**62), "--set", "max_steps=3"), "2**62 - 1")
    if LINUX:
        small = peak_mib_of_a_refusal("compare", "--policies", "greedy", "--seeds", "100001")
        huge = peak_mib_of_a_refusal("compare", "--policies", "greedy", "--seeds", "1000000000")
        assert huge < small + 100, f"{huge:.0f} MiB against {small:.0f} MiB"  # nothing sized by the request
    with pytest.raises(ValueError, match="at most 65536"):
        AUVCaptureVectorEnv(10**6)
    biggest = {
        "auv": {"count": 16},
        "grid": {"enabled": True, "size": 129},
        "current": {"kind": "vortex", "num_vortices": 64},
        "sensors": {"num_beams": 256},
        "static_obstacles": {"count": 512},
    }
    with pytest.raises(ValueError, match=r"use at most \d+ worlds"):
        AUVCaptureVectorEnv(32, **biggest)
    with pytest.raises(ConfigError, match="at most 4096 entries") as info:
        config_from_dict({"static_obstacles": {"circles": [[150.0, 50.0, 1.0]] * 960_000}})
    assert info.value.key == "static_obstacles.circles"
    with pytest.raises(ConfigError, match="at most 512"):
        config_from_dict({"static_obstacles": {"circles": [[x % 290 + 5.0, 20.0 + x // 290, 0.1] for x in range(513)]}})


def test_workers_are_never_more_than_the_episodes(monkeypatch):
    import auv_capture_env.compare as compare

    seen = []
    real = compare.ProcessPoolExecutor

    class Recording(real):  # type: ignore[misc, valid-type]
        def __init__(self, max_workers: int, **kwargs: object) -> None:
            seen.append(max_workers)
            super().__init__(max_workers=max_workers, **kwargs)

    monkeypatch.setattr(compare, "ProcessPoolExecutor", Recording)
    records = compare.compare_policies("paper_default", ["greedy"], [0, 1], workers=64, overrides={"max_steps": 5})
    assert seen == [2] and [r["seed"] for r in records] == [0, 1]


def test_a_long_episode_keeps_a_bounded_history():
    env = auv_capture_v1.parallel_env(max_steps=50, static_obstacles={"count": 0}, moving_obstacles={"count": 0})
    result = run_episode(env, make_policy("greedy"), seed=0, keep_states=True, keep_every=10)
    steps = result["steps"]
    assert len(result["states"]) == 1 + steps // 10 + (steps % 10 != 0)  # the reset, every 10th step, the last
    assert result["states"][-1].t[0] == steps


def test_rl_table_resumes_a_killed_run_to_the_same_table_and_records(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("rl_table_hostile", ROOT / "baselines" / "rl_table.py")
    assert spec is not None and spec.loader is not None
    rl_table = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(rl_table)

    def run(folder: Path) -> tuple[str, list[dict]]:
        args = ["--policies", "greedy,apf", "--scenarios", "random_easy,paper_no_current", "--seeds", "2"]
        assert rl_table.main([*args, "--records", str(folder / "r.jsonl"), "--out", str(folder / "t.md")]) == 0
        records = read_journal(folder / "r.jsonl").records
        for r in records:
            for key in r["wall_clock_fields"]:
                r[key] = None
        return (folder / "t.md").read_text(encoding="utf-8"), records

    (tmp_path / "full").mkdir()
    (tmp_path / "cut").mkdir()
    table, records = run(tmp_path / "full")
    lines = (tmp_path / "full" / "r.jsonl").read_bytes().splitlines(keepends=True)
    assert len(lines) == 8
    (tmp_path / "cut" / "r.jsonl").write_bytes(b"".join(lines[:5]) + lines[5][:30])  # killed mid-write
    assert run(tmp_path / "cut") == (table, records)  # appended, not rewritten: the same records in order
