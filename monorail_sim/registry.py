"""Plugin discovery through entry points.

Tire models register under ``monorail_sim.tire_models`` and controllers under
``monorail_sim.controllers``. Nothing in the simulator names a plugin class: it asks this
module for a name and gets back the class, or an error that lists what is installed.
"""

from __future__ import annotations

from functools import cache
from importlib.metadata import entry_points

TIRE_MODELS = "monorail_sim.tire_models"
CONTROLLERS = "monorail_sim.controllers"

# Plugins registered at run time (tests, notebooks): {group: {name: class}}.
_registered: dict[str, dict[str, type]] = {TIRE_MODELS: {}, CONTROLLERS: {}}


class UnknownPluginError(LookupError):
    """A plugin name that no installed package provides."""


@cache
def _installed(group: str) -> dict:
    """The entry points of a group by name, read once a process (a scan of every installed
    distribution's metadata takes 10-30 ms; a run asks for several plugins)."""
    return {ep.name: ep for ep in entry_points(group=group)}


def names(group: str) -> list[str]:
    """Sorted names of every plugin installed in an entry-point group."""
    found = set(_installed(group))
    found.update(_registered.get(group, {}))
    return sorted(found)


def load(group: str, name: str) -> type:
    """Return the class registered as ``name`` in ``group``.

    Raises
    ------
    UnknownPluginError
        If no plugin of that name is installed; the message lists the installed ones.
    """
    if name in _registered.get(group, {}):
        return _registered[group][name]
    if name in _installed(group):
        return _installed(group)[name].load()
    kind = group.rsplit(".", 1)[-1].replace("_", " ")
    raise UnknownPluginError(
        f"unknown {kind[:-1] if kind.endswith('s') else kind} {name!r}; installed: {', '.join(names(group))}"
    )


def register(group: str, name: str, cls: type) -> None:
    """Register a plugin class without an entry point (tests, notebooks)."""
    _registered.setdefault(group, {})[name] = cls


def unregister(group: str, name: str) -> None:
    """Remove a plugin registered with :func:`register`."""
    _registered.get(group, {}).pop(name, None)


def controller(spec):
    """A controller instance from a scenario's ``controller`` section.

    Parameters
    ----------
    spec : monorail_sim.scenario.schema.ControllerSpec
        ``name`` (an installed plugin) and ``params``.

    Returns
    -------
    Controller
        ``cls.from_config(params)``, not yet reset.

    Raises
    ------
    ValueError
        ``controller.params (<name>): ...`` when the plugin refuses its parameters.
    """
    cls = load(CONTROLLERS, spec.name)
    try:
        return cls.from_config(dict(spec.params))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"controller.params ({spec.name}): {exc}") from None
