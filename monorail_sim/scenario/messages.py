"""Turn pydantic's validation errors into located, readable ScenarioErrors."""

from __future__ import annotations

import math
import types
from typing import Any, Literal, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

from monorail_sim.scenario.base import RULE_ERROR, unwrap_annotation
from monorail_sim.scenario.errors import ScenarioError, format_path
from monorail_sim.yaml_lines import LineMap

_BOUNDS = {"greater_than": (">", "gt"), "greater_than_equal": (">=", "ge"),
           "less_than": ("<", "lt"), "less_than_equal": ("<=", "le")}
# On one line, an unknown key comes before a missing one (a typo gives both).
_RANK = {"extra_forbidden": 0, "missing": 2}
_KINDS = {
    "float_type": "a number", "float_parsing": "a number",
    "int_type": "an integer", "int_parsing": "an integer", "int_from_float": "an integer",
    "bool_type": "true or false", "bool_parsing": "true or false",
    "string_type": "a string", "path_type": "a path (a string)",
    "model_type": "a mapping", "model_attributes_type": "a mapping", "dict_type": "a mapping",
    "list_type": "a list",
}


def show(value: Any) -> str:
    """Write a value the way the YAML file would (for "got ..." in messages)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(value: Any) -> str:
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return repr(value)


def _field_by_key(model: type[BaseModel], key: Any) -> FieldInfo | None:
    for name, info in model.model_fields.items():
        if key in (name, info.alias):
            return info
    return None


def _lookup(root: type[BaseModel], loc: tuple) -> tuple[FieldInfo | None, type[BaseModel] | None]:
    """Field of the last location element, and the model the last element is looked up in."""
    annotation: Any = root
    info = owner = None
    for part in loc:
        annotation = unwrap_annotation(annotation)
        origin = get_origin(annotation)
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            owner, found = annotation, _field_by_key(annotation, part)
            if found is None:
                return None, owner
            info, annotation = found, found.annotation
        elif origin is list and isinstance(part, int):
            annotation = get_args(annotation)[0]
        elif origin is dict:
            annotation = get_args(annotation)[1]
        elif origin in (Union, types.UnionType):
            members = [m for m in get_args(annotation) if isinstance(m, type)
                       and issubclass(m, BaseModel) and "type" in m.model_fields
                       and get_args(m.model_fields["type"].annotation) == (part,)]
            if not members:
                return info, None
            annotation = members[0]
        else:
            return info, None
    return info, owner


def _clean(loc: tuple, data: Any) -> tuple[str | int, ...]:
    """Field path of an error location, without union tags."""
    path: list[str | int] = []
    current = data
    for index, part in enumerate(loc):
        last = index == len(loc) - 1
        if isinstance(current, list) and isinstance(part, int) and 0 <= part < len(current):
            path.append(part)
            current = current[part]
        elif isinstance(current, dict):
            if part in current:
                path.append(part)
                current = current[part]
            elif last:
                path.append(part)
            # else: the tag of a discriminated union (e.g. "circular"): not in the file
        else:
            path.append(part)
            current = None
    return tuple(path)


def _literal_choices(info: FieldInfo | None) -> list[str] | None:
    if info is None:
        return None
    annotation = unwrap_annotation(info.annotation)
    if get_origin(annotation) is Literal:
        return [str(a) for a in get_args(annotation)]
    return None


def _message(error: dict[str, Any], info: FieldInfo | None, owner: type[BaseModel] | None) -> str:
    kind, ctx, got = error["type"], error.get("ctx") or {}, show(error.get("input"))
    extra = (info.json_schema_extra if info is not None else None) or {}
    if kind == RULE_ERROR:
        return error["msg"]
    if kind == "missing":
        return "missing required field"
    if kind == "extra_forbidden":
        key = error["loc"][-1]
        names = [f.alias or n for n, f in owner.model_fields.items()] if owner else []
        return f"unknown field {key!r}; expected one of: {', '.join(names)}"
    if kind in _BOUNDS:
        op, name = _BOUNDS[kind]
        unit = extra.get("unit", "")
        unit = f" {unit}" if unit not in ("", "-") else ""
        note = extra.get("notes", {}).get(name)
        note = f" ({note})" if note else ""
        return f"must be {op} {_number(ctx[name])}{unit}{note}, got {got}"
    if kind == "finite_number":
        return f"must be finite, got {got}"
    if kind == "literal_error":
        choices = _literal_choices(info) or [ctx.get("expected", "")]
        return f"must be one of: {', '.join(choices)}; got {got}"
    if kind in ("too_short", "string_too_short") and ctx.get("min_length") == 1:
        return "must not be empty"
    if kind == "too_short":
        return f"must have at least {ctx['min_length']} items, got {ctx['actual_length']}"
    if kind == "too_long":
        return f"must have at most {ctx['max_length']} items, got {ctx['actual_length']}"
    if kind in _KINDS:
        return f"must be {_KINDS[kind]}, got {got}"
    return f"{error['msg']}, got {got}"


def _place(
    error: dict[str, Any], root: type[BaseModel], data: Any, lines: LineMap | None
) -> tuple[int | None, tuple[str | int, ...], str]:
    """Line, field path and message of one pydantic error."""
    loc, kind = tuple(error["loc"]), error["type"]
    if kind == "invalid_key" or (loc and loc[-1] == "[key]"):
        key, parent = (loc[-1], loc[:-1]) if kind == "invalid_key" else (loc[-2], loc[:-2])
        path = _clean(parent, data)
        line = lines.key_line((*path, str(key))) if lines else None
        return line, path, f"keys must be strings, got {show(key)}"
    path = _clean(loc, data)
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        path = (*path, "type")
        message = "missing required field"
        if kind == "union_tag_invalid":
            tags = error["ctx"]["expected_tags"].replace("'", "")
            message = f"unknown segment type {error['ctx']['tag']!r}; expected one of: {tags}"
    else:
        path = (*path, *((error.get("ctx") or {}).get("at", ())))
        message = _message(error, *_lookup(root, loc))
    if lines is None:
        return None, path, message
    line = lines.key_line(path) if kind == "extra_forbidden" else lines.value_line(path)
    return line, path, message


def convert(
    exc: ValidationError, root: type[BaseModel], data: Any, lines: LineMap | None, file: str | None
) -> ScenarioError:
    """Build the ScenarioError of a failed validation.

    Parameters
    ----------
    exc : pydantic.ValidationError
        The failure of ``root.model_validate(data)``.
    root : type of BaseModel
        The validated model (``Scenario``).
    data : Any
        The input data, used to tell field names from union tags in error locations.
    lines : LineMap or None
        Lines of the YAML nodes by field path (None: no lines).
    file : str or None
        The file name as the caller gave it.

    Returns
    -------
    ScenarioError
        The first problem in file order, with every problem in ``problems`` and
        pydantic's raw errors in ``errors``.
    """
    problems = []
    for error in exc.errors():
        line, path, message = _place(error, root, data, lines)
        rank = _RANK.get(error["type"], 1)
        problems.append((line, rank, len(problems), path, message))
    problems.sort(key=lambda p: (p[0] is None, p[0] or 0, p[1], p[2]))
    located = [ScenarioError(file, line, format_path(path), message)
               for line, _, _, path, message in problems]
    first = located[0]
    return ScenarioError(first.file, first.line, first.path, first.message,
                         errors=exc.errors(), problems=located)
