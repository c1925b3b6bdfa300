"""Output folders (issue 12, items 1-3): what ``--overwrite`` may replace, the staging swap that
keeps the previous result until the new one is complete, and the lock against a second writer.
``CARGORIDE_HYPOTHESIS_EXAMPLES`` sets the examples of the property (150 by default)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cargoride.errors import InputError
from cargoride.output_folder import MARKER, check_target, is_output, output_folder


@pytest.fixture
def home(tmp_path, monkeypatch) -> Path:
    """A home folder holding the working folder ``work`` with a scenario and a user folder."""
    home = tmp_path / "home"
    work = home / "work"
    (work / "mine").mkdir(parents=True)
    (work / "mine" / "notes.txt").write_text("the user's own file")
    (work / "s.toml").write_text("duration = 1.0\n")
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(work)
    return home


def previous_output(folder: Path, content: str = "old result") -> Path:
    with output_folder(folder, "test") as out:
        (out.path / "results.nc").write_text(content)
    return folder


@pytest.mark.parametrize(
    "name", ["", ".", "./", "..", "../..", "/", "~", "{home}", "{work}", "mine/.."]
)
def test_working_home_root_and_their_parents_are_refused_and_nothing_is_deleted(home, name):
    output = name.format(home=home, work=home / "work").replace("~", str(home))
    with pytest.raises(InputError, match="--output"):
        with output_folder(output, "test", overwrite=True):
            pytest.fail("entered")
    assert (home / "work" / "mine" / "notes.txt").read_text() == "the user's own file"
    assert (home / "work" / "s.toml").is_file()


def test_the_folder_of_an_input_file_and_its_parents_are_refused(home, tmp_path):
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    (inputs / "road.csv").write_text("0,0,0\n")
    for output in (inputs, tmp_path):
        with pytest.raises(InputError, match="the folder of the input"):
            check_target(output, overwrite=True, inputs=[inputs / "road.csv"])
    assert (inputs / "road.csv").is_file()


def test_overwrite_replaces_only_a_folder_cargoride_wrote(home):
    with pytest.raises(InputError, match="delete it yourself"):
        check_target("mine", overwrite=True)
    with pytest.raises(InputError, match="--overwrite"):
        check_target(previous_output(Path("out")))
    assert is_output(Path("out")) and not is_output(Path("mine"))
    assert check_target("out", overwrite=True) == (home / "work" / "out")


def test_a_folder_cargoride_did_not_write_is_never_offered_overwrite(home):
    """Without --overwrite, a folder of the user's own files must not be told that --overwrite
    would replace it: --overwrite refuses it too (a new user's trial, issue 12)."""
    with pytest.raises(InputError, match="delete it yourself") as refused:
        check_target("mine")
    assert "pass --overwrite" not in str(refused.value)
    assert (Path("mine") / "notes.txt").read_text() == "the user's own file"


def test_a_damaged_marker_is_not_taken_for_an_output(home):
    for text in ("", '{"format": "cargoride-outpu', "[1, 2]", '{"format": "other"}'):
        (Path("mine") / MARKER).write_text(text)
        assert not is_output(Path("mine"))


def test_a_replacement_is_swapped_in_only_when_complete(home):
    target = previous_output(Path("out"))
    with output_folder(target, "test", overwrite=True) as out:
        assert out.replacing and out.path != out.target
        (out.path / "results.nc").write_text("new result")
        assert (target / "results.nc").read_text() == "old result"
    assert (target / "results.nc").read_text() == "new result"
    assert sorted(p.name for p in Path.cwd().iterdir()) == ["mine", "out", "s.toml"]
    assert is_output(target)


@pytest.mark.parametrize("fault", [RuntimeError("failed"), KeyboardInterrupt()])
def test_a_failed_replacement_keeps_the_previous_result_and_its_own_partial_one(home, fault):
    target = previous_output(Path("out"))
    with pytest.raises(type(fault)):
        with output_folder(target, "test", overwrite=True) as out:
            (out.path / "results.partial.nc").write_text("partial")
            raise fault
    assert (target / "results.nc").read_text() == "old result"
    assert out.kept is not None and (out.kept / "results.partial.nc").read_text() == "partial"
    with pytest.raises(InputError), output_folder(target, "test", overwrite=True):
        raise InputError("current", 5.0, "0 .. 2 A")
    assert (target / "results.nc").read_text() == "old result"
    assert sorted(p.name for p in Path.cwd().iterdir()) == ["mine", "out", out.kept.name, "s.toml"]


def test_a_new_folder_keeps_a_failed_runs_partial_result_and_drops_an_empty_one(home):
    with pytest.raises(RuntimeError), output_folder("new", "test") as out:
        (out.path / "results.partial.nc").write_text("partial")
        raise RuntimeError("failed")
    assert out.path == out.target and (out.target / "results.partial.nc").is_file()
    with pytest.raises(InputError), output_folder("empty", "test"):
        raise InputError("duration", float("nan"), "a finite number > 0")
    assert not Path("empty").exists()


def test_resume_writes_into_the_folder_itself(home):
    target = previous_output(Path("study"))
    with output_folder(target, "test", resume=True) as out:
        assert out.path == target.resolve() and not out.replacing
        (out.path / "more.json").write_text("{}")
    assert sorted(p.name for p in target.iterdir()) == [MARKER, "more.json", "results.nc"]


def test_a_second_writer_is_refused_with_the_folder_and_the_process_named(home):
    with output_folder("out", "study sweep"):
        with pytest.raises(InputError) as refused, output_folder("out", "run", resume=True):
            pytest.fail("entered")
    message = str(refused.value)
    assert "out" in message and f"process {os.getpid()} (cargoride study sweep)" in message
    with output_folder("out", "run", resume=True):  # the lock went with its holder
        pass
    assert not list(Path.cwd().glob(".*lock"))


def test_an_unwritable_folder_is_refused_before_anything_runs():
    with pytest.raises(InputError, match="can be written"):
        with output_folder("/proc/cargoride-output", "test"):
            pytest.fail("entered")


EXAMPLES = int(os.environ.get("CARGORIDE_HYPOTHESIS_EXAMPLES", "150"))
SEGMENTS = ["", ".", "..", "mine", "out", "new", "s.toml", "~", "/", "sub", "[/b]", " "]


@settings(max_examples=EXAMPLES, deadline=None)
@given(
    parts=st.lists(st.sampled_from(SEGMENTS), min_size=1, max_size=4),
    absolute=st.booleans(),
    overwrite=st.booleans(),
    resume=st.booleans(),
)
def test_no_folder_argument_touches_a_file_cargoride_did_not_write(
    parts, absolute, overwrite, resume
):
    """Property: whatever ``-o`` is, the user's files, the input and the working folder stay,
    and a command either is refused (InputError) or ends with its result in a marked folder."""
    with tempfile.TemporaryDirectory() as root:
        home = Path(root, "home")
        work = home / "work"
        (work / "mine").mkdir(parents=True)
        (work / "mine" / "notes.txt").write_text("mine")
        (work / "s.toml").write_text("scenario")
        cwd, old_home = os.getcwd(), os.environ.get("HOME")
        os.chdir(work)
        os.environ["HOME"] = str(home)
        try:
            previous_output(work / "out")
            text = "/".join(parts).replace("~", str(home))
            output = str(work) + "/" + text if absolute else text
            try:
                with output_folder(
                    output, "test", overwrite=overwrite, resume=resume, inputs=["s.toml"]
                ) as out:
                    (out.path / "result.txt").write_text("new")
            except InputError:
                pass
            else:
                assert (out.target / "result.txt").read_text() == "new"
                assert is_output(out.target)
            assert (work / "mine" / "notes.txt").read_text() == "mine"
            assert (work / "s.toml").read_text() == "scenario"
            assert (work / "out" / "results.nc").is_file() or (
                work / "out" / "result.txt"
            ).is_file()
        finally:
            os.chdir(cwd)
            if old_home is None:
                del os.environ["HOME"]
            else:
                os.environ["HOME"] = old_home
