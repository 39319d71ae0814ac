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

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import Policy, register_policy, register_policy_prefix
from auv_capture_env.policies.observing import ObservingPolicy

__all__ = [
    "DEFAULT_OBS_VAR_FLOOR",
    "FORMAT_VERSION",
    "PRETRAINED_DIR",
    "PretrainedPolicy",
    "PretrainedWeights",
    "load_weights",
    "pretrained_names",
    "save_weights",
    "spec_mismatches",
]

FORMAT_VERSION = 1
PRETRAINED_DIR = Path(__file__).resolve().parent.parent / "pretrained"
ACTIVATIONS = ("tanh", "relu", "identity")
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
            :class:`~auv_capture_env.env.layout.VectorLayout`, or any iterable of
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
    """Read an exported weight file (``allow_pickle=False``).

    Raises:
        FileNotFoundError: No such file.
        ValueError: The file is not a weight file of this format, naming what is missing or wrong.
    """
    file = Path(path)
    if not file.is_file():
        raise FileNotFoundError(f"no weight file {str(path)!r}")
    try:
        with np.load(file, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except Exception as exc:  # zip and format errors of a file that is not an .npz
        raise ValueError(f"{file} is not a numpy .npz weight file: {exc}") from None
    needed = ("format_version", "n_layers", "activation", "obs_field_names", "obs_field_sizes", "config_json")
    missing = [k for k in needed if k not in arrays]
    if missing:
        raise ValueError(f"{file} is not a pretrained weight file: missing {missing}")
    version = int(arrays["format_version"])
    if version != FORMAT_VERSION:
        raise ValueError(f"{file}: weight-file format {version}, this version reads {FORMAT_VERSION}")
    n_layers = int(arrays["n_layers"])
    try:
        ws = [arrays[f"layer_{i}_weight"].astype(np.float32) for i in range(n_layers)]
        bs = [arrays[f"layer_{i}_bias"].astype(np.float32) for i in range(n_layers)]
    except KeyError as exc:
        raise ValueError(f"{file}: missing layer array {exc}") from None
    has_norm = "obs_mean" in arrays
    weights = PretrainedWeights(
        weights=ws,
        biases=bs,
        activation=str(arrays["activation"]),
        obs_fields=[
            (str(n), int(s)) for n, s in zip(arrays["obs_field_names"], arrays["obs_field_sizes"], strict=True)
        ],
        config=json.loads(str(arrays["config_json"])),
        obs_mean=arrays["obs_mean"].astype(np.float32) if has_norm else None,
        obs_var=arrays["obs_var"].astype(np.float32) if has_norm and "obs_var" in arrays else None,
        obs_clip=float(arrays["obs_clip"]) if "obs_clip" in arrays else 10.0,
        obs_epsilon=float(arrays["obs_epsilon"]) if "obs_epsilon" in arrays else 1e-8,
        metadata=json.loads(str(arrays["metadata_json"])) if "metadata_json" in arrays else {},
        frames=int(arrays["frames"]) if "frames" in arrays else 1,
        obs_var_floor=float(arrays["obs_var_floor"]) if "obs_var_floor" in arrays else DEFAULT_OBS_VAR_FLOOR,
    )
    weights.validate(str(file))
    return weights


class PretrainedPolicy(ObservingPolicy):
    """Acts with an exported actor network on the env's observation vectors (numpy only).

    Args:
        weights: Loaded weights, or the path of a weight file.
        name: The policy's name in records; default the file's stem.
    """

    def __init__(self, weights: PretrainedWeights | str | Path, name: str | None = None) -> None:
        if isinstance(weights, (str, Path)):
            self.name = name or f"npz:{weights}"
            weights = load_weights(weights)
        else:
            self.name = name or "pretrained"
        self.weights: PretrainedWeights = weights
        self._config: EnvConfig | None = None
        self._obs: np.ndarray | None = None
        self._history: np.ndarray | None = None  # (B, N, frames, D), the last observations, normalized

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:  # noqa: ARG002 - deterministic actions
        """Check that the file fits ``config`` and clear the observations.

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
        self._config = config
        self._obs = np.zeros((1, config.auv.count, self.weights.obs_size), dtype=np.float32)
        self._history = None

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
        f"shipped network weights {_name}.npz, numpy forward pass (see its metadata for recipe and seed)",
    )
register_policy_prefix("npz", _npz_policy, "an exported weight file, npz:PATH.npz (numpy forward pass, no torch)")
