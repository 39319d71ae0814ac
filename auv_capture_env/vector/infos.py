"""Gymnasium 1.x's vector info layout for the vector env: arrays batch first, a boolean ``_key`` mask per key.

``gymnasium.vector.VectorEnv`` documents it: ``infos[key]`` is an array over
the worlds (or a dict laid out the same way, nested), and ``infos["_" + key]``
a ``(B,)`` bool array saying in which worlds that key holds a value. The
masks are read-only (one array serves several keys), and so are the zero
``final_metrics`` arrays of a step in which no world ended.
Gymnasium's ``DictInfoToList`` and the adapters read it. The episode
metrics of the ended worlds are such a nested dict of arrays
(:func:`~auv_capture_env.metrics.episode_metrics_columns`, spread over the
B worlds); :func:`final_metrics_of` gives them back as the dicts a lone
``parallel_env`` reports.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from auv_capture_env.metrics import episode_metrics_from_columns

__all__ = ["final_metrics_of", "masked", "read_only", "spread_rows", "take_rows", "zeros_like_layout"]


def read_only(array: np.ndarray) -> np.ndarray:
    """``array`` marked read-only (in place), so that it can be handed out to several keys or steps."""
    array.flags.writeable = False
    return array


def masked(values: dict[str, Any], mask: np.ndarray) -> dict[str, Any]:
    """``values`` with a ``_key`` mask beside every key, nested dicts alike: ``mask`` itself, read-only.

    Every key shares the one mask array (a copy per key would cost more than
    the step at small batches), so it is made read-only.

    Args:
        values: Arrays (or dicts of them) whose first axis runs over the worlds.
        mask: ``(B,)`` bool: the worlds in which every key holds a value.
    """
    read_only(mask)
    out: dict[str, Any] = {}
    for key, value in values.items():
        out[key] = masked(value, mask) if isinstance(value, dict) else value
        out[f"_{key}"] = mask
    return out


def spread_rows(template: dict[str, Any], rows: np.ndarray, values: dict[str, Any]) -> dict[str, Any]:
    """Arrays over all the worlds with ``values`` (rows of ``rows``) written in, zeros elsewhere.

    Args:
        template: The arrays' ``(B, ...)`` shapes and dtypes: zero arrays of each
            leaf's shape, or any arrays laid out alike (their contents are not read).
        rows: The worlds that ``values`` describe, in its order.
        values: Arrays (or dicts of them) with one row per entry of ``rows``.
    """
    out: dict[str, Any] = {}
    for key, like in template.items():
        if isinstance(like, dict):
            out[key] = spread_rows(like, rows, values[key])
            continue
        full = np.zeros_like(like)
        full[rows] = values[key]
        out[key] = full
    return out


def zeros_like_layout(template: dict[str, Any]) -> dict[str, Any]:
    """Read-only zero arrays laid out as ``template`` (the ``final_metrics`` of a step where no world ended)."""
    return {
        key: zeros_like_layout(like) if isinstance(like, dict) else read_only(np.zeros_like(like))
        for key, like in template.items()
    }


def take_rows(values: dict[str, Any], rows: np.ndarray) -> dict[str, Any]:
    """Rows ``rows`` of every array of ``values`` (masks, the ``_`` keys, left out), nested dicts alike."""
    return {
        key: take_rows(value, rows) if isinstance(value, dict) else value[rows]
        for key, value in values.items()
        if not key.startswith("_")
    }


def final_metrics_of(final_metrics: dict[str, Any], rows: np.ndarray) -> list[dict[str, Any]]:
    """The episode metrics dicts of worlds ``rows`` (``infos["final_metrics"]``'s valid rows), in order.

    Each dict is the :func:`~auv_capture_env.metrics.episode_metrics` of that
    world's ended episode, equal to the ``episode_metrics`` of a lone
    ``parallel_env`` that ran it.

    Args:
        final_metrics: ``infos["final_metrics"]`` of a vector env's step.
        rows: Worlds where ``infos["_final_metrics"]`` is true.
    """
    return episode_metrics_from_columns(take_rows(final_metrics, np.asarray(rows, dtype=np.int64)))
