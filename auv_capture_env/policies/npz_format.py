"""The ``.npz`` weight-file format, read strictly: one schema line per member, lazy reads bounded by the zip header.

A weight file (see :mod:`auv_capture_env.policies.pretrained`) is a zip of
``.npy`` members. :func:`read_members` reads one without trusting it:

* the zip's central directory is read first; a member the format does not
  know, or members whose declared sizes add up to more than
  :data:`MAX_FILE_BYTES`, are refused before anything is decompressed (the
  zip reader never decompresses past a member's declared size);
* each member's ``.npy`` header is read before its data: the dtype kind and
  the number of dimensions must be those of its line of :data:`SCHEMA`
  (``allow_pickle`` is never on: object arrays are refused), and the data
  must fit the member's declared size;
* the value is then checked by the line's rule (integer versions and frame
  counts, finite weights, non-negative variances, a positive clip, JSON
  objects of bounded size).

Every failure is one :class:`WeightFileError` line naming the file and the
member. Checks that need several members (the layer shapes, the lengths of
the statistics) are :meth:`~auv_capture_env.policies.pretrained.PretrainedWeights.validate`'s.

A new member is one line in :data:`SCHEMA`.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "ACTIVATIONS",
    "CONFIG_KEYS",
    "FORMAT_VERSION",
    "MAX_FILE_BYTES",
    "SCHEMA",
    "Member",
    "WeightFileError",
    "read_bounded",
    "read_members",
]

FORMAT_VERSION = 1
"""The version this reader reads and the writer writes."""
ACTIVATIONS = ("tanh", "relu", "identity")
"""Activations after the hidden layers."""
MAX_FILE_BYTES = 64 * 2**20
"""Largest sum of the declared (uncompressed) sizes of a file's members: 64 MiB (the shipped files hold 33-62 kB)."""
MAX_LAYERS = 64
MAX_FRAMES = 64
MAX_FIELDS = 256
MAX_JSON_CHARS = 2**20
_HEADER_BYTES = 10_000  # numpy's own bound on an .npy header
_LAYER = re.compile(r"layer_(\d{1,3})_(weight|bias)")


class WeightFileError(ValueError):
    """A weight file that cannot be read as this format: ``FILE: MEMBER: reason`` on one line.

    Attributes:
        file: The file.
        member: The member at fault, or ``""`` for the file as a whole.
        reason: What is wrong.
    """

    def __init__(self, file: str | Path, member: str, reason: str) -> None:
        self.file, self.member, self.reason = str(file), member, reason
        super().__init__(f"{file}: {member}: {reason}" if member else f"{file}: {reason}")


class _Bad(Exception):
    """A member's value breaks its rule (the reason; the reader adds the file and the member)."""


@dataclass(frozen=True)
class Member:
    """One line of the schema: what a member must be.

    Attributes:
        kinds: The numpy dtype kinds accepted (``"iu"`` integers, ``"f"`` real floats, ``"U"`` text).
        ndim: Number of dimensions (0 for a scalar).
        required: Whether every file has it.
        convert: The member's value from its array, raising ``_Bad`` with the reason when it breaks the rule.
        meaning: What it holds (for the docs and messages).
    """

    kinds: str
    ndim: int
    required: bool
    convert: Callable[[np.ndarray], Any]
    meaning: str


def _integer(low: int, high: int) -> Callable[[np.ndarray], int]:
    def convert(arr: np.ndarray) -> int:
        value = int(arr)
        if not low <= value <= high:
            raise _Bad(f"must be an integer in {low}..{high}, got {value}")
        return value

    return convert


def _integers(low: int, high: int) -> Callable[[np.ndarray], list[int]]:
    def convert(arr: np.ndarray) -> list[int]:
        if arr.size and not (int(arr.min()) >= low and int(arr.max()) <= high):
            raise _Bad(f"every entry must be an integer in {low}..{high}")
        return [int(v) for v in arr]

    return convert


def _one_of(choices: tuple[str, ...]) -> Callable[[np.ndarray], str]:
    def convert(arr: np.ndarray) -> str:
        value = str(arr)
        if value not in choices:
            raise _Bad(f"must be one of {list(choices)}, got {value[:40]!r}")
        return value

    return convert


def _names(arr: np.ndarray) -> list[str]:
    names = [str(v) for v in arr]
    if not 1 <= len(names) <= MAX_FIELDS:
        raise _Bad(f"needs 1..{MAX_FIELDS} field names, got {len(names)}")
    if len(set(names)) != len(names):
        raise _Bad("field names must be distinct")
    bad = [n for n in names if not n.isidentifier()]
    if bad:
        raise _Bad(f"field names must be identifiers, got {bad[0][:40]!r}")
    return names


def _floats(low: float, *, low_open: bool = False) -> Callable[[np.ndarray], np.ndarray]:
    """Finite float32 values ``>= low`` (``> low`` with ``low_open``), as a float32 array."""

    def convert(arr: np.ndarray) -> np.ndarray:
        out = arr.astype(np.float32)
        if not np.isfinite(out).all():
            raise _Bad("holds NaN or infinite values (in float32)")
        if out.size and (out.min() <= low if low_open else out.min() < low):
            raise _Bad(f"every value must be {'>' if low_open else '>='} {low:g}, got {float(out.min()):g}")
        return out

    return convert


def _scalar(convert: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], float]:
    return lambda arr: float(convert(arr))


def _float64_at_least(low: float) -> Callable[[np.ndarray], float]:
    """A finite scalar ``>= low``, read at the float64 precision it is written with."""

    def convert(arr: np.ndarray) -> float:
        value = float(arr.astype(np.float64))
        if not math.isfinite(value):
            raise _Bad("is NaN or infinite")
        if value < low:
            raise _Bad(f"must be >= {low:g}, got {value:g}")
        return value

    return convert


def _finite(arr: np.ndarray) -> np.ndarray:
    return _floats(-math.inf)(arr)


def _json_object(arr: np.ndarray) -> dict[str, Any]:
    text = str(arr)
    if len(text) > MAX_JSON_CHARS:
        raise _Bad(f"is {len(text)} characters of JSON, at most {MAX_JSON_CHARS}")
    try:
        value = json.loads(text)
    except RecursionError:
        raise _Bad("is JSON nested too deep") from None
    except ValueError as exc:
        raise _Bad(f"is not valid JSON ({exc})") from None
    if not isinstance(value, dict):
        raise _Bad(f"must be a JSON object, got {type(value).__name__}")
    return value


CONFIG_KEYS: dict[str, Callable[[Any], bool]] = {
    "auv.count": lambda v: type(v) is int and 1 <= v <= 16,
    "sensors.num_beams": lambda v: type(v) is int and 1 <= v <= 256,
    "action_mode": lambda v: v in ("speed_turn", "velocity", "discrete"),
    "grid.enabled": lambda v: type(v) is bool,
    "observation.nearest_static": lambda v: type(v) is int and 0 <= v <= 64,
    "observation.team_sightings": lambda v: type(v) is bool,
}
"""The config fields a file may record, each with the test its value must pass (the first four are required)."""
_REQUIRED_CONFIG = ("auv.count", "sensors.num_beams", "action_mode", "grid.enabled")


def _config(arr: np.ndarray) -> dict[str, Any]:
    config = _json_object(arr)
    for key in _REQUIRED_CONFIG:
        if key not in config:
            raise _Bad(f"lacks {key!r}")
    for key, value in config.items():
        test = CONFIG_KEYS.get(key)
        if test is None:
            raise _Bad(f"unknown key {key[:40]!r}; known: {list(CONFIG_KEYS)}")
        if not test(value):
            raise _Bad(f"{key}: invalid value {value!r:.40}")
    return config


SCHEMA: dict[str, Member] = {
    "format_version": Member("iu", 0, True, _integer(FORMAT_VERSION, FORMAT_VERSION), "format version"),
    "n_layers": Member("iu", 0, True, _integer(1, MAX_LAYERS), "number of layers, the action layer included"),
    "activation": Member("U", 0, True, _one_of(ACTIVATIONS), "activation after every hidden layer"),
    "obs_field_names": Member("U", 1, True, _names, "names of the observation layout's fields, in order"),
    "obs_field_sizes": Member("iu", 1, True, _integers(1, 1_000_000), "sizes of those fields"),
    "config_json": Member("U", 0, True, _config, "the config fields that fix the layout and the action space"),
    "metadata_json": Member("U", 0, False, _json_object, "provenance: recipe, seed, commit, evaluation"),
    "frames": Member("iu", 0, False, _integer(1, MAX_FRAMES), "stacked observations the first layer reads"),
    "obs_mean": Member("f", 1, False, _finite, "VecNormalize mean per input"),
    "obs_var": Member("f", 1, False, _floats(0.0), "VecNormalize variance per input, >= 0"),
    "obs_clip": Member("f", 0, False, _scalar(_floats(0.0, low_open=True)), "VecNormalize clip, > 0"),
    "obs_epsilon": Member("f", 0, False, _scalar(_floats(0.0)), "VecNormalize epsilon, >= 0"),
    "obs_var_floor": Member("f", 0, False, _float64_at_least(0.0), "smallest variance the normalizer divides by, >= 0"),
}
"""Every member but the layers, by name."""
LAYER_MEMBERS: dict[str, Member] = {
    "weight": Member("f", 2, False, _finite, "layer i's (out, in) matrix"),
    "bias": Member("f", 1, False, _finite, "layer i's (out,) vector"),
}
"""The members ``layer_{i}_weight`` and ``layer_{i}_bias``, ``i = 0 .. n_layers - 1``."""


def _member_of(name: str) -> Member | None:
    if name in SCHEMA:
        return SCHEMA[name]
    match = _LAYER.fullmatch(name)
    return LAYER_MEMBERS[match.group(2)] if match else None


def _read_array(zf: zipfile.ZipFile, info: zipfile.ZipInfo, member: Member) -> np.ndarray:
    """One member's array, its header checked against ``member`` before its data is read."""
    with zf.open(info) as f:
        try:
            version = np.lib.format.read_magic(f)
            read_header = (
                np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
            )
            shape, fortran, dtype = read_header(f, max_header_size=_HEADER_BYTES)
        except ValueError as exc:
            raise _Bad(f"is not a .npy array ({' '.join(str(exc).split())[:80]})") from None
        if dtype.kind not in member.kinds or dtype.fields is not None or dtype.subdtype is not None:
            raise _Bad(f"has dtype {dtype.str}, expected kind {'/'.join(member.kinds)}")
        if len(shape) != member.ndim:
            raise _Bad(f"has shape {shape}, expected {member.ndim} dimension(s)")
        nbytes = math.prod(shape) * dtype.itemsize
        if nbytes > info.file_size:
            raise _Bad(f"declares {nbytes} bytes of data in a member of {info.file_size}")
        data = f.read(nbytes)
    if len(data) != nbytes:
        raise _Bad("is truncated")
    return np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C")


def read_bounded(path: str | Path) -> bytes:
    """The bytes of a weight file, read once, refused unread above :data:`MAX_FILE_BYTES`.

    Raises:
        FileNotFoundError: No such file.
        WeightFileError: The file is larger than the bound, or cannot be read.
    """
    file = Path(path)
    if not file.is_file():
        raise FileNotFoundError(f"no weight file {str(path)!r}")
    try:
        with file.open("rb") as f:
            size = os.fstat(f.fileno()).st_size
            if size > MAX_FILE_BYTES:
                raise WeightFileError(file, "", f"is {size} bytes, more than the {MAX_FILE_BYTES} allowed")
            return f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise WeightFileError(file, "", f"cannot be read ({exc.strerror or exc})") from None


def read_members(path: str | Path, data: bytes | None = None) -> dict[str, Any]:
    """Every member of a weight file, each checked by its schema line, as values (ints, strings, dicts, arrays).

    Args:
        path: The ``.npz`` file (named in errors).
        data: Its bytes, if already read (:func:`read_bounded`); else it is read now.

    Returns:
        ``{member name: value}``; only members the file holds.

    Raises:
        FileNotFoundError: No such file.
        WeightFileError: Naming the file and the member: not a zip of
            ``.npy`` members, a member unknown to the format, missing or
            breaking its rule, or more than :data:`MAX_FILE_BYTES` in all.
    """
    file = Path(path)
    if data is None:
        data = read_bounded(file)
    if len(data) > MAX_FILE_BYTES:
        raise WeightFileError(file, "", f"is more than the {MAX_FILE_BYTES} bytes allowed")
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, OSError) as exc:
        raise WeightFileError(file, "", f"is not a numpy .npz weight file ({exc})") from None
    with zf:
        infos = {(i.filename[:-4] if i.filename.endswith(".npy") else i.filename): i for i in zf.infolist()}
        missing = [name for name, m in SCHEMA.items() if m.required and name not in infos]
        if missing:
            raise WeightFileError(file, missing[0], "is missing (not a pretrained weight file?)")
        for name, info in infos.items():
            if _member_of(name) is None or not info.filename.endswith(".npy"):
                raise WeightFileError(file, name[:60], "is not a member of this format (see npz_format.SCHEMA)")
        total = sum(info.file_size for info in infos.values())
        if total > MAX_FILE_BYTES:
            raise WeightFileError(file, "", f"its members hold {total} bytes, more than the {MAX_FILE_BYTES} allowed")
        values: dict[str, Any] = {}
        for name, info in infos.items():
            member = _member_of(name)
            assert member is not None
            try:
                values[name] = member.convert(_read_array(zf, info, member))
            except _Bad as exc:
                raise WeightFileError(file, name, str(exc)) from None
            except (zipfile.BadZipFile, OSError, EOFError) as exc:  # a corrupt stream, a bad CRC
                raise WeightFileError(file, name, f"cannot be read ({exc})") from None
    return values
