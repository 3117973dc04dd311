"""`mjgear optimize` from the command line, on the analytic stand-in model: its error paths,
its Dask path, and a kill in the middle of the SQP followed by a resume.

The analytic model (``mjgear.optimize.evaluation.analytic_metrics``) has a closed-form optimum, so a
run that resumes wrongly (repeats, loses or reorders evaluations) shows in the archive and
in the result, not only in the exit code.
"""

from __future__ import annotations

import io
import os
import signal
from pathlib import Path

import pytest

from mjgear.optimize.archive import Archive
from mjgear.cli import main
from mjgear.optimize.trust_region import REPLICATES

PROBLEM = """\
name = "analytic-cli"
model = "analytic"
formulation = "n_min"
[variables]
names = ["tread", "height"]
[optimizer]
method = "paper"
doe_size = 6
sqp_iterations = 6
sqp_tolerance = 1e-9
"""


def _problem_file(tmp_path: Path, text: str = PROBLEM) -> Path:
    path = tmp_path / "analytic.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _rows(run_dir: Path) -> list[tuple]:
    with Archive(run_dir / "archive.sqlite") as archive:
        return archive.rows()


def test_resume_of_a_directory_that_holds_no_run_is_refused(tmp_path, capsys):
    assert main(["optimize", "--resume", str(tmp_path / "nothing")], out=io.StringIO()) == 2
    assert "not a run directory" in capsys.readouterr().err


def test_a_run_directory_of_another_problem_is_refused(tmp_path, capsys):
    problem = _problem_file(tmp_path)
    run_dir = tmp_path / "run"
    assert main(["optimize", str(problem), "-o", str(run_dir), "--workers", "1", "--budget", "3"], out=io.StringIO()) == 0
    other = tmp_path / "other.toml"
    other.write_text(PROBLEM.replace("doe_size = 6", "doe_size = 7"), encoding="utf-8")
    assert main(["optimize", str(other), "-o", str(run_dir), "--workers", "1"], out=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert "holds a run of another problem" in err and "--resume" in err
    assert len(_rows(run_dir)) == 3  # nothing written by the refused run


def test_neither_a_problem_nor_resume_is_an_error(capsys):
    assert main(["optimize"], out=io.StringIO()) == 2
    assert "give a problem file, or --resume DIR" in capsys.readouterr().err


def _killed_at(problem: str, run_dir: str, kill_at: int) -> None:
    """Child process: run the CLI and die by SIGKILL in evaluation number ``kill_at`` (no cleanup)."""
    from mjgear.optimize import evaluation

    model = evaluation.MODEL_FUNCTIONS["analytic"]
    calls = []

    def killing(*args):
        calls.append(1)
        if len(calls) == kill_at:
            os.kill(os.getpid(), signal.SIGKILL)
        return model(*args)

    evaluation.MODEL_FUNCTIONS["analytic"] = killing
    main(["optimize", problem, "-o", run_dir, "--workers", "1"], out=io.StringIO())


def test_a_kill_during_the_sqp_resumes_to_the_same_result(tmp_path, run_until_killed):
    """SIGKILL in the middle of the SQP, two evaluations before the end of an uninterrupted
    run (after the DOE, screening and noise probe): the resumed run re-simulates nothing that
    was archived and ends with the archive and the result of the uninterrupted run."""
    from mjgear.io import read_json

    problem = _problem_file(tmp_path)
    whole_dir, killed_dir = tmp_path / "whole", tmp_path / "killed"
    assert main(["optimize", str(problem), "-o", str(whole_dir), "--workers", "1"], out=io.StringIO()) == 0
    whole = _rows(whole_dir)
    kill_at = len(whole) - 2 - REPLICATES  # the run ends with REPLICATES drops verifying its best design
    history = read_json(whole_dir / "result.json")["result"]["history"]
    assert [r["stage"] for r in history][kill_at - 1] == "sqp"  # the evaluation killed is an SQP one
    assert run_until_killed(_killed_at, (str(problem), str(killed_dir), kill_at)) == -signal.SIGKILL
    assert len(_rows(killed_dir)) == kill_at - 1  # every finished evaluation was committed
    resumed = io.StringIO()
    assert main(["optimize", "--resume", str(killed_dir), "--workers", "1"], out=resumed) == 0
    assert f"; {len(whole) - kill_at + 1} drops run" in resumed.getvalue()
    assert _rows(killed_dir) == whole
    assert read_json(killed_dir / "result.json")["result"]["fun"] == read_json(whole_dir / "result.json")["result"]["fun"]


@pytest.mark.slow
def test_the_cli_runs_on_a_dask_scheduler(tmp_path):
    """`--scheduler ADDR` sends the drops to a Dask cluster and writes the archive the local
    run writes (same rows, same order)."""
    distributed = pytest.importorskip("distributed")
    problem = _problem_file(tmp_path)
    assert main(["optimize", str(problem), "-o", str(tmp_path / "local"), "--workers", "1"], out=io.StringIO()) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        out = io.StringIO()
        assert main(["optimize", str(problem), "-o", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address],
                    out=out) == 0
    assert _rows(tmp_path / "dask") == _rows(tmp_path / "local")


def test_scheduler_without_dask_says_how_to_install(tmp_path, capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_distributed(name, *args, **kwargs):
        if name == "distributed" or name.startswith("distributed."):
            raise ImportError("No module named 'distributed'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    problem = _problem_file(tmp_path)
    assert main(["optimize", str(problem), "-o", str(tmp_path / "run"), "--scheduler", "tcp://127.0.0.1:1"],
                out=io.StringIO()) == 2
    assert "pip install 'mjgear[dask]'" in capsys.readouterr().err


def test_a_short_budget_is_warned_and_a_resume_keeps_the_runs_budget(tmp_path, capsys):
    """`--budget 5` with the trust region on two variables (7 drops for a model step): the
    warning and its plan are printed before the run, the progress bar counts to 5; `--resume`
    without `--budget` keeps those 5 (replayed, nothing new) and says so; `--resume --budget 9`
    makes it 9 drops in all, the archive's included."""
    problem = _problem_file(tmp_path, PROBLEM.replace('method = "paper"', 'method = "trust-region"'))
    run_dir = tmp_path / "run"
    text = io.StringIO()
    assert main(["optimize", str(problem), "-o", str(run_dir), "--workers", "1", "--budget", "5"], out=text) == 0
    printed = text.getvalue()
    assert "warning: A budget of 5 drops is below the 7 the trust region needs for one model step" in printed
    assert printed.index("warning: A budget") < printed.index("drops spent")
    assert "/5 drops" in capsys.readouterr().err
    archived = len(_rows(run_dir))
    text = io.StringIO()
    assert main(["optimize", "--resume", str(run_dir), "--workers", "1"], out=text) == 0
    assert (f"budget: the 5 drops the run was started with, {archived} of them in its archive (--budget N sets another, "
            "in all)") in text.getvalue()
    assert len(_rows(run_dir)) == archived  # replayed: no new drop
    text = io.StringIO()
    assert main(["optimize", "--resume", str(run_dir), "--workers", "1", "--budget", "9"], out=text) == 0
    assert (f"budget: 9 drops in all, the {archived} in the run's archive included (it was started with a budget of 5)"
            in text.getvalue())
    assert archived < len(_rows(run_dir)) <= archived + 9
