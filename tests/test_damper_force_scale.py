"""The damper force scale (``SpencerDamper.force_scaled``, ``[damper] force_scale``).

Spencer et al. (1997), eqs. 2-4: ``y_dot = (alpha z + c0 x_dot + k0 (x - y)) / (c0 + c1)`` and
``z_dot`` do not depend on a common factor of alpha, c0, c1 and k0, and
``F = c1 y_dot + k1 (x - x0)`` is linear in c1 and k1: scaling all five by s scales the force
history of any motion by s exactly (to rounding)."""

from __future__ import annotations

import numpy as np
import pytest

from cargoride.damper.spencer import CurrentLaw, force_history
from cargoride.errors import InputError
from cargoride.presets.registry import damper_preset
from cargoride.scenario import scenario_from_dict


@pytest.mark.parametrize("preset", ["paper-prototype", "spencer1997"])
@pytest.mark.parametrize("scale", [0.1, 0.37, 4.0])
def test_force_history_scales_exactly(preset, scale):
    damper = damper_preset(preset)
    t = np.linspace(0.0, 1.0, 2001)
    x = 0.01 * np.sin(2 * np.pi * 2.5 * t) + 0.004 * np.sin(2 * np.pi * 7.0 * t)
    v = 0.01 * 2 * np.pi * 2.5 * np.cos(2 * np.pi * 2.5 * t) + 0.004 * 2 * np.pi * 7.0 * np.cos(
        2 * np.pi * 7.0 * t
    )
    current = np.linspace(0.0, damper.max_input, t.size)
    # 40 RK4 substeps keep the Bouc-Wen rate (about 3e4 1/s when z saturates) well inside
    # RK4's stability region, where rounding differences are not amplified
    base = force_history(damper, t, x, v, current, substeps=40)
    scaled = force_history(damper.force_scaled(scale), t, x, v, current, substeps=40)
    np.testing.assert_allclose(scaled, scale * base, rtol=1e-9, atol=1e-9 * np.abs(base).max())


def test_exponential_law_keeps_its_rate():
    """A law scaled by s is s times the law at every current (the rate 1.9 1/A is kept)."""
    law = CurrentLaw("exponential", (2.0e5, 2.5e5, 1.9))
    scaled = law.scaled(0.2)
    current = np.linspace(0.0, 2.0, 9)
    np.testing.assert_allclose(scaled(current), 0.2 * law(current), rtol=1e-14)


def test_scale_one_is_the_same_damper():
    damper = damper_preset("paper-prototype")
    assert damper.force_scaled(1.0) is damper


def test_scenario_key_scales_every_damper():
    """c0 and alpha scale by the key's 0.1, gamma (a Bouc-Wen shape parameter of Spencer et
    al. 1997) does not: the scaling of the module doc."""
    plain = scenario_from_dict({"road": {"type": "bump"}}).configuration()
    scaled = scenario_from_dict(
        {"road": {"type": "bump"}, "damper": {"force_scale": 0.1}}
    ).configuration()
    for a, b in zip(plain.secondary.dampers, scaled.secondary.dampers, strict=True):
        assert float(b.c0(1.0)) == pytest.approx(0.1 * float(a.c0(1.0)), rel=1e-15)
        assert float(b.alpha(1.0)) == pytest.approx(0.1 * float(a.alpha(1.0)), rel=1e-15)
        assert float(b.gamma(1.0)) == float(a.gamma(1.0))
        assert "force scaled by 0.1" in b.provenance
    assert scaled == plain.with_damper_force_scale(0.1)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), 1e4])
def test_bad_scale_is_refused_with_the_key(bad):
    with pytest.raises(InputError, match=r"damper\.force_scale = .* is not allowed: Input"):
        scenario_from_dict({"road": {"type": "bump"}, "damper": {"force_scale": bad}})


def test_record_of_a_file_damper_keeps_its_scale_and_overrides(tmp_path):
    """A result's stored scenario (``Scenario.resolved``) replaces a damper file by its
    parameters: read back, it is the same scaled damper (overrides first, then the scale, as
    the scenario reader applies them), not the file's damper at scale 1."""
    from cargoride.damper.io import save_damper

    save_damper(damper_preset("paper-prototype"), tmp_path / "damper.toml")
    data = {
        "road": {"type": "bump"},
        "damper": {
            "file": "damper.toml",
            "force_scale": 0.1,
            "overrides": {"eta": 50.0, "k1": 1000.0},
        },
    }
    scenario = scenario_from_dict(data, "s.toml", str(tmp_path))
    again = scenario_from_dict(scenario.resolved(), "record", str(tmp_path))
    assert again.configuration() == scenario.configuration()
    (damper, *_) = again.configuration().secondary.dampers
    expected = damper_preset("paper-prototype").with_(eta=50.0, k1=1000.0).force_scaled(0.1)
    assert float(damper.alpha(1.0)) == pytest.approx(float(expected.alpha(1.0)), rel=1e-15)
    # k1 = 1000 N/m override times the scale 0.1; eta, the coil filter, is not one of the five
    # scaled parameters (module doc)
    assert damper.eta == 50.0 and damper.k1 == pytest.approx(100.0, rel=1e-15)
