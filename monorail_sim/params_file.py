"""Reading a parameter file: YAML with key lines, ``{value, unit, source}`` entries, groups.

Every parameter file of the package (vehicle, MR damper, aerodynamic coefficients, quarter
car) writes each number as ``{value, unit, source}``: the SI value, its unit as the reader
expects it, and where it comes from (``thesis <where>``, ``estimate: <reason>``; the damper
file also ``literature: <reference>``). This module reads such a file into plain data with
the line of every key, checks one entry, and builds nested dataclass groups with strict
keys; every error is a :class:`ParameterError` naming the file, the line and the key path.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path
from typing import Any, get_type_hints

import yaml

#: Keys of one parameter entry.
ENTRY_KEYS = ("value", "unit", "source")
#: Source prefixes of most files (the damper file adds ``literature:``); ``calibrated:`` is
#: what ``monorail-sim calibrate`` writes (the target and its residual).
SOURCES = ("thesis", "estimate:", "calibrated:")
# text that YAML 1.1 reads as a string although it looks like a number (1e6, 9.0e5)
_NUMBER_LIKE = re.compile(r"^[-+]?[0-9.]+[eE][-+]?[0-9]+$")


class ParameterError(ValueError):
    """A parameter file is malformed or inconsistent.

    Parameters
    ----------
    file : str
        Path of the parameter file (or a label for text input).
    line : int or None
        1-based line of the offending key, when known.
    path : str
        Dotted key path, e.g. ``suspension.K1``.
    message : str
        What is wrong.
    """

    def __init__(self, file: str, line: int | None, path: str, message: str):
        self.file, self.line, self.path, self.message = str(file), line, path, message
        where = f"{self.file}:{line}" if line else self.file
        super().__init__(f"{where} {path}: {message}" if path else f"{where}: {message}")


def quantity_field(unit: str, rule: str = "positive", **extra: Any) -> Any:
    """Declare a dataclass field read from one entry.

    Parameters
    ----------
    unit : str
        The unit the entry must state.
    rule : str
        ``positive`` (> 0), ``nonnegative`` (>= 0) or ``any``.
    **extra
        More field metadata for the reader's own use (e.g. ``force=True``).
    """
    if rule not in ("positive", "nonnegative", "any"):
        raise ValueError(f"rule: must be positive, nonnegative or any, got {rule!r}")
    return field(metadata={"unit": unit, "rule": rule, **extra})


@dataclass
class Context:
    """Where the entries of one file are read: its name, key lines and the sources found."""

    file: str
    lines: dict[str, int]
    sources: dict[str, str] = field(default_factory=dict)
    error_type: type = ParameterError

    def error(self, path: str, message: str, line_of: str | None = None) -> Exception:
        """An error at ``path``, on the line of ``line_of`` (default ``path``, else the
        nearest enclosing key the file has)."""
        key = path if line_of is None else line_of
        line = self.lines.get(key)
        while line is None and re.search(r"[.\[]", key):
            key = re.sub(r"(\.[^.\[]*|\[\d+\])$", "", key)
            line = self.lines.get(key)
        return self.error_type(self.file, line, path, message)


def read_text(path, error_type: type = ParameterError) -> str:
    """The text of a parameter file (an unreadable file is an ``error_type``)."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise error_type(str(path), None, "", f"cannot read file: {exc}") from exc


def load(path, default: Path, parse_text, error_type: type = ParameterError) -> Any:
    """Read a parameter file and parse it with its own parser.

    Parameters
    ----------
    path : str or pathlib.Path or None
        The file; ``default`` (the shipped one) when None.
    default : pathlib.Path
        The shipped file.
    parse_text : callable
        The file's parser, ``parse_text(text, filename)`` (e.g. ``parse_params``).
    error_type : type
        Error class ``(file, line, path, message)`` for a file that cannot be read.

    Returns
    -------
    Any
        What ``parse_text`` returns; its errors name the file as given.
    """
    path = Path(default if path is None else path)
    return parse_text(read_text(path, error_type), str(path))


def parse(text: str, filename: str, error_type: type = ParameterError) -> tuple[Any, Context]:
    """Parse YAML text and record the line of every mapping key.

    Parameters
    ----------
    text : str
        The file's text.
    filename : str
        Name used in error messages.
    error_type : type
        Error class ``(file, line, path, message)`` to raise.

    Returns
    -------
    (data, Context)
        The parsed data and the context of the file (``lines`` by dotted key path, list
        items as ``key[i]``).

    Raises
    ------
    error_type
        Invalid YAML, a duplicate key, or a document its aliases make too large.
    """
    from monorail_sim.yaml_lines import TooLarge, check_size

    try:
        root = yaml.compose(text, Loader=_LOADER)
        check_size(root)  # an alias bomb, before the line map expands it
        data = yaml.load(text, Loader=_LOADER)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        raise error_type(filename, line, "", f"invalid YAML: {exc}") from exc
    except TooLarge as exc:
        raise error_type(filename, exc.line, "", str(exc)) from None
    ctx = Context(filename, {}, error_type=error_type)
    _map_lines(root, "", ctx)
    return data, ctx


def join(prefix: str, key: str) -> str:
    """``prefix.key``, or ``key`` at the top level."""
    return f"{prefix}.{key}" if prefix else key


# libyaml's loader where PyYAML has it (ten times faster on the vehicle file), else Python's
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _map_lines(node: yaml.Node | None, prefix: str, ctx: Context) -> None:
    if isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            path = f"{prefix}[{index}]"
            ctx.lines.setdefault(path, item.start_mark.line + 1)
            _map_lines(item, path, ctx)
        return
    if not isinstance(node, yaml.MappingNode):
        return
    for key_node, value_node in node.value:
        path = join(prefix, str(key_node.value))
        line = key_node.start_mark.line + 1
        if path in ctx.lines:
            raise ctx.error_type(ctx.file, line, path,
                                 f"duplicate key (first at line {ctx.lines[path]})")
        ctx.lines[path] = line
        _map_lines(value_node, path, ctx)


def quantity(entry: Any, path: str, unit: str, ctx: Context, rule: str = "positive",
             sources: tuple[str, ...] = SOURCES) -> float:
    """Check one ``{value, unit, source}`` entry; return its value, note its source.

    Parameters
    ----------
    entry : Any
        The parsed entry.
    path : str
        Its dotted key path.
    unit : str
        The unit it must state.
    ctx : Context
        The file's context; ``ctx.sources[path]`` receives the source.
    rule : str
        ``positive`` (> 0), ``nonnegative`` (>= 0) or ``any``.
    sources : tuple of str
        Accepted source prefixes; one ending in ``:`` needs text after it.

    Raises
    ------
    ParameterError
        (``ctx.error_type``) naming the key and what is wrong.
    """
    if not isinstance(entry, Mapping):
        raise ctx.error(path, f"must be a mapping {{value, unit: {unit}, source}}, got {entry!r}")
    for key in entry:
        if key not in ENTRY_KEYS:
            raise ctx.error(f"{path}.{key}", "unknown key (expected value, unit, source)", path)
    for key in ENTRY_KEYS:
        if key not in entry:
            raise ctx.error(f"{path}.{key}", "missing key", line_of=path)
    value = entry["value"]
    if isinstance(value, bool) or not isinstance(value, int | float):
        hint = ""
        if isinstance(value, str) and _NUMBER_LIKE.match(value):
            hint = " (YAML 1.1 reads 1e6 or 9.0e5 as text: write 1.0e+6)"
        raise ctx.error(path, f"value must be a number, got {value!r}{hint}")
    value = float(value)
    if not math.isfinite(value):
        raise ctx.error(path, f"value must be finite, got {value}")
    if entry["unit"] != unit:
        raise ctx.error(path, f"unit must be '{unit}', got {entry['unit']!r}")
    source = entry["source"]
    if not isinstance(source, str) or not source.startswith(sources):
        names = [f"'{s}'" for s in sources]
        listed = ", ".join(names[:-1]) + f" or {names[-1]}" if len(names) > 1 else names[0]
        raise ctx.error(path, f"source must start with {listed}, got {source!r}")
    for prefix in sources:
        if prefix.endswith(":") and source.startswith(prefix) and not source[len(prefix):].strip():
            raise ctx.error(path, f"'{prefix}' needs a reason or reference after it")
    if rule == "positive" and value <= 0.0:
        raise ctx.error(path, f"must be > 0 {unit}, got {value:g}")
    if rule == "nonnegative" and value < 0.0:
        raise ctx.error(path, f"must be >= 0 {unit}, got {value:g}")
    ctx.sources[path] = source
    return value


def build(cls: type, data: Any, prefix: str, ctx: Context, *, top: type,
          sources: tuple[str, ...] = SOURCES) -> Any:
    """Build a group dataclass (recursively) from its mapping, keys strict.

    Fields that are dataclasses are groups; the others are entries declared with
    :func:`quantity_field`; fields with metadata ``yaml=False`` are not read. ``top`` is
    the file's own class: for it the field values are returned as a dict (the caller adds
    what the file does not hold).

    Parameters
    ----------
    cls : type
        The dataclass to build.
    data : Any
        Its parsed mapping.
    prefix : str
        Its key path ("" at the top).
    ctx : Context
        The file's context.
    top : type
        The file's top-level class.
    sources : tuple of str
        Accepted source prefixes.
    """
    if not isinstance(data, Mapping):
        where = prefix or "<top level>"
        raise ctx.error(where, f"must be a mapping of keys, got {type(data).__name__}")
    hints = get_type_hints(cls)
    wanted = [f for f in fields(cls) if f.metadata.get("yaml", True)]
    names = [f.name for f in wanted]
    for key in data:
        if key not in names:
            raise ctx.error(join(prefix, str(key)),
                            f"unknown key (expected one of: {', '.join(names)})")
    values = {}
    for f in wanted:
        path = join(prefix, f.name)
        if f.name not in data:
            raise ctx.error(path, "missing key", line_of=prefix)
        if is_dataclass(hints[f.name]):
            values[f.name] = build(hints[f.name], data[f.name], path, ctx, top=top,
                                   sources=sources)
        else:
            values[f.name] = quantity(data[f.name], path, f.metadata["unit"], ctx,
                                      f.metadata["rule"], sources)
    return values if cls is top else cls(**values)
