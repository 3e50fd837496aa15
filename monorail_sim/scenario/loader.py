"""Load and validate scenario YAML files."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from pydantic import ValidationError

from monorail_sim.scenario.document import read_mapping
from monorail_sim.scenario.errors import ScenarioError, ScenarioWarning, format_path
from monorail_sim.scenario.messages import convert
from monorail_sim.scenario.schema import Scenario, scenario_class


def load(path: str | os.PathLike[str]) -> Scenario:
    """Read, validate and return the scenario of a YAML file.

    Parameters
    ----------
    path : str or path-like
        The scenario file; relative paths in it (``vehicle``) are resolved
        against its folder.

    Returns
    -------
    Scenario
        The validated scenario, with ``source_path`` and ``source_text`` set.

    Raises
    ------
    ScenarioError
        If the file cannot be read, is not valid YAML or does not fit the schema;
        the message names the file, the line and the field path.

    Warns
    -----
    ScenarioWarning
        For every design rule (thesis eq. 2.15, 2.18) the route departs from,
        unless ``track.strict`` is true (then it is a ScenarioError).
    """
    file = os.fspath(path)
    source = Path(file)
    try:
        text = source.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(file, None, "", "file not found") from None
    except IsADirectoryError:
        raise ScenarioError(file, None, "", "is a folder, not a scenario file") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(file, None, "", f"not UTF-8 text ({exc.reason})") from None
    except OSError as exc:
        raise ScenarioError(file, None, "", f"cannot read the file ({exc.strerror})") from None
    scenario = _build(text, file, source.resolve().parent)
    scenario._source_path = source.resolve()
    return scenario


def loads(text: str, filename: str = "<string>") -> Scenario:
    """Validate and return the scenario of YAML text.

    Parameters
    ----------
    text : str
        The YAML document.
    filename : str
        Name used in messages; unless it looks like ``<string>``, relative paths
        in the scenario are resolved against its folder (else the working folder).

    Returns
    -------
    Scenario
        The validated scenario (``source_path`` None, ``source_text`` set).

    Raises
    ------
    ScenarioError
        As :func:`load`.
    """
    base = Path.cwd() if filename.startswith("<") else Path(filename).resolve().parent
    return _build(text, filename, base)


def _build(text: str, file: str, base_dir: Path) -> Scenario:
    data, lines = read_mapping(text, file, ScenarioError, "scenario fields")
    findings: list = []
    model = scenario_class(data)
    try:
        scenario = model.model_validate(
            data, context={"base_dir": base_dir, "findings": findings}
        )
    except ValidationError as exc:
        raise convert(exc, model, data, lines, file) from None
    for at, message in findings:
        warnings.warn(
            ScenarioWarning(file, lines.value_line(at), format_path(at), message), stacklevel=3
        )
    scenario._source_text = text
    return scenario
