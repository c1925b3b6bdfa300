"""The numba cache is dropped when any compiled source of the package changes."""

from __future__ import annotations

import hashlib

from cargoride.compiled_cache import drop_stale, sources_digest


def make_package(root):
    (root / "solver").mkdir(parents=True)
    (root / "solver" / "kernel.py").write_text(
        "from pkg.control import N\n@njit(cache=True)\ndef rhs(): pass\n"
    )
    (root / "control.py").write_text("N = 3\n")
    (root / "solver" / "dopri5.py").write_text("@njit(cache=True)\ndef step(): rhs()\n")
    (root / "plain.py").write_text("x = 1\n")
    (root / "solver" / "pipeline.py").write_text("import numba\nSLP = 1\n")
    cache = root / "solver" / "__pycache__"
    cache.mkdir()
    return cache


def fake_cache(cache):
    for name in ("dopri5.step-1.py311.nbi", "dopri5.step-1.py311.1.nbc"):
        (cache / name).write_bytes(b"compiled")


def test_cache_dropped_only_when_a_compiled_source_changes(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "user-cache"))
    package = tmp_path / "pkg"
    cache = make_package(package)
    fake_cache(cache)
    assert drop_stale(package)  # no stamp yet: whatever is there may be stale
    assert not list(cache.glob("*.nb?"))
    fake_cache(cache)
    assert not drop_stale(package)  # same sources: the cache stays
    assert len(list(cache.glob("*.nb?"))) == 2
    (package / "plain.py").write_text("x = 2\n")  # not compiled: no effect
    assert not drop_stale(package)
    # the trap: kernel.py changes, dopri5.py (whose cache holds the old kernel) does not
    (package / "solver" / "kernel.py").write_text(
        "from pkg.control import N\n@njit(cache=True)\ndef rhs(): return 1\n"
    )
    assert drop_stale(package)
    fake_cache(cache)
    # a constant a compiled module imports from a plain module (frozen into compiled code)
    (package / "control.py").write_text("N = 4\n")
    assert drop_stale(package)
    fake_cache(cache)
    # a module without cache=True that shapes compiled code (an intrinsic, a pipeline)
    (package / "solver" / "pipeline.py").write_text("import numba\nSLP = 0\n")
    assert drop_stale(package)
    assert not list(cache.glob("*.nb?"))


def test_a_cache_numba_creates_after_the_check_is_kept(tmp_path, monkeypatch):
    """A fresh install: no __pycache__ at import; numba fills it later in that process."""
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    package = tmp_path / "pkg"
    cache = make_package(package)
    cache.rmdir()
    assert not drop_stale(package)
    cache.mkdir()
    fake_cache(cache)
    assert not drop_stale(package)
    assert len(list(cache.glob("*.nb?"))) == 2


def test_cache_dir_from_environment_is_covered(tmp_path, monkeypatch):
    package = tmp_path / "pkg"
    make_package(package)
    source = package / "solver"
    # numba's _CacheLocator.get_suitable_cache_subpath: <folder name>_<sha1 of its path>
    subpath = f"solver_{hashlib.sha1(str(source).encode()).hexdigest()}"
    user = tmp_path / "numba-cache" / subpath
    user.mkdir(parents=True)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba-cache"))
    fake_cache(user)
    assert drop_stale(package)  # no stamp yet in that cache
    fake_cache(user)  # what the first run compiles after the check
    assert not drop_stale(package)  # the second run keeps it
    digest = sources_digest(package)
    stamps = list((tmp_path / "numba-cache").glob("cargoride-*"))
    assert [p.read_text().strip() for p in stamps] == [digest]
    (source / "kernel.py").write_text("@njit(cache=True)\ndef rhs(): return 2\n")
    assert drop_stale(package)
    assert not list(user.glob("*.nb?"))
