"""The hardware chain's outputs (docs/design.md, "From force to hardware"): the identified
damper as a damper TOML file the scenario loads (``[damper] file = "damper.toml"``), the rig
records, and a report with the geometry, the fit per current, the loops, and the confirming
truck run next to the force-scaled damper the search used."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cargoride.damper.identify import simulate_record
from cargoride.damper.io import save_damper
from cargoride.damper.rig import write_records
from cargoride.design.hardware import HardwareDesign, geometry_rows
from cargoride.design.truck import TruckProblem, describe_design
from cargoride.report.document import Document, write_csv

HARDWARE_SECTIONS = (
    ("geometry", "Geometry"),
    ("identification", "Identification"),
    ("confirmation", "Confirming truck run"),
    ("reproduce", "Reproduce"),
)
DAMPER_FILE = "damper.toml"


def plot_loops(chain: HardwareDesign) -> Figure:
    """Force against velocity of every rig record (after its first cycle) and of the
    identified damper on the same motion, one panel per record.

    Parameters
    ----------
    chain : a finished hardware chain.

    Returns
    -------
    A figure on the Agg canvas.
    """
    records = chain.records
    columns = len({r.current for r in records})
    rows = -(-len(records) // columns)
    figure = Figure(figsize=(3.0 * columns, 2.6 * rows), layout="constrained")
    FigureCanvasAgg(figure)
    axes = np.atleast_1d(figure.subplots(rows, columns, squeeze=False)).ravel()
    for ax, record, error in zip(axes, records, chain.fit.nrmse, strict=False):
        model = simulate_record(chain.damper, record)
        keep = record.time - record.time[0] >= record.period
        ax.plot(record.v[keep], record.force[keep], ".", ms=1.5, c="0.5", label="design model")
        ax.plot(record.v[keep], model[keep], "-", lw=1.0, c="tab:red", label="identified")
        ax.set_title(
            f"{record.frequency:g} Hz, {record.current:g} A: NRMSE {100 * error:.1f} %",
            fontsize="small",
        )
        ax.set_xlabel("velocity [m/s]", fontsize="small")
        ax.set_ylabel("force [N]", fontsize="small")
        ax.grid(alpha=0.3)
    for ax in axes[len(records) :]:
        ax.set_visible(False)
    axes[0].legend(fontsize="x-small")
    return figure


def write_hardware(
    chain: HardwareDesign, problem: TruckProblem, folder: str | Path, source: str = "DESIGN_OUT"
) -> dict[str, Path]:
    """Write ``damper.toml``, ``records/``, ``nrmse.csv``, ``objectives.csv`` and the report.

    Parameters
    ----------
    chain : a finished hardware chain.
    problem : the design search it belongs to.
    folder : the output folder.
    source : how the report names the design search's output folder.

    Returns
    -------
    dict[str, Path]
        The files written, by name (``damper``, ``markdown``, ``html``, ...).
    """
    folder = Path(folder)
    paths = {"damper": save_damper(chain.damper, folder / DAMPER_FILE)}
    write_records(chain.records, folder / "records", overwrite=True)
    by_current = chain.nrmse_by_current()
    nrmse_rows = [
        [label, float(i), float(f), float(e)]
        for label, i, f, e in zip(
            chain.fit.labels, chain.fit.currents, chain.fit.frequencies, chain.fit.nrmse,
            strict=True,
        )
    ]  # fmt: skip
    paths["nrmse"] = folder / "nrmse.csv"
    write_csv(paths["nrmse"], ["record", "current [A]", "frequency [Hz]", "NRMSE [-]"], nrmse_rows)
    objectives = chain.objectives(problem)
    paths["objectives"] = folder / "objectives.csv"
    write_csv(
        paths["objectives"],
        ["objective", "units", "force-scaled damper", "identified damper", "difference [-]"],
        [[n, u, a, b, b / a - 1.0] for n, u, a, b in objectives],
    )
    report = Document(folder, HARDWARE_SECTIONS)
    report.section("geometry")
    report.paragraph(
        f"Design: {describe_design(chain.design)}. The design model (seed paper eqs. 1-13) sized "
        f"for {chain.design.get('force_scale', 1.0):.4g} x the paper's design targets (3000 N at "
        "0 A, 6500 N at 2 A in the 1 Hz, +-15 mm test); bore, rod, coils, turns and fluid are "
        "the paper's."
    )
    rows = [list(row) for row in geometry_rows(chain.geometry)]
    report.table(["dimension", "value", "unit"], rows)
    report.section("identification")
    report.paragraph(
        f"{len(chain.records)} virtual-rig records of the design model (`records/`), identified "
        f"as a Spencer damper (`{DAMPER_FILE}`; in a scenario: `[damper] file = "
        f'"{DAMPER_FILE}"`). Force NRMSE, the largest over the frequencies at each current:'
    )
    report.table(["current [A]", "NRMSE [%]"], [[i, 100.0 * e] for i, e in by_current.items()])
    report.figure(plot_loops(chain), "loops", "Design-model records and the identified damper.")
    report.section("confirmation")
    report.paragraph(
        "The search's objectives on its roads with the force-scaled base damper (what the "
        "search evaluated) and with the identified damper of the sized geometry:"
    )
    report.table(
        ["objective", "force-scaled damper", "identified damper", "difference [%]"],
        [[f"{n} [{u}]" if u else n, a, b, 100.0 * (b / a - 1.0)] for n, u, a, b in objectives],
    )
    report.section("reproduce")
    report.paragraph(f"`cargoride design hardware {problem.source} {source} -o OUT/`")
    paths.update(report.write(f"cargoride hardware chain: {problem.name}"))
    return paths
