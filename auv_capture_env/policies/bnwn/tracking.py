"""The track stage: the sightings of moving obstacles kept per AUV, and what they say about each obstacle.

:func:`track` appends this step's sightings to the tracks of the planner's
memory and returns the :class:`~auv_capture_env.policies.bnwn.memory.Forecast`
the later stages read: each obstacle where it was sighted (or dead-reckoned
from its track while just out of view), its radius, and, with
``predict_moving``, the velocity and turn rate of its last three sightings.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.memory import Forecast, PlannerMemory, PlannerSetup
from auv_capture_env.policies.bnwn.motion import reflect_at_walls
from auv_capture_env.policies.bnwn.pace import fit_patrols

__all__ = ["forecast", "track"]


def track(setup: PlannerSetup, memory: PlannerMemory, view: TeamView) -> tuple[PlannerMemory, Forecast]:
    """Record the sightings of ``view`` (its ``moving_*``, NaN where unseen) and forecast every obstacle."""
    tracks = memory.tracks.copy()
    tracks.update(view.t.astype(float), view.moving_x, view.moving_y)
    seen_radius = np.where(np.isfinite(view.moving_r), view.moving_r, memory.seen_radius)
    memory = dataclasses.replace(memory, tracks=tracks, seen_radius=seen_radius)
    return memory, forecast(setup, memory, view)


def forecast(setup: PlannerSetup, memory: PlannerMemory, view: TeamView) -> Forecast:
    """The moving obstacles from the memory's tracks as of ``view``'s step (see :class:`Forecast`).

    With ``predict_moving``: the constant speed and turn rate of the last
    three sightings (a circling obstacle is predicted on its circle, a
    straight one on its line), and an obstacle that slipped out of the
    sonar cone is dead-reckoned from its track for up to ``track_memory``
    steps (bouncing off the walls with ``reflect_walls``). With
    ``line_forecast``, an obstacle whose track lies on a line
    (:func:`~auv_capture_env.policies.bnwn.pace.fit_patrols`) keeps no turn rate.
    """
    params = setup.params
    body = view.config.auv.body_radius
    mx, my, mr = view.moving_x, view.moving_y, view.moving_r + body
    mvx = np.zeros_like(mx)
    mvy = np.zeros_like(my)
    m_turn = np.zeros_like(mx)
    if params.predict_moving:
        tr = memory.tracks
        mvx, mvy, dt1, known1 = tr.velocity()
        v0x, v0y, _, known0 = tr.velocity(lag=1)
        turn = np.angle(np.exp(1j * (np.arctan2(mvy, mvx) - np.arctan2(v0y, v0x)))) / dt1
        m_turn = np.where(known1 & known0 & (np.hypot(v0x, v0y) > 1e-6), turn, 0.0)
        if params.line_forecast:
            # Ours: a track that lies on a line is a patrol there; at its turn-round the last three
            # sightings read a turn rate of about pi per step, which would fold the forecast back.
            m_turn = np.where(fit_patrols(tr, params.patrol_tolerance).confident, 0.0, m_turn)
        # An obstacle that slipped out of the cone a step or two ago is still there: dead-reckon
        # it from its track (kept for tracks.max_gap steps).
        age = view.t[:, None, None] - tr.t[..., -1]
        lost = ~np.isfinite(mx) & np.isfinite(tr.x[..., -1]) & (age >= 1)
        if lost.any():
            ex, ey, evx, evy = tr.x[..., -1].copy(), tr.y[..., -1].copy(), mvx.copy(), mvy.copy()
            cw, sw = np.cos(m_turn), np.sin(m_turn)
            ws = view.config.workspace
            r = np.where(np.isfinite(memory.seen_radius), memory.seen_radius, 0.0)
            for k in range(1, tr.max_gap + 1):
                step_k = lost & (age >= k)
                ex = np.where(step_k, ex + evx, ex)
                ey = np.where(step_k, ey + evy, ey)
                if params.reflect_walls:
                    ex, evx = reflect_at_walls(ex, evx, r, ws.width - r, step_k)
                    ey, evy = reflect_at_walls(ey, evy, r, ws.height - r, step_k)
                evx, evy = (
                    np.where(step_k, evx * cw - evy * sw, evx),
                    np.where(step_k, evx * sw + evy * cw, evy),
                )
            mx = np.where(lost, ex, mx)
            my = np.where(lost, ey, my)
            mvx = np.where(lost, evx, mvx)
            mvy = np.where(lost, evy, mvy)
            mr = np.where(lost, memory.seen_radius + body, mr)
    return Forecast(mx, my, mr, mvx, mvy, m_turn)
