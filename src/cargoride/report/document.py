"""A small document builder: headings, paragraphs, lists, tables and figures, rendered twice.

A :class:`Document` is a list of blocks rendered to Markdown (figures referenced as
``figures/*.png``) and to a self-contained HTML page (figures embedded as base64 PNG). The
paper report (:mod:`cargoride.report.paper_report`) and the sweep report
(:mod:`cargoride.report.sweep_report`) are built with it; it formats numbers and computes none.
"""

from __future__ import annotations

import base64
import csv
import html
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

if TYPE_CHECKING:
    import xarray as xr

    from cargoride.studies.runner import RunStats


@dataclass
class Block:
    """One piece of a document: ``kind`` is heading, paragraph, table, figure or list."""

    kind: str
    content: Any


def fmt(value: Any, digits: int = 3) -> str:
    """A table cell: floats to ``digits`` significant digits (whole numbers from 10^digits).

    >>> fmt(0.123456), fmt(12345.6), fmt(float("nan")), fmt(None), fmt("A")
    ('0.123', '12346', 'n/a', 'n/a', 'A')
    """
    if isinstance(value, float | np.floating):
        if not math.isfinite(float(value)):
            return "n/a"
        if abs(float(value)) >= 10**digits:
            return f"{float(value):.0f}"
        return f"{float(value):.{digits}g}"
    if value is None:
        return "n/a"
    return str(value)


def pct(value: float) -> str:
    """A relative change as a signed percentage.

    >>> pct(-0.4321), pct(float("nan"))
    ('-43.2 %', 'n/a')
    """
    return "n/a" if not math.isfinite(value) else f"{100.0 * value:+.1f} %"


def sci(value: float) -> str:
    """A number in short scientific notation, as one would type it.

    >>> sci(1e-6), sci(2.5e-3), sci(1e7)
    ('1e-6', '2.5e-3', '1e7')
    """
    mantissa, exponent = f"{value:e}".split("e")
    return f"{float(mantissa):g}e{int(exponent)}"


def yes(value: bool | None) -> str:
    """``yes``, ``no`` or ``n/a``."""
    return "n/a" if value is None else ("yes" if value else "no")


class Document:
    """Blocks of a report written into ``folder`` (figures into ``folder/figures``).

    Parameters
    ----------
    folder : the output folder (created if missing).
    sections : section ids and titles, in order (the HTML anchors and table of contents).
    """

    def __init__(self, folder: Path, sections: tuple[tuple[str, str], ...]):
        self.folder = folder
        self.sections = sections
        self.blocks: list[Block] = []
        (folder / "figures").mkdir(parents=True, exist_ok=True)

    def section(self, key: str) -> None:
        """Start the section ``key`` (one of ``sections``) with its title as a heading."""
        title = dict(self.sections)[key]
        self.blocks.append(Block("heading", (2, title, key)))

    def heading(self, text: str, level: int = 3) -> None:
        """A heading inside a section (``level`` 3 and below)."""
        self.blocks.append(Block("heading", (level, text, None)))

    def paragraph(self, text: str) -> None:
        """A paragraph; `backticks` mark code."""
        self.blocks.append(Block("paragraph", text))

    def items(self, items: list[str]) -> None:
        """A bulleted list."""
        self.blocks.append(Block("list", items))

    def table(self, headers: list[str], rows: list[list[Any]]) -> None:
        """A table; its cells are formatted by :func:`fmt`."""
        self.blocks.append(Block("table", (headers, [[fmt(v) for v in r] for r in rows])))

    def figure(self, figure: Figure, name: str, caption: str) -> None:
        """Save ``figure`` as ``figures/<name>.png`` and show it with ``caption``."""
        path = self.folder / "figures" / f"{name}.png"
        figure.savefig(path, dpi=100)
        self.blocks.append(Block("figure", (f"figures/{name}.png", caption)))

    def write(self, title: str) -> dict[str, Path]:
        """Write ``report.md`` and ``report.html``; returns their paths by name."""
        paths = {"markdown": self.folder / "report.md", "html": self.folder / "report.html"}
        paths["markdown"].write_text(self.markdown(title))
        paths["html"].write_text(self.html(title))
        return paths

    def markdown(self, title: str) -> str:
        """The document as Markdown, figures referenced by path."""
        out = [f"# {title}", ""]
        for block in self.blocks:
            if block.kind == "heading":
                level, text, key = block.content
                anchor = f' <a id="{key}"></a>' if key else ""
                out += [f"{'#' * level} {text}{anchor}", ""]
            elif block.kind == "paragraph":
                out += [block.content, ""]
            elif block.kind == "list":
                out += [f"- {item}" for item in block.content] + [""]
            elif block.kind == "table":
                headers, rows = block.content
                out.append("| " + " | ".join(headers) + " |")
                out.append("|" + "|".join("---" for _ in headers) + "|")
                out += ["| " + " | ".join(r) + " |" for r in rows]
                out.append("")
            elif block.kind == "figure":
                src, caption = block.content
                out += [f"![{caption}]({src})", "", f"*{caption}*", ""]
        return "\n".join(out)

    def html(self, title: str) -> str:
        """The document as one HTML page, figures embedded, a table of contents on top."""
        body = [f"<h1>{html.escape(title)}</h1>", "<nav><ol>"]
        body += [f'<li><a href="#{k}">{html.escape(t)}</a></li>' for k, t in self.sections]
        body.append("</ol></nav>")
        open_section = False
        for block in self.blocks:
            if block.kind == "heading":
                level, text, key = block.content
                if key:
                    if open_section:
                        body.append("</section>")
                    body.append(f'<section id="{key}">')
                    open_section = True
                body.append(f"<h{level}>{html.escape(text)}</h{level}>")
            elif block.kind == "paragraph":
                body.append(f"<p>{inline(block.content)}</p>")
            elif block.kind == "list":
                body.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in block.content))
                body.append("</ul>")
            elif block.kind == "table":
                headers, rows = block.content
                head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
                lines = "".join(
                    "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                    for r in rows
                )
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{lines}</tbody></table>")
            elif block.kind == "figure":
                src, caption = block.content
                data = base64.b64encode((self.folder / src).read_bytes()).decode()
                body.append(
                    f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(caption)}">'
                    f"<figcaption>{html.escape(caption)}</figcaption></figure>"
                )
        if open_section:
            body.append("</section>")
        return (
            "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title><style>{CSS}</style></head><body>"
            + "\n".join(body)
            + "</body></html>\n"
        )


CSS = (
    "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;line-height:1.45}"
    "table{border-collapse:collapse;margin:1em 0;font-size:0.85em}"
    "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}"
    "figure{margin:1.5em 0}img{max-width:100%}figcaption{font-style:italic;font-size:0.9em}"
    "code{background:#f4f4f4;padding:0 3px}"
)


def inline(text: str) -> str:
    """Escape text and render `code` spans."""
    parts = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))


def write_csv(path: Path, headers: list[str], rows: list[list[Any]]) -> None:
    """Write a CSV table; floats as ``repr`` so that they read back bit for bit."""
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(headers)
        for row in rows:
            writer.writerow([repr(v) if isinstance(v, float) else v for v in row])


def run_statistics(command: str, stats: RunStats) -> str:
    """The sentence of a study report on what its run did (no final full stop).

    Parameters
    ----------
    command : the command that made the report, shown as code.
    stats : the run's statistics.

    Returns
    -------
    str
        Cases, how many were simulated, resumed and failed, the executor, its workers and the
        wall, case wall and case CPU times [s].
    """
    return (
        f"`{command}` ran {stats.cases} cases ({stats.ran} simulated, {stats.resumed} resumed "
        f"from `cases/`, {stats.failed} failed) on the {stats.executor} executor with "
        f"{stats.workers} worker(s) in {stats.wall_time:.1f} s ({stats.case_time:.1f} s of case "
        f"wall time, {stats.case_cpu_time:.1f} s of case CPU time)"
    )


def warnings_paragraph(
    datasets: dict[str, xr.Dataset], split: str | None = None, label: str = ""
) -> str:
    """The paragraph of a study report on the warnings its cases gave.

    Parameters
    ----------
    datasets : the study's grids by name (those with a ``warnings`` variable count).
    split : a dimension to count separately along (its values shown with ``label``), in the
        grids that have it.
    label : how the values of ``split`` are named (``"force scale"``).

    Returns
    -------
    str
        Each kind of warning with the number of cases of each grid that gave it, or that no
        case gave one.
    """
    from cargoride.simulation import count_warnings

    lines = []
    for name, data in datasets.items():
        if "warnings" not in data:
            continue
        warned = data["warnings"]
        if split is not None and split in warned.dims:
            parts = [(f"{name}, {label} {float(v):g}", warned.sel({split: v})) for v in
                     warned[split].values]  # fmt: skip
        else:
            parts = [(name, warned)]
        for where, values in parts:
            lines += [f"{where}: {line}" for line in count_warnings(values.values.ravel().tolist())]
    if not lines:
        return "No case gave a warning."
    return "Warnings (the cases of each grid that gave one): " + "; ".join(lines) + "."
