"""The truck design file: validation, one batch per generation, the road set, the limits."""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.batch import simulate_batch
from cargoride.design.truck import ROAD_METRICS, design_from_dict, static_sag
from cargoride.errors import InputError
from cargoride.presets.paper import paper_configuration
from cargoride.road import BumpRoad, ISO8608Road


def spec(**changes):
    data = {
        "base": {"duration": 1.0, "sample_rate": 200.0},
        "variables": {
            "spring_stiffness": {"low": 20_000.0, "high": 60_000.0},
            "force_scale": {"low": 0.05, "high": 1.0},
            "law": {"options": ["constant", "skyhook"]},
        },
        "roads": [
            {"name": "iso", "type": "iso8608", "seeds": 2},
            {"type": "bump", "height": 0.1},
        ],
        "objectives": [
            {"metric": "worst_item_rms_acc", "roads": "iso", "k": 1.0},
            {"metric": "worst_item_peak_acc", "roads": "bump"},
        ],
        "constraints": {"stroke_limit": 0.05, "tyre_lift_off": False, "static_sag": 0.2},
    }
    data.update(changes)
    return data


def test_file_builds_the_space_roads_and_limits():
    problem = design_from_dict(spec())
    assert problem.space.names == ("spring_stiffness", "force_scale", "law")
    assert problem.roads.labels == ("iso[0]", "iso[1]", "bump")
    assert [r.seed for r in problem.roads.roads[:2]] == [0, 1]  # common random numbers
    assert [o.name for o in problem.objectives] == [
        "worst_item_rms_acc:iso+1std",
        "worst_item_peak_acc:bump",
    ]
    assert [c.name for c in problem.constraints] == ["peak_damper_stroke", "lift_off", "static_sag"]


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        (
            {"variables": {"spring_rate": {"low": 1.0, "high": 2.0}}},
            "did you mean 'spring_stiffness'",
        ),
        ({"variables": {"force_scale": {"low": 2.0, "high": 1.0}}}, "low < high"),
        ({"variables": {"law": {"options": ["skyhok"]}}}, "did you mean 'skyhook'"),
        ({"variables": {"mounts": {"options": [{"corner_front": -1.0}]}}}, "corner_front"),
        (
            {"roads": [{"type": "bump", "heigth": 0.1}]},
            "unknown key .heigth. in \\[road\\]; did you mean .height.",
        ),
        ({"roads": [{"type": "bump", "seeds": 3}]}, "only for type = 'iso8608'"),
        ({"objectives": [{"metric": "grms"}]}, "valid names"),
        ({"objectives": [{"metric": "lift_off", "roads": "rough"}]}, "valid names: all, bump, iso"),
        ({"generations": 0}, "generations"),
        (  # the paper damper takes 0 .. 2 A: refused before the search, by its key
            {"variables": {"current": {"low": 0.0, "high": 16.0}}},
            "variables.current.high = 16.0 is not allowed: 0 .. 2 ",
        ),
        ({"generation": 3}, "unknown key 'generation'; did you mean 'generations'"),
        (
            {"constraints": {"stroke_limt": 0.05}},
            "unknown key 'stroke_limt' in \\[constraints\\]; did you mean 'stroke_limit'",
        ),
        (
            {"objectives": [{"metric": "lift_off", "kk": 1.0}]},
            "unknown key 'kk' in \\[objectives.0\\]; did you mean 'k'",
        ),
    ],
)
def test_bad_input_names_field_and_value(changes, match):
    with pytest.raises(InputError, match=match) as caught:
        design_from_dict(spec(**changes), source="d.toml")
    assert "d.toml" in str(caught.value)


def test_static_sag_is_weight_over_spring_rates():
    config = paper_configuration("A")
    mass = config.pallet.mass + sum(i.mass for i in config.cargo)
    # static deflection m g / (4 k): 25 kN/m secondary springs (paper Table 3), g_n
    assert static_sag(config) == pytest.approx(mass * 9.80665 / (4 * 25_000.0), rel=1e-12)


def test_generation_is_one_batch_equal_to_direct_runs():
    """Consistency: a design's metrics are those of its own truck run directly on the same
    roads; its static sag m g / (4 k) with m = 321 + 2300 kg (paper Table 3, layout A)."""
    problem = design_from_dict(spec())
    designs = [
        {"spring_stiffness": 30_000.0, "force_scale": 0.1, "law": "constant"},
        {"spring_stiffness": 50_000.0, "force_scale": 0.5, "law": "constant"},
    ]
    evaluations = problem.evaluate(designs, workers=1)
    roads = [ISO8608Road(seed=0), ISO8608Road(seed=1), BumpRoad(height=0.1)]
    for design, evaluation in zip(designs, evaluations, strict=True):
        base = paper_configuration("A")
        config = base.with_damper_force_scale(design["force_scale"]).with_(
            secondary=base.with_damper_force_scale(design["force_scale"]).secondary.with_(
                spring_stiffness=(design["spring_stiffness"],) * 4
            )
        )
        direct = simulate_batch(
            config, roads, 0.0, duration=1.0, sample_rate=200.0, channels="metrics", workers=1
        )
        worst = direct.data["rms_acc"].max("cargo_item").values
        np.testing.assert_allclose(evaluation.values["worst_item_rms_acc"], worst, rtol=1e-12)
        assert evaluation.static_sag == pytest.approx(
            2621.0 * 9.80665 / (4 * design["spring_stiffness"]), rel=1e-12
        )
    objective = problem.objectives[0]
    iso = evaluations[0].values["worst_item_rms_acc"][:2]
    # the objective's definition: mean + k std over the road's seeds, k = 1 in spec()
    assert objective.function(evaluations[0]) == pytest.approx(iso.mean() + iso.std())
    assert set(ROAD_METRICS) >= {"worst_item_rms_acc", "peak_damper_stroke", "lift_off"}


def test_shipped_example_is_valid():
    from pathlib import Path

    from cargoride.design.truck import load_design

    examples = Path(__file__).parents[1] / "examples"
    for path in sorted(examples.glob("design*.toml")):
        problem = load_design(path)
        assert problem.objectives and problem.roads.roads


def test_item_metrics_in_g_are_the_batch_item_metrics():
    """The g-based cargo objectives read the metrics-only batch's per-item values along each
    axis, the largest over the items: checked against numpy on the time histories of a batch
    of the same cases (``acc``, each item's acceleration along x, y, z [m/s^2]), peak |a| and
    RMS over every output sample over standard gravity g = 9.80665 m/s^2 (ISO 80000-3). Before,
    the test fed a synthetic Dataset to the code and compared it with itself."""
    config = paper_configuration("A")
    roads = [ISO8608Road(k=6.0, speed=15.0, seed=s) for s in (1, 2)]
    kwargs = {"duration": 1.0, "sample_rate": 200.0}
    metrics = simulate_batch(config, roads, [0.2, 1.0], channels="metrics", **kwargs).data
    histories = simulate_batch(config, roads, [0.2, 1.0], **kwargs).data
    acc = histories["acc"].transpose("case", "cargo_item", "axis", "time").values / 9.80665
    axes = list(histories["axis"].values)
    assert acc.shape[:3] == (2, 3, 3) and np.abs(acc).max() > 0.01  # items move
    for axis in "zxy":
        along = acc[:, :, axes.index(axis), :]
        expected = {
            "peak": np.abs(along).max(axis=2).max(axis=1),
            "rms": np.sqrt((along**2).mean(axis=2)).max(axis=1),
        }
        for kind, values in expected.items():
            got = ROAD_METRICS[f"worst_item_{kind}_g_{axis}"].of(metrics)
            np.testing.assert_allclose(got, values, rtol=1e-9, err_msg=f"{kind} {axis}")


def test_a_design_is_described_with_units_and_four_digits():
    from cargoride.design.truck import describe_design

    text = describe_design(
        {"force_scale": 0.12971234, "spring_stiffness": 42951.2888, "current": 1.4412}
    )
    assert text == "spring_stiffness = 42951 N/m, force_scale = 0.1297, current = 1.441 A"


def test_per_corner_spring_rates_reach_their_corners_and_exclude_the_common_rate():
    """A per-corner design variable sets that corner's spring alone (corner order fl, fr, rl,
    rr); its run equals the hand-built truck's (consistency); the static sag is m g / sum k."""
    variables = {
        "spring_stiffness_fl": {"low": 20_000.0, "high": 60_000.0},
        "spring_stiffness_rr": {"low": 20_000.0, "high": 60_000.0},
    }
    problem = design_from_dict(spec(variables=variables))
    design = {"spring_stiffness_fl": 22_000.0, "spring_stiffness_rr": 55_000.0}
    base = paper_configuration("A")
    _, k_fr, k_rl, _ = base.secondary.spring_stiffness
    rates = (22_000.0, k_fr, k_rl, 55_000.0)
    assert problem.configuration(design).secondary.spring_stiffness == rates
    (evaluation,) = problem.evaluate([design], workers=1)
    by_hand = base.with_(secondary=base.secondary.with_(spring_stiffness=rates))
    direct = simulate_batch(
        by_hand,
        [ISO8608Road(seed=0), ISO8608Road(seed=1), BumpRoad(height=0.1)],
        0.0,
        duration=1.0,
        sample_rate=200.0,
        channels="metrics",
        workers=1,
    )
    np.testing.assert_allclose(
        evaluation.values["worst_item_rms_acc"],
        direct.data["rms_acc"].max("cargo_item").values,
        rtol=1e-12,
    )
    mass = by_hand.pallet.mass + sum(i.mass for i in by_hand.cargo)
    assert evaluation.static_sag == pytest.approx(mass * 9.80665 / sum(rates), rel=1e-12)
    from cargoride.scenario import scenario_from_dict

    written = scenario_from_dict(problem.scenario_dict(design))  # what recommended.toml holds
    assert written.configuration().secondary.spring_stiffness == rates
    both = {**variables, "spring_stiffness": {"low": 20_000.0, "high": 60_000.0}}
    with pytest.raises(InputError, match="either spring_stiffness"):
        design_from_dict(spec(variables=both))
    with pytest.raises(InputError, match="did you mean 'spring_stiffness_fr' or 'spring_stiff"):
        design_from_dict(spec(variables={"spring_stiffness_fk": {"low": 1.0, "high": 2.0}}))


def _executor_designs():
    return [
        {"spring_stiffness": 30_000.0 + 2000.0 * i, "force_scale": 0.1 + 0.1 * i, "law": law}
        for i, law in enumerate(["constant", "skyhook", "constant"])
    ]


def _same_evaluations(left, right):
    for a, b in zip(left, right, strict=True):
        assert a.values.keys() == b.values.keys()
        for name in a.values:
            np.testing.assert_array_equal(a.values[name], b.values[name])
        assert a.static_sag == b.static_sag


def test_chunked_generation_on_an_executor_is_the_one_batch():
    """Consistency: a generation split into chunks (two per worker) gives every design bit for
    bit the numbers of the single batch: a case's run does not depend on its batch."""
    from cargoride.studies.executors import SerialExecutor

    problem = design_from_dict(spec())
    designs = _executor_designs()
    with SerialExecutor() as executor:
        _same_evaluations(
            problem.evaluate(designs, workers=1), problem.evaluate(designs, executor=executor)
        )


@pytest.mark.slow
def test_generation_on_a_dask_cluster_is_the_one_batch(dask_scheduler):
    """The same on a Dask cluster of two worker processes (the session's, conftest)."""
    from cargoride.studies.executors import make_executor

    problem = design_from_dict(spec())
    designs = _executor_designs()
    with make_executor("dask", scheduler=dask_scheduler) as executor:
        _same_evaluations(
            problem.evaluate(designs, workers=1), problem.evaluate(designs, executor=executor)
        )
