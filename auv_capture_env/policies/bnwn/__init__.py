"""The paper's method (BNWN + DJ + VVS), in parts that can be used and tested alone.

* :mod:`.domains` — obstacle domain division and the Hermite boundary (Section III-A).
* :mod:`.subtargets` — the red-node chain (Section III-B).
* :mod:`.dynamic_grid` — ellipse, dynamic grid, pheromone, waypoint choice (Section IV).
* :mod:`.dj` — danger judgment of moving obstacles (Section IV-B).
* :mod:`auv_capture_env.policies.vvs` — velocity vector synthesis (Section V).
* :mod:`.params` — :class:`BNWNParams`, the planner's parameters, validated.
* :mod:`.memory` — the planner's state (:class:`~.memory.PlannerMemory`) and the per-step parts the stages pass on.
* the stages, each a function of that state: :mod:`.chains` (plan), :mod:`.tracking` (track),
  :mod:`.dj` (DJ), :mod:`.neurons` (grid), :mod:`.scoring` (score), :mod:`.command` (command).
* :mod:`.decision` — what the planner decided at each step, and its figure overlays.
* :mod:`.policy` — :class:`BNWNPolicy`, whose ``act`` runs the stages; its variants
  (``bnwn``, ``bnwn-paper``, ``bnwn-novvs``, ...) are the table :data:`~.policy.VARIANTS`.
"""

from auv_capture_env.policies.bnwn.params import BNWNParams
from auv_capture_env.policies.bnwn.policy import BNWNPolicy, Decision

__all__ = ["BNWNParams", "BNWNPolicy", "Decision"]
