"""The paper study: its grids, the paper's values file and a comparison that is computed."""

from __future__ import annotations

import copy
import math

import pytest

from cargoride.studies.executors import SerialExecutor
from cargoride.studies.paper import (
    PaperStudyOptions,
    compare_with_paper,
    paper_damping_ratio,
    paper_studies,
    paper_values,
    run_paper_study,
)
from cargoride.studies.paper_claims import CLAIMS, check_claims, seed_trend

TINY = PaperStudyOptions(
    geometries=("paper-table3",),
    duration=1.5,
    sample_rate=100.0,
    frequencies=(0.8, 3.0),
    settle_time=2.0,
    seeds=(1, 2),
    inverse_scales=(0.05, 1.0),
)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return run_paper_study(out, SerialExecutor(), progress=False, options=TINY)


def test_full_study_grids_cover_the_paper():
    studies = paper_studies()
    assert studies["table4"].shape == (3, 3, 2)  # road x current x geometry
    assert studies["table5"].shape == (3, 3, 2)  # road x layout x geometry
    assert studies["fig11"].shape == (3, 30, 2)  # current x frequency x geometry
    assert [a.name for a in studies["table4"].axes] == ["road", "current", "geometry"]
    # paper Fig. 11: 0, 0.6 and 1.6 A from 0.3 to 20 Hz; the 10 mm rig amplitude is
    # cargoride's assumption (the paper does not state it), the duration 15 s + 20 periods
    assert list(studies["fig11"].axes[0].values) == [0.0, 0.6, 1.6]
    frequencies = studies["fig11"].axes[1].values
    assert min(frequencies) == pytest.approx(0.3) and max(frequencies) == pytest.approx(20.0)
    rig = studies["fig11"].cases()[0]["scenario"]
    assert rig["road"]["amplitude"] == 0.01
    assert rig["duration"] == pytest.approx(15.0 + 20.0 / rig["road"]["frequency"])


def test_paper_values_file_has_tables_2_4_5_with_rows_and_columns():
    values = paper_values()
    tables = {str(r["table"]) for r in values}
    assert tables == {"2", "4", "5"}
    bump = [r for r in values if r["row"] == "Speed Bump / 0 A" and r["metric"] == "peak_z_p"]
    # paper Table 4: speed bump at 0 A, peak pallet heave 0.16 m
    assert len(bump) == 1 and bump[0]["value"] == 0.16 and bump[0]["unit"] == "m"
    # Table 4/5 typos: an RMS value above its own peak
    assert any("0.16 rad exceeds its peak 0.042 rad" in r["note"] for r in values)
    assert any("0.068 rad exceeds its peak 0.011 rad" in r["note"] for r in values)
    assert len([r for r in values if str(r["table"]) == "2"]) == 4


def test_comparison_is_computed_from_results_and_values(tiny):
    values = paper_values()
    rows = compare_with_paper(tiny.datasets, values, tiny.damper["identified"])
    row = next(r for r in rows if r["row"] == "Speed Bump / 0 A" and r["metric"] == "peak_z_p")
    ours = float(tiny.datasets["table4"]["peak_z_p"].sel(road="bump", current=0.0,
                                                         geometry="paper-table3"))  # fmt: skip
    assert row["ours"] == ours
    assert row["relative_difference"] == pytest.approx((ours - 0.16) / 0.16)
    # change one paper value: only its row moves
    edited = copy.deepcopy(values)
    target = next(r for r in edited if r["row"] == "Speed Bump / 0 A" and r["metric"] == "peak_z_p")
    target["value"] = 0.32
    moved = compare_with_paper(tiny.datasets, edited, tiny.damper["identified"])
    changed = [a for a, b in zip(rows, moved, strict=True) if a != b]
    assert len(changed) == 1
    assert changed[0]["row"] == "Speed Bump / 0 A" and changed[0]["metric"] == "peak_z_p"
    # change one result: the comparison and the trend checks follow it
    datasets = {k: v.copy(deep=True) for k, v in tiny.datasets.items()}
    where = {"road": "bump", "current": 1.6, "geometry": "paper-table3"}
    datasets["table4"]["peak_z_p"].loc[where] = 0.5 * ours
    after = compare_with_paper(datasets, values)
    row = next(r for r in after if r["row"] == "Speed Bump / 1.6 A" and r["metric"] == "peak_z_p")
    assert row["ours"] == 0.5 * ours
    claim = "speed bump: peak heave falls as current rises (0 -> 1.6 A)"
    checked = {c["claim"]: c for c in check_claims(datasets, values)}
    assert checked[claim]["our_change"] == pytest.approx(-0.5)
    assert checked[claim]["holds"] is True
    # paper Table 4: peak heave 0.16 m at 0 A, 0.091 m at 1.6 A on the speed bump
    assert checked[claim]["paper_change"] == pytest.approx((0.091 - 0.16) / 0.16)
    assert checked[claim]["paper_holds"] is True


def test_every_claim_is_checked(tiny):
    # consistency with the claims' own definitions (cargoride.studies.paper_claims)
    checked = check_claims(tiny.datasets, paper_values())
    assert len(checked) == len(CLAIMS) * len(TINY.geometries)
    claims = {c.text: c for c in CLAIMS}
    for c in checked:
        claim = claims[c["claim"]]
        if claim.metric == "isolation_ratio":  # the ratio itself (our_change + 1), at most 2
            expected = c["our_change"] + 1.0 <= 2.0
        else:  # a relative change of more than 1 % in the stated direction
            expected = c["our_change"] * claim.direction > 0.01
        assert c["holds"] == expected, c


def test_table2_and_damping_ratio(tiny):
    identified = tiny.damper["identified"]
    # paper Table 2: dynamic range 1.920 at 2 A (0.5 Hz, +-15 mm); 3 %: the identification's
    # tolerance of tests/test_paper_damper.py (the shipped set meets it within 1 %)
    assert identified[2.0] == pytest.approx(1.92, rel=0.03)
    table2 = [r for r in tiny.comparison if str(r["table"]) == "2"]
    assert all(math.isfinite(r["ours"]) for r in table2)
    # One damping ratio for the report, the locking verdict and docs/design.md:
    # zeta = c_eq / (2 sqrt(k m/4)), c_eq = E / (pi omega X^2) (equivalent viscous damping,
    # Chopra, Dynamics of Structures, ch. 3) of the damper at 0 A on +-15 mm at the pallet's
    # heave frequency; k = 25 kN/m one spring, m = 2621 kg the loaded pallet (paper Table 3).
    # E here by Simpson's rule on the power F v over the last period, not the F-x loop.
    from scipy.integrate import simpson

    from cargoride.damper.spencer import harmonic_force
    from cargoride.presets.paper import paper_configuration
    from cargoride.vehicle.assembly import build_model
    from cargoride.vehicle.locking import locking_at_zero_current

    ratio = tiny.damper["damping_ratio"]
    model = build_model(paper_configuration("A"))
    assert ratio == paper_damping_ratio()
    assert ratio["damping_ratio"] == locking_at_zero_current(model).damping_ratio
    f, amplitude = ratio["frequency"], ratio["amplitude"]
    assert amplitude == 0.015
    t, _, v, force = harmonic_force(model.dampers[0], f, amplitude, 0.0, cycles=3.0)
    last = t >= t[-1] - 1.0 / f
    energy = simpson(force[last] * v[last], x=t[last])
    c_eq = energy / (math.pi * 2 * math.pi * f * amplitude**2)
    zeta = c_eq / (2 * math.sqrt(25_000.0 * 2621.0 / 4))
    # 2e-3: Simpson's rule on F v against the package's loop integral of the same record
    assert ratio["damping_ratio"] == pytest.approx(zeta, rel=2e-3)
    # a snapshot of the number docs/design.md and docs/paper_study.md state: update them with it
    assert f"{zeta:.2f}" == "8.05"


def test_study_results_saved_as_netcdf(tiny, tmp_path):
    assert tiny.stats.failed == 0
    assert set(tiny.datasets) == {"table4", "table5", "fig11", "seeds", "inverse",
                                  "sized_table4", "sized_table5"}  # fmt: skip
    for name in ("table5", "sized_table5"):
        assert tiny.datasets[name]["cargo_mass"].attrs["units"] == "kg"


def test_seed_trend_counts_the_seeds(tiny):
    # halving the 1.6 A RMS of every seed: a change of -0.5 on each, by construction
    data = tiny.datasets["seeds"].copy(deep=True)
    trend = seed_trend(data)["paper-table3"]
    assert trend["seeds"] == 2
    data["rms_z_p"].loc[{"current": 1.6}] = 0.5 * data["rms_z_p"].sel(current=0.0)
    halved = seed_trend(data)["paper-table3"]
    assert halved["falls"] == 2 and halved["median_change"] == pytest.approx(-0.5)


@pytest.mark.slow
def test_the_sized_cases_are_stored_and_resumed(tmp_path):
    """The inverse and sized grids' cases go to cases/ like the others: a resumed run loads
    them all, and a deleted sized case is the only one that runs again. A sized case that the
    inverse grid ran already (same scale, current and geometry) runs once and counts once."""
    import json

    options = PaperStudyOptions(
        geometries=("paper-table3",), duration=1.0, sample_rate=100.0, frequencies=(),
        seeds=(), inverse_scales=(0.05, 1.0), sized_scale=0.05,
    )  # fmt: skip
    first = run_paper_study(tmp_path, SerialExecutor(), progress=False, options=options)
    # table4 9 + table5 9 + inverse 18 + sized 18, of which sized_table4's 9 are inverse cases
    assert (first.stats.cases, first.stats.ran, first.stats.resumed) == (45, 45, 0)
    records = [json.loads(p.read_text()) for p in (tmp_path / "cases").glob("*.json")]
    assert len(records) == 45
    again = run_paper_study(tmp_path, SerialExecutor(), progress=False, options=options,
                            resume=True)  # fmt: skip
    assert (again.stats.cases, again.stats.ran, again.stats.resumed) == (45, 0, 45)
    sized5 = next(r for r in records if r["study"] == "sized_table5")
    (tmp_path / "cases" / f"{sized5['id']}.json").unlink()
    third = run_paper_study(tmp_path, SerialExecutor(), progress=False, options=options,
                            resume=True)  # fmt: skip
    assert (third.stats.ran, third.stats.resumed) == (1, 44)
    assert third.datasets["sized_table5"].equals(first.datasets["sized_table5"])
