"""The studies' section of ``monorail-sim report``: indices, calibrations, tunings.

A folder the report is given may hold study folders (``study.json`` of a sensitivity
study, ``calibration.json``, ``tune.json``). Each becomes tables of the report's own kind
(:class:`monorail_sim.report.tables.Table`, our values alone: a study has no thesis
counterpart) with its bar charts, copied into the report's ``figures/``. The runs inside a
study folder belong to the study: the report's thesis tables leave them out.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from monorail_sim.report.tables import NO_THESIS, Cell, Row, Table

# The file that marks a study folder, by kind.
MARKERS = ("study.json", "calibration.json", "tune.json")


def study_folders(path: Path) -> list[Path]:
    """Every study folder at or under ``path``."""
    found = {p.parent.resolve() for marker in MARKERS for p in path.rglob(marker)}
    if path.is_dir() and any((path / m).is_file() for m in MARKERS):
        found.add(path.resolve())
    return sorted(found)


def _cell(value) -> Cell:
    return Cell(None if value is None else float(value), mark=NO_THESIS)


def _key(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name)


def sensitivity_tables(folder: Path, data: dict, figures: Path) -> list[Table]:
    """One table per metric: each parameter's indices, the bar chart beside it."""
    import pandas as pd

    from monorail_sim.study.charts import COLUMNS, figure_name

    indices_file = folder / "indices.csv"
    if not indices_file.is_file():
        return []
    indices = pd.read_csv(indices_file, keep_default_na=False, na_values=[""])
    method = data.get("method", "morris")
    names = {"mu_star": "mu*", "mu_star_conf": "mu* 95 % interval", "mu": "mu",
             "sigma": "sigma", "S1": "S1", "S1_conf": "S1 95 % interval", "ST": "ST",
             "ST_conf": "ST 95 % interval"}
    ranges = data.get("parameters", {})
    tables = []
    for metric, group in indices.groupby("metric", sort=False):
        unit = group["unit"].iloc[0] if method == "morris" else "-"
        columns = [f"{names[c]} [{unit}]" for c in COLUMNS[method]]
        table = Table(f"{_key(data['study'])}_{_key(metric)}",
                      f"Sensitivity study {data['study']}: {metric}"
                      f" ({method}, {len(data.get('runs', []))} samples)",
                      "parameter (range)", columns)
        for row in group.sort_values(COLUMNS[method][0], ascending=False).itertuples():
            span = ranges.get(row.parameter, {}).get("range")
            label = row.parameter + ("" if not span else f" ({span[0]:g} to {span[1]:g})")
            table.rows.append(Row(label, [_cell(getattr(row, c)) for c in COLUMNS[method]]))
        table.notes.append(
            "mu* is the mean absolute elementary effect dy / (dx / range): the metric's change"
            " for a move across the parameter's whole range; sigma the spread of the effects"
            " (interactions, nonlinearity)" if method == "morris" else
            "S1 and ST are the first-order and total shares of the metric's variance")
        if isinstance(group["note"].iloc[0], str) and group["note"].iloc[0]:
            table.notes.append(group["note"].iloc[0])
        table.notes.append(f"from `{folder}`" + (f" (study file `{data['file']}`)"
                                                 if data.get("file") else ""))
        chart = folder / "figures" / figure_name(metric)
        if chart.is_file():
            figures.mkdir(parents=True, exist_ok=True)
            copy = figures / f"{_key(data['study'])}_{chart.name}"
            shutil.copyfile(chart, copy)
            table.figures.append(copy)
        tables.append(table)
    reasons = Table(f"{_key(data['study'])}_ranges", f"Sensitivity study {data['study']}:"
                    " parameter ranges", "parameter", ["low", "high"])
    for name, spec in ranges.items():
        reasons.rows.append(Row(name, [_cell(spec["range"][0]), _cell(spec["range"][1])]))
        reasons.notes.append(f"{name}: {spec['reason']}")
    return tables + [reasons]


def calibration_tables(folder: Path, data: dict) -> list[Table]:
    """The targets before and after, and the parameters against their ranges."""
    targets = Table(f"{_key(data['study'])}_targets",
                    f"Calibration {data['study']}: targets",
                    "target", ["reference", "before", "before error [%]", "calibrated",
                               "calibrated error [%]"])
    for t in data.get("targets", []):
        targets.rows.append(Row(f"{t['label']} [{t['unit']}]", [
            _cell(t["value"]), _cell(t["before"]), _cell(100 * t["before_error"]),
            _cell(t["after"]), _cell(100 * t["after_error"])]))
    targets.rows.append(Row("RMS of the relative errors [%]", [
        Cell(None), Cell(None), _cell(data.get("rms_before_pct")), Cell(None),
        _cell(data.get("rms_after_pct"))]))
    sources = sorted({t["source"] for t in data.get("targets", [])})
    targets.notes += [f"reference: {s}" for s in sources]
    targets.notes.append(f"{data.get('evaluations')} points of scipy.optimize.least_squares"
                         f" ({data.get('message')}); from `{folder}`")
    params = Table(f"{_key(data['study'])}_parameters",
                   f"Calibration {data['study']}: parameters", "parameter [unit]",
                   ["low", "high", "file", "calibrated", "share of the range [%]"])
    for p in data.get("parameters", []):
        low, high = p["range"]
        share = 100 * p.get("share", (p["calibrated"] - low) / (high - low))
        params.rows.append(Row(f"{p['path']} [{p['unit']}]", [
            _cell(low), _cell(high), _cell(p["file"]), _cell(p["calibrated"]),
            _cell(share)]))
        params.notes.append(f"{p['path']}: {p['reason']}")
    return [targets, params]


def tune_tables(folder: Path, data: dict) -> list[Table]:
    """Tuned vs default vs passive on every model."""
    table = Table(f"{_key(data['study'])}_tuned", f"Tuning {data['study']}:"
                  f" {data.get('controller')} for {data.get('objective')}", "model: run",
                  list(data.get("columns", [])))
    for row in data.get("rows", []):
        table.rows.append(Row(row["label"], [_cell(v) for v in row["values"]]))
    table.notes += list(data.get("notes", []))
    table.notes.append(f"from `{folder}`")
    return [table]


def study_tables(folders: list[Path], figures: Path) -> list[Table]:
    """The tables of every study folder, in folder order."""
    tables = []
    for folder in folders:
        for marker, build in (("study.json", lambda f, d: sensitivity_tables(f, d, figures)),
                              ("calibration.json", calibration_tables),
                              ("tune.json", tune_tables)):
            path = folder / marker
            if not path.is_file():
                continue
            try:
                data = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if isinstance(data, dict) and "study" in data:
                tables += build(folder, data)
    return tables
