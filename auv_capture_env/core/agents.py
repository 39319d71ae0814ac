"""The agents' names, defined once: AUV ``i`` is ``auv_{i}`` in every face, policy, picture and script."""

from __future__ import annotations

__all__ = ["agent_name", "agent_names"]


def agent_name(index: int) -> str:
    """The name of AUV ``index`` (``auv_0``, ``auv_1``, ...)."""
    return f"auv_{index}"


def agent_names(count: int) -> list[str]:
    """The names of AUVs ``0 .. count - 1``, in slot order (an env's ``possible_agents``)."""
    return [agent_name(i) for i in range(count)]
