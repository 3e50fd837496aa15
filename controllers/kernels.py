"""The controllers' compiled kernels (``plugins/src/blf.cc``, ``filters.cc``), through ctypes.

The kernels are built with the MuJoCo plugins by ``pip install``, so a run pays no JIT
compile. They work in place on a controller's own float64 arrays, whose addresses the
controller takes once, when it is reset (its ``_bind_kernel``).
"""

from __future__ import annotations

import ctypes

_LIB: ctypes.CDLL | None = None


def library() -> ctypes.CDLL:
    """The plugins' library with the kernels' argument types set, loaded once."""
    global _LIB
    if _LIB is None:
        from monorail_plugins import load

        lib = load()
        i, d, p = ctypes.c_int, ctypes.c_double, ctypes.c_void_p
        signatures = {
            "monorail_blf_step": ([i, p, p], i),
            "monorail_qlf_step": ([p, p, p], i),
            "monorail_bank_step": ([i, p, p, p, p], None),
            "monorail_bank_output": ([i, p, p, p], None),
            "monorail_estimator_update": ([p, d, p], None),
        }
        for name, (args, result) in signatures.items():
            f = getattr(lib, name)
            f.argtypes, f.restype = args, result
        _LIB = lib
    return _LIB
