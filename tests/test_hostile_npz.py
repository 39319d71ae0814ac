"""Hostile weight files: every bad member is one line naming the file and the member, before any weight is used.

Each case starts from a valid exported file (a real two-layer network of the
``random_easy`` layout), changes one member (or adds, removes or inflates
one), and loads it through ``load_weights`` and through the command line.
"""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from auv_capture_env import auv_capture_v1
from auv_capture_env.env.observations import observation_layout
from auv_capture_env.policies import npz_format
from auv_capture_env.policies.pretrained import (
    PretrainedPolicy,
    PretrainedWeights,
    WeightFileError,
    config_fields,
    load_weights,
    reading_once,
    save_weights,
    session_weights,
)
from auv_capture_env.rollout import run_episode
from auv_capture_env.scenarios import load_scenario


def _weights() -> PretrainedWeights:
    config = load_scenario("random_easy")
    layout = observation_layout(config)
    rng = np.random.default_rng(0)
    d = layout.size
    return PretrainedWeights(
        weights=[rng.normal(size=(8, d)).astype(np.float32), rng.normal(size=(2, 8)).astype(np.float32)],
        biases=[np.zeros(8, np.float32), np.zeros(2, np.float32)],
        activation="tanh",
        obs_fields=[(f.name, f.size) for f in layout],
        config=config_fields(config),
        obs_mean=np.zeros(d, np.float32),
        obs_var=np.ones(d, np.float32),
        metadata={"scenario": "random_easy"},
    )


@pytest.fixture
def good(tmp_path: Path) -> Path:
    return save_weights(tmp_path / "good.npz", _weights())


def _rewrite(src: Path, dst: Path, **changes: object) -> Path:
    """A copy of ``src`` with members replaced (a value) or removed (``None``)."""
    with np.load(src, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    for key, value in changes.items():
        if value is None:
            arrays.pop(key, None)
        else:
            arrays[key] = np.asarray(value)
    np.savez(dst, **arrays)
    return dst


D = sum(f.size for f in observation_layout(load_scenario("random_easy")))
CASES = [
    ("config_json", {"config_json": "null"}, "must be a JSON object"),
    ("obs_var_floor", {"obs_var_floor": np.array(-1e-3)}, "must be >= 0"),
    ("obs_var_floor", {"obs_var_floor": np.array(np.nan)}, "NaN or infinite"),
    ("obs_var_floor", {"obs_var_floor": np.array([1e-3])}, "expected 0 dimension"),
    ("config_json", {"config_json": "5"}, "must be a JSON object"),
    ("config_json", {"config_json": "[" * 100_000 + "]" * 100_000}, "nested too deep|JSON object"),
    ("config_json", {"config_json": json.dumps({"auv.count": 4})}, "lacks"),
    ("config_json", {"config_json": "{not json"}, "not valid JSON"),
    ("metadata_json", {"metadata_json": "[1]"}, "must be a JSON object"),
    ("obs_field_names", {"obs_field_names": np.array("position")}, r"expected 1 dimension"),
    ("frames", {"frames": np.array([1, 2])}, "expected 0 dimension"),
    ("frames", {"frames": np.array(1.7)}, "expected kind i/u"),
    ("frames", {"frames": np.array(0)}, r"integer in 1\.\.64"),
    ("n_layers", {"n_layers": np.array([2])}, "expected 0 dimension"),
    ("format_version", {"format_version": np.array("1")}, "expected kind i/u"),
    ("format_version", {"format_version": np.array(1.5)}, "expected kind i/u"),
    ("format_version", {"format_version": np.array(2)}, r"integer in 1\.\.1"),
    ("obs_clip", {"obs_clip": np.array(-5.0, np.float32)}, "must be > 0"),
    ("obs_var", {"obs_mean": None}, "come together"),
    ("obs_var", {"obs_var": -np.ones(D, np.float32)}, "must be >= 0"),
    ("layer_0_weight", {"layer_0_weight": np.full((8, D), np.nan, np.float32)}, "NaN or infinite"),
    ("layer_1_bias", {"layer_1_bias": np.array([np.inf, 0.0], np.float32)}, "NaN or infinite"),
    ("layer_0_weight", {"layer_0_weight": np.ones((8, D), np.complex64)}, "dtype"),
    ("layer_0_weight", {"layer_0_weight": np.ones((8, D), bool)}, "dtype"),
    ("layer_0_weight", {"layer_0_weight": np.ones((8, D), "datetime64[s]")}, "dtype"),
    ("layer_0_bias", {"layer_0_bias": np.zeros(8, [("a", "f4")])}, "dtype"),
    ("layer_1_weight", {"layer_1_weight": None}, "is missing"),
    ("layer_2_weight", {"layer_2_weight": np.zeros((2, 2), np.float32)}, "beyond n_layers"),
    ("junk", {"junk": np.zeros(3)}, "not a member of this format"),
    ("obs_field_sizes", {"obs_field_sizes": np.array([D])}, "1 entries for"),
    ("activation", {"activation": "sigmoid"}, "must be one of"),
    ("obs_field_names", {"obs_field_names": np.array(["a", "a"])}, "distinct"),
]


@pytest.mark.parametrize(("member", "changes", "reason"), CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_a_bad_member_is_one_line_naming_the_file_and_the_member(good, tmp_path, member, changes, reason):
    bad = _rewrite(good, tmp_path / "bad.npz", **changes)
    with pytest.raises(WeightFileError, match=reason) as info:
        load_weights(bad)
    message = str(info.value)
    assert "\n" not in message and str(bad) in message and member in message, message


def test_field_names_unlike_the_layout_are_refused_when_the_episode_starts(good, tmp_path):
    bad = _rewrite(good, tmp_path / "foo.npz", obs_field_names=np.array(["foo"]), obs_field_sizes=np.array([D]))
    policy = PretrainedPolicy(bad)  # the file alone is consistent: one field of D values
    env = auv_capture_v1.parallel_env(scenario="random_easy")
    with pytest.raises(ValueError, match="observation field 'foo'"):
        run_episode(env, policy, seed=0)


def test_an_unused_huge_member_is_refused_from_the_zip_header_without_decompressing(good, tmp_path):
    big = tmp_path / "big.npz"
    big.write_bytes(good.read_bytes())
    # 200 MB of zeros compress to about 200 kB: a zip bomb in miniature.
    with (
        zipfile.ZipFile(big, "a", compression=zipfile.ZIP_DEFLATED) as zf,
        zf.open("layer_0_weight_copy.npy", "w", force_zip64=True) as f,
    ):
        for _ in range(200):
            f.write(bytes(2**20))
    with pytest.raises(WeightFileError, match="not a member"):
        load_weights(big)
    inflated = tmp_path / "inflated.npz"  # a known member declaring more than the bound
    with np.load(good) as data:
        arrays = {k: data[k] for k in data.files if k != "metadata_json"}
    np.savez_compressed(inflated, **arrays, metadata_json=np.array("{}" + " " * (npz_format.MAX_FILE_BYTES // 4)))
    with pytest.raises(WeightFileError, match="more than the"):
        load_weights(inflated)


def test_a_session_reads_each_file_once_and_reports_a_changed_file(good, tmp_path, monkeypatch):
    reads = []
    real = npz_format.read_members
    monkeypatch.setattr("auv_capture_env.policies.pretrained.read_members", lambda *a: reads.append(a) or real(*a))
    with reading_once([f"npz:{good}"]):
        first = session_weights(good)
        assert session_weights(good) is first and len(reads) == 1
        _rewrite(good, tmp_path / "other.npz", activation="relu").replace(good)  # replaced during the run
        with pytest.warns(RuntimeWarning, match="changed since it was read"):
            assert session_weights(good) is first
    assert load_weights(good).activation == "relu" and len(reads) == 2  # outside a session, read afresh


def test_the_command_line_reports_a_bad_file_in_one_line(good, tmp_path):
    bad = _rewrite(good, tmp_path / "bad.npz", obs_clip=np.array(-5.0, np.float32))
    out = subprocess.run(
        [sys.executable, "-m", "auv_capture_env.cli", "compare", "--policies", f"npz:{bad}", "--seeds", "1"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert "obs_clip" in out.stderr and str(bad) in out.stderr


def test_a_compare_run_reads_its_weight_file_once(good, tmp_path, monkeypatch):
    from auv_capture_env.cli import main
    from auv_capture_env.policies import pretrained

    reads = []
    real = pretrained.read_bounded
    monkeypatch.setattr(pretrained, "read_bounded", lambda p: reads.append(p) or real(p))
    args = ["compare", "--scenario", "random_easy", "--policies", f"npz:{good}", "--seeds", "3"]
    assert main([*args, "--set", "max_steps=5", "--out", str(tmp_path / "out"), "--no-figures"]) == 0
    assert len(reads) == 1  # the usage check, the journal's digest and the three episodes share one read
