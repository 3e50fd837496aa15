"""Write the report: ``report.md`` (pipe tables, PNGs in ``figures/``) and one
self-contained ``report.html`` (inline CSS, PNGs inlined as base64 data URIs).

Both are made from one list of blocks, so they say the same. A cell where the thesis
prints a value shows ours, the thesis's and the difference (absolute and in %); where it
does not, ours alone, marked ``(thesis: withheld)`` or ``(not printed)``.
"""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass
from pathlib import Path

from monorail_sim.report.tables import NO_THESIS, NOT_PRINTED, PRINTED, WITHHELD, Cell, Table

NO_RUN = "–"
CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 2em auto;
       max-width: 1200px; color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: right; vertical-align: top; }
th { background: #f3f3f3; } td:first-child, th:first-child { text-align: left; }
td.missing { color: #999; text-align: center; }
span.thesis { color: #555; font-size: 0.9em; display: block; }
img { max-width: 100%; border: 1px solid #eee; margin: 0.5em 0; }
p.note { font-size: 0.85em; color: #444; }
code { background: #f5f5f5; padding: 0 0.2em; }
"""


@dataclass(frozen=True)
class Block:
    """One piece of the report: a heading, a paragraph, a list, a table or an image."""

    kind: str            # "h1", "h2", "p", "note", "ul", "table", "img"
    text: str = ""
    items: tuple = ()
    table: Table | None = None
    image: Path | None = None


def number(value: float) -> str:
    """A value with four significant digits."""
    if value == 0:
        return "0"
    return f"{value:.0f}" if 1000 <= abs(value) < 1e5 else f"{value:.4g}"


def cell_text(cell: Cell) -> tuple[str, str]:
    """(our value, what the thesis says) as text; the second part may be empty.

    Ours and the difference have four significant digits; the thesis's value is shown as
    it prints it.
    """
    if not cell.filled:
        return NO_RUN, ""
    ours = cell.ours if isinstance(cell.ours, str) else number(float(cell.ours))
    if cell.mark == PRINTED and cell.thesis is not None:
        pct = cell.difference_pct
        pct_text = "" if pct is None else f", {pct:+.1f} %"
        return ours, (f"thesis {cell.thesis:.6g}; diff {_signed(cell.difference)}"
                      f"{pct_text}")
    if cell.mark == WITHHELD:
        return ours, "(thesis: withheld)"
    if cell.mark == NOT_PRINTED:
        return ours, "(not printed)"
    return ours, ""


def _signed(value: float | None) -> str:
    if value is None or not math.isfinite(value):
        return "?"
    return ("+" if value >= 0 else "-") + number(abs(value))


def _md_escape(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _md_table(table: Table) -> list[str]:
    head = [table.row_header, *table.columns]
    lines = ["| " + " | ".join(_md_escape(h) for h in head) + " |",
             "|" + "---|" * len(head)]
    for row in table.rows:
        cells = []
        for cell in row.cells:
            ours, thesis = cell_text(cell)
            cells.append(ours if not thesis else f"{ours} {thesis}")
        lines.append("| " + " | ".join(_md_escape(c) for c in [row.label, *cells]) + " |")
    return lines


def markdown(blocks: list[Block], out: Path) -> str:
    """The report as Markdown; images are referenced relative to ``out``."""
    lines: list[str] = []
    for b in blocks:
        if b.kind == "h1":
            lines += [f"# {b.text}", ""]
        elif b.kind == "h2":
            lines += [f"## {b.text}", ""]
        elif b.kind in ("p", "note"):
            lines += [b.text, ""]
        elif b.kind == "ul":
            lines += [f"- {item}" for item in b.items] + [""]
        elif b.kind == "table":
            lines += _md_table(b.table) + [""]
            lines += [f"Note: {n}" + "  " for n in b.table.notes]
            if b.table.notes:
                lines.append("")
        elif b.kind == "img":
            rel = b.image.relative_to(out) if b.image.is_relative_to(out) else b.image
            lines += [f"![{b.text}]({rel.as_posix()})", ""]
    return "\n".join(lines).rstrip() + "\n"


def _html_table(table: Table) -> str:
    esc = html.escape
    parts = ["<table>", "<tr>" + "".join(f"<th>{esc(h)}</th>"
                                          for h in [table.row_header, *table.columns])
             + "</tr>"]
    for row in table.rows:
        tds = [f"<td>{esc(row.label)}</td>"]
        for cell in row.cells:
            ours, thesis = cell_text(cell)
            if not cell.filled:
                tds.append(f'<td class="missing" title="no run">{esc(ours)}</td>')
                continue
            extra = f'<span class="thesis">{esc(thesis)}</span>' if thesis else ""
            title = f' title="{esc(", ".join(cell.runs))}"' if cell.runs else ""
            tds.append(f"<td{title}>{esc(ours)}{extra}</td>")
        parts.append("<tr>" + "".join(tds) + "</tr>")
    parts.append("</table>")
    parts += [f'<p class="note">Note: {_inline(n)}</p>' for n in table.notes]
    return "\n".join(parts)


def _inline(text: str) -> str:
    """Escape, and turn `code` spans into <code>."""
    pieces = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(pieces))


def page(blocks: list[Block], title: str) -> str:
    """The report as one self-contained HTML page (no external URL)."""
    body = []
    for b in blocks:
        if b.kind in ("h1", "h2"):
            body.append(f"<{b.kind}>{_inline(b.text)}</{b.kind}>")
        elif b.kind == "p":
            body.append(f"<p>{_inline(b.text)}</p>")
        elif b.kind == "note":
            body.append(f'<p class="note">{_inline(b.text)}</p>')
        elif b.kind == "ul":
            body.append("<ul>" + "".join(f"<li>{_inline(str(i))}</li>" for i in b.items)
                        + "</ul>")
        elif b.kind == "table":
            body.append(_html_table(b.table))
        elif b.kind == "img":
            data = base64.b64encode(b.image.read_bytes()).decode("ascii")
            body.append(f'<figure><img alt="{html.escape(b.text)}" '
                        f'src="data:image/png;base64,{data}">'
                        f"<figcaption>{_inline(b.text)}</figcaption></figure>")
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")


def write(blocks: list[Block], out: Path, title: str) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``; return their paths."""
    out.mkdir(parents=True, exist_ok=True)
    md, page_path = out / "report.md", out / "report.html"
    md.write_text(markdown(blocks, out), encoding="utf-8")
    page_path.write_text(page(blocks, title), encoding="utf-8")
    return md, page_path


__all__ = ["NO_THESIS", "Block", "cell_text", "markdown", "number", "page", "write"]
