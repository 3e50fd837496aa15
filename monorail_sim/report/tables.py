"""The report's tables as data: cells with our value, the thesis's and the difference."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from monorail_sim.report.thesis import NO_THESIS, NOT_PRINTED, PRINTED, WITHHELD


@dataclass
class Cell:
    """One cell: our value, and the thesis's where it prints one.

    Attributes
    ----------
    ours : float, str or None
        Our value (None: no run gives it), or a text (e.g. ``contact kept``).
    thesis : float or None
        The thesis's printed value.
    mark : str
        What the thesis gives here: ``printed``, ``withheld``, ``not printed`` or
        ``none`` (a table of our own).
    runs : tuple of str
        Folders of the runs the value comes from.
    """

    ours: float | str | None
    thesis: float | None = None
    mark: str = NOT_PRINTED
    runs: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.thesis is not None:
            self.mark = PRINTED

    @property
    def filled(self) -> bool:
        """Whether we have a value (a finite number or a text)."""
        if isinstance(self.ours, str):
            return True
        return self.ours is not None and math.isfinite(self.ours)

    @property
    def number(self) -> float | None:
        """Our value as a number (None for a text such as ``diverged at t = ...``)."""
        if not self.filled or isinstance(self.ours, str):
            return None
        return float(self.ours)

    @property
    def difference(self) -> float | None:
        """ours - thesis, in the cell's unit (None without both)."""
        if self.thesis is None or not self.filled or isinstance(self.ours, str):
            return None
        return float(self.ours) - self.thesis

    @property
    def difference_pct(self) -> float | None:
        """(ours - thesis) / |thesis| x 100 [%] (None without both, or thesis 0)."""
        diff = self.difference
        if diff is None or self.thesis == 0:
            return None
        return diff / abs(self.thesis) * 100.0


@dataclass
class Row:
    """A row: its label (with its unit where the unit varies by row) and cells."""

    label: str
    cells: list[Cell]


@dataclass
class Table:
    """A table of the report.

    Attributes
    ----------
    key : str
        Identifier, e.g. ``table_4_1`` or ``runs_my_sweep``.
    title : str
        Caption, with the thesis's table number where it reproduces one.
    row_header : str
        Header of the label column (with the unit where all rows share it).
    columns : list of str
        Column headers, each with its unit.
    rows : list of Row
    notes : list of str
        How our columns map to the thesis's, where values come from, duplicates.
    figures : list of pathlib.Path
        PNGs belonging to the table.
    """

    key: str
    title: str
    row_header: str
    columns: list[str]
    rows: list[Row] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)

    @property
    def filled(self) -> bool:
        """Whether every cell has our value."""
        return bool(self.rows) and all(c.filled for r in self.rows for c in r.cells)

    def cell(self, row: str, column: str) -> Cell:
        """The cell at a row label and column header."""
        for r in self.rows:
            if r.label == row:
                return r.cells[self.columns.index(column)]
        raise KeyError(f"table {self.key}: no row {row!r}; rows: "
                       f"{', '.join(r.label for r in self.rows)}")


__all__ = ["NO_THESIS", "NOT_PRINTED", "PRINTED", "WITHHELD", "Cell", "Row", "Table"]
