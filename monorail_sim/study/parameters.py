"""Study parameters by path: a scenario field, or an entry of one of its parameter files.

A study names what it varies as a sweep names a field (``dampers.force_scale``,
``track.segments[2].radius``), and also any ``{value, unit, source}`` entry of the
scenario's parameter files, by the scenario field that holds the file and the entry's key
path inside it: ``vehicle.suspension.K6`` is the entry ``suspension.K6`` of the file in the
scenario's ``vehicle`` field, ``dampers.params.force_scale`` the damper file's
``force_scale``. A sample's changed entries are written into a copy of the file
(:func:`derived_text`) that its run's scenario then points to; the copy keeps every
comment and every other line as it was.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from monorail_sim import params_file

# Scenario fields that hold a parameter file, and the reader that checks that file's text.
FILE_FIELDS = ("dampers.params", "vehicle")


def _vehicle_reader(text: str, name: str):
    from monorail_sim.vehicle.params import parse_params

    return parse_params(text, name)


def _damper_reader(text: str, name: str):
    from monorail_sim.dampers.params import parse_params

    return parse_params(text, name)


READERS = {"vehicle": _vehicle_reader, "dampers.params": _damper_reader}


def split(path: str) -> tuple[str | None, str | None]:
    """``(file field, entry key path)`` of a parameter path, or ``(None, None)`` for a
    scenario field (``vehicle.suspension.K6`` -> ``("vehicle", "suspension.K6")``)."""
    for field in FILE_FIELDS:
        if path.startswith(field + "."):
            return field, path[len(field) + 1:]
    return None, None


def file_of(scenario, field: str) -> Path:
    """The parameter file a scenario's ``field`` names (``vehicle``, ``dampers.params``)."""
    node = scenario
    for part in field.split("."):
        node = getattr(node, part)
    return Path(node)


class UnknownEntry(LookupError):
    """A parameter path that names no entry of its file."""


@dataclass(frozen=True)
class Entry:
    """One ``{value, unit, source}`` entry of a parameter file.

    Attributes
    ----------
    file : pathlib.Path
        The file.
    key : str
        Its key path (``suspension.K6``).
    value : float
        Its value [``unit``].
    unit, source : str
        As the file states them.
    line : int
        Line of its key in the file.
    """

    file: Path
    key: str
    value: float
    unit: str
    source: str
    line: int

    @property
    def estimated(self) -> bool:
        """Whether the file gives it as an estimate (``estimate:``, or ``calibrated:`` by an
        earlier calibration) rather than from the thesis or the literature."""
        return self.source.startswith(("estimate:", "calibrated:"))


class ParameterFile:
    """A parameter file's text, its entries and where their value and source stand.

    Parameters
    ----------
    path : path-like
        The file.
    field : str
        The scenario field that holds it (``vehicle`` or ``dampers.params``): its reader
        checks every derived copy.
    """

    def __init__(self, path, field: str) -> None:
        self.path, self.field = Path(path), field
        self.text = params_file.read_text(self.path)
        # character offsets of the marks: the pure-Python loader counts characters
        loader = yaml.CSafeLoader if self.text.isascii() and hasattr(yaml, "CSafeLoader") \
            else yaml.SafeLoader
        self._nodes: dict[str, yaml.MappingNode] = {}
        self._lines: dict[str, int] = {}
        self._collect(yaml.compose(self.text, Loader=loader), "")

    def _collect(self, node, prefix: str) -> None:
        if not isinstance(node, yaml.MappingNode):
            return
        keys = {k.value for k, _ in node.value}
        if prefix and set(params_file.ENTRY_KEYS) <= keys:
            self._nodes[prefix] = node
            return
        for key, value in node.value:
            path = params_file.join(prefix, str(key.value))
            self._lines[path] = key.start_mark.line + 1
            self._collect(value, path)

    @property
    def keys(self) -> list[str]:
        """Every entry's key path, in file order."""
        return list(self._nodes)

    def entry(self, key: str) -> Entry:
        """The entry at ``key``.

        Raises
        ------
        UnknownEntry
            With a message naming the file and the entries next to it.
        """
        node = self._nodes.get(key)
        if node is None:
            group = key.rpartition(".")[0]
            near = [k.rpartition(".")[2] for k in self._nodes if k.rpartition(".")[0] == group]
            if not near:  # a group the file does not have: name its groups
                group, near = "", list(dict.fromkeys(k.split(".")[0] for k in self._nodes))
            raise UnknownEntry(f"no entry {key} in {self.path} ({group or 'top level'}:"
                               f" {', '.join(near)})")
        fields = {k.value: v for k, v in node.value}
        value = yaml.safe_load(self.text[fields["value"].start_mark.index:
                                         fields["value"].end_mark.index])
        return Entry(self.path, key, float(value), str(fields["unit"].value),
                     str(fields["source"].value), self._lines[key])

    def derived_text(self, values: dict[str, float], source: dict[str, str],
                     comment: dict[str, str] | None = None) -> str:
        """The file's text with entries changed, everything else as it was.

        Parameters
        ----------
        values : dict
            Entry key path -> new value (in the entry's unit).
        source : dict
            Entry key path -> its new source text.
        comment : dict, optional
            Entry key path -> a comment line written above the entry's key.
        """
        edits = []  # (start, end, text): replaced from the end so offsets hold
        for key, value in values.items():
            fields = {k.value: v for k, v in self._nodes[key].value}
            for name, text in (("value", repr(float(value))),
                               ("source", json.dumps(source[key]))):
                node = fields[name]
                edits.append((node.start_mark.index, node.end_mark.index, text))
        for key, text in (comment or {}).items():
            line_start = self._line_offset(self._lines[key])
            indent = len(self.text[line_start:]) - len(self.text[line_start:].lstrip(" "))
            edits.append((line_start, line_start, " " * indent + "# " + text + "\n"))
        out = self.text
        for start, end, text in sorted(edits, reverse=True):
            out = out[:start] + text + out[end:]
        return out

    def _line_offset(self, line: int) -> int:
        offset = 0
        for _ in range(line - 1):
            offset = self.text.index("\n", offset) + 1
        return offset

    def check(self, text: str, name: str):
        """Read a derived text with the file's own reader (raises ParameterError)."""
        return READERS[self.field](text, name)


def digest(text: str) -> str:
    """Short SHA-256 of a text: the name of a derived file, the same on every rerun."""
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def write_derived(folder: Path, stem: str, text: str) -> Path:
    """Write a derived file as ``folder/<stem>-<digest>.yaml`` (kept if already there)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}-{digest(text)}.yaml"
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        partial = path.with_suffix(".partial")
        partial.write_text(text, encoding="utf-8")
        partial.replace(path)
    return path


def value_text(value: Any) -> str:
    """A value as a run's label shows it: four significant digits."""
    return f"{value:.4g}" if isinstance(value, float) else str(value)
