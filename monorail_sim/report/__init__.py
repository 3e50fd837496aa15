"""The thesis report: runs and sweeps turned into tables and plots beside the thesis's.

>>> from monorail_sim.report import build_report
>>> report = build_report(["runs/thesis_table_6_1"], "report")
>>> report.table("table_6_1").cell("200", "BLF [m]").ours

:mod:`~monorail_sim.report.collect` finds the runs, :mod:`~monorail_sim.report.studies`
decides from each scenario's content which thesis table or figure it belongs to,
:mod:`~monorail_sim.report.thesis` holds the values the thesis prints,
:mod:`~monorail_sim.report.figures` draws the PNGs and :mod:`~monorail_sim.report.render`
writes ``report.md`` and a self-contained ``report.html``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from monorail_sim.folder import prepare
from monorail_sim.report.collect import Collection, ReportError, SkippedRun, collect
from monorail_sim.report.render import Block, write
from monorail_sim.report.studies import Studies, build_studies
from monorail_sim.report.tables import Cell, Row, Table

__all__ = ["Cell", "Report", "ReportError", "Row", "Table", "build_report"]

TITLE = "monorail-sim report"


@dataclass
class Report:
    """A written report.

    Attributes
    ----------
    tables : list of Table
        Every table, in report order, as data.
    figures : list of pathlib.Path
        Every PNG written (under ``out/figures``).
    markdown, html : pathlib.Path
        ``report.md`` and ``report.html``.
    runs : list of pathlib.Path
        Run folders used.
    skipped : list of SkippedRun
        Run folders not used, with the reason.
    notes : list of str
        Figures not drawn and recordings not read, with the reason.
    """

    tables: list[Table]
    figures: list[Path]
    markdown: Path
    html: Path
    runs: list[Path] = field(default_factory=list)
    skipped: list[SkippedRun] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def table(self, key: str) -> Table:
        """The table with this key (``table_6_1``, ``fig_6_12``, ...)."""
        for table in self.tables:
            if table.key == key:
                return table
        raise KeyError(f"no table {key!r}; tables: {', '.join(t.key for t in self.tables)}")


def build_report(paths, out="report") -> Report:
    """Build the report of the runs under ``paths`` into the folder ``out``.

    Parameters
    ----------
    paths : sequence of str or path-like
        Run folders (``summary.json``), sweep folders (``sweep.json``, ``results.csv``),
        folders holding them (searched recursively), or ``max-speed --json`` files.
    out : str or path-like
        Output folder: ``report.md``, ``report.html`` and ``figures/*.png``.

    Returns
    -------
    Report
        The tables as data, the figure paths, the Markdown and HTML paths.

    Raises
    ------
    ReportError
        No complete run and no max-speed table under ``paths`` (the message names the
        folders), a path that does not exist, or a summary that is not JSON.
    FolderError
        If ``out`` is a file or cannot be written in (checked once the runs are found).
    """
    paths = [Path(p) for p in paths]
    if not paths:
        raise ReportError("no folder given")
    found = collect(paths)
    if not found.runs and not found.max_speed and not found.studies:
        where = ", ".join(str(p) for p in paths)
        extra = (f" ({len(found.skipped)} run(s) found, none complete)" if found.skipped
                 else " (no summary.json or max-speed --json file under it)")
        raise ReportError(f"{where}: no run found{extra}")
    out = prepare(out)
    figures_dir = out / "figures"
    studies = build_studies(found)
    from monorail_sim.report import figures
    from monorail_sim.study.report import study_tables

    studies.tables += study_tables(found.studies, figures_dir)

    written: list[Path] = [f for t in studies.tables for f in t.figures]  # the studies'
    for bar in studies.bars:
        path = figures.bar_chart(bar, figures_dir)
        if path is not None:
            bar.table.figures.append(path)
            written.append(path)
    plots, notes = figures.time_histories(studies.plots, figures_dir)
    written += plots
    notes = studies.notes + notes
    skipped = list(found.skipped) + list(studies.short.values())
    blocks = _blocks(found, studies, plots, notes, skipped)
    md, page = write(blocks, out, TITLE)
    return Report(studies.tables, written, md, page,
                  [r.folder for r in found.runs if str(r.folder) not in studies.short],
                  skipped, notes)


def _blocks(found: Collection, studies: Studies, plots: list[Path], notes: list[str],
            skipped: list[SkippedRun]) -> list[Block]:
    blocks = [Block("h1", TITLE),
              Block("p", "Tables and figures of the reference thesis, reproduced from our "
                    "runs. Where the thesis prints a value, a cell shows ours, the "
                    "thesis's and the difference (ours - thesis, absolute and in % of the "
                    "thesis's); where it withholds or does not print one, ours stands "
                    "alone, marked so. SI units; a dash is a cell no run gives."),
              Block("h2", "Sources")]
    sources = [f"folder `{p}`" for p in found.paths]
    sources += [f"sweep `{s.name}` in `{s.folder}`" + (f" (from `{s.file}`)" if s.file else "")
                for s in found.sweeps]
    sources += [f"max-speed table `{m.path}`" for m in found.max_speed]
    sources += [f"study `{s}`" for s in found.studies]
    versions = found.versions
    sources += [f"{name}: {', '.join(v)}" for name, v in versions.items()]
    sources.append(f"{len(found.runs)} complete run(s) read, "
                   f"{len(studies.used) - len(studies.short)} in thesis studies, "
                   f"{len(skipped)} not used")
    blocks.append(Block("ul", items=tuple(sources)))
    for table in studies.tables:
        blocks.append(Block("h2", table.title))
        blocks.append(Block("table", table=table))
        for path in table.figures:
            blocks.append(Block("img", table.title, image=path))
    if plots:
        blocks.append(Block("h2", "Time histories"))
        titles = {p.key: p.title for p in studies.plots}
        for path in plots:
            blocks.append(Block("img", titles.get(path.stem, path.stem), image=path))
        blocks.append(Block("note", "Fig. 4.5 shows the body's vertical displacement, as the "
                            "thesis's caption says; x is the car body's station where the "
                            "run records it, else time.")
                      if any(p.stem == "fig_4_5" for p in plots) else
                      Block("note", "x is the car body's station where the run records "
                            "it, else time."))
    if notes:
        blocks.append(Block("h2", "Figures not drawn"))
        blocks.append(Block("ul", items=tuple(notes)))
    blocks.append(Block("h2", "Runs not used or failed"))
    if skipped:
        blocks.append(Block("ul", items=tuple(f"`{s.folder}`: {s.reason}" for s in skipped)))
    else:
        blocks.append(Block("p", "None: every run found is complete and used."))
    return blocks
