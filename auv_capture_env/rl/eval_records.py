"""Evaluation records of the training scripts (``eval.jsonl``), shared by the SB3 and RLlib baselines."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["read_jsonl", "summarize_episodes"]


def summarize_episodes(results: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Means over evaluation episodes (records of :func:`auv_capture_env.rollout.run_episode`)."""
    return {
        "episodes": len(results),
        "success_rate": float(np.mean([bool(r["success"]) for r in results])),
        "return_mean": float(np.mean([r["return"] for r in results])),
        "steps_mean": float(np.mean([r["steps"] for r in results])),
        "collisions_mean": float(np.mean([r["collisions"] for r in results])),
        "path_length_mean": float(np.mean([r["path_length"] for r in results])),
    }


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    """The records of a JSON-lines file (empty if there is none)."""
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]
