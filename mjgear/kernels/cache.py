"""numba's disk cache of mjgear's compiled code, addressed by the kernels' content.

numba keys a cached function on the timestamp of its own source file only. A compiled
function that calls compiled functions of other files (the drop's step loop in
:mod:`mjgear.kernels.loop` calls :mod:`mjgear.kernels.callback`, :mod:`mjgear.kernels.friction`
and :mod:`mjgear.kernels.native`) is linked with its callees' machine code, so after an edit of a
callee's file it would go on running the old callee (a hand-made mutant of the damper
kernel survived the drop tests that way).

:func:`kernel_cache` therefore points numba's cache, while the kernel modules are imported
(numba picks a function's cache folder when it is decorated; :mod:`mjgear.kernels` imports
them all inside it, the first time any of them is needed), at a folder named
after the SHA-256 of all KERNEL_SOURCES together: ``mjgear/kernels/__pycache__/numba-<hash>``, or
``$NUMBA_CACHE_DIR/mjgear-<hash>`` where the user has set one. Code compiled from other
sources lives in another folder, so no process can load it, whenever it was compiled (a
process that imported the old sources and compiles late writes into the old folder).
Folders of other fingerprints are removed, best effort. The user's own numba functions
keep numba's usual cache.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

KERNEL_SOURCES = ("callback.py", "friction.py", "loop.py", "native.py")
"""The modules of :mod:`mjgear.kernels`: all of mjgear's compiled (numba) code."""
PACKAGE = Path(__file__).parent


def kernel_fingerprint(package: Path = PACKAGE) -> str:
    """SHA-256 of KERNEL_SOURCES in ``package``."""
    digest = hashlib.sha256()
    for name in KERNEL_SOURCES:
        digest.update((package / name).read_bytes())
    return digest.hexdigest()


def cache_folder(package: Path = PACKAGE) -> Path:
    """Where the kernels of ``package`` as they are now are cached."""
    fingerprint = kernel_fingerprint(package)[:16]
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        return Path(user) / f"mjgear-{fingerprint}"
    return package / "__pycache__" / f"numba-{fingerprint}"


def prune(folder: Path) -> None:
    """Remove the cache folders of other fingerprints beside ``folder`` (best effort)."""
    prefix = folder.name.rsplit("-", 1)[0] + "-"
    try:
        for other in folder.parent.glob(f"{prefix}*"):
            if other != folder and other.is_dir():
                shutil.rmtree(other, ignore_errors=True)
    except OSError:
        pass


@contextmanager
def kernel_cache(package: Path = PACKAGE) -> Iterator[Path]:
    """numba's cache folder set to :func:`cache_folder` for the block (import the kernel
    modules inside it), then put back."""
    from numba.core import config

    folder = cache_folder(package)
    prune(folder)
    previous = config.CACHE_DIR
    config.CACHE_DIR = str(folder)
    try:
        yield folder
    finally:
        config.CACHE_DIR = previous
