"""The bar charts of a sensitivity study: one per metric, each parameter's indices."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

# Columns of indices.csv per method.
COLUMNS = {"morris": ("mu_star", "mu_star_conf", "mu", "sigma"),
           "sobol": ("S1", "S1_conf", "ST", "ST_conf")}


def figure_name(label: str) -> str:
    """A metric's figure file name: ``max_speed_R50_5pc_13kN.png``."""
    text = label.replace("%", "pc")
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") + ".png"


def draw_bars(name: str, method: str, indices, folder: Path) -> list[Path]:
    """One horizontal bar chart per metric of an indices table: mu* and sigma (Morris) or S1
    and ST (Sobol), with their 95 % intervals, parameters sorted by the first; written as
    ``folder/<metric>.png``."""
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    # (index, its interval or None, legend) of the two bars, the first sorting the rows
    bars = ((("mu_star", "mu_star_conf", "mu*"), ("sigma", None, "sigma")) if method == "morris"
            else (("S1", "S1_conf", "S1"), ("ST", "ST_conf", "ST")))
    written = []
    for label, group in indices.groupby("metric", sort=False):
        if not np.isfinite(group[bars[0][0]].to_numpy(dtype=float)).any():
            continue
        group = group.sort_values(bars[0][0])
        n = len(group)
        fig, ax = plt.subplots(figsize=(7.0, 1.4 + 0.38 * n))
        pos = np.arange(n)
        for offset, (column, conf, legend), color in zip((0.2, -0.2), bars,
                                                          ("#1f77b4", "#ff7f0e")):
            ax.barh(pos + offset, group[column], 0.4, label=legend, color=color,
                    xerr=None if conf is None else group[conf], capsize=2)
        ax.set_xlabel(f"elementary effect [{group['unit'].iloc[0]}]" if method == "morris"
                      else "share of the variance [-]")
        ax.set_yticks(pos, list(group["parameter"]), fontsize=8)
        ax.set_title(f"{name}: {label}", fontsize=9)
        ax.legend(fontsize=8, loc="lower right")
        ax.grid(True, axis="x", alpha=0.3)
        fig.tight_layout()
        path = folder / figure_name(label)
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    return written
