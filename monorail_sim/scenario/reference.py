"""The scenario field reference (a Markdown table), generated from the schema."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, get_args, get_origin

import annotated_types as at
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

from monorail_sim.scenario.base import unwrap_annotation
from monorail_sim.scenario.schema import MODELS, SHIPPED_VEHICLE

# the package's folder (where the shipped parameter files live)
PACKAGE_DIR = SHIPPED_VEHICLE.parents[1]

_BOUND_TEXT = ((at.Gt, "gt", ">"), (at.Ge, "ge", ">="), (at.Lt, "lt", "<"), (at.Le, "le", "<="))


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "not set"
    if isinstance(value, BaseModel):
        shorthand = getattr(value, "model", None) or getattr(value, "name", None)
        if shorthand and hasattr(type(value), "_shorthand"):
            return str(shorthand)
        given = [f"{key}: {_value(getattr(value, key))}" for key in sorted(value.model_fields_set)]
        return "{" + ", ".join(given) + "}" if given else "see below"
    if isinstance(value, Path):
        shipped = PACKAGE_DIR / "params"
        # a file shipped with the package: its place in the package, not on this machine
        return (f"monorail_sim/params/{value.name}" if value.parent == shipped
                else str(value))
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return str(value) if not isinstance(value, str) or value else '""'


def _default(info: FieldInfo) -> str:
    if info.default_factory is not None:
        return _value(info.default_factory())
    if info.default is PydanticUndefined:
        return "required"
    return _value(info.default)


def _bounds(info: FieldInfo) -> str:
    parts = []
    for item in info.metadata:
        for kind, name, op in _BOUND_TEXT:
            if isinstance(item, kind):
                parts.append(f"{op} {_value(getattr(item, name))}")
    return ", ".join(parts)


def _type(info: FieldInfo) -> str:
    annotation = unwrap_annotation(info.annotation)
    label = (info.json_schema_extra or {}).get("type")
    if label:
        return label
    origin = get_origin(annotation)
    if origin is Literal:
        text = " | ".join(str(a) for a in get_args(annotation))
    elif isinstance(annotation, type) and issubclass(annotation, BaseModel):
        text = "name or mapping" if hasattr(annotation, "_shorthand") else "mapping"
    elif origin is list:
        item = unwrap_annotation(get_args(annotation)[0])
        text = f"[{item.__name__}, {item.__name__}]" if isinstance(item, type) else "list"
    elif origin is dict:
        text = "mapping"
    elif annotation is Path:
        text = "path"
    else:
        text = getattr(annotation, "__name__", str(annotation))
    bounds = _bounds(info)
    return f"{text} {bounds}" if bounds else text


def _rows(model: type[BaseModel], prefix: str,
          only: str | None = None) -> list[tuple[str, str, str, str, str]]:
    """Rows of every field of ``model`` (or of the field ``only``) and of the fields in it."""
    rows = []
    for name, info in model.model_fields.items():
        if only is not None and name != only:
            continue
        path = prefix + (info.alias or name)
        extra = info.json_schema_extra or {}
        unit = extra.get("unit", "")
        rows.append((path, _type(info), "" if unit == "-" else unit, _default(info),
                     info.description or ""))
        annotation = unwrap_annotation(info.annotation)
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            rows += _rows(annotation, path + ".")
        elif get_origin(annotation) is list:
            variants = get_args(unwrap_annotation(get_args(annotation)[0]))
            if variants and all(isinstance(v, type) and issubclass(v, BaseModel) for v in variants):
                rows += _variant_rows(variants, path + "[].")
    return rows


def _variant_rows(variants: tuple, prefix: str, tag: str = "type",
                  tags: list[str] | None = None) -> list[tuple[str, str, str, str, str]]:
    """Rows of a union keyed on ``tag``: shared fields once, the others marked by variant
    (``tags``: the variants' tag values, by default each one's ``Literal`` of ``tag``)."""
    if tags is None:
        tags = [get_args(v.model_fields[tag].annotation)[0] for v in variants]
    names = [tag] + [n for v in variants for n in v.model_fields if n != tag]
    rows = []
    for name in dict.fromkeys(names):
        owners = [t for t, v in zip(tags, variants) if name in v.model_fields]
        first = next(v for v in variants if name in v.model_fields)
        field_rows = _rows(first, prefix, only=name)
        (path, kind, unit, default, text), *nested = field_rows
        if name == tag and tag == "type":
            kind, default = " | ".join(tags), "required"
            text = "Segment type; selects the fields below."
        elif len(owners) < len(variants):
            text = f"({', '.join(owners)} only) {text}"
        rows.append((path, kind, unit, default, text))
        rows += nested
    return rows


def schema_reference() -> str:
    """Markdown table of every scenario field, recursively.

    Returns
    -------
    str
        A table with the columns field, type, unit, default and description,
        one row per field path (``track.segments[].radius``), in schema order.
    """
    def cell(text: str) -> str:
        return text.replace("|", "\\|").replace("\n", " ")

    lines = ["| field | type | unit | default | description |", "|---|---|---|---|---|"]
    for row in _variant_rows(tuple(MODELS.values()), "", "model", list(MODELS)):
        lines.append("| " + " | ".join(cell(c) for c in row) + " |")
    return "\n".join(lines) + "\n"
