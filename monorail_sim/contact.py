"""Tire-guideway contact kinematics: where each tire touches its beam surface.

For every tire at once: project the wheel centre onto the track, find its surface (the
running surface on top, or the beam side at the guide or stabilizing height, with cant and
that surface's roughness), and return the radial deflection and its rate, the contact point
and frame, and the slip velocities the tire models need. The guideway is fixed in space, so
the deflection rate is the wheel centre's approach to the fixed, canted and warped surface
(including the roughness slope and the cant twist), not a rate in the moving track frame.

Frames: the contact frame has ``n`` the surface's outward normal (from the beam into the
tire), ``x`` the rolling direction (along the track's travel direction) and ``y = n x x``.

The simulation computes all of this inside MuJoCo, in the engine plugin
``monorail.guideway_contact`` (``plugins/src/guideway_contact.cc``, with the tire models);
:func:`contact_reference` is the plain numpy implementation built on
:class:`~monorail_sim.track.alignment.Alignment` and
:class:`~monorail_sim.track.roughness.RoughnessTable` that the tests hold the plugin to.
"""

from __future__ import annotations

import numpy as np

# Tire groups (also the order of tires in every array: running, guide, stabilizing).
RUNNING, GUIDE, STABILIZING = 0, 1, 2
# Columns of the per-tire frame array: contact point, normal, rolling direction, lateral.
P, N, X, Y = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)

#: The ``monorail.guideway_contact`` plugin's sensor: one block of n values (one per tire)
#: per name, in this order, then one status value (-1; i < n: the first tire that left
#: the guideway; n + i: the first compressed beyond its ``max_deflection_m``). The one
#: table of its layout (``plugins/src/guideway_contact.h`` writes it; the loop and the
#: recorded channels read it through :func:`sensor_block`).
SENSOR_BLOCKS = (
    "normal_force", "longitudinal_force", "lateral_force", "aligning_moment", "deflection",
    "slip_angle", "slip_ratio", "contact", "station", "deflection_rate", "v_lat", "v_long",
    "v_roll") + tuple(f"{part}_{axis}" for part in ("point", "normal", "rolling", "lateral")
                      for axis in "xyz")
#: Index of the first block of the contact frame (point, normal, rolling, lateral: 3 each).
FRAME_BLOCK = SENSOR_BLOCKS.index("point_x")


def sensor_block(name: str) -> int:
    """Index of a quantity's block in the contact plugin's sensor (``SENSOR_BLOCKS``)."""
    return SENSOR_BLOCKS.index(name)


def sensor_size(n_tires: int) -> int:
    """Values in the contact plugin's sensor for ``n_tires`` tires (the blocks, a status)."""
    return len(SENSOR_BLOCKS) * n_tires + 1


def contact_reference(alignment, roughness, xipos, xmat, cvel, subtree_com, rootid, tires,
                      s_guess=None):
    """Contact kinematics of all tires at once: the plugin's reference.

    Parameters
    ----------
    alignment : Alignment
        The route (in the stations the kernel's node table uses).
    roughness : RoughnessTable
        Roughness of the six surfaces in the same stations.
    xipos, xmat, cvel, subtree_com, rootid : numpy.ndarray
        MuJoCo state as for the kernel.
    tires : TireSet
        Per-tire constants.
    s_guess : numpy.ndarray, optional
        Newton start stations.

    Returns
    -------
    dict
        ``station, delta, delta_rate, v_lat, v_long, v_roll`` (n,) and ``frame`` (n, 12).
    """
    b = tires.body
    c = xipos[b]
    s, yc, zc = alignment.project(c, s_guess=s_guess)
    st = alignment.evaluate(s)
    _, T = alignment.frame(s)
    t, ey, ez = T[:, :, 0], T[:, :, 1], T[:, :, 2]
    rows = np.arange(b.size)
    rough = roughness.evaluate(s)[tires.surface, rows]
    slope = roughness.slope(s)[tires.surface, rows]
    w = cvel[b, :3]
    v = cvel[b, 3:] + np.cross(w, c - subtree_com[rootid[b]])
    kap, cant_rate = st.curvature, st.cant_rate
    cc, sc = np.cos(st.cant), np.sin(st.cant)
    sdot = np.einsum("ij,ij->i", v, t) / (1.0 - kap * (cc * yc - sc * zc))
    ydot = np.einsum("ij,ij->i", v, ey) + sdot * cant_rate * zc
    zdot = np.einsum("ij,ij->i", v, ez) - sdot * cant_rate * yc
    running = tires.group == RUNNING
    side = tires.side
    n = np.where(running[:, None], ez, side[:, None] * ey)
    gap = np.where(running, zc, side * yc) - tires.offset - rough
    gap_rate = np.where(running, zdot, side * ydot) - slope * sdot
    axis = np.einsum("nij,nj->ni", xmat[b].reshape(-1, 3, 3), tires.axis_local)
    an = np.einsum("ij,ij->i", axis, n)
    q = np.sqrt(np.maximum(1.0 - an**2, 1e-12))
    dez = sdot[:, None] * (kap[:, None] * sc[:, None] * t - cant_rate[:, None] * ey)
    dey = sdot[:, None] * (-kap[:, None] * cc[:, None] * t + cant_rate[:, None] * ez)
    dn = np.where(running[:, None], dez, side[:, None] * dey)
    an_rate = np.einsum("ij,ij->i", np.cross(w, axis), n) + np.einsum("ij,ij->i", axis, dn)
    d = (-n + an[:, None] * axis) / q[:, None]
    p = c + (gap / q)[:, None] * d
    x = np.cross(axis, n)
    x /= np.linalg.norm(x, axis=1)[:, None] * np.sign(np.einsum("ij,ij->i", x, t))[:, None]
    y = np.cross(n, x)
    vp = v + np.cross(w, p - c)
    return {
        "station": s,
        "delta": tires.radius * q - gap,
        "delta_rate": -tires.radius * an * an_rate / q - gap_rate,
        "v_lat": np.einsum("ij,ij->i", vp, y),
        "v_long": -np.einsum("ij,ij->i", vp, x),
        "v_roll": np.einsum("ij,ij->i", v, x),
        "frame": np.concatenate([p, n, x, y], axis=1),
    }
