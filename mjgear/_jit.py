"""numba's disk cache of mjgear's compiled code, kept consistent across its modules.

numba keys a cached function on the timestamp of its own source file only. A compiled
function that calls compiled functions of other files (the drop's step loop in
:mod:`mjgear._loop` calls :mod:`mjgear._kernels`, :mod:`mjgear.friction` and
:mod:`mjgear._native`) is linked with its callees' machine code, so after an edit of a
callee's file it would go on running the old callee. :func:`refresh_cache` fingerprints
KERNEL_SOURCES together and, when the fingerprint changes, removes their cache files
from mjgear's ``__pycache__`` before anything is compiled. (Where numba keeps its cache
elsewhere, ``NUMBA_CACHE_DIR`` or a read-only install, the sources do not change in
place: a reinstall gives every file a new timestamp.)
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

KERNEL_SOURCES = ("_kernels.py", "_loop.py", "_native.py", "friction.py")
"""mjgear's modules with compiled (numba) code."""
_FINGERPRINT = "mjgear-kernels.sha256"


def kernel_fingerprint(package: Path) -> str:
    """SHA-256 of KERNEL_SOURCES in ``package``."""
    digest = hashlib.sha256()
    for name in KERNEL_SOURCES:
        digest.update((package / name).read_bytes())
    return digest.hexdigest()


def refresh_cache(package: Path = Path(__file__).parent) -> bool:
    """Remove the cached compiled code of KERNEL_SOURCES if any of them changed since it
    was compiled; True if it did."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    cache = package / "__pycache__"
    fingerprint = kernel_fingerprint(package)
    stamp = cache / _FINGERPRINT
    try:
        if stamp.read_text() == fingerprint:
            return False
    except OSError:
        pass
    stems = {name.removesuffix(".py") for name in KERNEL_SOURCES}
    try:
        for cached in cache.glob("*.nb[ic]"):
            if cached.name.split(".", 1)[0] in stems:
                cached.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        partial = stamp.with_name(f"{stamp.name}.{os.getpid()}")
        partial.write_text(fingerprint)
        partial.replace(stamp)  # atomic
    except OSError:
        return False  # a read-only install: nothing to refresh
    return True
