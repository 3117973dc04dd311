"""Where a reference file in data/reference/ came from: the software, the machine, the
commit (the scripts that write them import this from their own folder)."""

from __future__ import annotations

import datetime
import platform
import subprocess

import mujoco
import numpy as np

import mjgear


def environment() -> dict[str, str]:
    """Versions, machine, date and commit ("+ uncommitted changes" when the tree is dirty)."""
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], capture_output=True, text=True).stdout.strip()

    commit = git("rev-parse", "HEAD") + (" + uncommitted changes" if git("status", "--porcelain") else "")
    return {
        "commit": commit,
        "mjgear_version": mjgear.__version__,
        "mujoco_version": mujoco.__version__,
        "numpy_version": np.__version__,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "date": datetime.date.today().isoformat(),
    }
