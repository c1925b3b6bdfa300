"""Damper TOML files: round trip, inline laws, strict keys with suggestions."""

import tomllib

import pytest

from cargoride.damper.io import damper_from_dict, damper_to_dict, load_damper, save_damper
from cargoride.damper.spencer import CurrentLaw, SpencerDamper
from cargoride.errors import InputError, UnknownNameError
from cargoride.presets.paper_damper import paper_prototype_damper, paper_reference_damper
from cargoride.presets.spencer1997 import spencer1997


@pytest.mark.parametrize("make", [paper_reference_damper, paper_prototype_damper, spencer1997])
def test_round_trip_is_exact(tmp_path, make):
    damper = make()
    path = save_damper(damper, tmp_path / "damper.toml")
    assert load_damper(path) == damper


def test_laws_are_inline_tables(tmp_path):
    path = save_damper(paper_reference_damper(), tmp_path / "d.toml")
    text = path.read_text()
    assert 'alpha = { kind = "exponential", coefficients = [' in text
    assert "k0 = " in text
    data = tomllib.loads(text)
    assert data["laws"]["c0"]["kind"] == "polynomial"
    assert data["format"] == "cargoride-damper"


def _data():
    return damper_to_dict(paper_reference_damper())


def test_unknown_top_key_suggests_close_match():
    data = _data()
    data["strok"] = 0.1
    with pytest.raises(UnknownNameError, match="strok.*did you mean 'stroke'") as info:
        damper_from_dict(data, "my.toml")
    assert "my.toml" in str(info.value)


def test_unknown_law_name_and_law_key(tmp_path):
    data = _data()
    data["laws"]["alhpa"] = data["laws"].pop("alpha")
    with pytest.raises(UnknownNameError, match="alhpa.*'alpha'"):
        damper_from_dict(data)
    data = _data()
    data["laws"]["c0"] = {"kind": "polynomial", "coeficients": [1.0]}
    with pytest.raises(UnknownNameError, match="coeficients.*'coefficients'"):
        damper_from_dict(data)
    data = _data()
    data["laws"]["c0"] = {"kind": "exponentail", "coefficients": [1.0, 1.0, 1.0]}
    with pytest.raises(UnknownNameError, match="exponentail.*'exponential'"):
        damper_from_dict(data)


def test_missing_law_and_bad_values_name_the_file(tmp_path):
    data = _data()
    del data["laws"]["c1"]
    with pytest.raises(InputError, match="laws.c1"):
        damper_from_dict(data, "file.toml")
    path = tmp_path / "bad.toml"
    path.write_text(
        save_damper(paper_reference_damper(), tmp_path / "ok.toml").read_text() + "c0x = 1.0\n"
    )
    with pytest.raises(UnknownNameError, match=r"bad.toml.*c0x.*did you mean 'c0'"):
        load_damper(path)
    data = _data()
    data["laws"]["c0"] = -5.0
    with pytest.raises(InputError, match=r"file.toml.*damper c0") as info:
        damper_from_dict(data, "file.toml")
    assert info.value.source == "file.toml"
    data = _data()
    data["n"] = "two"
    with pytest.raises(InputError, match="n = 'two'.*a number"):
        damper_from_dict(data)


def test_invalid_toml_and_missing_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("kind = \n")
    with pytest.raises(InputError, match="valid TOML"):
        load_damper(path)
    with pytest.raises(InputError, match="readable file"):
        load_damper(tmp_path / "nowhere.toml")


def test_dashpot_needs_only_c0(tmp_path):
    path = tmp_path / "dashpot.toml"
    path.write_text('kind = "dashpot"\n[laws]\nc0 = 1500.0\n')
    damper = load_damper(path)
    assert damper.kind == "dashpot"
    assert damper.c0 == CurrentLaw.constant(1500.0)
    assert isinstance(damper, SpencerDamper)
