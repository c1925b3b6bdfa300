"""Mutation testing of the physics and numerics modules with cosmic-ray (docs/reliability.md).

For each target module the script copies the repository to a scratch folder, lets cosmic-ray
list its mutants, keeps only those inside the module's physics functions (mutants in a ``raise``
statement or in the test of an ``if`` whose body only raises are validation, not physics) and of
the operators in :data:`OPERATORS`, then runs every kept mutant against the module's fast tests.
The numba kernels run with ``NUMBA_DISABLE_JIT=1``: a mutated kernel would otherwise cost a
20-s compile per mutant. Targets run ``--jobs`` at a time, each in its own copy.

Usage::

    python tools/mutation.py                    # the floor's targets, a report in out/mutation
    python tools/mutation.py all                # every target (road_profile, cargo too)
    python tools/mutation.py road spencer -j 1  # some targets

A surviving mutant listed in ``tools/mutation_equivalent.toml`` (module, operator, source line)
is counted as equivalent; the report lists every other survivor.
"""

from __future__ import annotations

import argparse
import ast
import compileall
import contextlib
import hashlib
import json
import math
import os
import py_compile
import random
import shutil
import sqlite3
import subprocess
import sys
import time
import tomllib
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

ROOT = Path(__file__).resolve().parents[1]
COSMIC_RAY = Path(sys.executable).with_name("cosmic-ray")
FORK = ROOT / "tools" / "mutation_fork.py"
SOCKET = "fork.sock"
EQUIVALENT_FILE = ROOT / "tools" / "mutation_equivalent.toml"
HARNESS_ERROR = 3  # mutation_fork.HARNESS_ERROR: a child that ended with the server's fault

# One or two replacements per construct: arithmetic swapped for its inverse, comparisons moved
# across their boundary or reversed, conditions negated, numbers +-1, loops run zero times.
OPERATORS = {
    "core/ReplaceBinaryOperator_Add_Sub",
    "core/ReplaceBinaryOperator_Sub_Add",
    "core/ReplaceBinaryOperator_Mul_Div",
    "core/ReplaceBinaryOperator_Div_Mul",
    "core/ReplaceBinaryOperator_Pow_Mul",
    "core/ReplaceBinaryOperator_FloorDiv_Div",
    "core/ReplaceComparisonOperator_Lt_LtE",
    "core/ReplaceComparisonOperator_LtE_Lt",
    "core/ReplaceComparisonOperator_Gt_GtE",
    "core/ReplaceComparisonOperator_GtE_Gt",
    "core/ReplaceComparisonOperator_Lt_Gt",
    "core/ReplaceComparisonOperator_Gt_Lt",
    "core/ReplaceComparisonOperator_Eq_NotEq",
    "core/ReplaceComparisonOperator_NotEq_Eq",
    "core/ReplaceUnaryOperator_USub_UAdd",
    "core/ReplaceUnaryOperator_Delete_USub",
    "core/ReplaceUnaryOperator_Delete_Not",
    "core/AddNot",
    "core/ReplaceTrueWithFalse",
    "core/ReplaceFalseWithTrue",
    "core/ReplaceAndWithOr",
    "core/ReplaceOrWithAnd",
    "core/ReplaceBreakWithContinue",
    "core/ReplaceContinueWithBreak",
    "core/NumberReplacer",
    "core/ZeroIterationForLoop",
}


@dataclass(frozen=True)
class Target:
    """A module, the physics functions of it to mutate (``"*"``: module-level statements too),
    the fast tests that judge its mutants, whether the numba JIT is disabled for them and the
    wall time a mutant's tests may take (its CPU time: :func:`_cpu_limit`)."""

    module: str
    functions: tuple[str, ...]
    tests: tuple[str, ...]
    disable_jit: bool = True
    timeout: float = 600.0  # wall time [s]; the CPU limit (_cpu_limit) stops a crawling mutant


# The fast tests that judge the road's mutants, in road.py and road_profile.py alike.
ROAD_TESTS = (
    "tests/test_road_rate.py",
    "tests/test_road.py::test_gd0_from_k_and_class",
    "tests/test_road.py::test_iso_variance_matches_closed_form",
    "tests/test_road.py::test_periodic_spline_table_matches_scipy",
    "tests/test_road.py::test_iso_profile_equals_its_plain_definition",
    "tests/test_road.py::test_periodic_spline_table_equals_its_plain_algorithm",
    "tests/test_road.py::test_rear_wheels_see_the_road_wheelbase_later",
    "tests/test_property_files.py::"
    "test_measured_road_of_uneven_tiny_steps_is_refused_not_resampled_forever",
)

TARGETS = {
    "spencer": Target(
        "src/cargoride/damper/spencer.py",
        (
            "CurrentLaw.__call__",
            "CurrentLaw.row",
            "SpencerDamper.z_max",
            "SpencerDamper.pack",
            "law_value",
            "evaluate_laws",
            "spencer_core",
            "spencer_rates",
            "_rig_rates",
            "prescribed_motion_force",
            "force_history",
            "harmonic_force",
            "loop_energy",
            "peak_force_ratio",
        ),
        (
            "tests/test_spencer_closed_forms.py",
            "tests/test_kernel_independent.py::test_spencer_equations_in_the_kernel",
            "tests/test_spencer.py::test_dashpot_limit_is_exact",
            "tests/test_spencer.py::test_z_saturates_at_published_value",
            "tests/test_spencer.py::test_dashpot_kind_is_linear",
        ),
    ),
    "road": Target(
        "src/cargoride/road.py",
        (
            "_offsets",
            "HarmonicRoad.compile",
            "_edge_times",
            "BumpRoad.compile",
            "HaversineBumpRoad.profile",
            "HaversineBumpRoad.compile",
            "iso8608_gd0",
            "ISO8608Road.gd0",
            "ISO8608Road.profile",
            "ISO8608Road.compile",
            "MeasuredRoad.compile",
            "FourPostRig.compile",
        ),
        ROAD_TESTS,
    ),
    "assembly": Target(
        "src/cargoride/vehicle/assembly.py",
        (
            "point_row",
            "wheel_row",
            "VehicleModel.item_rows",
            "VehicleModel.gravity_load",
            "VehicleModel.static_deflection",
            "VehicleModel.static_sag",
            "VehicleModel.static_tyre_load",
            "VehicleModel.modes",
            "VehicleModel._locked_transform",
            "VehicleModel.frequency_response",
            "Modes.dominant_coordinate",
            "build_model",
        ),
        ("tests/test_assembly_independent.py", "tests/test_vehicle.py"),
    ),
    "kernel": Target(
        "src/cargoride/solver/kernel.py",
        (
            "new_work",
            "track_height",
            "road_inputs",
            "damper_motion",
            "_column_sums",
            "coil_rate",
            "rhs",
            "damper_inputs",
            "outputs",
            "road_history",
            "accumulate_metrics",
        ),
        (
            "tests/test_kernel_independent.py",
            "tests/test_road_rate.py",
            "tests/test_dense_output.py::test_metrics_run_reduces_the_history",
            "tests/test_control_sensors.py::test_new_work_layout_with_delay_buffers",
            "tests/test_control_sensors.py::"
            "test_the_low_pass_step_response_is_the_sampled_first_order_one",
            "tests/test_control_sensors.py::test_the_delay_shifts_by_whole_samples",
        ),
    ),
    # The control laws as they run in the kernel (cargoride.control holds only their
    # parameters and packing), judged by the control tests that need no compiled simulation.
    "kernel_control": Target(
        "src/cargoride/solver/kernel.py",
        (
            "_mix",
            "noise_normal",
            "sense",
            "law_command",
            "scheduled",
            "track_force",
            "laws_need_rates",
            "sample_laws",
            "hold_commands",
            "record_command",
        ),
        (
            "tests/test_control.py::test_law_at_hand_made_states",
            "tests/test_control.py::test_hybrid_limits_at_hand_made_states",
            "tests/test_control.py::test_command_within_limits",
            "tests/test_control_sample_laws.py",
            "tests/test_control_laws.py::test_clipped_optimal_is_dyke_et_al_s_rule",
            "tests/test_control_laws.py::"
            "test_force_tracking_and_schedule_return_the_computed_current_within_limits",
            "tests/test_control_laws.py::test_the_schedule_is_interpolated_at_the_controller_samples",
            "tests/test_control_laws.py::test_the_inverse_damper_model_gives_the_desired_force",
            "tests/test_control_sensors.py::test_the_noise_is_the_splitmix64_box_muller_normal",
            "tests/test_control_sensors.py::test_noise_then_low_pass_then_delay",
            "tests/test_control_sensors.py::test_new_work_layout_with_delay_buffers",
            "tests/test_control_sensors.py::"
            "test_the_low_pass_step_response_is_the_sampled_first_order_one",
            "tests/test_control_sensors.py::test_the_delay_shifts_by_whole_samples",
            "tests/test_control_integrator.py",
        ),
    ),
    "dopri5": Target(
        "src/cargoride/solver/dopri5.py",
        (
            "*",
            "solver_settings",
            "integrate",
            "integrate_metrics",
            "_dense_coefficients",
            "_dense_state",
            "_scaled_error",
            "restart_step",
            "_integrate",
        ),
        ("tests/test_dense_output.py", "tests/test_control_integrator.py"),
    ),
    "metrics": Target(
        "src/cargoride/metrics.py",
        (
            "*",
            "peak",
            "rms",
            "largest",
            "peak_g",
            "rms_g",
            "tyre_extension",
            "grms_of",
            "_axis_channel",
            "_channel",
            "_reduce",
            "summary",
            "amplitude_spectrum",
        ),
        ("tests/test_metrics_closed_forms.py",),
        disable_jit=False,
    ),
    "road_profile": Target(
        "src/cargoride/road_profile.py",
        (
            "_spectrum_magnitude",
            "iso8608_profile",
            "spline_table",
            "periodic_spline_table",
            "_factorise",
            "_periodic_spline_solve",
            "_segment",
            "_tridiagonal_solve",
            "fade_in_ramp",
        ),
        ROAD_TESTS,
    ),
}


# The cargo metrics: every function (less validation and messages), judged by the module's own
# test file. control.py is not a target: it holds the laws' parameters and their packing; the
# laws themselves run in solver/kernel.py (target kernel_control).
CARGO_MODULES = ("comfort", "cross_spectra", "fatigue", "kinematics", "nonstationary", "packaging",
                 "sdof", "shock", "spectra")  # fmt: skip
TARGETS.update(
    {
        f"cargo_{name}": Target(
            f"src/cargoride/cargo/{name}.py", ("**",), (f"tests/test_cargo_{name}.py",)
        )
        for name in CARGO_MODULES
    }
)


# Issue 19's floor, the longest first: with --jobs 2 the others fill the second core while
# dopri5 runs (docs/performance.md, "Mutation run", for the measured times).
FLOOR = ("dopri5", "kernel_control", "road", "spencer", "kernel", "metrics", "assembly")


def physics_lines(source: str, functions: tuple[str, ...]) -> set[int]:
    """Line numbers of ``functions`` (``"Class.method"``, ``"*"`` for module-level assignments,
    ``"**"`` for every function and method) in ``source``, less the lines of validation:
    ``raise`` statements, the tests of ``if`` statements whose body only raises, an assignment
    whose name only such a test reads next (the size checked before a refusal), and f-strings
    (messages)."""
    tree = ast.parse(source)
    lines: set[int] = set()

    def span(node: ast.AST) -> range:
        return range(node.lineno, (node.end_lineno or node.lineno) + 1)  # type: ignore[attr-defined]

    for node in tree.body:
        if "*" in functions and isinstance(node, ast.Assign | ast.AnnAssign):
            lines.update(span(node))
        candidates: list[tuple[str, ast.AST]] = [(getattr(node, "name", ""), node)]
        if isinstance(node, ast.ClassDef):
            candidates = [(f"{node.name}.{getattr(n, 'name', '')}", n) for n in node.body]
        for name, candidate in candidates:
            wanted = name in functions or "**" in functions
            if wanted and isinstance(candidate, ast.FunctionDef):
                body_start = candidate.body[0]
                lines.update(range(body_start.lineno, candidate.end_lineno + 1))  # type: ignore[operator]
                if isinstance(body_start, ast.Expr) and isinstance(body_start.value, ast.Constant):
                    lines.difference_update(span(body_start))  # the docstring
                for sub in ast.walk(candidate):
                    if isinstance(sub, ast.Raise | ast.JoinedStr):
                        lines.difference_update(span(sub))
                    if _only_raises(sub):
                        lines.difference_update(span(sub.test))  # type: ignore[attr-defined]
                    body = getattr(sub, "body", None)
                    if isinstance(body, list):  # a value computed only for the check after it
                        for i, first in enumerate(body[:-1]):
                            if _checked_then_dropped(first, body[i + 1], body[i + 2 :]):
                                lines.difference_update(span(first))
    return lines


def _only_raises(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and all(isinstance(s, ast.Raise) for s in node.body)


def _checked_then_dropped(first: ast.stmt, then: ast.stmt, rest: list[ast.stmt]) -> bool:
    """``first`` assigns a name that the next statement, an ``if`` that only raises, tests and
    that no later statement reads."""
    if not (isinstance(first, ast.Assign) and _only_raises(then)):
        return False
    names = {t.id for t in first.targets if isinstance(t, ast.Name)}
    tested = {n.id for n in ast.walk(then.test) if isinstance(n, ast.Name)}  # type: ignore[attr-defined]
    later = {n.id for s in rest for n in ast.walk(s) if isinstance(n, ast.Name)}
    return bool(names & tested) and not names & later


def _copy_repository(destination: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", ".*", "out", "*.sqlite")
    destination.mkdir(parents=True)
    for name in ("src", "tests"):
        shutil.copytree(ROOT / name, destination / name, ignore=ignore)
        _compile(destination / name)
    shutil.copy(ROOT / "pyproject.toml", destination / "pyproject.toml")


def _compile(folder: Path) -> None:
    """Byte-code of every module in ``folder``, checked by the hash of its source: the mutated
    module's no longer matches and is compiled afresh (never written back,
    ``PYTHONDONTWRITEBYTECODE``); the others load without a compile (0.2 s a child). A
    timestamp check could load a stale mutant: two mutants of one size written within a
    second."""
    compileall.compile_dir(
        folder, quiet=1, invalidation_mode=py_compile.PycInvalidationMode.CHECKED_HASH
    )


def _environment(copy: Path, target: Target) -> dict[str, str]:
    env = {**os.environ, "PYTHONPATH": f"{copy / 'src'}{os.pathsep}{copy}"}
    env["NUMBA_CACHE_DIR"] = str(copy / ".numba")
    env["NUMBA_DISABLE_JIT"] = "1" if target.disable_jit else "0"
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    # One BLAS thread: a forked child (tools/mutation_fork.py) would wait for the parent's
    # pool, and the cores are the other job's.
    env.update(OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    return env


def _test_command(target: Target, copy: Path) -> str:
    """The fork server's client (:mod:`mutation_fork`) asking for the target's fast tests,
    with plain asserts (a failure is all a mutant needs; rewriting the test modules' asserts
    took 0.3 s per child)."""
    tests = " ".join(target.tests)
    return (
        f"{sys.executable} {FORK} run {copy / SOCKET} -x -q -p no:cacheprovider --assert=plain "
        f"-m 'not slow' {tests}"
    )


def _write_config(copy: Path, target: Target) -> Path:
    """The copy's cosmic-ray configuration, with the target's tests as they are listed now."""
    config = copy / "cosmic-ray.toml"
    config.write_text(
        "[cosmic-ray]\n"
        f'module-path = "{target.module}"\n'
        f"timeout = {2 * target.timeout}\n"  # the fork server's limits stop a mutant first
        "excluded-modules = []\n"
        f'test-command = "{_test_command(target, copy)}"\n'
        "[cosmic-ray.distributor]\n"
        'name = "local"\n'
    )
    return config


@contextlib.contextmanager
def _fork_server(copy: Path, env: dict[str, str], target: Target) -> Iterator[None]:
    """A :mod:`mutation_fork` server in the copy for as long as the block runs."""
    socket_path = copy / SOCKET
    socket_path.unlink(missing_ok=True)
    cpu = str(_cpu_limit(copy))
    command = [sys.executable, str(FORK), "serve", str(socket_path), str(int(target.timeout)), cpu]
    server = subprocess.Popen(command, cwd=copy, env=env)
    try:
        while not socket_path.exists():
            if server.poll() is not None:
                raise RuntimeError(f"the fork server of {target.module} stopped at start")
            time.sleep(0.1)
        for attempt in ("first", "second"):  # a fault of the server's own shows by the second
            check = subprocess.run(
                _test_command(target, copy), shell=True, cwd=copy, env=env, capture_output=True
            )
            if check.returncode != 0:
                raise RuntimeError(
                    f"{target.module}: the unmutated tests fail in the fork server's {attempt} "
                    f"child:\n{check.stdout.decode()[-3000:]}"
                )
        yield
    finally:
        server.terminate()
        server.wait()
        socket_path.unlink(missing_ok=True)


CPU_LIMIT_FILE = "cpu-limit.txt"  # in the target's copy, written by the baseline run


def _cpu_limit(copy: Path) -> int:
    """The CPU seconds a mutant's tests may take: 1.5 times the unmutated tests' in a plain
    pytest (start-up included, which the fork server's children do not pay), at least 15 s.
    A CPU limit, unlike a wall-time one, does not kill a slow survivor on a loaded machine.
    Measured (session 9): the unmutated children take 4.8-6.4 s, the slowest survivor 9.3 s;
    a mutant that hangs costs the whole limit, and with three times the baseline (30 s for
    dopri5) the one mutant in fourteen that hangs took half of the target's CPU."""
    path = copy / CPU_LIMIT_FILE
    baseline = float(path.read_text()) if path.is_file() else 10.0
    return max(15, math.ceil(1.5 * baseline))


def _filter(session: Path, copy: Path, target: Target) -> None:
    """Mark every mutant outside the physics lines or the chosen operators as skipped; of a
    number keep only the +1 mutant (the -1 one is killed by the same tests all but always,
    and would take a third of the run)."""
    source = (copy / target.module).read_text()
    keep = physics_lines(source, target.functions)

    def wanted(m) -> bool:  # type: ignore[no-untyped-def]
        if m.operator_name not in OPERATORS or m.start_pos[0] not in keep:
            return False
        return not (m.operator_name == "core/NumberReplacer" and m.occurrence % 2 == 1)

    with use_db(str(session), WorkDB.Mode.open) as db:
        skip = [item.job_id for item in db.pending_work_items if not wanted(item.mutations[0])]
        skipped = WorkResult(worker_outcome=WorkerOutcome.SKIPPED, output="filtered")
        db.set_multiple_results(skip, skipped)


def _equivalents() -> list[dict[str, str]]:
    if not EQUIVALENT_FILE.is_file():
        return []
    return list(tomllib.loads(EQUIVALENT_FILE.read_text())["mutant"])


def run_target(
    name: str,
    target: Target,
    work: Path,
    count: bool = False,
    rerun: bool = False,
    sample: int | None = None,
) -> dict[str, object]:
    """Run the mutants of one target; return its counts and surviving mutants.

    ``count``: only count the mutants to run. ``rerun``: run the survivors of the last run
    again against the tests as they are now. ``sample``: continue the last run (if any) with
    at most ``sample`` more mutants drawn at random from those not yet run.
    """  # fmt: skip
    copy = work / name
    if sample == 0:  # only the report of the last run
        return _collect(name, target, copy, time.monotonic(), 0.0)
    if rerun:
        return _rerun_survivors(name, target, copy)
    if sample is not None and (copy / "session.sqlite").is_file():
        return _continue_sample(name, target, copy, sample)
    if copy.exists():
        shutil.rmtree(copy)
    _copy_repository(copy)
    (copy / MODULE_HASH_FILE).write_text(_module_hash(ROOT / target.module))
    env = _environment(copy, target)
    config = _write_config(copy, target)
    started = time.monotonic()
    session = copy / "session.sqlite"
    subprocess.run([COSMIC_RAY, "init", config, session], cwd=copy, env=env, check=True)
    _filter(session, copy, target)
    if sample is not None:
        _keep_sample(session, sample)
    if count:
        with use_db(str(session), WorkDB.Mode.open) as db:
            return {"target": name, "mutants": db.num_work_items - db.num_results}
    # The unmutated tests once in a plain pytest, without the fork server's time limit: a
    # compiled target (metrics) fills the copy's numba cache here, which its mutants reuse.
    tests = " ".join(target.tests)
    log = copy / "baseline.txt"
    with log.open("w") as out:
        baseline = subprocess.Popen(
            f"{sys.executable} -m pytest -x -q -p no:cacheprovider -m 'not slow' {tests}",
            shell=True,
            cwd=copy,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
        )
        _, status, usage = os.wait4(baseline.pid, 0)  # its own CPU, not the other targets'
    baseline.returncode = os.waitstatus_to_exitcode(status)
    if baseline.returncode != 0:
        raise RuntimeError(f"{name}: the unmutated tests fail:\n{log.read_text()[-3000:]}")
    baseline_seconds = time.monotonic() - started
    (copy / CPU_LIMIT_FILE).write_text(f"{usage.ru_utime + usage.ru_stime:.2f}\n")
    with _fork_server(copy, env, target):
        subprocess.run([COSMIC_RAY, "exec", config, session], cwd=copy, env=env, check=True)
    return _collect(name, target, copy, started, baseline_seconds)


NOT_SAMPLED = "not sampled"


def _keep_sample(session: Path, sample: int) -> None:
    """Skip all but ``sample`` of the pending mutants, drawn with a fixed seed."""
    with use_db(str(session), WorkDB.Mode.open) as db:
        pending = sorted(item.job_id for item in db.pending_work_items)
        keep = set(random.Random(19).sample(pending, min(sample, len(pending))))
        skipped = WorkResult(worker_outcome=WorkerOutcome.SKIPPED, output=NOT_SAMPLED)
        db.set_multiple_results([j for j in pending if j not in keep], skipped)


MODULE_HASH_FILE = "module.sha256"  # in the target's copy: its module as the session listed it


def _module_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _check_unchanged(copy: Path, target: Target) -> None:
    """Refuse to continue a session whose module changed since it listed its mutants: they
    sit at that text's lines and columns and would be planted in the wrong places (the target
    must run again in full). Checked before the session is touched."""
    recorded = copy / MODULE_HASH_FILE
    if recorded.is_file() and recorded.read_text() != _module_hash(ROOT / target.module):
        raise SystemExit(
            f"{target.module} changed since the session in {copy} listed its mutants: run "
            f"the target again in full (without --rerun or --sample)"
        )


def _refresh(copy: Path, target: Target) -> None:
    """The copy's sources, tests and test command as they are in the repository now (a run
    that was stopped may have left a mutant in place)."""
    for name in ("src", "tests"):
        shutil.rmtree(copy / name)
        shutil.copytree(ROOT / name, copy / name, ignore=shutil.ignore_patterns("__pycache__"))
        _compile(copy / name)
    _write_config(copy, target)


def _continue_sample(name: str, target: Target, copy: Path, sample: int) -> dict[str, object]:
    _check_unchanged(copy, target)
    started = time.monotonic()
    session = copy / "session.sqlite"
    with sqlite3.connect(session) as db:  # forget an earlier sample's skips
        db.execute("DELETE FROM work_results WHERE output = ?", (NOT_SAMPLED,))
    _keep_sample(session, sample)
    _refresh(copy, target)
    env = _environment(copy, target)
    with _fork_server(copy, env, target):
        subprocess.run([COSMIC_RAY, "exec", copy / "cosmic-ray.toml", session], cwd=copy, env=env)
    return _collect(name, target, copy, started, 0.0)


def _rerun_survivors(name: str, target: Target, copy: Path) -> dict[str, object]:
    """Forget the survivors' results, refresh the copy's tests and run those mutants again.
    Mutants a stopped run never reached are marked not sampled first, so that only the
    survivors run; ``--sample`` reaches them later."""
    _check_unchanged(copy, target)
    started = time.monotonic()
    session = copy / "session.sqlite"
    with use_db(str(session), WorkDB.Mode.open) as db:
        survivors = [
            item.job_id
            for item, result in db.completed_work_items
            if result.test_outcome == TestOutcome.SURVIVED
        ]
        never_run = [item.job_id for item in db.pending_work_items]
        skipped = WorkResult(worker_outcome=WorkerOutcome.SKIPPED, output=NOT_SAMPLED)
        db.set_multiple_results(never_run, skipped)
    with sqlite3.connect(session) as db:
        db.executemany("DELETE FROM work_results WHERE job_id = ?", [(j,) for j in survivors])
    _refresh(copy, target)
    env = _environment(copy, target)
    with _fork_server(copy, env, target):
        subprocess.run(
            [COSMIC_RAY, "exec", copy / "cosmic-ray.toml", session], cwd=copy, env=env, check=True
        )
    return _collect(name, target, copy, started, 0.0)


def _collect(
    name: str, target: Target, copy: Path, started: float, baseline_seconds: float
) -> dict[str, object]:
    """Counts, equivalent and surviving mutants of a finished session."""
    session = copy / "session.sqlite"
    source = (copy / target.module).read_text().splitlines()
    equivalents = [e for e in _equivalents() if e["module"] == target.module]
    keep = physics_lines("\n".join(source), target.functions)
    with use_db(str(session), WorkDB.Mode.open) as db:
        rows = [
            (item.mutations[0].operator_name, item.mutations[0].start_pos, result)
            for item, result in db.completed_work_items
            if result.worker_outcome != WorkerOutcome.SKIPPED
            and item.mutations[0].start_pos[0] in keep
        ]
        not_sampled = sum(1 for _, r in db.completed_work_items if r.output == NOT_SAMPLED)
    killed = sum(1 for r in rows if r[2].test_outcome == TestOutcome.KILLED)
    incompetent = sum(1 for r in rows if r[2].test_outcome == TestOutcome.INCOMPETENT)
    survivors, equivalent = [], []
    for operator, (line, column), result in rows:
        if result.test_outcome != TestOutcome.SURVIVED:
            continue
        text = source[line - 1].strip()
        entry = {
            "line": line,
            "column": column,
            "operator": operator,
            "source": text,
            "diff": result.diff,
        }
        match = [
            e
            for e in equivalents
            if (e["operator"], e["source"]) == (operator, text)
            and e.get("column", column) == column
        ]
        if match:
            equivalent.append({**entry, "reason": match[0]["reason"]})
        else:
            survivors.append(entry)
    judged = len(rows) - incompetent - len(equivalent)
    times = copy / "fork-times.txt"  # children that ended with the server's own fault
    codes = [line.split()[-1] for line in times.read_text().splitlines()] if times.is_file() else []
    return {
        "harness_errors": codes.count(str(HARNESS_ERROR)),
        "target": name,
        "module": target.module,
        "mutants": len(rows),
        "not_sampled": not_sampled,
        "killed": killed,
        "incompetent": incompetent,
        "equivalent": equivalent,
        "survived": survivors,
        "score": killed / judged if judged else 1.0,
        "baseline_seconds": round(baseline_seconds, 1),
        "seconds": round(time.monotonic() - started, 1),
    }


def write_report(results: list[dict[str, object]], out: Path) -> None:
    """``report.json`` and a markdown summary ``report.md`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.json").write_text(json.dumps(results, indent=1))
    lines = [
        "| module | mutants run | not sampled | killed | equivalent | survived | score |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        equivalent, survived = r["equivalent"], r["survived"]
        assert isinstance(equivalent, list) and isinstance(survived, list)
        lines.append(
            f"| `{r['module']}` | {r['mutants']} | {r.get('not_sampled', 0)} | {r['killed']} | "
            f"{len(equivalent)} | {len(survived)} | {r['score']:.3f} |"
        )
    for r in results:
        if r.get("harness_errors"):
            lines.append(
                f"\n**{r['module']}: {r['harness_errors']} children ended with exit code "
                f"{HARNESS_ERROR}** (the fork server's fault or pytest's internal error): the "
                "mutants they count as killed were not judged; run again."
            )
        for kind in ("survived", "equivalent"):
            for m in r[kind]:  # type: ignore[attr-defined]
                reason = f" ({m['reason']})" if "reason" in m else ""
                lines.append(
                    f"\n{kind.upper()} `{r['module']}:{m['line']}:{m['column']}` "
                    f"{m['operator']}{reason}\n```\n{m['diff']}```"
                )
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "targets",
        nargs="*",
        help=f"some of {', '.join(TARGETS)}; 'all' for every one; default: the seven targets "
        f"of the floor ({', '.join(FLOOR)}), what `make mutation` runs",
    )
    parser.add_argument("-j", "--jobs", type=int, default=2, help="targets run at once")
    parser.add_argument(
        "--work",
        type=Path,
        default=Path("/tmp/cargoride-mutation"),
        help="folder of each target's copy and session (default %(default)s); --rerun and "
        "--sample continue the sessions found there",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=ROOT / "out" / "mutation",
        help="folder of report.md and report.json (default %(default)s)",
    )
    parser.add_argument("--count", action="store_true", help="only count the mutants in scope")
    parser.add_argument(
        "--rerun", action="store_true", help="run the last run's survivors again (tests as now)"
    )
    parser.add_argument(
        "--sample",
        type=int,
        help="continue the last run with at most this many of its mutants not yet run; 0: "
        "print the last run's report",
    )
    args = parser.parse_args()
    names = list(TARGETS) if args.targets == ["all"] else args.targets or list(FLOOR)
    unknown = sorted(set(names) - set(TARGETS))
    if unknown:
        parser.error(f"unknown targets {unknown}: choose from {', '.join(TARGETS)}")
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(
            pool.map(
                lambda n: run_target(n, TARGETS[n], args.work, args.count, args.rerun, args.sample),
                names,
            )
        )
    if args.count:
        for r in results:
            print(f"{r['target']}: {r['mutants']} mutants in scope")
        return
    write_report(results, args.out)
    if any(r["survived"] for r in results):
        sys.exit(1)


if __name__ == "__main__":
    main()
