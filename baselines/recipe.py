"""Training recipes: ``baselines/recipes/NAME.yaml``, read by ``train_sb3.py --recipe NAME``.

A recipe is one (algorithm, scenario) training configuration kept as a file:
its budget, its seed list and the hyper-parameters, so that a run and its
curve are reproduced by one command. Files are read with ``yaml.safe_load``
and validated; an unknown key or a value of the wrong type is an error that
names the file and the dotted key. Every key but ``scenario`` has a default
(:class:`Recipe`)::

    description: "IPPO on random_easy"
    algo: ippo                 # ippo (shared actor and critic) or mappo (critic also reads env.state())
    scenario: random_easy      # the scenario evaluated (and trained on, without a curriculum)
    total_steps: 8000000       # environment samples (AUV-steps) per seed
    seeds: [0, 1, 2]
    n_envs: 64                 # worlds stepped together
    set: []                    # config overrides KEY=VALUE, as auv-capture --set
    ppo: {learning_rate: 3.0e-4, learning_rate_schedule: constant, n_steps: 128, batch_size: 512, n_epochs: 5, gamma: 0.99,
          gae_lambda: 0.95, clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5,
          net_arch: [64, 64], activation: tanh}
    normalize: {obs: false, reward: false, obs_var_floor: 0.001}   # SB3's VecNormalize, variance floored
    frame_stack: 1             # the actor reads the last K observations (SB3's VecFrameStack; IPPO only)
    eval: {every: 500000, seeds: 30, seed_start: 5000}
    curriculum:                # optional: train through these scenarios in order (steps sum to total_steps)
      - {scenario: random_easy, steps: 2000000}
      - {scenario: random_medium, steps: 6000000}
    family: ""                 # optional: train on a scenario family (configs/families/NAME), a member per episode;
                               # evaluations play the family's member of each evaluation seed
    demos:                     # optional (IPPO, one frame): behaviour-clone an expert first, then PPO
      {policy: bnwn, episodes: 300, seed: 200000, epochs: 30, successful_only: false}
    notes: "how the values were chosen"
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import yaml

from auv_capture_env.policies.pretrained import DEFAULT_OBS_VAR_FLOOR

RECIPE_DIR = Path(__file__).resolve().parent / "recipes"
ALGOS = ("ippo", "mappo")
LR_SCHEDULES = ("constant", "linear")
ACTIVATIONS = ("tanh", "relu")


_KINDS: dict[str, type] = {"int": int, "float": float, "bool": bool, "str": str}


class RecipeError(ValueError):
    """A recipe file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class PPOSettings:
    """PPO's hyper-parameters (SB3 names)."""

    learning_rate: float = 3e-4
    learning_rate_schedule: str = "constant"  # or "linear": from learning_rate at the start to 0 at the end
    n_steps: int = 128
    batch_size: int = 512
    n_epochs: int = 5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    net_arch: tuple[int, ...] = (64, 64)
    activation: str = "tanh"


@dataclass(frozen=True)
class Normalize:
    """SB3 ``VecNormalize``: observation and reward normalization.

    ``obs_var_floor`` is the smallest observation variance divided by
    (:class:`~auv_capture_env.rl.normalize.FlooredVecNormalize`); 0 is plain
    ``VecNormalize``, as the recipes trained before the floor existed.
    """

    obs: bool = False
    reward: bool = False
    obs_var_floor: float = DEFAULT_OBS_VAR_FLOOR


@dataclass(frozen=True)
class EvalSettings:
    """Periodic evaluation on fixed seeds."""

    every: int = 500_000
    seeds: int = 30
    seed_start: int = 5000


@dataclass(frozen=True)
class Phase:
    """One curriculum phase: ``steps`` samples on ``scenario``."""

    scenario: str
    steps: int


@dataclass(frozen=True)
class DemoSettings:
    """Behaviour cloning before PPO: the expert's episodes on the training scenario, recorded by the run.

    Episodes use seeds ``seed .. seed + episodes - 1`` (keep them apart from
    the evaluation and held-out seeds); ``epochs`` passes of behaviour cloning.
    """

    policy: str = "bnwn"
    episodes: int = 300
    seed: int = 200_000
    epochs: int = 30
    successful_only: bool = False


@dataclass(frozen=True)
class Recipe:
    """A validated recipe file."""

    name: str
    scenario: str
    description: str = ""
    algo: str = "ippo"
    total_steps: int = 4_000_000
    seeds: tuple[int, ...] = (0, 1, 2)
    n_envs: int = 64
    set: tuple[str, ...] = ()
    ppo: PPOSettings = field(default_factory=PPOSettings)
    normalize: Normalize = field(default_factory=Normalize)
    eval: EvalSettings = field(default_factory=EvalSettings)
    curriculum: tuple[Phase, ...] = ()
    frame_stack: int = 1
    demos: DemoSettings | None = None
    family: str = ""
    notes: str = ""


def _fail(source: str, key: str, reason: str) -> RecipeError:
    return RecipeError(f"{source}: {key}: {reason}")


def _coerce(source: str, key: str, value: Any, kind: type) -> Any:
    """``value`` as ``kind`` (int, float, bool, str), or a :class:`RecipeError`."""
    if kind is bool:
        if isinstance(value, bool):
            return value
    elif kind is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif kind is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        if isinstance(value, str):  # YAML 1.1 reads 3e-4 (no dot) as a string
            try:
                return float(value)
            except ValueError:
                pass
    elif kind is str and isinstance(value, str):
        return value
    raise _fail(source, key, f"expected {kind.__name__}, got {value!r}")


def _section(source: str, prefix: str, data: Any, cls: type) -> Any:
    """Build dataclass ``cls`` from mapping ``data``, rejecting unknown keys."""
    if data is None:
        return cls()
    if not isinstance(data, dict):
        raise _fail(source, prefix, f"expected a mapping, got {data!r}")
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise _fail(source, f"{prefix}.{unknown[0]}", f"unknown key; known: {sorted(known)}")
    values: dict[str, Any] = {}
    for name, value in data.items():
        key = f"{prefix}.{name}"
        if name == "net_arch":
            if not isinstance(value, list) or not value:
                raise _fail(source, key, f"expected a non-empty list of layer widths, got {value!r}")
            values[name] = tuple(_coerce(source, key, v, int) for v in value)
            if min(values[name]) <= 0:
                raise _fail(source, key, "widths must be positive")
            continue
        values[name] = _coerce(source, key, value, _KINDS[str(known[name].type)])
    try:
        return cls(**values)
    except TypeError:
        missing = sorted(f for f in known if f not in values)
        raise _fail(source, prefix, f"missing keys {missing}") from None


def parse_recipe(data: Any, name: str, source: str = "recipe") -> Recipe:
    """Validate the mapping of a recipe file.

    Raises:
        RecipeError: Unknown keys, wrong types or values out of range, naming ``source`` and the key.
    """
    if not isinstance(data, dict):
        raise _fail(source, "(top)", "a recipe is a mapping of keys to values")
    known = {f.name for f in fields(Recipe)} - {"name"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise _fail(source, unknown[0], f"unknown key; known: {sorted(known)}")
    if "scenario" not in data:
        raise _fail(source, "scenario", "required")
    v: dict[str, Any] = {"name": name, "scenario": _coerce(source, "scenario", data["scenario"], str)}
    for key in ("description", "algo", "notes", "family"):
        if key in data:
            v[key] = _coerce(source, key, data[key], str)
    for key in ("total_steps", "n_envs", "frame_stack"):
        if key in data:
            v[key] = _coerce(source, key, data[key], int)
            if v[key] <= 0:
                raise _fail(source, key, "must be positive")
    if "seeds" in data:
        seeds = data["seeds"]
        if not isinstance(seeds, list) or not seeds:
            raise _fail(source, "seeds", f"expected a non-empty list of seeds, got {seeds!r}")
        v["seeds"] = tuple(_coerce(source, "seeds", s, int) for s in seeds)
        if len(set(v["seeds"])) != len(v["seeds"]) or min(v["seeds"]) < 0:
            raise _fail(source, "seeds", "seeds must be distinct and non-negative")
    if "set" in data:
        if not isinstance(data["set"], list):
            raise _fail(source, "set", "expected a list of KEY=VALUE strings")
        v["set"] = tuple(_coerce(source, "set", s, str) for s in data["set"])
    v["ppo"] = _section(source, "ppo", data.get("ppo"), PPOSettings)
    v["normalize"] = _section(source, "normalize", data.get("normalize"), Normalize)
    v["eval"] = _section(source, "eval", data.get("eval"), EvalSettings)
    if v.get("algo", "ippo") not in ALGOS:
        raise _fail(source, "algo", f"expected one of {ALGOS}, got {v['algo']!r}")
    if v.get("frame_stack", 1) > 1 and v.get("algo", "ippo") == "mappo":
        raise _fail(source, "frame_stack", "stacked frames are for the IPPO actor-critic; mappo reads one frame")
    floor = v["normalize"].obs_var_floor
    if not (math.isfinite(floor) and floor >= 0):
        raise _fail(source, "normalize.obs_var_floor", f"must be finite and >= 0, got {floor}")
    ppo: PPOSettings = v["ppo"]
    if ppo.activation not in ACTIVATIONS:
        raise _fail(source, "ppo.activation", f"expected one of {ACTIVATIONS}")
    if ppo.learning_rate_schedule not in LR_SCHEDULES:
        raise _fail(source, "ppo.learning_rate_schedule", f"expected one of {LR_SCHEDULES}")
    if ppo.learning_rate_schedule != "constant" and data.get("curriculum"):
        raise _fail(source, "ppo.learning_rate_schedule", "a schedule over a curriculum is not supported")
    for key in ("learning_rate", "n_steps", "batch_size", "n_epochs", "clip_range"):
        if getattr(ppo, key) <= 0:
            raise _fail(source, f"ppo.{key}", "must be positive")
    if data.get("demos") is not None:
        demos = v["demos"] = _section(source, "demos", data["demos"], DemoSettings)
        for key in ("episodes", "epochs"):
            if getattr(demos, key) <= 0:
                raise _fail(source, f"demos.{key}", "must be positive")
        if demos.seed < 0:
            raise _fail(source, "demos.seed", "must be non-negative")
        if v.get("algo", "ippo") != "ippo" or v.get("frame_stack", 1) > 1 or data.get("curriculum"):
            raise _fail(source, "demos", "behaviour cloning is for IPPO on one frame, without a curriculum")
    if v.get("family") and (v.get("algo", "ippo") != "ippo" or data.get("curriculum") or data.get("demos")):
        raise _fail(source, "family", "families are for IPPO on their own (no curriculum, no demos)")
    if "curriculum" in data and data["curriculum"] is not None:
        phases = data["curriculum"]
        if not isinstance(phases, list) or not phases:
            raise _fail(source, "curriculum", "expected a non-empty list of {scenario, steps}")
        v["curriculum"] = tuple(_section(source, f"curriculum[{i}]", p, Phase) for i, p in enumerate(phases))
        for i, p in enumerate(v["curriculum"]):
            if not p.scenario:
                raise _fail(source, f"curriculum[{i}].scenario", "required")
            if p.steps <= 0:
                raise _fail(source, f"curriculum[{i}].steps", "must be positive")
        total = sum(p.steps for p in v["curriculum"])
        if total != v.get("total_steps", Recipe.total_steps):
            raise _fail(source, "curriculum", f"phase steps sum to {total}, total_steps is {v.get('total_steps')}")
    return Recipe(**v)


def recipe_path(name_or_path: str) -> Path:
    """The file of recipe ``NAME`` in ``baselines/recipes/`` (or a path to a YAML file)."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml"):
        return path
    return RECIPE_DIR / f"{name_or_path}.yaml"


def list_recipes() -> list[str]:
    """Names of the recipes in ``baselines/recipes/``."""
    return sorted(p.stem for p in RECIPE_DIR.glob("*.yaml"))


def load_recipe(name_or_path: str) -> Recipe:
    """Read and validate a recipe by name or path.

    Raises:
        RecipeError: No such recipe, not YAML, or invalid.
    """
    path = recipe_path(name_or_path)
    if not path.is_file():
        raise RecipeError(f"no recipe {name_or_path!r} (known: {', '.join(list_recipes())})")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise RecipeError(f"{path}: not valid YAML: {exc}") from None
    return parse_recipe(data, path.stem, str(path))
