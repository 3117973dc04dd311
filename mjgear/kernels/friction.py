"""The bristle friction law of :mod:`mjgear.simulation.friction`, compiled: the forces of the
current ground contacts and their generalized forces Jᵀ F, in place."""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def friction_kernel(geom_pairs, contact_pos, ground, geom_xpos, geom_xmat, geom_body, application_height, cdof,
                    subtree_com, body_root,
                    qvel, dof_pointer, dof_index, stiffness, damping, mu, anchor, active, normal, force, sliding,
                    slots, qfrc, qfrc_applied):  # pragma: no cover - compiled
    """The bristle law of :mod:`mjgear.simulation.friction` for the current contacts (in place:
    anchors, activity, forces, the contacts' ``slots``; ``qfrc`` = Σ Jᵀ F, also added to
    ``qfrc_applied``). The force acts ``application_height[g]`` above the contact point
    (0: where the geom touches; its radius: at a tube's axis)."""
    qfrc[:] = 0.0
    n = geom_pairs.shape[0]
    present = np.zeros(active.shape[0], dtype=np.bool_)
    for i in range(n):
        g = geom_pairs[i, 1] if geom_pairs[i, 0] == ground else geom_pairs[i, 0]
        # which end of the capsule: the side of its centre along its axis (local z)
        side = 0.0
        for a in range(3):
            side += (contact_pos[i, a] - geom_xpos[g, a]) * geom_xmat[g, 6 + a]
        slots[i] = 2 * g + (1 if side > 0.0 else 0)
        present[slots[i]] = True
    for s in range(active.shape[0]):
        if active[s] and not present[s]:
            active[s] = False  # the contact has gone: a new one starts unstretched
            force[s, 0] = 0.0
            force[s, 1] = 0.0
            sliding[s] = False
    for i in range(n):
        s = slots[i]
        g = s // 2
        b = geom_body[g]
        if not active[s]:
            active[s] = True
            # a new contact starts with the stretch of the segment's other end if that one
            # is on the ground (one slip state per segment), unstretched otherwise
            sibling = s + 1 if s % 2 == 0 else s - 1
            anchor[s, 0] = contact_pos[i, 0]
            anchor[s, 1] = contact_pos[i, 1]
            if active[sibling]:  # stretch p − a = −F/k of the sibling's last force
                anchor[s, 0] += force[sibling, 0] / stiffness[sibling]
                anchor[s, 1] += force[sibling, 1] / stiffness[sibling]
        # the material point's velocity: Σ_d (v_d + ω_d × r) q̇_d, r from the root's subtree COM
        c = subtree_com[body_root[b]]
        rx, ry, rz = contact_pos[i, 0] - c[0], contact_pos[i, 1] - c[1], contact_pos[i, 2] + application_height[g] - c[2]
        vx = 0.0
        vy = 0.0
        for k in range(dof_pointer[b], dof_pointer[b + 1]):
            d = dof_index[k]
            vx += (cdof[d, 3] + cdof[d, 1] * rz - cdof[d, 2] * ry) * qvel[d]
            vy += (cdof[d, 4] + cdof[d, 2] * rx - cdof[d, 0] * rz) * qvel[d]
        fx = -stiffness[s] * (contact_pos[i, 0] - anchor[s, 0]) - damping[s] * vx
        fy = -stiffness[s] * (contact_pos[i, 1] - anchor[s, 1]) - damping[s] * vy
        cap = mu * normal[s]
        magnitude = math.sqrt(fx * fx + fy * fy)
        sliding[s] = magnitude > cap
        if sliding[s]:
            scale = cap / magnitude if magnitude > 0.0 else 0.0
            fx *= scale
            fy *= scale
            anchor[s, 0] = contact_pos[i, 0] + fx / stiffness[s]
            anchor[s, 1] = contact_pos[i, 1] + fy / stiffness[s]
        force[s, 0] = fx
        force[s, 1] = fy
        # Jᵀ F: the force (fx, fy, 0) at the point
        for k in range(dof_pointer[b], dof_pointer[b + 1]):
            d = dof_index[k]
            jx = cdof[d, 3] + cdof[d, 1] * rz - cdof[d, 2] * ry
            jy = cdof[d, 4] + cdof[d, 2] * rx - cdof[d, 0] * rz
            qfrc[d] += jx * fx + jy * fy
    for d in range(qfrc.shape[0]):
        qfrc_applied[d] += qfrc[d]
