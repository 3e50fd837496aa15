"""The top-level mapping of a user's YAML file, or an error naming its line.

Scenario, sweep and study files read their text the same way: :func:`read_mapping` parses
it with the line map (:func:`monorail_sim.yaml_lines.parse`) and turns what is wrong with the
YAML into the caller's own error class, located by file and line; :func:`read_spec` also
validates it against a schema, with its paths relative to the file's folder.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import yaml
from pydantic import ValidationError

from monorail_sim.scenario.errors import format_path
from monorail_sim.scenario.messages import convert
from monorail_sim.yaml_lines import DocumentError, LineMap, parse


def kind(value: object) -> str:
    """How a message names a value that is not a mapping (``a list``, ``null``)."""
    if value is None:
        return "null"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the string {value!r}"
    return f"a {type(value).__name__}"


def read_mapping(text: str, file: str, error: type, fields: str,
                 hint: Callable[[str], str] | None = None) -> tuple[dict, LineMap]:
    """Parse YAML text whose top level must be a mapping.

    Parameters
    ----------
    text : str
        The YAML document.
    file : str
        Name used in messages.
    error : type
        The error to raise, called as ``error(file, line, path, message)``
        (:class:`~monorail_sim.scenario.ScenarioError` or a subclass).
    fields : str
        What the top level maps, for the messages (``scenario fields``).
    hint : callable, optional
        ``hint(problem)``: text added to the message of a YAML syntax error ("" for none).

    Returns
    -------
    (dict, LineMap)
        The data and the line of every field.

    Raises
    ------
    error
        On malformed YAML (at the problem's line, with the line its context started on),
        a document the line map refuses (duplicate key, too large), an empty file or a
        top level that is not a mapping.
    """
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
        extra = hint(problem) if hint is not None else ""
        raise error(file, line, "", f"malformed YAML: {problem}{context}{extra}") from None
    except yaml.YAMLError as exc:
        raise error(file, None, "", f"malformed YAML: {exc}") from None
    except DocumentError as exc:
        raise error(file, exc.line, format_path(exc.path), str(exc)) from None
    if lines is None:
        raise error(file, None, "", f"file is empty; expected a mapping of {fields}")
    if not isinstance(data, dict):
        raise error(file, lines.values[()], "",
                    f"top level must be a mapping of {fields}, got {kind(data)}")
    return data, lines


def read_spec(text: str, file: str, model: type, error: type, fields: str,
              hint: Callable[[str], str] | None = None):
    """Parse and validate a YAML file's top-level mapping as ``model``.

    Relative paths in it resolve against the file's folder (the working folder for a name
    like ``<string>``). Parameters as for :func:`read_mapping`, and ``model``, the pydantic
    schema.

    Returns
    -------
    (model instance, LineMap)

    Raises
    ------
    error
        As :func:`read_mapping`, and for the first problem of the validation, at its line.
    """
    data, lines = read_mapping(text, file, error, fields, hint)
    folder = Path.cwd() if file.startswith("<") else Path(file).resolve().parent
    try:
        spec = model.model_validate(data, context={"base_dir": folder})
    except ValidationError as exc:
        problem = convert(exc, model, data, lines, file)
        raise error(problem.file, problem.line, problem.path, problem.message) from None
    return spec, lines
