"""Run ``mjgear`` in a child process that file permissions apply to, even under root.

Root writes into read-only folders (CAP_DAC_OVERRIDE), so a test of read-only handling
proves nothing when the suite runs as root, as CI's containers do. The child drops the
two capabilities that bypass file permissions from its bounding set before ``exec``: the
new program then starts without them (its permitted set is the bounding set ∩ what root
gets on exec), and a folder without write permission refuses it as it would anyone.
"""

from __future__ import annotations

import ctypes
import os
import subprocess
import sys
from collections.abc import Sequence

PR_CAPBSET_DROP = 24
CAP_DAC_OVERRIDE = 1
CAP_DAC_READ_SEARCH = 2


def _drop_permission_override() -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    for capability in (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH):
        if libc.prctl(PR_CAPBSET_DROP, capability, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), f"prctl(PR_CAPBSET_DROP, {capability})")


def can_drop_root() -> bool:
    """Whether permissions can be made to bind this process's children (Linux, or not root)."""
    return os.name == "posix" and (os.geteuid() != 0 or sys.platform.startswith("linux"))


def run_mjgear(argv: Sequence[object], timeout: float = 300.0) -> subprocess.CompletedProcess[str]:
    """``python -m mjgear argv`` in a child that file permissions bind; stdout and stderr captured."""
    preexec = _drop_permission_override if os.geteuid() == 0 else None
    return subprocess.run([sys.executable, "-m", "mjgear", *map(str, argv)], capture_output=True, text=True,
                          timeout=timeout, preexec_fn=preexec)
