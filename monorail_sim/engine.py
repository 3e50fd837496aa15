"""The MuJoCo engine plugins of the vehicle: registration and the version check.

``import monorail_sim`` calls :func:`register`; plain ``import mujoco`` registers them too,
through the ``mujoco.plugins`` entry point (``monorail_plugins.load``). The library's
struct layouts are those of the MuJoCo headers it was built with, so it registers nothing
under another MuJoCo, and :func:`register` says how to rebuild.

:func:`step_timer_off` switches MuJoCo's profiling timer off around a run.

Plugins: ``monorail.bushing`` (the secondary suspension's linear bushings),
``monorail.mr_damper`` (the MR dampers, actuators on tendons; ``ctrl`` = voltage).
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
from pathlib import Path

import mujoco

import monorail_plugins

REBUILD = "pip install --force-reinstall --no-deps -e . (from the monorail-sim repository)"


class PluginLibraryError(RuntimeError):
    """The plugin library is missing or was built for another MuJoCo."""


def _version_text(v: int) -> str:
    return f"{v // 1000000}.{v // 1000 % 1000}.{v % 1000}"


def register() -> Path:
    """Load the plugin library into MuJoCo (once) and check its MuJoCo version.

    Returns
    -------
    pathlib.Path
        The library loaded.

    Raises
    ------
    PluginLibraryError
        If the library was not built, or was built against other MuJoCo headers than the
        ``mujoco`` that is installed (the message says how to rebuild).
    """
    try:
        path = monorail_plugins.library_path()
    except FileNotFoundError as exc:
        raise PluginLibraryError(str(exc)) from None
    built, running = monorail_plugins.build_version(), mujoco.mj_version()
    if built != running:
        raise PluginLibraryError(
            f"{path} was built for MuJoCo {_version_text(built)}, but mujoco "
            f"{mujoco.mj_versionString()} is installed: its plugins are not registered. "
            f"Install mujoco=={_version_text(built)} or rebuild: {REBUILD}")
    if not monorail_plugins.registered():  # pragma: no cover - the versions agree here
        raise PluginLibraryError(f"{path} did not register its plugins")
    mujoco.mj_loadPluginLibrary(str(path))
    return path


@functools.cache
def _timer_slot() -> ctypes.c_void_p | None:
    """MuJoCo's global ``mjcb_time`` (mujoco.h) in the library the bindings loaded, or None
    where that library is not found by name (the timer then stays as it is)."""
    folder = Path(mujoco.__file__).parent
    for library in (folder / f"libmujoco.so.{mujoco.mj_versionString()}",
                    *sorted(folder.glob("libmujoco*.dylib"))):
        if library.is_file():
            return ctypes.c_void_p.in_dll(ctypes.CDLL(str(library)), "mjcb_time")
    return None


@contextlib.contextmanager
def step_timer_off():
    """MuJoCo's profiling timer off inside the block, restored after it.

    The Python bindings install a timer (``mjcb_time``) at ``import mujoco`` that MuJoCo
    calls around every stage of a step to fill ``MjData.timer``; nothing in a run reads
    ``timer``, and the calls (``clock_gettime``) took 1.2 us of the vehicle's 11-12 us
    step (perf, 21 December 2026). ``mujoco.set_mjcb_time(None)`` puts the bindings' timer
    back, so the global is written directly. It is process-global: a run in a thread of
    a process that profiles in another would see no timings meanwhile (runs here are
    processes, not threads).
    """
    slot = _timer_slot()
    if slot is None:
        yield
        return
    saved = slot.value
    slot.value = None
    try:
        yield
    finally:
        slot.value = saved
