"""A study's parameter sets turned into scenarios: checked when loaded, written when run.

Every parameter set of a study (a sensitivity sample, a calibration's trial values, a
controller's trial gains) is a mapping of parameter path to value. :class:`Planner` splits
it into scenario field changes and parameter-file entries, writes the entries into copies
of the files (:mod:`monorail_sim.study.parameters`) and checks the result as a run would:
the file with its own reader, the scenario with the schema. A failure is a
:class:`~monorail_sim.study.schema.StudyError` at the study file's line of the parameter
the message is about, naming the parameter set.
"""

from __future__ import annotations

import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from monorail_sim.params_file import ParameterError
from monorail_sim.scenario import SHIPPED_VEHICLE, ScenarioError, override
from monorail_sim.scenario.errors import format_path
from monorail_sim.scenario.schema import SHIPPED_DAMPER
from monorail_sim.study.parameters import (
    ParameterFile,
    UnknownEntry,
    file_of,
    split,
    value_text,
    write_derived,
)
from monorail_sim.study.schema import StudyError

# Files a study without a base scenario reads (max-speed metrics, calibrations).
DEFAULT_FILES = {"vehicle": SHIPPED_VEHICLE, "dampers.params": SHIPPED_DAMPER}
# Stems of the derived files, by the scenario field that holds them.
STEMS = {"vehicle": "vehicle", "dampers.params": "mr_damper"}


@dataclass(frozen=True)
class ParameterSet:
    """One parameter set, checked: scenario changes and derived file texts.

    Attributes
    ----------
    values : dict
        Parameter path -> value, as the study gives them.
    changes : dict
        Scenario field path -> value (the study's ``set``, duration and scenario fields).
    texts : dict
        Scenario field holding a file (``vehicle``, ``dampers.params``) -> its derived text.
    """

    values: dict
    changes: dict
    texts: dict

    def files(self, folder: Path, planner: Planner) -> dict[str, Path]:
        """Every parameter file of this set: derived ones written into ``folder``."""
        paths = {f: planner.source(f) for f in DEFAULT_FILES}
        for field, text in self.texts.items():
            paths[field] = write_derived(folder, STEMS[field], text)
        return paths

    def file_changes(self, folder: Path, planner: Planner) -> dict:
        """The scenario changes, derived files included (written into ``folder``)."""
        return {**self.changes, **{f: str(p) for f, p in self.files(folder, planner).items()
                                   if f in self.texts}}


class Planner:
    """Turns parameter sets of one study into checked scenarios.

    Parameters
    ----------
    file : str
        The study file, for messages.
    lines : LineMap
        Its lines.
    at : tuple
        Field path of the parameter mapping in the study file (``("parameters",)``).
    paths : list of str
        The parameter paths.
    base : Scenario or None
        The base scenario (None: the default parameter files, no scenario).
    common : dict
        Scenario changes of every set (``set``, ``duration``).
    label : str
        How a derived entry's source names the study (``sensitivity study r200``).
    sources : dict, optional
        Parameter file per scenario field, without a base (default :data:`DEFAULT_FILES`).
    """

    def __init__(self, file: str, lines, at: tuple, paths: list[str], base, common: dict,
                 label: str, sources: dict | None = None) -> None:
        self.file, self.lines, self.at, self.paths = file, lines, at, list(paths)
        self.base, self.common, self.label = base, dict(common), label
        self._sources = {**DEFAULT_FILES, **(sources or {})}
        self.files: dict[str, ParameterFile] = {}
        self.entries = {}
        for path in self.paths:
            field, key = split(path)
            if field is None:
                continue
            if field not in self.files:
                self.files[field] = ParameterFile(self.source(field), field)
            try:
                self.entries[path] = self.files[field].entry(key)
            except UnknownEntry as exc:
                raise self.error(path, str(exc), key_line=True) from None
        # derived files of the checks made before anything runs (a run writes its own)
        self._scratch = tempfile.TemporaryDirectory(prefix="monorail-study-")

    @property
    def scratch(self) -> Path:
        """Where the checks write their derived files."""
        return Path(self._scratch.name)

    def source(self, field: str) -> Path:
        """The parameter file in ``field`` before any change: the base's, or the default."""
        return file_of(self.base, field) if self.base is not None else self._sources[field]

    def error(self, path: str | None, message: str, key_line: bool = False) -> StudyError:
        """An error at the study file's line of parameter ``path`` (the mapping's without)."""
        at = self.at if path is None else (*self.at, path)
        line = self.lines.key_line(at) if key_line or path is None else \
            self.lines.value_line(at)
        return StudyError(self.file, line, format_path(at), message)

    def check(self, values: dict[str, Any], name: str, source: dict[str, str] | None = None,
              comment: dict[str, str] | None = None, scenario: bool = True) -> ParameterSet:
        """Check one parameter set as its runs will use it.

        Parameters
        ----------
        values : dict
            Parameter path -> value.
        name : str
            How messages name the set (``sample 17``).
        source, comment : dict, optional
            Entry path -> the source text (and a comment line) to write into the derived
            file; default a source naming the study and the file's own value.
        scenario : bool
            Also check the base scenario with the changes (False: files only).
        """
        label = ", ".join(f"{p}={value_text(v)}" for p, v in values.items())
        texts, by_field = {}, {}
        for path, value in values.items():
            field, key = split(path)
            if field is not None:
                by_field.setdefault(field, {})[key] = (path, value)
        for field, items in by_field.items():
            pfile = self.files[field]
            new = {key: value for key, (_, value) in items.items()}
            sources = {}
            for key, (path, _) in items.items():
                entry = self.entries[path]
                sources[key] = (source or {}).get(path) or (
                    f"estimate: {self.label}, {name} (the file gives {entry.value:g}"
                    f" {entry.unit}: {entry.source})")
            notes = {key: (comment or {})[path] for key, (path, _) in items.items()
                     if path in (comment or {})}
            text = pfile.derived_text(new, sources, notes)
            try:
                pfile.check(text, f"{pfile.path.name} ({name})")
            except ParameterError as exc:
                blame = next((p for k, (p, _) in items.items() if exc.path.startswith(k)),
                             next(iter(items.values()))[0])
                raise self.error(blame, f"{name} ({label}): {exc.message}") from None
            texts[field] = text
        changes = {**self.common, **{p: v for p, v in values.items() if split(p)[0] is None}}
        result = ParameterSet(dict(values), changes, texts)
        if scenario and self.base is not None:
            self.scenario(result, self.scratch, name, label)
        return result

    def scenario(self, pset: ParameterSet, folder: Path, name: str = "",
                 label: str = "", base=None):
        """The base scenario (or ``base``) with a set's changes, derived files in ``folder``.

        Raises
        ------
        StudyError
            If the scenario schema refuses the changes.
        """
        base = self.base if base is None else base
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the base's findings were given at its load
                return override(base, pset.file_changes(folder, self))
        except ScenarioError as exc:
            blame = next((p for p in pset.values if split(p)[0] is None and (
                exc.path == p or exc.path.startswith((p + ".", p + "[")))), None)
            raise self.error(blame, f"{name} ({label}): {exc}".strip()) from None
