"""Issue 12's hostile-input set, run as a hostile user would (docs/reliability.md, "the hostile
set"): each input is one ``cargoride`` command in a fresh folder, judged by its exit code, the
absence of a traceback, what it must say, and (where a previous result is there) that the
previous result is kept byte for byte. Prints one JSON line per input, then the counts by class.

    python tools/hostile.py [--src SOURCE_FOLDER] [--only TEXT] [-o results.jsonl]

``--src`` runs another checkout's ``src`` (the code before a fix: before/after counts); the
default is the cargoride this Python imports. About 10 minutes on 2 shared cores. On code
before the issue-12 fixes the 1e9-seed sweep allocates until the system kills it.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

PY = sys.executable
BUMP = 'name = "b"\nduration = 0.2\nsample_rate = 100.0\n[road]\ntype = "bump"\n'
LONG = (
    'name = "long"\nduration = 20000.0\nsample_rate = 10.0\ncurrent = 0.5\n'
    'road = { type = "harmonic", height = 0.01, wavelength = 1.0, speed = 20.0 }\n'
)
SWEEP = (
    '[base]\nduration = 0.2\nsample_rate = 100.0\nroad = { type = "bump" }\n'
    '[[axis]]\nname = "current"\nfield = "current"\nvalues = [0.0, 1.0, 2.0]\n'
)
LONG_SWEEP = (
    "[base]\nduration = 1500.0\nsample_rate = 10.0\n"
    'road = { type = "harmonic", height = 0.01, wavelength = 1.0, speed = 20.0 }\n'
    '[[axis]]\nname = "current"\nfield = "current"\nvalues = [0.0, 0.4, 0.8, 1.2, 1.6, 2.0]\n'
)
LIMITED = textwrap.dedent("""\
    import resource, signal, sys
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (50 * 1024, 50 * 1024))
    from cargoride.cli import app
    sys.argv = ["cargoride", *sys.argv[1:]]
    app()
""")
# Ctrl-C's usual meaning for a child of a non-interactive shell (which inherits SIGINT ignored)
WITH_SIGINT = (
    "import runpy, signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "runpy.run_module('cargoride.cli', run_name='__main__', alter_sys=True)"
)
ROWS = "\n".join(f"{i * 500},5,5" for i in range(120))


@dataclass
class Input:
    """One hostile input: the files it needs, the command, the exit codes that are right."""

    kind: str
    name: str
    args: list[str] | Callable[[Path], list[str]]
    codes: set[int]
    files: dict[str, str | tuple[str]] = field(default_factory=dict)
    says: str | None = None  # text the output must hold
    check: Callable[[Path, str], bool] | None = None
    previous: bool = False  # a finished result in out/ first: it must be kept
    limited: bool = False  # a 50 kB file size limit (a full disk)
    interrupt: str | None = None  # SIGINT once this glob exists (then 4 s)


def inputs(damper: str) -> list[Input]:
    run = ["run", "s.toml", "-o", "out"]
    out: list[Input] = []
    add = out.append

    # -- output folders (data loss) --------------------------------------------------------
    for target in ["", ".", "..", "/", str(Path.home()), "sub/.."]:
        add(
            Input(
                "output folder",
                f"run -o {target!r} --overwrite",
                ["run", "s.toml", "-o", target, "--overwrite"],
                {2},
                {"s.toml": BUMP},
                check=lambda f, o: (f / "s.toml").exists() and (f / "keep.txt").exists(),
            )
        )
        add(
            Input(
                "output folder",
                f"sweep -o {target!r} --overwrite",
                ["study", "sweep", "w.toml", "-o", target, "--overwrite", "--serial"],
                {2},
                {"w.toml": SWEEP},
                check=lambda f, o: (f / "keep.txt").exists(),
            )
        )
    add(
        Input(
            "output folder",
            "-o the scenario's own folder",
            ["run", "in/s.toml", "-o", "in", "--overwrite"],
            {2},
            {"in/s.toml": BUMP},
            check=lambda f, o: (f / "in" / "s.toml").exists(),
        )
    )
    add(
        Input(
            "output folder",
            "-o a folder that is not cargoride's, --overwrite",
            ["run", "s.toml", "-o", "mine", "--overwrite"],
            {2},
            {"s.toml": BUMP, "mine/thesis.tex": "x"},
            check=lambda f, o: (f / "mine" / "thesis.tex").exists(),
        )
    )
    add(
        Input(
            "output folder", "-o a file", ["run", "s.toml", "-o", "s.toml"], {2}, {"s.toml": BUMP}
        )
    )
    add(
        Input(
            "output folder",
            "-o an existing result without --overwrite",
            run,
            {2},
            {"s.toml": BUMP},
            previous=True,
            says="--overwrite",
        )
    )
    add(
        Input(
            "output folder",
            "-o /proc/x (cannot be made)",
            ["run", "s.toml", "-o", "/proc/x"],
            {2},
            {"s.toml": BUMP},
        )
    )
    measured = BUMP.replace('type = "bump"', 'type = "measured"\nfile = "r.csv"')
    for name, body in [
        ("current = 5.0", "current = 5.0\n" + BUMP),
        ("duration = nan", BUMP.replace("duration = 0.2", "duration = nan")),
        ("measured road shorter than the run", measured.replace("0.2", "99.0")),
        ("road height = nan", BUMP + "height = nan\n"),
        ("solver.rtol = 0", BUMP + "[solver]\nrtol = 0.0\n"),
    ]:
        add(
            Input(
                "bad input onto a previous result",
                f"{name} --overwrite",
                [*run, "--overwrite"],
                {2},
                {"s.toml": body, "r.csv": "distance [m],left [m],right [m]\n0,0,0\n1,0,0\n"},
                previous=True,
            )
        )

    # -- scenario values ---------------------------------------------------------------------
    values = {
        "current": ["5.0", "nan", "inf", "-1.0", "true", '"a"', "[1.0, 2.0]", "1e300"],
        "duration": ["0.0", "-1.0", "nan", "inf", "1e12", '"x"', "true"],
        "sample_rate": ["0.0", "-5.0", "nan", "1e9", "true"],
    }
    for key, bad in values.items():
        for value in bad:
            text = re.sub(rf"^{key} = .*\n", "", BUMP, flags=re.MULTILINE)
            add(
                Input(
                    "scenario value",
                    f"{key} = {value}",
                    run,
                    {2},
                    {"s.toml": f"{key} = {value}\n" + text},
                )
            )
    for name, road in [
        ("road type bumpp", 'type = "bumpp"'),
        ("bump height = -0.1", 'type = "bump"\nheight = -0.1'),
        ("bump height = inf", 'type = "bump"\nheight = inf'),
        ("bump length = 0", 'type = "bump"\nlength = 0.0'),
        ("ISO class Q", 'type = "iso8608"\nclass = "Q"'),
        ("ISO k and class", 'type = "iso8608"\nk = 5\nclass = "C"'),
        ("ISO seed = -1", 'type = "iso8608"\nseed = -1'),
        ("ISO seed = true", 'type = "iso8608"\nseed = true'),
        ("ISO speed = 0", 'type = "iso8608"\nspeed = 0.0'),
        ("harmonic wavelength = -1", 'type = "harmonic"\nwavelength = -1.0'),
    ]:
        add(Input("road", name, run, {2}, {"s.toml": BUMP.replace('type = "bump"', road)}))
    for name, text in [
        ("max_steps = 0", "[solver]\nmax_steps = 0\n"),
        ("max_steps = -5", "[solver]\nmax_steps = -5\n"),
        ("max_steps = 1.5", "[solver]\nmax_steps = 1.5\n"),
        ("max_steps with scipy", '[solver]\nmethod = "scipy-RK45"\nmax_steps = 10\n'),
        ("solver.method = rk4", '[solver]\nmethod = "rk4"\n'),
        ("rtol = -1", "[solver]\nrtol = -1.0\n"),
        ("rtol = nan", "[solver]\nrtol = nan\n"),
        ("control law misspelt", '[control]\nlaw = "skyhok"\n'),
        ("control rate = 0", '[control]\nlaw = "skyhook"\nrate = 0.0\n'),
        ("vehicle preset misspelt", '[vehicle]\npreset = "paper-protoype"\n'),
        ("layout D", '[vehicle]\nlayout = "D"\n'),
        ("geometry misspelt", '[vehicle]\ngeometry = "layot"\n'),
        ("negative cargo mass", '[vehicle]\ncargo = [{ name = "a", mass = -5.0 }]\n'),
        (
            "cargo item outside the pallet",
            '[vehicle]\ncargo = [{ name = "a", mass = 5.0, x = 9.0 }]\n',
        ),
        ("truck override misspelt", "[vehicle]\ntruck = { wheel_mas = 3.0 }\n"),
        ("subnormal spring, run", "[vehicle]\nsecondary = { spring_stiffness = 1e-310 }\n"),
        ("damper preset misspelt", '[damper]\npreset = "spencer197"\n'),
        ("damper file missing", '[damper]\nfile = "nope.toml"\n'),
        ("damper.parameters laws = x", '[damper]\nparameters = { laws = "x" }\n'),
        (
            "override max_input 1e308, current 1e300",
            "[damper]\noverrides = { max_input = 1e308 }\n",
        ),
        ("cargo profile misspelt", '[cargo]\nprofile = "astm-trck"\n'),
    ]:
        body = ("current = 1e300\n" if "1e300" in name else "") + BUMP + text
        add(
            Input(
                "scenario value",
                name,
                run,
                {2},
                {"s.toml": body},
                says="did you mean" if "misspelt" in name else None,
            )
        )
    for name, text, hint in [
        ("misspelt top key", "duraton = 1.0\n", "unknown key 'duraton'; did you mean 'duration'"),
        ("misspelt road key", "", "unknown key 'lenght' in [road]; did you mean 'length'"),
    ]:
        body = text + BUMP if text else BUMP + "lenght = 3.0\n"
        add(Input("messages", name, run, {2}, {"s.toml": body}, says=hint))
    add(
        Input(
            "messages",
            "no lift-off printed as none",
            run,
            {0},
            {"s.toml": BUMP},
            check=lambda f, o: (
                "lift_off_time_fl" in o and "nan" not in o.split("lift_off_time_fl")[1][:30]
            ),
        )
    )
    add(
        Input(
            "messages",
            "help not cut at 'Figs.'",
            ["study", "--help"],
            {0},
            says="Figs. 2, 7-11, compared",
        )
    )

    # -- files -------------------------------------------------------------------------------
    deep = "x = " + "[" * 5000 + "]" * 5000 + "\n"
    for name, files in [
        ("scenario missing", {}),
        ("scenario is a folder", {"s.toml/x": ""}),
        ("scenario binary", {"s.toml": "\x00\xff\xfe junk"}),
        ("scenario invalid TOML", {"s.toml": "duration = = 1\n"}),
        ("scenario nested 5000 deep", {"s.toml": deep}),
        (
            "road CSV missing",
            {"s.toml": BUMP.replace('type = "bump"', 'type = "measured"\nfile = "r.csv"')},
        ),
        (
            "road CSV with NaN",
            {
                "s.toml": BUMP.replace('type = "bump"', 'type = "measured"\nfile = "r.csv"'),
                "r.csv": "distance [m],left [m],right [m]\n0,0,0\n1,nan,0\n2,0,0\n",
            },
        ),
        (
            "road CSV, text cells",
            {
                "s.toml": BUMP.replace('type = "bump"', 'type = "measured"\nfile = "r.csv"'),
                "r.csv": "distance,left,right\n0,a,b\n",
            },
        ),
        (
            "road CSV in inches",
            {
                "s.toml": BUMP.replace('type = "bump"', 'type = "measured"\nfile = "r.csv"'),
                "r.csv": "distance [in],left [in],right [in]\n" + ROWS,
            },
        ),
        (
            "road symlink loop",
            {
                "s.toml": BUMP.replace('type = "bump"', 'type = "measured"\nfile = "a.csv"'),
                "a.csv": ("b.csv",),
                "b.csv": ("a.csv",),
            },
        ),
    ]:
        add(Input("files", name, run, {2}, files))  # type: ignore[arg-type]
    add(
        Input(
            "files",
            "scenario empty: every key has its default, the default scenario runs",
            run,
            {0},
            {"s.toml": ""},
        )
    )
    add(
        Input(
            "files",
            "road CSV in mm read as mm",
            run,
            {0},
            {
                "s.toml": BUMP.replace('type = "bump"', 'type = "measured"\nfile = "r.csv"'),
                "r.csv": "distance [mm],left [mm],right [mm]\n" + ROWS,
            },
            check=lambda f, o: _peak(f / "out" / "results.nc", "road_height") < 0.1,
        )
    )
    add(
        Input(
            "files",
            "damper file nested 5000 deep",
            ["damper", "test", "-d", "d.toml", "-o", "out"],
            {2},
            {"d.toml": deep},
        )
    )
    add(
        Input(
            "files",
            "sweep nested 5000 deep",
            ["study", "sweep", "w.toml", "-o", "out"],
            {2},
            {"w.toml": deep},
        )
    )

    # -- user strings reaching the console and the plots -------------------------------------
    for name, text in [
        ("[/bold] x", "[/bold] x"),
        ("$x^$", "$x^$"),
        ("emoji code", ":smile:"),
        ("[red]", "[red]unclosed"),
    ]:
        add(
            Input(
                "user strings",
                f"scenario name {name}",
                run,
                {0},
                {"s.toml": BUMP.replace('"b"', json.dumps(text))},
                check=lambda f, o: (f / "out" / "time_history.png").exists(),
            )
        )
    add(
        Input(
            "user strings",
            "-o 'out/[/b]res'",
            ["run", "s.toml", "-o", "out/[/b]res"],
            {0},
            {"s.toml": BUMP},
        )
    )
    add(
        Input(
            "user strings",
            "sweep name [/bold]",
            ["study", "sweep", "w.toml", "-o", "out", "--serial", "--no-progress"],
            {0},
            {"w.toml": 'name = "[/bold] $x$"\n' + SWEEP},
        )
    )

    # -- dampers -----------------------------------------------------------------------------
    for name, old, new in [
        ("A = 1e308", "A = 301.0", "A = 1e308"),
        ("n = 1e308", "n = 2.0", "n = 1e308"),
        ("n = 0.5", "n = 2.0", "n = 0.5"),
        ("A = nan", "A = 301.0", "A = nan"),
        ("misspelt key", "A = 301.0", "A = 301.0\nstroek = 1.0"),
    ]:
        add(
            Input(
                "damper",
                f"damper file {name}",
                ["damper", "test", "-d", "d.toml", "-o", "out"],
                {2},
                {"d.toml": damper.replace(old, new)},
            )
        )
    for name, args in [
        ("test --delay 1e9", ["damper", "test", "-o", "out", "--delay", "1e9"]),
        ("test --cycles 1e12", ["damper", "test", "-o", "out", "--cycles", "1e12"]),
        ("test --cycles 1", ["damper", "test", "-o", "out", "--cycles", "1"]),
        (
            "test --prefix ../../escaped",
            ["damper", "test", "-o", "a/b/out", "--prefix", "../../escaped"],
        ),
        ("test --frequencies x", ["damper", "test", "-o", "out", "--frequencies", "x"]),
        ("test --currents nan", ["damper", "test", "-o", "out", "--currents", "nan"]),
        ("design --preset misspelt", ["damper", "design", "--preset", "paper-referense"]),
        ("fit a missing folder", ["damper", "fit", "nope", "-o", "d.toml"]),
    ]:
        add(Input("damper", name, args, {2}, check=lambda f, o: not list(f.rglob("escaped*"))))

    # -- sweeps ------------------------------------------------------------------------------
    sweep = ["study", "sweep", "w.toml", "-o", "out", "--serial", "--no-progress"]
    for name, text in [
        (
            "range of 1e9 seeds",
            '[base]\nroad = { type = "iso8608", class = "C" }\n[[axis]]\n'
            'name = "seed"\nfield = "road.seed"\n'
            "range = { start = 0, stop = 1000000000 }\n",
        ),
        (
            "range step 0",
            SWEEP.replace("values = [0.0, 1.0, 2.0]", "range = { start = 0, stop = 2, step = 0 }"),
        ),
        (
            "linspace to inf",
            SWEEP.replace("values = [0.0, 1.0, 2.0]", "linspace = { start = 0.0, stop = inf }"),
        ),
        ("empty values", SWEEP.replace("[0.0, 1.0, 2.0]", "[]")),
        ("axis named status", SWEEP.replace('name = "current"', 'name = "status"')),
        ("misspelt axis key", SWEEP.replace("values =", "valuse =")),
        ("no axis", "[base]\nduration = 0.2\n"),
        (
            "base scenario missing",
            'scenario = "nope.toml"\n' + SWEEP.split("[base]")[0] + SWEEP.split("}\n", 1)[1],
        ),
        (
            "range start = true",
            SWEEP.replace("values = [0.0, 1.0, 2.0]", "range = { start = true, stop = 2 }"),
        ),
    ]:
        add(
            Input(
                "sweep",
                name,
                sweep,
                {2},
                {"w.toml": text},
                says="did you mean" if "misspelt" in name else None,
            )
        )
    add(
        Input(
            "sweep",
            "a current out of range: that case is recorded as failed, the others run",
            sweep,
            {0},
            {"w.toml": SWEEP.replace("2.0]", "9.0]")},
            says="0 resumed, 1 failed",
        )
    )
    add(
        Input(
            "sweep",
            "damaged case files on --resume",
            _resume_damaged,
            {0},
            {"w.toml": SWEEP},
            says="3 run, 0 resumed",
        )
    )

    # -- faults ------------------------------------------------------------------------------
    add(
        Input(
            "faults",
            "disk full while writing results.nc",
            ["run", "s.toml", "-o", "out"],
            {1},
            {"s.toml": BUMP.replace("0.2", "2.0").replace("100.0", "1000.0")},
            says="could not be written",
            limited=True,
        )
    )
    add(
        Input(
            "faults",
            "disk full onto a previous result",
            ["run", "s.toml", "-o", "out", "--overwrite"],
            {1},
            {"s.toml": BUMP.replace("0.2", "2.0").replace("100.0", "1000.0")},
            previous=True,
            limited=True,
        )
    )
    add(
        Input(
            "faults",
            "Ctrl-C during a long run",
            ["run", "s.toml", "-o", "out", "--no-plots"],
            {130},
            {"s.toml": LONG},
            says="results.partial.nc",
            interrupt="out/.cargoride-output.json",
            check=lambda f, o: (f / "out" / "results.partial.nc").exists(),
        )
    )
    add(
        Input(
            "faults",
            "Ctrl-C during a long serial study",
            ["study", "sweep", "w.toml", "-o", "out", "--serial", "--no-progress"],
            {130},
            {"w.toml": LONG_SWEEP},
            says="--resume",
            interrupt="out/cases/*.json",
        )
    )
    add(
        Input(
            "faults",
            "Ctrl-C during a long run onto a previous result",
            ["run", "s.toml", "-o", "out", "--no-plots", "--overwrite"],
            {130},
            {"s.toml": LONG},
            previous=True,
            interrupt="out.incomplete-*/.cargoride-output.json",
        )
    )
    add(
        Input(
            "model",
            "ISO road rolls the pallet 0.2 rad: warned",
            run,
            {0},
            {"s.toml": 'duration = 10.0\nsample_rate = 200.0\n[road]\ntype = "iso8608"\n'},
            says="small-angle",
        )
    )
    return out


def _peak(path: Path, name: str) -> float:
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as data:
        return float(abs(data[name]).max())


def _resume_damaged(folder: Path) -> list[str]:
    cli(folder, ["study", "sweep", "w.toml", "-o", "out", "--serial", "--no-progress"])
    files = sorted((folder / "out" / "cases").glob("*.json"))
    for path, text in zip(files, ['{"id": "trunc', "", "[1,2]"], strict=True):
        path.write_text(text)
    return ["study", "sweep", "w.toml", "-o", "out", "--serial", "--no-progress", "--resume"]


ENV: dict[str, str] = {}


def cli(
    folder: Path, args: list[str], limited: bool = False, interrupt: str | None = None
) -> tuple[int, str]:
    head = [PY, "limited.py"] if limited else [PY, "-c", WITH_SIGINT]
    process = subprocess.Popen(
        [*head, *args],
        cwd=folder,
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    if interrupt is not None:
        deadline = time.monotonic() + 300
        while not list(folder.glob(interrupt)) and process.poll() is None:
            if time.monotonic() > deadline:
                break
            time.sleep(0.05)
        time.sleep(4.0)
        process.send_signal(signal.SIGINT)
    try:
        out, _ = process.communicate(timeout=600)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        out, _ = process.communicate()
        return -1, out + " (timed out)"
    return process.returncode, out


def digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def judge(item: Input, previous: Path) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name) / "work"
        (folder / "sub").mkdir(parents=True)
        (folder / "keep.txt").write_text("the user's file")
        (folder / "limited.py").write_text(LIMITED)
        for rel, text in item.files.items():
            if isinstance(text, tuple):  # a symbolic link
                (folder / rel).symlink_to(folder / text[0])
            else:
                (folder / rel).parent.mkdir(parents=True, exist_ok=True)
                (folder / rel).write_text(text)
        before = None
        if item.previous:
            shutil.copytree(previous, folder / "out")
            before = digest(folder / "out")
        args = item.args(folder) if callable(item.args) else item.args
        start = time.perf_counter()
        code, out = cli(folder, args, item.limited, item.interrupt)
        reasons = []
        if code not in item.codes:
            reasons.append(f"exit {code}, expected {sorted(item.codes)}")
        if "Traceback" in out:
            reasons.append("traceback")
        if item.says is not None and item.says not in " ".join(out.split()):
            reasons.append(f"does not say {item.says!r}")
        if item.check is not None:
            try:
                if not item.check(folder, out):
                    reasons.append("check failed")
            except Exception as error:  # noqa: BLE001 - a check that cannot run fails
                reasons.append(f"check failed ({type(error).__name__})")
        if before is not None and digest(folder / "out") != before:
            reasons.append("previous result changed")
        return {
            "kind": item.kind,
            "input": item.name,
            "code": code,
            "ok": not reasons,
            "why": "; ".join(reasons),
            "seconds": round(time.perf_counter() - start, 1),
            "tail": " ".join(out.split())[-200:],
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--src", help="the src folder to run (default: this cargoride)")
    parser.add_argument("--only", help="run the inputs whose name holds this text")
    parser.add_argument("-o", "--output", type=Path, help="also write the JSON lines here")
    options = parser.parse_args()
    if options.src:
        src = str(Path(options.src).resolve())
    else:
        import cargoride

        src = str(Path(cargoride.__file__).resolve().parents[1])
    ENV.update(os.environ, PYTHONPATH=src)
    damper = subprocess.run(
        [
            PY,
            "-c",
            "import tomli_w; from cargoride.damper.io import damper_to_dict; "
            "from cargoride.presets.paper_damper import paper_reference_damper as p; "
            "print(tomli_w.dumps(damper_to_dict(p())))",
        ],
        env=ENV,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    with tempfile.TemporaryDirectory() as name:
        made = Path(name)
        (made / "s.toml").write_text(BUMP.replace("0.2", "2.0").replace("100.0", "1000.0"))
        code, out = cli(made, ["run", "s.toml", "-o", "out"])
        assert code == 0, out
        results = []
        sink = options.output.open("w") if options.output else None
        for item in inputs(damper):
            if options.only and options.only not in item.name:
                continue
            result = judge(item, made / "out")
            results.append(result)
            line = json.dumps(result)
            print(line, flush=True)
            if sink:
                sink.write(line + "\n")
    by_kind: Counter[str] = Counter()
    ok_kind: Counter[str] = Counter()
    for r in results:
        by_kind[r["kind"]] += 1
        ok_kind[r["kind"]] += r["ok"]
    summary = {
        "total": len(results),
        "ok": sum(ok_kind.values()),
        "by_kind": {k: f"{ok_kind[k]}/{n}" for k, n in by_kind.items()},
    }
    print(json.dumps(summary))
    if sink:
        sink.write(json.dumps(summary) + "\n")
        sink.close()


if __name__ == "__main__":
    main()
