"""Load and validate scenario YAML files."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import yaml
from pydantic import ValidationError

from monorail_sim.scenario.errors import ScenarioError, ScenarioWarning, format_path
from monorail_sim.yaml_lines import DocumentError, parse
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


def _kind(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the string {value!r}"
    return f"a {type(value).__name__}"


def _build(text: str, file: str, base_dir: Path) -> Scenario:
    try:
        data, lines = parse(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "cannot be parsed"
        line = None if mark is None else mark.line + 1
        context = ""
        if exc.context and exc.problem:
            started = exc.context_mark.line + 1 if exc.context_mark else None
            where = f" started on line {started}" if started not in (None, line) else ""
            context = f" ({exc.context}{where})"
        raise ScenarioError(file, line, "", f"malformed YAML: {problem}{context}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(file, None, "", f"malformed YAML: {exc}") from None
    except DocumentError as exc:
        raise ScenarioError(file, exc.line, format_path(exc.path), str(exc)) from None
    if lines is None:
        raise ScenarioError(file, None, "", "file is empty; expected a mapping of scenario fields")
    if not isinstance(data, dict):
        raise ScenarioError(
            file, lines.values[()], "",
            f"top level must be a mapping of scenario fields, got {_kind(data)}",
        )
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
