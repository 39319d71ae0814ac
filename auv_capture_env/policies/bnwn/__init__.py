"""The paper's method (BNWN + DJ + VVS), in parts that can be used and tested alone.

* :mod:`.domains` — obstacle domain division and the Hermite boundary (Section III-A).
* :mod:`.subtargets` — the red-node chain (Section III-B).
* :mod:`.dynamic_grid` — ellipse, dynamic grid, pheromone, waypoint choice (Section IV).
* :mod:`.dj` — danger judgment of moving obstacles (Section IV-B).
* :mod:`auv_capture_env.policies.vvs` — velocity vector synthesis (Section V).
* :mod:`.params` — :class:`BNWNParams`, the planner's parameters, validated.
* :mod:`.decision` — what the planner decided at each step, and its figure overlays.
* :mod:`.policy` — :class:`BNWNPolicy`, registered as ``bnwn`` (and ``bnwn-novvs``).
"""

from auv_capture_env.policies.bnwn.params import BNWNParams
from auv_capture_env.policies.bnwn.policy import BNWNPolicy, Decision

__all__ = ["BNWNParams", "BNWNPolicy", "Decision"]
