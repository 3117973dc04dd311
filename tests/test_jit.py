"""numba's disk cache of mjgear's compiled code follows every kernel source (mjgear._jit).

numba checks only a function's own file: without the fingerprint, the drop's step loop
(mjgear._loop) kept running a damper kernel of mjgear._kernels that had been edited (the
hand-made mutant "damper pumps energy" survived the drop tests that way).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import mjgear
from mjgear import _jit


def _package(tmp_path: Path) -> Path:
    package = tmp_path / "mjgear"
    (package / "__pycache__").mkdir(parents=True)
    source = Path(mjgear.__file__).parent
    for name in _jit.KERNEL_SOURCES:
        shutil.copy(source / name, package / name)
    return package


def _cache_files(package: Path) -> list[str]:
    return sorted(p.name for p in (package / "__pycache__").glob("*.nb[ic]"))


def test_an_edit_of_any_kernel_source_drops_all_their_cached_code(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    package = _package(tmp_path)
    cache = package / "__pycache__"
    compiled = ["_loop.drop_steps-142.py311.nbi", "_loop.drop_steps-142.py311.0.nbc",
                "_kernels.damper_step-94.py311.nbi", "friction.friction_kernel-170.py311.nbi"]
    other = ["design.GearDesign-1.py311.nbi", "_loop.cpython-311.pyc"]  # not a kernel's, not numba's
    for name in compiled + other:
        (cache / name).write_bytes(b"x")
    assert _jit.refresh_cache(package)  # no fingerprint yet: the cache is not trusted
    assert _cache_files(package) == ["design.GearDesign-1.py311.nbi"]
    for name in compiled:
        (cache / name).write_bytes(b"x")
    assert not _jit.refresh_cache(package)  # unchanged sources: the cache stays
    assert len(_cache_files(package)) == len(compiled) + 1
    kernels = package / "_kernels.py"
    kernels.write_text(kernels.read_text().replace("f = -rate *", "f = rate *"))  # a callee edited
    assert _jit.refresh_cache(package)
    assert _cache_files(package) == ["design.GearDesign-1.py311.nbi"]
    assert (cache / "_loop.cpython-311.pyc").exists()


def test_a_user_cache_directory_is_left_alone(tmp_path, monkeypatch):
    package = _package(tmp_path)
    (package / "__pycache__" / "_loop.drop_steps-142.py311.nbi").write_bytes(b"x")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))
    assert not _jit.refresh_cache(package)
    assert _cache_files(package) == ["_loop.drop_steps-142.py311.nbi"]
