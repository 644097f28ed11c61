"""The command line's boundary: one-line errors with exit status 2, outputs replaced whole."""

import os

import pytest

from passive_avoid.experiments import cli
from passive_avoid.experiments.cli import main


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["reproduce", "--epochs", "-3"], "--epochs: must be >= 1, got -3"),
        (["reproduce", "--epochs", "0"], "--epochs: must be >= 1, got 0"),
        (["reproduce", "--epochs", "many"], "--epochs: expected an integer"),
        (["reproduce", "--only", "nope"], "--only: unknown experiment(s) nope"),
        (["panda", "--trials", "0"], "--trials: must be >= 1"),
        (["verify", "--samples", "0"], "--samples: must be >= 1"),
        (["run", "no/such/scene.toml"], "cannot read the scene file"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
    ],
)
def test_bad_arguments_are_one_line_with_status_2(argv, fragment, capsys, tmp_path):
    argv = [*argv, "--out", str(tmp_path / "out")] if argv[0] != "frobnicate" else argv
    try:
        status = main(argv)
    except SystemExit as stop:  # argparse exits itself
        status = stop.code
    assert status == 2
    assert fragment in _one_line_error(capsys)


def test_out_must_be_a_writable_folder(tmp_path, capsys):
    a_file = tmp_path / "results.txt"
    a_file.write_text("not a folder")
    assert main(["reproduce", "--only", "discrete_time_2", "--out", str(a_file)]) == 2
    assert "is a file, expected a folder" in _one_line_error(capsys)
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    # root may write anywhere it has the permission bits; nobody may create folders in /proc
    target = locked / "out" if not os.access(locked, os.W_OK) else "/proc/passive-avoid/out"
    try:
        assert main(["reproduce", "--out", str(target)]) == 2
        assert "cannot write to" in _one_line_error(capsys)
    finally:
        locked.chmod(0o700)


def test_an_interrupted_run_leaves_the_previous_outputs(tmp_path, monkeypatch, capsys):
    out = tmp_path / "results"
    assert main(["reproduce", "--only", "discrete_time_2", "--out", str(out)]) == 0
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert (out / "report.md").is_file() and (out / "data" / "discrete_time_2.csv").is_file()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    import passive_avoid.experiments as experiments

    monkeypatch.setattr(experiments, "run_scene", interrupted)
    assert main(["reproduce", "--only", "discrete_time_1", "--out", str(out)]) == 130
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]  # no staging left
    assert cli.PROG in capsys.readouterr().err
