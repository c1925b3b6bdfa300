"""Issue 12's hostile inputs outside the output folders, run as a user would (docs/reliability.md
section 8): one ``cargoride`` command per class in a fresh folder, each judged by its exit code,
the absence of a traceback and what it must (not) write. Prints one JSON line per input and the
count that behaved as documented.

    python tests/hostile_inputs.py [SOURCE_FOLDER]   # default: the cargoride this imports

Not collected by pytest (the same faults are tested one by one in tests/test_reliability_*.py).
On code before the fixes, the 1e9-seed sweep allocates until the system kills it (gigabytes).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import cargoride

SRC = sys.argv[1] if len(sys.argv) > 1 else str(Path(cargoride.__file__).resolve().parents[1])
PY = sys.executable
ENV = os.environ | {"PYTHONPATH": SRC}
BUMP = 'name = "b"\nduration = 0.2\nsample_rate = 100.0\n[road]\ntype = "bump"\n'
LIMITED = textwrap.dedent("""\
    import resource, signal, sys
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (50 * 1024, 50 * 1024))
    from cargoride.cli import app
    sys.argv = ["cargoride", *sys.argv[1:]]
    app()
""")


def cli(folder, *args, limited=False):
    head = [PY, "limited.py"] if limited else [PY, "-m", "cargoride.cli"]
    r = subprocess.run(
        [*head, *args], cwd=folder, env=ENV, capture_output=True, text=True, timeout=600
    )
    return r.returncode, r.stdout + r.stderr


def case(name, files, args, ok_codes, check=None, limited=False):
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        (folder / "limited.py").write_text(LIMITED)
        for rel, text in files.items():
            if isinstance(text, tuple):  # symlink
                (folder / rel).symlink_to(folder / text[0])
            else:
                (folder / rel).parent.mkdir(parents=True, exist_ok=True)
                (folder / rel).write_text(text)
        if callable(args):
            args = args(folder)
        code, out = cli(folder, *args, limited=limited) if args else (0, "")
        good = code in ok_codes and "Traceback" not in out and (check is None or check(folder, out))
        return {"case": name, "code": code, "ok": bool(good), "tail": " ".join(out.split())[-160:]}


def deep(n):
    return "x = " + "[" * n + "]" * n + "\n"


DAMPER = subprocess.run(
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
).stdout
rows = "\n".join(f"{d * 1000},5,5" for d in [i * 0.5 for i in range(120)])
SWEEP = (
    '[base]\nduration = 0.2\nsample_rate = 100.0\nroad = { type = "bump" }\n'
    '[[axis]]\nname = "current"\nfield = "current"\nvalues = [0.0, 1.0, 2.0]\n'
)
SEEDS = (
    '[base]\nroad = { type = "iso8608", class = "C" }\n[[axis]]\nname = "seed"\n'
    'field = "road.seed"\nrange = { start = 0, stop = 1000000000 }\n'
)


def resume_damaged(folder):
    cli(folder, "study", "sweep", "sw.toml", "-o", "out", "--serial", "--no-progress")
    files = sorted((folder / "out" / "cases").glob("*.json"))
    for path, text in zip(files, ['{"id": "trunc', "", "[1,2]"], strict=True):
        path.write_text(text)
    return ["study", "sweep", "sw.toml", "-o", "out", "--serial", "--no-progress", "--resume"]


results = [
    case(
        "4 disk full during netCDF write",
        {"b.toml": BUMP.replace("0.2", "2.0").replace("100.0", "1000.0")},
        ["run", "b.toml", "-o", "out"],
        {1},
        lambda f, o: "could not be written" in o or "File too large" in o,
        limited=True,
    ),
    case(
        "7 $...$ in scenario name",
        {"s.toml": BUMP.replace('"b"', '"$x^$"')},
        ["run", "s.toml", "-o", "out"],
        {0},
        lambda f, o: (f / "out" / "time_history.png").exists(),
    ),
    case("8 deep scenario", {"s.toml": deep(5000)}, ["run", "s.toml", "-o", "out"], {2}),
    case(
        "8 deep damper",
        {"d.toml": deep(5000)},
        ["damper", "test", "-d", "d.toml", "-o", "out"],
        {2},
    ),
    case("8 deep sweep", {"w.toml": deep(5000)}, ["study", "sweep", "w.toml", "-o", "out"], {2}),
    case(
        "8 deep (300) sweep base",
        {
            "w.toml": SWEEP.replace(
                "[base]\n",
                "[base]\nvehicle = { truck = " + "{ a = " * 300 + "1" + " }" * 300 + " }\n",
            )
        },
        ["study", "sweep", "w.toml", "-o", "out", "--serial", "--no-progress"],
        {2},
    ),
    case(
        "9 symlink loop road",
        {
            "s.toml": BUMP.replace('type = "bump"', 'type = "measured"\nfile = "a.csv"'),
            "a.csv": ("b.csv",),
            "b.csv": ("a.csv",),
        },
        ["run", "s.toml", "-o", "out"],
        {2},
        lambda f, o: "a.csv" in o,
    ),
    case(
        "10 damper A = 1e308",
        {"d.toml": DAMPER.replace("A = 301.0", "A = 1e308")},
        ["damper", "test", "-d", "d.toml", "-o", "out"],
        {2},
    ),
    case(
        "10 damper n = 1e308",
        {"d.toml": DAMPER.replace("n = 2.0", "n = 1e308")},
        ["damper", "test", "-d", "d.toml", "-o", "out"],
        {2},
    ),
    case(
        "11 damaged case files on --resume",
        {"sw.toml": SWEEP},
        resume_damaged,
        {0},
        lambda f, o: "3 run, 0 resumed" in o,
    ),
    case(
        "12 range of 1e9 seeds",
        {"sw.toml": SEEDS},
        ["study", "sweep", "sw.toml", "-o", "out"],
        {2},
    ),
    case(
        "14 current = true",
        {"s.toml": "current = true\n" + BUMP},
        ["run", "s.toml", "-o", "out"],
        {2},
    ),
    case(
        "14 ISO k and class",
        {"s.toml": BUMP.replace('type = "bump"', 'type = "iso8608"\nk = 5\nclass = "C"')},
        ["run", "s.toml", "-o", "out"],
        {2},
    ),
    case(
        "14 road CSV in mm",
        {
            "s.toml": BUMP.replace('type = "bump"', 'type = "measured"\nfile = "r.csv"'),
            "r.csv": "distance [mm],left [mm],right [mm]\n" + rows,
        },
        ["run", "s.toml", "-o", "out"],
        {0},
        lambda f, o: (
            abs(
                float(
                    __import__("xarray")
                    .open_dataset(f / "out" / "results.nc", engine="h5netcdf")["road_height"]
                    .max()
                )
            )
            < 0.1
        ),
    ),
    case(
        "14 fit --popsize -3",
        {},
        lambda f: (
            cli(
                f,
                "damper",
                "test",
                "-o",
                "rec",
                "--frequencies",
                "0.5",
                "--currents",
                "0,1",
                "--sample-rate",
                "50",
                "--cycles",
                "2",
            ),
            ["damper", "fit", "rec", "-o", "d.toml", "--popsize", "-3"],
        )[1],
        {2},
    ),
    case("14 test --delay 1e9", {}, ["damper", "test", "-o", "out", "--delay", "1e9"], {2}),
    case(
        "15 max_steps = 0",
        {"s.toml": BUMP + "[solver]\nmax_steps = 0\n"},
        ["run", "s.toml", "-o", "out"],
        {2},
    ),
    case(
        "15 max_steps = -5",
        {"s.toml": BUMP + "[solver]\nmax_steps = -5\n"},
        ["run", "s.toml", "-o", "out"],
        {2},
    ),
    case(
        "15 override max_input = 1e308, current 1e300",
        {"s.toml": "current = 1e300\n" + BUMP + "[damper]\noverrides = { max_input = 1e308 }\n"},
        ["run", "s.toml", "-o", "out"],
        {2},
        lambda f, o: "RuntimeWarning" not in o,
    ),
    case(
        "15 max_steps with scipy",
        {"s.toml": BUMP + '[solver]\nmethod = "scipy-RK45"\nmax_steps = 10\n'},
        ["run", "s.toml", "-o", "out"],
        {2},
    ),
    case(
        "16 damper.parameters laws = x",
        {"s.toml": BUMP + '[damper]\nparameters = { laws = "x" }\n'},
        ["run", "s.toml", "-o", "out"],
        {2},
        lambda f, o: "s.toml" in o,
    ),
    case(
        "16 modes, subnormal stiffness",
        {"s.toml": BUMP + "[vehicle]\nsecondary = { spring_stiffness = 1e-310 }\n"},
        ["modes", "s.toml"],
        {2},
        lambda f, o: "s.toml" in o,
    ),
    case(
        "17 --prefix ../../escaped",
        {},
        lambda f: ["damper", "test", "-o", "a/b/out", "--prefix", "../../escaped"],
        {2},
        lambda f, o: not list(f.rglob("escaped*")),
    ),
    case(
        "model: ISO roll 0.2 rad warned",
        {"s.toml": 'duration = 10.0\nsample_rate = 200.0\n[road]\ntype = "iso8608"\n'},
        ["run", "s.toml", "-o", "out"],
        {0},
        lambda f, o: "small-angle" in o,
    ),
]
for r in results:
    print(json.dumps(r))
print(json.dumps({"total": len(results), "ok": sum(r["ok"] for r in results)}))
