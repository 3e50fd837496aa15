"""Building blocks shared by every section of the scenario schema."""

from __future__ import annotations

import math
import types
from pathlib import Path
from typing import Annotated, Any, Union, get_args, get_origin

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo
from pydantic_core import PydanticCustomError

# Error type of every check this package makes itself (not pydantic's own).
RULE_ERROR = "scenario_rule"


class StrictModel(BaseModel):
    """Base of every scenario section: strict types, no unknown keys, finite floats."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


def quantity(
    description: str,
    unit: str,
    default: Any = ...,
    *,
    notes: dict[str, str] | None = None,
    label: str | None = None,
    **constraints: Any,
) -> Any:
    """Declare a field with its unit kept beside its description.

    Parameters
    ----------
    description : str
        One-line meaning of the field, as printed in the schema reference.
    unit : str
        SI unit of the field ("-" for dimensionless, "" for none).
    default : Any
        Default value; ``...`` (the default) makes the field required.
    notes : dict of str to str, optional
        Extra text appended to the error of a constraint, keyed by the
        constraint name ("gt", "le", ...), e.g. the source of a limit.
    label : str, optional
        Type as printed in the schema reference, where the annotation does not say.
    **constraints
        Passed to ``pydantic.Field`` (gt, ge, lt, le, min_length, alias,
        default_factory, ...).
    """
    extra: dict[str, Any] = {"unit": unit}
    if notes:
        extra["notes"] = notes
    if label:
        extra["type"] = label
    if "default_factory" in constraints:
        return Field(description=description, json_schema_extra=extra, **constraints)
    return Field(default, description=description, json_schema_extra=extra, **constraints)


def rule_error(message: str, at: tuple[str | int, ...] = ()) -> PydanticCustomError:
    """Build a validation error raised by a schema check.

    Parameters
    ----------
    message : str
        Readable message, without the field path (no braces).
    at : tuple of str or int
        Path of the offending field relative to the model that raises, so a
        model-level check can point at one field (e.g. ``("sensors", "rate")``).
    """
    return PydanticCustomError(RULE_ERROR, message, {"at": tuple(at)})


def existing_file(path: Path, info: ValidationInfo) -> Path:
    """A file a document names, resolved against the document's folder (the validation
    context's ``base_dir``, else the working folder); it must exist."""
    base = (info.context or {}).get("base_dir") or Path.cwd()
    resolved = (base / path).resolve() if not path.is_absolute() else path
    if not resolved.is_file():
        raise rule_error(f"file not found: {resolved}")
    return resolved


def check_finite(value: Any, at: tuple[str | int, ...] = ()) -> None:
    """Raise if a free-form value (plugin params) holds a NaN or an infinity.

    Parameters
    ----------
    value : Any
        Scalar, list or mapping as read from YAML.
    at : tuple of str or int
        Path of ``value`` relative to the field being validated.
    """
    if isinstance(value, float) and not math.isfinite(value):
        raise rule_error(f"must be finite, got {value!r}", at)
    if isinstance(value, dict):
        for key, item in value.items():
            check_finite(item, (*at, str(key)))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            check_finite(item, (*at, index))


def unwrap_annotation(annotation: Any) -> Any:
    """Strip ``Annotated[...]`` and ``Optional[...]`` from a type annotation."""
    while True:
        origin = get_origin(annotation)
        if origin is Annotated:
            annotation = get_args(annotation)[0]
        elif origin in (Union, types.UnionType) and type(None) in get_args(annotation):
            rest = [a for a in get_args(annotation) if a is not type(None)]
            annotation = rest[0] if len(rest) == 1 else Union[tuple(rest)]
        else:
            return annotation
