"""The control study (``cargoride study control``): its grids, its batching of controlled
cases, its comparison of the laws with passive-off and passive-on, and its report.

The compared ratios are checked against the same ratios computed here with numpy from made-up
metrics; the laws themselves are checked in tests/test_control.py (Karnopp, Crosby & Harwood
1974 skyhook and the other definitions named there).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from cargoride.cli import app
from cargoride.control import FEEDBACK_LAWS
from cargoride.metrics import CARGO_ITEM
from cargoride.presets.paper_damper import paper_prototype_damper
from cargoride.scenario import scenario_from_dict
from cargoride.simulation import count_warnings
from cargoride.studies import cases as case_runner
from cargoride.studies.control import (
    COIL_POWER,
    COMPARED,
    SEEDS_ROAD,
    ControlStudyOptions,
    compare_laws,
    control_studies,
    findings,
    run_control_study,
)
from cargoride.studies.grid import make_case

SMALL = ControlStudyOptions(
    laws=("skyhook", "groundhook"),
    roads=("harmonic", "random"),
    seeds=(1, 2),
    duration=0.5,
    sample_rate=200.0,
)


def test_the_grids_cover_every_law_road_seed_and_damper():
    studies = control_studies()
    roads, seeds = studies["control_roads"], studies["control_seeds"]
    assert roads.shape == (2, 3, 2 + len(FEEDBACK_LAWS))
    assert seeds.shape == (2, 10, 2 + len(FEEDBACK_LAWS))
    ids = {c["id"] for s in studies.values() for c in s.cases()}
    # The random road of control_roads is seed 1 of control_seeds: the same case, run once.
    assert len(ids) == 2 * (2 + len(FEEDBACK_LAWS)) * (3 + 10 - 1)
    by_coords = {tuple(c["coords"].values()): c["scenario"] for c in roads.cases()}
    on = by_coords[(0.1, "bump", "passive-on")]
    assert on["current"] == 2.0  # the paper damper's max_input [A]
    assert "control" not in on and on["damper"]["force_scale"] == 0.1
    sky = scenario_from_dict(by_coords[(1.0, "harmonic", "skyhook")])
    assert sky.control_law().law == "skyhook" and sky.current == 0.0


def test_controlled_cases_of_a_chunk_run_as_one_batch(monkeypatch):
    """A chunk of cases under different laws runs in one metrics batch (not one by one), and
    each case gets its own law's metrics: those of the scenario run alone (consistency)."""
    base = {"duration": 0.5, "sample_rate": 200.0, "road": {"type": "harmonic"},
            "damper": {"force_scale": 0.1}}  # fmt: skip
    laws = ("skyhook", "groundhook", "constant")
    chunk = [make_case(base | {"control": {"law": law}}, study="s") for law in laws]

    def alone(case):
        raise AssertionError("a metrics-only controlled case ran alone")

    batches = []
    run_batch = case_runner._run_batch
    monkeypatch.setattr(case_runner, "run_case", alone)
    monkeypatch.setattr(case_runner, "_run_batch", lambda m: batches.append(len(m)) or run_batch(m))
    outputs = case_runner.run_chunk(chunk)
    assert batches == [3]
    for law, output in zip(laws, outputs, strict=True):
        single = scenario_from_dict(base | {"control": {"law": law}}).run().metrics()
        for name in ("rms_z_p", "peak_theta_p", "peak_damper_force"):
            assert output["metrics"][name] == pytest.approx(float(single[name]), rel=1e-10)
    assert len({o["metrics"]["rms_z_p"] for o in outputs}) == 3


def _made_up(seeds: bool) -> xr.Dataset:
    """A study Dataset with known metrics over (force_scale, [seed,] law)."""
    rng = np.random.default_rng(3)
    laws = ["passive-off", "passive-on", "skyhook"]
    dims = ("force_scale", "seed", "law") if seeds else ("force_scale", "road", "law")
    coords = {"force_scale": [1.0, 0.1], "law": laws}
    coords |= {"seed": [1, 2, 3]} if seeds else {"road": ["bump"]}
    shape = (2, 3 if seeds else 1, 3)
    data = {}
    for metric, over in COMPARED.values():
        if over:
            data[metric] = ((*dims, CARGO_ITEM), rng.uniform(0.5, 2.0, (*shape, 4)))
        else:
            data[metric] = (dims, rng.uniform(0.5, 2.0, shape))
    return xr.Dataset(data, coords=coords)


def test_the_comparison_is_each_ratio_to_the_passive_settings():
    roads, seeds = _made_up(False), _made_up(True)
    comparison = compare_laws({"control_roads": roads, "control_seeds": seeds})
    assert list(comparison.road.values) == ["bump", SEEDS_ROAD]
    for name, (metric, over) in COMPARED.items():
        one = roads[metric].to_numpy()
        one = one.max(-1) if over else one  # the worst item
        many = seeds[metric].to_numpy()
        many = many.max(-1) if over else many
        off, on = one[..., 0:1], one[..., 1:2]
        got = comparison.sel(road="bump")
        np.testing.assert_allclose(got[name].to_numpy(), one[:, 0])
        np.testing.assert_allclose(got[f"{name}_vs_off"].to_numpy(), (one / off)[:, 0])
        np.testing.assert_allclose(
            got[f"{name}_vs_passive"].to_numpy(), (one / np.minimum(off, on))[:, 0]
        )
        mean = many.mean(axis=1)  # over the seeds
        per_seed = many / many[..., 0:1]
        got = comparison.sel(road=SEEDS_ROAD)
        np.testing.assert_allclose(got[name].to_numpy(), mean)
        np.testing.assert_allclose(got[f"{name}_vs_off"].to_numpy(), mean / mean[:, 0:1])
        np.testing.assert_allclose(got[f"{name}_vs_off_min"].to_numpy(), per_seed.min(axis=1))
        np.testing.assert_allclose(got[f"{name}_vs_off_max"].to_numpy(), per_seed.max(axis=1))
    for f in findings(comparison):
        ratios = comparison[f"{f.quantity}_vs_passive"].sel(force_scale=f.force_scale, road=f.road)
        assert f.best_vs_passive == float(ratios.min())
        assert f.best_law == str(ratios.law.values[int(np.argmin(ratios.to_numpy()))])


def test_a_small_control_study_writes_its_report(tmp_path):
    """End to end: every case succeeds, passive-off is the unit of every ratio, the report
    holds every section and a figure per damper."""
    from cargoride.report.control_report import SECTIONS, write_control_report

    study = run_control_study(tmp_path, options=SMALL, progress=False)
    assert study.stats.failed == 0 and study.stats.ran == 2 * 4 * 3
    c = study.comparison
    for name in COMPARED:
        assert np.all(c[f"{name}_vs_off"].sel(law="passive-off").to_numpy() == 1.0)
    # The controlled cases differ from the passive ones (the law was applied).
    assert np.all(c["rms_z_p_vs_off"].sel(law="skyhook").to_numpy() != 1.0)
    paths = write_control_report(study, tmp_path)
    html = paths["html"].read_text()
    assert all(f'id="{key}"' in html for key, _ in SECTIONS)
    assert (tmp_path / "figures" / "control_scale_1.png").is_file()
    assert (tmp_path / "figures" / "control_scale_0.1.png").is_file()
    assert (tmp_path / "tables" / "control.csv").read_text().count("\n") == 2 * 3 * 4 + 1
    assert xr.open_dataset(tmp_path / "control_comparison.nc", engine="h5netcdf").sizes["law"] == 4
    # the warnings are counted per grid and damper force scale, as the console counts them
    markdown = paths["markdown"].read_text()
    assert "Warnings (the cases of each grid that gave one)" in markdown or (
        "No case gave a warning." in markdown
    )
    # the coil power I^2 R (6.77 ohm, derived): 0 W passive-off, 4 * 2^2 R passive-on (2 A)
    r = paper_prototype_damper().coil_resistance
    assert np.all(c[COIL_POWER].sel(law="passive-off").to_numpy() == 0.0)
    np.testing.assert_allclose(c[COIL_POWER].sel(law="passive-on").to_numpy(), 16 * r, rtol=1e-12)
    assert np.all(c[COIL_POWER].sel(law="skyhook").to_numpy() > 0.0)
    assert "coil power [W]" in markdown
    for name, data in study.datasets.items():
        for scale in data["force_scale"].values:
            for line in count_warnings(data["warnings"].sel(force_scale=scale).values.ravel()):
                assert f"{name}, force scale {float(scale):g}: {line}" in markdown


def test_the_cli_offers_the_control_study():
    result = CliRunner().invoke(app, ["study", "control", "--help"])
    assert result.exit_code == 0
    assert "passive" in result.output


def test_a_controlled_run_s_title_names_the_law_not_a_current():
    from cargoride.cli.run import describe

    base = {"road": {"type": "bump"}, "damper": {"force_scale": 0.1}}
    title = describe(scenario_from_dict(base | {"control": {"law": "skyhook"}}))
    assert "under skyhook control from 0 A" in title and "force x 0.1" in title
    assert describe(scenario_from_dict(base | {"current": 0.5})).endswith("at 0.5 A")
    iso = describe(scenario_from_dict({"road": {"type": "iso8608"}}))
    assert "(k = 7, seed 0)" in iso  # the default k, not None
