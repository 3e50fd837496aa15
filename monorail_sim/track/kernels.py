"""The alignment node table as the engine plugins read it (the guideway file).

:func:`pack` lays the node table out in the rows of :data:`ROWS`; :data:`GX` and
:data:`GW` are the Gauss-Legendre rule of the clothoid quadrature
(:func:`monorail_sim.track.alignment.plane_pose`), written beside it so that the plugins
integrate as the numpy reference does (``monorail_sim/track/guideway_file.py``,
``plugins/src/guideway.cc``).
"""

from __future__ import annotations

import numpy as np

from monorail_sim.track.alignment import GAUSS_W, GAUSS_X, NodeTable

# Row order of the packed node table (one row per NodeTable field).
ROWS = ("s", "x", "y", "heading", "curvature", "curvature_rate", "cant", "cant_rate")
GX = np.ascontiguousarray(GAUSS_X)
GW = np.ascontiguousarray(GAUSS_W)


def pack(table: NodeTable) -> np.ndarray:
    """Pack a node table into one contiguous (8, M) array in :data:`ROWS` order."""
    return np.ascontiguousarray(np.stack([getattr(table, r) for r in ROWS]))
