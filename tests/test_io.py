"""Output files: atomic, and with the user's umask like any tool's output."""

from __future__ import annotations

import os
import stat

import pytest

from mjgear.io import atomic_open, write_json


@pytest.mark.skipif(os.name != "posix", reason="POSIX permissions")
@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_written_files_take_the_umask(tmp_path, mask, mode):
    """They were created 0600 whatever the umask (the temporary file's permissions)."""
    previous = os.umask(mask)
    try:
        path = write_json(tmp_path / "metrics.json", {"a": 1})
    finally:
        os.umask(previous)
    assert stat.S_IMODE(path.stat().st_mode) == mode


def test_a_failed_write_leaves_the_previous_file(tmp_path):
    path = tmp_path / "result.json"
    path.write_text("previous")
    with pytest.raises(RuntimeError):
        with atomic_open(path, "w", encoding="utf-8") as handle:
            handle.write("partial")
            raise RuntimeError("crash mid-write")
    assert path.read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # no temporary left behind
