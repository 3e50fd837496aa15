"""Change fields of a loaded scenario by field path, and validate the result again.

For the command line (``--duration``, ``--controller``) and for sweeps, whose grids name
fields by path: ``{"track.segments[2].radius": 100, "controller.name": "passive"}``.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Mapping
from typing import Any

from pydantic import ValidationError

from monorail_sim.scenario.errors import ScenarioError, ScenarioWarning, format_path
from monorail_sim.scenario.messages import convert
from monorail_sim.scenario.schema import Scenario, scenario_class

_PART = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def parse_path(path: str) -> tuple[str | int, ...]:
    """Split a field path like ``track.segments[2].radius``.

    Parameters
    ----------
    path : str
        Dotted keys with ``[index]`` for list items.

    Raises
    ------
    ValueError
        If the path is empty or not of that form.
    """
    parts: list[str | int] = []
    position = 0
    for match in _PART.finditer(path):
        if match.start() != position:
            break
        parts.append(match.group(1) if match.group(1) is not None else int(match.group(2)))
        position = match.end()
        if position < len(path) and path[position] == ".":
            position += 1
    if not parts or position != len(path):
        raise ValueError(f"field path must look like track.segments[2].radius, got {path!r}")
    return tuple(parts)


def override(scenario: Scenario, updates: Mapping[str, Any]) -> Scenario:
    """Copy a scenario with fields changed, and validate it again.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario (from :func:`load` or :func:`loads`).
    updates : mapping of str to Any
        New values by field path (``"track.segments[2].radius"``), in the
        units of the schema. Mappings on the way are created if the scenario
        left them at their defaults; list items must exist.

    Returns
    -------
    Scenario
        The changed scenario; ``source_path`` and ``source_text`` are kept.

    Raises
    ------
    ScenarioError
        If a path does not lead to a field or the result does not fit the
        schema (no line: the error is in the update, not in the file).

    Warns
    -----
    ScenarioWarning
        For the design-rule findings of the changed route (see :func:`load`).
    """
    file = str(scenario.source_path) if scenario.source_path else "<override>"
    data = scenario.model_dump(by_alias=True, exclude_unset=True)
    for path, value in updates.items():
        try:
            parts = parse_path(path)
        except ValueError as exc:
            raise ScenarioError(file, None, path, str(exc)) from None
        _set(data, parts, value, file, path)
    base = scenario.source_path.parent if scenario.source_path else None
    changed = from_data(data, file, base)
    changed._source_path, changed._source_text = scenario.source_path, scenario.source_text
    return changed


def to_data(scenario: Scenario) -> dict:
    """The scenario as run, as plain JSON data.

    ``summary.json`` keeps it as ``scenario_data``. Only the fields the file (or an override) set, so that :func:`from_data` gives the same
    scenario back, with the same checks; file paths are absolute.
    """
    return scenario.model_dump(mode="json", by_alias=True, exclude_unset=True)


def from_data(data: Mapping[str, Any], file: str = "<data>", base_dir=None) -> Scenario:
    """Validate a scenario given as data (from :func:`to_data`).

    Any mapping of scenario fields will do, as a parsed file would give.

    Parameters
    ----------
    data : mapping
        Scenario fields, as in a file.
    file : str
        Where the data came from, for messages.
    base_dir : path-like, optional
        Folder relative file paths are resolved against; default the working directory.

    Raises
    ------
    ScenarioError
        If the data does not fit the schema (the message names ``file`` and the field).

    Warns
    -----
    ScenarioWarning
        For the design-rule findings of the route.
    """
    findings: list = []
    model = scenario_class(data)
    try:
        scenario = model.model_validate(dict(data), context={"base_dir": base_dir,
                                                                "findings": findings})
    except ValidationError as exc:
        raise convert(exc, model, data, None, file) from None
    for at, message in findings:
        warnings.warn(ScenarioWarning(file, None, format_path(at), message), stacklevel=3)
    return scenario


def _set(data: Any, parts: tuple[str | int, ...], value: Any, file: str, path: str) -> None:
    node = data
    for index, part in enumerate(parts):
        last = index == len(parts) - 1
        if isinstance(part, int):
            if not isinstance(node, list) or not 0 <= part < len(node):
                size = len(node) if isinstance(node, list) else 0
                raise ScenarioError(file, None, path, f"no list item [{part}] here ({size} items)")
        elif not isinstance(node, dict):
            raise ScenarioError(file, None, path, f"{part!r} is not inside a mapping")
        elif not last and part not in node:
            node[part] = {} if isinstance(parts[index + 1], str) else []
        if last:
            node[part] = value
        else:
            node = node[part]
