"""Pretrained policies: an exported actor network run by a numpy forward pass (``pretrained:NAME``).

A weight file is a plain ``.npz`` (read with ``allow_pickle=False``: no code
runs when it is loaded, and torch is not needed) written by
:func:`auv_capture_env.rl.export.export_policy` from a trained
Stable-Baselines3 PPO actor. It holds

* ``layer_{i}_weight`` ``(out, in)`` and ``layer_{i}_bias`` ``(out,)`` for
  ``i = 0 .. n_layers - 1``, the hidden layers followed by the action layer;
  ``activation`` (``tanh``, ``relu`` or ``identity``) after every hidden layer;
* ``obs_field_names`` / ``obs_field_sizes``: the env's ``observation_spec``
  layout the actor was trained on (names and sizes, in order), and
  ``config_json``: the config fields that fix that layout and the action
  space (``auv.count``, ``sensors.num_beams``, ``action_mode``,
  ``grid.enabled``);
* optionally ``obs_mean``, ``obs_var``, ``obs_clip``, ``obs_epsilon``,
  ``obs_var_floor``: the observation statistics of SB3's ``VecNormalize``
  (:class:`~auv_capture_env.rl.normalize.FlooredVecNormalize` in training),
  applied here as ``clip((obs - mean) / sqrt(max(var, floor) + epsilon),
  -clip, clip)``. The floor keeps an input that was (nearly) constant in
  training from being divided by about ``sqrt(epsilon)``; a file without
  ``obs_var_floor`` gets :data:`DEFAULT_OBS_VAR_FLOOR` (see its note);
* optionally ``frames`` (K, default 1): the actor reads the last K
  normalized observations, oldest first, as SB3's ``VecFrameStack`` stacks
  them (``frames * D`` inputs); frames from before the episode's start are
  zeros. :class:`PretrainedPolicy` keeps that history per AUV;
* ``metadata_json``: how the file was made (recipe, seed, commit, training
  steps, evaluation results).

:func:`load_weights` reads a file strictly (:mod:`~auv_capture_env.policies.npz_format`:
a schema line per member, checked before any weight is used, and a size
bound read from the zip header before anything is decompressed). Inside
:func:`reading_once` (``auv-capture compare`` runs in one) each file is read
once, and a file changed since is reported and not read again.

The action is deterministic: the network's output (the Gaussian mean)
clipped to the Box ``[-1, 1]`` as SB3's ``predict(deterministic=True)``
does, or the arg-max for ``discrete``.

Every ``NAME.npz`` in the package folder ``auv_capture_env/pretrained/`` is
registered as the policy ``pretrained:NAME``; ``npz:PATH`` loads any other
exported file. Like the ``sb3:`` policy, it reads the env's observation
vectors through :meth:`~auv_capture_env.policies.observing.ObservingPolicy.observe`,
which :func:`~auv_capture_env.rollout.run_episode` calls after every reset
and step.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import Policy, register_policy, register_policy_prefix
from auv_capture_env.policies.npz_format import (
    ACTIVATIONS,
    FORMAT_VERSION,
    WeightFileError,
    read_bounded,
    read_members,
)
from auv_capture_env.policies.observing import ObservingPolicy
from auv_capture_env.policies.training_spec import warn_if_unlike_training

__all__ = [
    "DEFAULT_OBS_VAR_FLOOR",
    "FORMAT_VERSION",
    "PRETRAINED_DIR",
    "PretrainedPolicy",
    "PretrainedWeights",
    "WeightFileError",
    "join_session",
    "load_weights",
    "policy_file",
    "pretrained_names",
    "reading_once",
    "save_weights",
    "session_weights",
    "spec_mismatches",
]

PRETRAINED_DIR = Path(__file__).resolve().parent.parent / "pretrained"
DEFAULT_OBS_VAR_FLOOR = 1e-3
"""The smallest observation variance the normalizer divides by (a standard deviation of about 0.03).

Every observation field is scaled to order 1 by the env. An input that is
constant in the training scenario (the current, a static target's velocity,
the teammates' alive flags, "has a point") has a running variance of about
1e-11, so without a floor any change of it, a current of 0.01 included, is
multiplied by about 10^4 and reaches the clip. The floor sits a decade below
the smallest variance of any input that does vary in the shipped training
scenarios (0.0049, the wandering target's velocity on ``random_medium``; every
other varying input is above 0.013), so it leaves every such input as it was
trained: 1e-2 was tried first and cost ``pretrained:ippo_random_medium`` 8
points in distribution (docs/training.md). With it, a change of 0.01 in an
input that was constant moves its normalized value by about 0.3. Files
written without an ``obs_var_floor`` member get this value too: where such an
input sits at its training mean (every episode of the training scenario) its
normalized value is 0 whatever the divisor, and the inputs that varied are
above the floor, so in distribution the floor changes nothing.
"""


@dataclass
class PretrainedWeights:
    """The contents of an exported weight file.

    Attributes:
        weights: Per layer ``(out, in)`` float32 matrices, hidden layers then the action layer.
        biases: Per layer ``(out,)`` float32 vectors.
        activation: Applied after every hidden layer: ``tanh``, ``relu`` or ``identity``.
        obs_fields: ``(name, size)`` of every field of the observation layout, in order.
        config: The config fields that fix the layout and the action space
            (``auv.count``, ``sensors.num_beams``, ``action_mode``, ``grid.enabled``).
        obs_mean: ``VecNormalize`` observation mean ``(D,)``, or ``None``.
        obs_var: ``VecNormalize`` observation variance ``(D,)``, or ``None``.
        obs_clip: ``VecNormalize``'s ``clip_obs``.
        obs_epsilon: ``VecNormalize``'s ``epsilon``.
        obs_var_floor: The variance floor of the normalizer (0 reproduces plain ``VecNormalize``).
        metadata: Free-form provenance (recipe, seed, commit, steps, evaluation).
        frames: K, the number of stacked observations the first layer reads (``K * D`` inputs).
        sha256: Digest of the file the weights were read from (``""`` for weights made in memory).
    """

    weights: list[np.ndarray]
    biases: list[np.ndarray]
    activation: str
    obs_fields: list[tuple[str, int]]
    config: dict[str, Any]
    obs_mean: np.ndarray | None = None
    obs_var: np.ndarray | None = None
    obs_clip: float = 10.0
    obs_epsilon: float = 1e-8
    metadata: dict[str, Any] = field(default_factory=dict)
    frames: int = 1
    sha256: str = ""
    obs_var_floor: float = DEFAULT_OBS_VAR_FLOOR

    @property
    def obs_size(self) -> int:
        """D, the length of one observation of the env."""
        return sum(size for _, size in self.obs_fields)

    @property
    def input_size(self) -> int:
        """``frames * D``, the input length of the first layer."""
        return self.frames * self.obs_size

    def validate(self, source: str = "weights") -> None:
        """Check shapes and values.

        Raises:
            ValueError: Naming ``source`` and what is wrong.
        """
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"{source}: unknown activation {self.activation!r}; expected one of {ACTIVATIONS}")
        if not self.weights or len(self.weights) != len(self.biases):
            raise ValueError(f"{source}: needs as many biases as weight matrices (at least one layer)")
        if self.frames < 1:
            raise ValueError(f"{source}: frames must be at least 1, got {self.frames}")
        width = self.input_size
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            if w.ndim != 2 or w.shape[1] != width or b.shape != (w.shape[0],):
                raise ValueError(
                    f"{source}: layer {i} has weight {w.shape} and bias {b.shape}, expected ({'out'}, {width}) and (out,)"
                )
            width = w.shape[0]
        for name, arr in (("obs_mean", self.obs_mean), ("obs_var", self.obs_var)):
            if arr is not None and arr.shape != (self.obs_size,):
                raise ValueError(f"{source}: {name} has shape {arr.shape}, expected ({self.obs_size},)")
        if (self.obs_mean is None) != (self.obs_var is None):
            raise ValueError(f"{source}: obs_mean and obs_var come together")
        if not (np.isfinite(self.obs_clip) and self.obs_clip > 0):
            raise ValueError(f"{source}: obs_clip must be positive and finite, got {self.obs_clip}")
        if not (np.isfinite(self.obs_epsilon) and self.obs_epsilon >= 0):
            raise ValueError(f"{source}: obs_epsilon must be >= 0 and finite, got {self.obs_epsilon}")
        if (
            self.obs_var is not None
            and not max(float(np.min(self.obs_var, initial=np.inf)), self.obs_var_floor) + self.obs_epsilon > 0
        ):
            raise ValueError(f"{source}: max(obs_var, obs_var_floor) + obs_epsilon must be positive for every input")
        if not (np.isfinite(self.obs_var_floor) and self.obs_var_floor >= 0):
            raise ValueError(f"{source}: obs_var_floor must be finite and >= 0, got {self.obs_var_floor}")
        for key in ("auv.count", "sensors.num_beams", "action_mode", "grid.enabled"):
            if key not in self.config:
                raise ValueError(f"{source}: config_json lacks {key!r}")
        n_out = self.weights[-1].shape[0]
        discrete = self.config["action_mode"] == "discrete"
        if not discrete and n_out != 2:
            raise ValueError(f"{source}: a Box action needs 2 outputs, the action layer has {n_out}")

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Observations ``(..., D)`` as the network reads them (``VecNormalize``'s statistics, if any; float32)."""
        x = np.asarray(obs, dtype=np.float32)
        if self.obs_mean is not None and self.obs_var is not None:
            var = np.maximum(self.obs_var, np.float32(self.obs_var_floor))
            x = np.clip(
                (x - self.obs_mean) / np.sqrt(var + np.float32(self.obs_epsilon)),
                -self.obs_clip,
                self.obs_clip,
            ).astype(np.float32)
        return x

    def forward(self, obs: np.ndarray) -> np.ndarray:
        """The network's output (Gaussian mean or logits) for observations ``(..., frames * D)`` (float32).

        With ``frames > 1`` the input is K raw observations, oldest first, each
        normalized on its own; :meth:`network` takes an input already normalized
        (where a missing frame is zeros).
        """
        x = np.asarray(obs, dtype=np.float32)
        lead = x.shape[:-1]
        x = self.normalize(x.reshape(*lead, -1, self.obs_size)).reshape(*lead, -1)
        return self.network(x)

    def network(self, x: np.ndarray) -> np.ndarray:
        """The network's output for normalized inputs ``(..., frames * D)``."""
        x = np.asarray(x, dtype=np.float32)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = x @ w.T + b
            if i < last:
                if self.activation == "tanh":
                    x = np.tanh(x)
                elif self.activation == "relu":
                    x = np.maximum(x, np.float32(0.0))
        return x

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic actions for observations ``(..., frames * D)``: ``(..., 2)`` in ``[-1, 1]`` or ``(...)`` int."""
        return self.actions_from_output(self.forward(obs))

    def actions_from_output(self, out: np.ndarray) -> np.ndarray:
        """The deterministic action of the network's output (the clipped mean, or the arg-max)."""
        if self.config["action_mode"] == "discrete":
            return np.argmax(out, axis=-1).astype(np.int64)
        return np.clip(out, -1.0, 1.0).astype(np.float32)


def config_fields(config: EnvConfig) -> dict[str, Any]:
    """The config fields stored in a weight file (those that fix the layout and the action space)."""
    return {
        "auv.count": int(config.auv.count),
        "sensors.num_beams": int(config.sensors.num_beams),
        "action_mode": str(config.action_mode),
        "grid.enabled": bool(config.grid.enabled),
        "observation.nearest_static": int(config.observation.nearest_static),
        "observation.team_sightings": bool(config.observation.team_sightings),
    }


def _file_config_value(weights: PretrainedWeights, key: str) -> Any:
    """The file's value of a :func:`config_fields` key; the observation options are read off its fields when absent.

    Files written before the observation options existed lack those keys;
    their field list says what they were trained on.
    """
    if key in weights.config:
        return weights.config[key]
    sizes = dict(weights.obs_fields)
    if key == "observation.nearest_static":
        return sizes.get("static_map", 0) // 4
    if key == "observation.team_sightings":
        return "team_sightings" in sizes
    return None


def spec_mismatches(weights: PretrainedWeights, config: EnvConfig, layout: Any = None) -> list[str]:
    """What differs between the file's observation spec and ``config`` (empty if they fit).

    Args:
        weights: The loaded file.
        config: The env's config.
        layout: Optionally the env's ``observation_spec`` (a
            :class:`~auv_capture_env.env.vector_layout.VectorLayout`, or any iterable of
            fields with ``name`` and ``size``), compared field by field.

    Returns:
        One line per mismatch, naming the field, the file's value and the env's.
    """
    out = []
    for key, value in config_fields(config).items():
        theirs = _file_config_value(weights, key)
        if theirs != value:
            out.append(f"{key}: the file has {theirs!r}, the env {value!r}")
    if layout is not None:
        env_fields = [(f.name, int(f.size)) for f in layout]
        if env_fields != list(weights.obs_fields):
            file_d, env_d = dict(weights.obs_fields), dict(env_fields)
            for name in dict.fromkeys([*file_d, *env_d]):
                if file_d.get(name) != env_d.get(name):
                    out.append(
                        f"observation field {name!r}: size {file_d.get(name)} in the file, {env_d.get(name)} in the env"
                    )
            if not out:
                out.append(
                    f"observation field order: the file has {[n for n, _ in weights.obs_fields]}, the env {[n for n, _ in env_fields]}"
                )
    return out


def save_weights(path: str | Path, weights: PretrainedWeights) -> Path:
    """Write ``weights`` to ``path`` (``.npz``, no pickled objects); the path written."""
    weights.validate(str(path))
    arrays: dict[str, np.ndarray] = {
        "format_version": np.array(FORMAT_VERSION, dtype=np.int64),
        "n_layers": np.array(len(weights.weights), dtype=np.int64),
        "activation": np.array(weights.activation),
        "obs_field_names": np.array([n for n, _ in weights.obs_fields]),
        "obs_field_sizes": np.array([s for _, s in weights.obs_fields], dtype=np.int64),
        "config_json": np.array(json.dumps(weights.config, sort_keys=True)),
        "metadata_json": np.array(json.dumps(weights.metadata, sort_keys=True)),
        "frames": np.array(weights.frames, dtype=np.int64),
    }
    for i, (w, b) in enumerate(zip(weights.weights, weights.biases, strict=True)):
        arrays[f"layer_{i}_weight"] = np.asarray(w, dtype=np.float32)
        arrays[f"layer_{i}_bias"] = np.asarray(b, dtype=np.float32)
    if weights.obs_mean is not None and weights.obs_var is not None:
        arrays["obs_mean"] = np.asarray(weights.obs_mean, dtype=np.float32)
        arrays["obs_var"] = np.asarray(weights.obs_var, dtype=np.float32)
        arrays["obs_clip"] = np.array(weights.obs_clip, dtype=np.float32)
        arrays["obs_epsilon"] = np.array(weights.obs_epsilon, dtype=np.float64)
        arrays["obs_var_floor"] = np.array(weights.obs_var_floor, dtype=np.float64)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("wb") as f:
        np.savez_compressed(f, **arrays)  # type: ignore[arg-type]
    return out


def load_weights(path: str | Path) -> PretrainedWeights:
    """Read an exported weight file strictly (see :mod:`~auv_capture_env.policies.npz_format`).

    Raises:
        FileNotFoundError: No such file.
        WeightFileError: (a ``ValueError``) The file is not a weight file of this format:
            one line naming the file and the member that is missing or wrong.
    """
    file = Path(path)
    data = read_bounded(file)  # the file is read once: the digest and the members come from these bytes
    m = read_members(file, data)
    n_layers = m["n_layers"]
    layers = {name for name in m if name.startswith("layer_")}
    expected = {f"layer_{i}_{part}" for i in range(n_layers) for part in ("weight", "bias")}
    if layers != expected:
        name = sorted(expected - layers or layers - expected)[0]
        raise WeightFileError(file, name, f"{'is missing' if name in expected else 'is beyond'} n_layers = {n_layers}")
    names, sizes = m["obs_field_names"], m["obs_field_sizes"]
    if len(names) != len(sizes):
        raise WeightFileError(file, "obs_field_sizes", f"has {len(sizes)} entries for {len(names)} field names")
    has_norm = "obs_mean" in m or "obs_var" in m
    for name in ("obs_mean", "obs_var", "obs_clip", "obs_epsilon", "obs_var_floor"):
        if has_norm and name in ("obs_mean", "obs_var") and name not in m:
            raise WeightFileError(file, name, "is missing: obs_mean and obs_var come together")
        if not has_norm and name in m:
            raise WeightFileError(file, name, "is given without obs_mean and obs_var")
    weights = PretrainedWeights(
        weights=[m[f"layer_{i}_weight"] for i in range(n_layers)],
        biases=[m[f"layer_{i}_bias"] for i in range(n_layers)],
        activation=m["activation"],
        obs_fields=list(zip(names, sizes, strict=True)),
        config=m["config_json"],
        obs_mean=m.get("obs_mean"),
        obs_var=m.get("obs_var"),
        obs_clip=m.get("obs_clip", 10.0),
        obs_epsilon=m.get("obs_epsilon", 1e-8),
        metadata=m.get("metadata_json", {}),
        frames=m.get("frames", 1),
        sha256=hashlib.sha256(data).hexdigest(),
        obs_var_floor=m.get("obs_var_floor", DEFAULT_OBS_VAR_FLOOR),
    )
    try:
        weights.validate(str(file))
    except ValueError as exc:
        raise WeightFileError(file, "", str(exc).removeprefix(f"{file}: ")) from None
    return weights


_Signature = tuple[int, int, int]  # st_ino, st_size, st_mtime_ns
_Table = dict[str, tuple[_Signature, PretrainedWeights]]
_sessions: list[_Table] = []  # the open session's table, or empty outside one
_reported: set[str] = set()


def _signature(file: Path) -> _Signature | None:
    try:
        st = os.stat(file)
    except OSError:
        return None
    return (st.st_ino, st.st_size, st.st_mtime_ns)


def session_weights(path: str | Path) -> PretrainedWeights:
    """The weights of ``path``: read once per :func:`reading_once` session, else read now.

    Inside a session a file read before is not read again; if it has
    changed (or gone) since, a warning says so once and the weights read
    first are kept, so that every episode of a run uses the same network.
    """
    file = Path(path)
    if not _sessions:
        return load_weights(file)
    table = _sessions[-1]
    key = str(file.resolve())
    entry = table.get(key)
    if entry is None:
        weights = load_weights(file)
        table[key] = (_signature(file) or (0, 0, 0), weights)
        return weights
    signature, weights = entry
    if _signature(file) != signature and key not in _reported:
        _reported.add(key)
        warnings.warn(
            f"{file} changed since it was read at the start of this run; the run keeps the weights read then",
            RuntimeWarning,
            stacklevel=2,
        )
    return weights


@contextmanager
def reading_once(preloaded: Iterable[str] = ()) -> Iterator[_Table]:
    """A session in which every weight file is read once (nested sessions share the outer one).

    Args:
        preloaded: Policy names; the files of those that are ``npz:PATH`` or
            ``pretrained:NAME`` are read now, so that a bad file fails here.

    Yields:
        The session's table, for :func:`join_session` in worker processes.
    """
    opened = not _sessions
    if opened:
        _sessions.append({})
    try:
        for name in preloaded:
            path = policy_file(name)
            if path is not None:
                session_weights(path)
        yield _sessions[-1]
    finally:
        if opened:
            _sessions.clear()


def join_session(table: _Table) -> None:
    """Start this process's session with a parent's table (a worker's initializer): no file is read again."""
    _sessions[:] = [dict(table)]


def policy_file(name: str) -> Path | None:
    """The weight file of a policy name ``npz:PATH`` or ``pretrained:NAME``; ``None`` for other policies."""
    if name.startswith("npz:"):
        return Path(name[4:])
    if name.startswith("pretrained:") and name[11:] in pretrained_names():
        return PRETRAINED_DIR / f"{name[11:]}.npz"
    return None


class PretrainedPolicy(ObservingPolicy):
    """Acts with an exported actor network on the env's observation vectors (numpy only).

    Args:
        weights: Loaded weights, or the path of a weight file.
        name: The policy's name in records; default the file's stem.
    """

    def __init__(self, weights: PretrainedWeights | str | Path, name: str | None = None) -> None:
        if isinstance(weights, (str, Path)):
            self.name = name or f"npz:{weights}"
            weights = session_weights(weights)
        else:
            self.name = name or "pretrained"
        self.weights: PretrainedWeights = weights
        self._config: EnvConfig | None = None
        self._obs: np.ndarray | None = None
        self._history: np.ndarray | None = None  # (B, N, frames, D), the last observations, normalized

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:  # noqa: ARG002 - deterministic actions
        """Check that the file fits ``config`` and clear the observations.

        A config unlike the one in the file's metadata (another scenario, or
        other values) gives a :class:`~auv_capture_env.policies.training_spec.TrainingSpecWarning`
        naming the differences.

        Raises:
            ValueError: The file was exported for another observation layout or action mode (naming the fields).
        """
        problems = spec_mismatches(self.weights, config)
        if problems:
            raise ValueError(
                f"{self.name}: the weight file's observation spec does not match this env: "
                + "; ".join(problems)
                + f" (exported from {self.weights.metadata.get('scenario', 'an unknown scenario')!r}"
                + "".join(f" --set {o}" for o in self.weights.metadata.get("scenario_overrides", []))
                + ")"
            )
        warn_if_unlike_training(self.name, self.weights.metadata, config)
        self._config = config
        self._obs = np.zeros((1, config.auv.count, self.weights.obs_size), dtype=np.float32)
        self._history = None

    def check_observation_spec(self, layout: Any) -> None:
        """Check the file's observation fields, name by name and size by size, against the env's layout.

        :func:`~auv_capture_env.rollout.run_episode` calls it after every reset
        with ``env.observation_spec`` (a policy does not import the env).

        Raises:
            ValueError: Naming each field that differs.
        """
        problems = spec_mismatches(self.weights, self._config, layout) if self._config is not None else []
        if problems:
            raise ValueError(
                f"{self.name}: the weight file's observation fields do not match this env: " + "; ".join(problems)
            )

    def observe(self, observations: Any) -> None:
        """The env's observations (see :class:`ObservingPolicy`), checked for the file's length D.

        Raises:
            ValueError: The observation vectors do not have the file's length.
        """
        sample = observations if isinstance(observations, np.ndarray) else next(iter(observations.values()), None)
        if sample is not None and np.shape(sample)[-1] != self.weights.obs_size:
            raise ValueError(
                f"{self.name}: the env's observations have {np.shape(sample)[-1]} values, the weight file "
                f"expects {self.weights.obs_size} (fields {self.weights.obs_fields})"
            )
        super().observe(observations)
        if self._obs is not None:
            self._push(self._obs)

    def _push(self, obs: np.ndarray) -> None:
        """Append the normalized ``obs`` ``(B, N, D)`` to the history of the last ``frames`` observations."""
        frame = self.weights.normalize(obs)
        if self._history is None or self._history.shape[0] != frame.shape[0]:
            shape = (*frame.shape[:2], self.weights.frames, frame.shape[-1])
            self._history = np.zeros(shape, dtype=np.float32)  # zeros before the start, as VecFrameStack
        self._history[:, :, :-1] = self._history[:, :, 1:]
        self._history[:, :, -1] = frame

    def act(self, view: TeamView) -> np.ndarray:
        """Deterministic actions ``(B, N, 2)`` (or ``(B, N)`` int for ``discrete``) from the observed vectors."""
        obs, _ = self._observed(view)
        if self._history is None:  # acting on the reset's observations, none observed yet
            self._push(obs)
        assert self._history is not None
        x = self._history.reshape(*self._history.shape[:2], -1)
        return self.weights.actions_from_output(self.weights.network(x))


def pretrained_names(folder: Path = PRETRAINED_DIR) -> list[str]:
    """The names of the weight files shipped in ``folder`` (``NAME.npz`` gives ``NAME``)."""
    return sorted(p.stem for p in folder.glob("*.npz")) if folder.is_dir() else []


def _shipped_factory(path: Path, name: str) -> Any:
    def factory(**kwargs: Any) -> Policy:
        return PretrainedPolicy(path, name=kwargs.pop("name", name), **kwargs)

    return factory


def _npz_policy(path: str, **kwargs: Any) -> Policy:
    """``npz:PATH``: any exported weight file."""
    return PretrainedPolicy(path, **kwargs)


for _name in pretrained_names():
    register_policy(
        f"pretrained:{_name}",
        _shipped_factory(PRETRAINED_DIR / f"{_name}.npz", f"pretrained:{_name}"),
        f"shipped network weights {_name}.npz, numpy forward pass (training scenario, recipe, seed: "
        f"auv-capture policies --metadata pretrained:{_name})",
    )
register_policy_prefix("npz", _npz_policy, "an exported weight file, npz:PATH.npz (numpy forward pass, no torch)")
