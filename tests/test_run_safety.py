"""Nothing is lost or mixed up around a run directory: unreadable archives are refused,
not started afresh; one optimization per directory; an edited or another problem is
refused on resume; workers end when their parent is killed.
"""

from __future__ import annotations

import io
import multiprocessing
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mjgear.optimize.archive import Archive, ArchiveError
from mjgear.cli import main
from mjgear.optimize.run import RunLock, end_with_parent, prepare_run_dir

from unprivileged import can_drop_root, run_mjgear

PROBLEM = """name = "analytic"
model = "analytic"
formulation = "n_min"
[variables]
names = ["tread", "height"]
[optimizer]
doe_size = 4
infill_rounds = 0
sqp_iterations = 1
"""


def _archive_with_rows(path: Path, n: int = 200) -> None:
    with Archive(path) as archive:
        for i in range(n):
            archive.put(key=f"k{i}", model="analytic", design={"x": i}, case={}, settings={}, status="ok", message="",
                        metrics={"load_factor": 3.0 + i, "pad": "x" * 200}, wall_time=0.1, version="test")
    for extra in (path.with_name(path.name + "-wal"), path.with_name(path.name + "-shm")):
        extra.unlink(missing_ok=True)


@pytest.mark.parametrize("damage", ["empty", "garbage", "half"])
def test_an_archive_that_cannot_be_read_is_refused_not_restarted(tmp_path, damage):
    path = tmp_path / "archive.sqlite"
    _archive_with_rows(path)
    size = path.stat().st_size
    if damage == "empty":
        path.write_bytes(b"")
    elif damage == "garbage":
        path.write_bytes(os.urandom(4096))
    else:
        with path.open("r+b") as handle:
            handle.truncate(size // 2)
    before = path.read_bytes()
    with pytest.raises(ArchiveError, match=r"the archive cannot be read .*nothing was written"):
        Archive(path)
    assert path.read_bytes() == before  # untouched


def test_resuming_over_a_truncated_archive_keeps_the_results(tmp_path, capsys):
    run = tmp_path / "run"
    problem = tmp_path / "p.toml"
    problem.write_text(PROBLEM)
    assert main(["optimize", str(problem), "-o", str(run), "--workers", "1"]) == 0
    result = (run / "result.json").read_bytes()
    (run / "archive.sqlite").write_bytes(b"")
    capsys.readouterr()
    assert main(["optimize", "--resume", str(run), "--workers", "1"]) == 2
    assert "the archive cannot be read (it is empty: 0 bytes)" in capsys.readouterr().err
    assert (run / "result.json").read_bytes() == result


def test_one_optimization_per_run_directory(tmp_path):
    lock = RunLock(tmp_path)
    with pytest.raises(ValueError, match=rf"{tmp_path} is in use by another mjgear optimize \(pid {os.getpid()}\)"):
        RunLock(tmp_path)
    lock.release()
    RunLock(tmp_path).release()  # free again once released (or once its process has ended)


def test_an_edited_or_another_problem_is_refused_on_resume(tmp_path):
    problem = tmp_path / "p.toml"
    problem.write_text(PROBLEM)
    run = tmp_path / "run"
    prepare_run_dir(problem, run, resume=False)
    assert prepare_run_dir(None, run, resume=True).name == "analytic"
    assert prepare_run_dir(problem, run, resume=True).name == "analytic"  # the same file: fine
    other = tmp_path / "other.toml"
    other.write_text(PROBLEM.replace("doe_size = 4", "doe_size = 6"))
    with pytest.raises(ValueError, match=r"other.toml is not the problem of that run"):
        prepare_run_dir(other, run, resume=True)
    stored = run / "problem.toml"
    stored.write_text(stored.read_text().replace("doe_size = 4", "doe_size = 5"))
    with pytest.raises(ValueError, match=r"was edited after the run started"):
        prepare_run_dir(None, run, resume=True)


def _worker(parent: int, started) -> None:  # runs in a child process
    end_with_parent(parent, interval=0.05)
    started.set()
    time.sleep(60.0)


def test_a_worker_ends_once_its_parent_is_gone():
    """The pool's workers watch the process that made the pool: killed with SIGKILL, it
    cannot shut them down, and they idled on. Here a stand-in parent is killed."""
    parent = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    context = multiprocessing.get_context("spawn")
    started = context.Event()
    worker = context.Process(target=_worker, args=(parent.pid, started))
    worker.start()
    try:
        assert started.wait(30.0)
        time.sleep(0.2)
        assert worker.is_alive()  # the parent lives: the worker stays
        parent.kill()
        parent.wait()
        worker.join(5.0)
        assert not worker.is_alive() and worker.exitcode == 1
    finally:
        parent.kill()
        if worker.is_alive():
            worker.kill()


@pytest.mark.skipif(not can_drop_root(), reason="needs POSIX permissions (and Linux capabilities under root)")
def test_a_finished_run_in_a_read_only_folder_is_re_read_without_writing(tmp_path):
    """It could not even be re-read: opening the archive wrote SQLite's journal files.
    The folder and its files are made read-only, and the re-read runs in a child that
    permissions bind even under root (tests/unprivileged.py)."""
    problem = tmp_path / "p.toml"
    problem.write_text(PROBLEM)
    run = tmp_path / "run"
    assert main(["optimize", str(problem), "-o", str(run), "--workers", "1"], out=io.StringIO()) == 0
    first = io.StringIO()
    assert main(["optimize", "--resume", str(run), "--workers", "1"], out=first) == 0
    before = {p.name: (p.stat().st_mtime_ns, p.stat().st_size) for p in run.iterdir()}
    for path in [*run.iterdir(), run]:
        path.chmod(0o555 if path.is_dir() else 0o444)
    try:
        again = run_mjgear(["optimize", "--resume", run, "--workers", "1"])
    finally:
        for path in [run, *run.iterdir()]:
            path.chmod(0o755 if path.is_dir() else 0o644)
    assert again.returncode == 0, again.stderr
    assert "is read-only: the run was re-read from its archive; nothing was written" in again.stdout
    after = {p.name: (p.stat().st_mtime_ns, p.stat().st_size) for p in run.iterdir()}
    assert after == before  # no file written, none added (no -wal, -shm, .lock)
    # the same result as the writable re-read
    summary = [line for line in again.stdout.splitlines() if line.startswith(("tread", "height", "load_factor"))]
    assert summary and summary == [line for line in first.getvalue().splitlines()
                                   if line.startswith(("tread", "height", "load_factor"))]