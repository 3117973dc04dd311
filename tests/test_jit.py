"""numba's disk cache of mjgear's compiled code follows every kernel source (mjgear.kernels.cache).

numba checks only a function's own file: the drop's step loop (mjgear.kernels.loop) kept running
a damper kernel of mjgear.kernels.callback that had been edited (the hand-made mutant "damper
pumps energy" survived the drop tests that way). The cache folder is now named after the
content of all kernel sources.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from mjgear.kernels import cache as _jit


def _package(tmp_path: Path) -> Path:
    package = tmp_path / "kernels"
    (package / "__pycache__").mkdir(parents=True)
    for name in _jit.KERNEL_SOURCES:
        shutil.copy(_jit.PACKAGE / name, package / name)
    return package


def test_an_edit_of_any_kernel_source_moves_the_cache_folder(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    package = _package(tmp_path)
    before = _jit.cache_folder(package)
    assert before.parent == package / "__pycache__" and before.name.startswith("numba-")
    for name in _jit.KERNEL_SOURCES:  # each file counts, the callees' too
        path = package / name
        text = path.read_text()
        path.write_text(text + "\n# edited\n")
        assert _jit.cache_folder(package) != before, name
        path.write_text(text)
        assert _jit.cache_folder(package) == before, name  # a reverted edit finds its own code again


def test_the_folder_is_numbas_while_the_kernels_are_imported_and_old_folders_go(tmp_path, monkeypatch):
    from numba.core import config

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    package = _package(tmp_path)
    stale = package / "__pycache__" / "numba-0123456789abcdef"
    stale.mkdir()
    keep = package / "__pycache__" / "loop.cpython-311.pyc"
    keep.write_bytes(b"x")
    previous = config.CACHE_DIR
    with _jit.kernel_cache(package) as folder:
        assert config.CACHE_DIR == str(folder)
    assert config.CACHE_DIR == previous  # the user's own numba functions keep numba's cache
    assert not stale.exists() and keep.exists()


def test_a_user_cache_folder_holds_mjgears_by_fingerprint(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "user"))
    package = _package(tmp_path)
    folder = _jit.cache_folder(package)
    assert folder.parent == tmp_path / "user" and folder.name.startswith("mjgear-")
    (package / "callback.py").write_text((package / "callback.py").read_text().replace("f = -rate *", "f = rate *"))
    assert _jit.cache_folder(package) != folder


def test_the_installed_kernels_are_cached_in_their_fingerprints_folder():
    from mjgear.kernels import loop as _loop

    folder = _jit.cache_folder()
    assert Path(_loop.drop_steps._cache._cache_path).is_relative_to(folder)
