"""Parameter sweeps on Dask: sweep files, task seeds and files, resume, real local clusters.

The clusters are real ``distributed.LocalCluster``s of worker processes. The sweeps are
small (a shortened velocity-noise scene, two noise levels, 2 x 2 points) so that the whole
file runs in well under a minute on two shared cores.
"""

from __future__ import annotations

import csv
import io
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from passive_avoid.experiments.cli import main
from passive_avoid.experiments.sweep import (
    BUILTIN_SWEEPS,
    SweepError,
    load_sweep,
    run_sweep,
    run_task,
    sweep_tasks,
    task_seed,
)
from passive_avoid.experiments.sweep.store import TaskStore, read_table

TINY = """
name = "tiny"
scene = "velocity_noise"
seed = 7
epochs = 6
block = 2
controllers = ["obstacle_aware", "baseline"]
metrics = ["min_distance", "collided"]

[fixed]
"plant.steps" = {steps}
"experiment.levels" = [0.3, 0.6]
"experiment.example_level" = 0.3

[[axes]]
path = "controllers.obstacle_aware.s_obstacle"
values = [30.0, 60.0]
name = "s_obstacle"

[[axes]]
path = "controllers.obstacle_aware.gamma_critical"
values = [2.0, 4.0]
name = "gamma_critical"
"""


def _sweep_file(
    tmp_path: Path, name: str = "tiny.toml", steps: int = 150, changes: dict | None = None
) -> Path:
    text = TINY.format(steps=steps)
    for old, new in (changes or {}).items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text)
    return path


def _reference_csv(sweep, tmp_path: Path) -> bytes:
    """The sweep computed task by task in this process, without Dask."""
    out = tmp_path / "reference"
    store = TaskStore(out, sweep).open()
    tasks = sweep_tasks(sweep)
    for task in tasks:
        store.write(task, run_task(task))
    table, _ = store.combine(tasks)
    store.write_results(table)
    return (out / "results.csv").read_bytes()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The tiny sweep's file and its ``results.csv`` computed in this process."""
    folder = tmp_path_factory.mktemp("tiny")
    path = _sweep_file(folder)
    return path, _reference_csv(load_sweep(path), folder)


@pytest.fixture(scope="module")
def cluster():
    """A real local cluster of two worker processes, warmed up (kernels loaded)."""
    from distributed import Client

    from passive_avoid.experiments.sweep.engine import local_cluster

    with local_cluster(2, dashboard=False) as local, Client(local) as client:
        client.run(_warm_up)
        yield client


def _warm_up() -> None:
    from passive_avoid.experiments.point_mass.runner import noise_sweep_runs
    from passive_avoid.experiments.scenes import load_scene, with_values

    scene = with_values(load_scene("velocity_noise"), {"plant.steps": 5})
    noise_sweep_runs(scene, 1, 0, examples=0)


# ----------------------------------------------------------------------- sweep files


def test_the_shipped_sweeps_read_and_name_their_axes():
    for name in BUILTIN_SWEEPS:
        sweep = load_sweep(name)
        assert sweep.name == name and len(sweep.axes) == 2
        assert (
            len(sweep.scenes) == len(sweep.points) == np.prod([len(a.values) for a in sweep.axes])
        )
    gains = load_sweep("gains")
    assert gains.axes[0].values == tuple(np.linspace(10.0, 100.0, 10))
    assert [d.name for d in gains.dimensions] == ["s_obstacle", "gamma_critical", "level"]
    scaling = load_sweep("distance-scaling")
    assert np.allclose(np.diff(np.log(scaling.axes[0].values)), np.log(30.0) / 6)
    assert load_sweep("panda-push").controllers == ("obstacle-aware", "velocity-preserving")


def test_points_carry_their_values_into_the_scenes(tmp_path):
    sweep = load_sweep(_sweep_file(tmp_path))
    assert sweep.points == [(30.0, 2.0), (30.0, 4.0), (60.0, 2.0), (60.0, 4.0)]
    aware = sweep.scenes[2]["controllers"]["obstacle_aware"]
    assert (aware["s_obstacle"], aware["gamma_critical"]) == (60.0, 2.0)
    assert sweep.scenes[2]["plant"]["steps"] == 150
    assert list(sweep.scenes[0]["controllers"]) == ["obstacle_aware", "baseline"]
    assert [(b.first, b.count) for b in sweep.blocks()] == [(0, 2), (2, 2), (4, 2)]


def test_task_seeds_depend_only_on_base_seed_point_and_block(tmp_path):
    sweep = load_sweep(_sweep_file(tmp_path))
    tasks = sweep_tasks(sweep)
    assert len(tasks) == 12 and len({t.seed for t in tasks}) == 12
    for task in tasks:
        expected = np.random.SeedSequence([7, task.point, task.block]).generate_state(1)[0]
        assert task.seed == task_seed(7, task.point, task.block) == int(expected)
    # a longer sweep keeps the seeds of the blocks both have (more epochs = more blocks)
    longer = load_sweep(
        _sweep_file(tmp_path, "longer.toml", changes={"epochs = 6": "epochs = 10"})
    )
    assert [t.seed for t in sweep_tasks(longer) if t.block < 3][:3] == [t.seed for t in tasks[:3]]


def _bad(tmp_path, old: str, new: str) -> Path:
    text = TINY.format(steps=150)
    assert old in text, old
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("gamma_critical\"\nvalues", "gamma_criticl\"\nvalues",
         r"'axes\[1\]' \(controllers.obstacle_aware.gamma_criticl = 2.0\).*'controllers."
         r"obstacle_aware.gamma_criticl' is not a parameter"),
        ('path = "controllers.obstacle_aware.s_obstacle"', 'path = "plantx.dt"',
         r"'axes\[0\]' \(plantx.dt = 30.0\).*the scene has no 'plantx'"),
        ("values = [30.0, 60.0]", "values = [30.0, -60.0]",
         r"'axes\[0\]' \(controllers.obstacle_aware.s_obstacle = -60.0\).*must be > 0"),
        ("values = [30.0, 60.0]", "values = [30.0, 120.0]",
         r"point 2 \(s_obstacle = 120.0, gamma_critical = 2.0\).*discrete-time bound"),
        ("values = [30.0, 60.0]", 'values = [30.0, "a"]', r"'axes\[0\].values' must be all"),
        ("values = [30.0, 60.0]", "values = [30.0, 30.0]", r"'axes\[0\].values' lists a value"),
        ("values = [30.0, 60.0]", "linspace = [1.0, 2.0]", r"'axes\[0\].linspace' must be"),
        ("values = [30.0, 60.0]", "logspace = [0.0, 2.0, 3]", r"'axes\[0\].logspace' start"),
        ("values = [30.0, 60.0]", "values = []", r"'axes\[0\].values' must be a non-empty"),
        ('name = "gamma_critical"', 'name = "s_obstacle"', r"'axes\[1\].name' 's_obstacle' is"),
        ('name = "gamma_critical"', 'name = "epoch"', r"'axes\[1\].name' 'epoch' is taken"),
        ("epochs = 6", "epochs = 0", r"'epochs' must be >= 1"),
        ("block = 2", "block = 2.5", r"'block' expected an integer"),
        ("seed = 7", "seed = 7\nsed = 1", r"unknown key 'sed'"),
        ('"obstacle_aware", "baseline"]', '"obstacle_aware", "pid"]',
         r"'controllers\[1\]' 'pid' is not one of the scene's controllers"),
        ('"collided"]', '"max_torque"]', r"'metrics\[1\]' 'max_torque' is not one of"),
        ('scene = "velocity_noise"', 'scene = "qualitative"', r"'scene' sweeps run noise-sweep"),
        ('scene = "velocity_noise"', 'scene = "no/such.toml"', r"'scene' = 'no/such.toml'"),
        ('"experiment.example_level" = 0.3', '"experiment.example_level" = 0.4',
         r"'fixed' 'experiment.example_level' must be one of the levels"),
        ('"plant.steps"', '"title"', r"'fixed' 'title' changes no simulation"),
        ('controllers = ["obstacle_aware", "baseline"]', 'controllers = ["baseline"]',
         r"'axes\[0\].path' 'controllers.obstacle_aware.s_obstacle': the sweep does not run"),
        ('name = "tiny"', 'name = "tiny one"', r"'name' must be letters"),
        ("[[axes]]", "[[axes]]\nspacing = 1", r"unknown key 'axes\[0\].spacing'"),
    ],
)  # fmt: skip
def test_bad_sweep_files_raise_errors_naming_the_file_and_the_key(tmp_path, old, new, message):
    path = _bad(tmp_path, old, new)
    with pytest.raises(SweepError, match=message) as error:
        load_sweep(path)
    assert str(path) in str(error.value)


def test_bad_sweep_files_fail_the_command_in_one_line(tmp_path, capsys):
    path = _bad(tmp_path, "values = [30.0, 60.0]", "values = [30.0, -60.0]")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "must be > 0" in err and str(path) in err
    for argv, fragment in [
        (["sweep", "nope"], "cannot read the sweep file"),
        (["sweep", "quick", "--workers", "0"], "--workers: must be >= 1"),
        (["sweep", "quick", "--scheduler", "localhost:8786"], "--scheduler: expected tcp://"),
        (["sweep", "quick", "--workers", "2", "--scheduler", "tcp://x:1"], "not allowed with"),
    ]:
        try:
            status = main([*argv, "--out", str(tmp_path / "out2")])
        except SystemExit as stop:
            status = stop.code
        assert status == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and fragment in err, err


# ----------------------------------------------------------------------- file format


def test_task_files_round_trip_and_an_output_folder_holds_one_sweep(tmp_path):
    sweep = load_sweep(_sweep_file(tmp_path))
    task = sweep_tasks(sweep)[5]
    result = run_task(task)
    columns = result.columns
    assert list(columns) == ["point", "s_obstacle", "gamma_critical", "level", "controller",
                             "epoch", "seed", "min_distance", "collided"]  # fmt: skip
    assert len(columns["point"]) == 2 * 2 * 2  # levels x controllers x epochs of the block
    assert set(columns["epoch"]) == {task.first_epoch, task.first_epoch + 1}
    np.testing.assert_array_equal(columns["collided"], columns["min_distance"] < 0)
    store = TaskStore(tmp_path / "out", sweep).open()
    path = store.write(task, result)
    back, meta = read_table(path)
    assert list(back) == list(columns)
    for name, values in columns.items():
        assert back[name].dtype.kind == np.asarray(values).dtype.kind, name
        np.testing.assert_array_equal(back[name], values)
    assert (meta["seed"], meta["point"], meta["block"]) == (task.seed, task.point, task.block)
    assert meta["fingerprint"] == sweep.fingerprint and meta["elapsed"] == result.elapsed
    assert store.finished(sweep_tasks(sweep)) == [task]
    assert not list(store.tasks_dir.glob(".*"))  # no temporary left behind
    # the same folder refuses another sweep; a folder of other files is refused too
    other = load_sweep(_sweep_file(tmp_path, "other.toml", changes={"seed = 7": "seed = 8"}))
    with pytest.raises(SweepError, match="holds the results of another sweep"):
        TaskStore(tmp_path / "out", other).open()
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(SweepError, match="is not a sweep folder"):
        TaskStore(tmp_path / "mine", sweep).open()
    # the combined table: CSV and Parquet hold the same rows
    store.write_results(store.combine([task])[0])
    table, _ = read_table(tmp_path / "out" / "results.parquet")
    rows = list(csv.DictReader(io.StringIO((tmp_path / "out" / "results.csv").read_text())))
    assert len(rows) == len(table["point"])
    np.testing.assert_array_equal([float(r["min_distance"]) for r in rows], table["min_distance"])
    assert [r["controller"] for r in rows] == list(table["controller"])


# ----------------------------------------------------------------------- real clusters


def test_one_and_two_workers_give_the_rows_of_an_in_process_run(
    tmp_path, cluster, reference, capsys
):
    sweep_path, reference = reference
    sweep = load_sweep(sweep_path)
    one = tmp_path / "one"
    assert main(["sweep", str(sweep_path), "--workers", "1", "--out", str(one)]) == 0
    assert "12 computed, 0 failed" in capsys.readouterr().out
    two = run_sweep(sweep, tmp_path / "two", client=cluster, progress=False, report=False)
    assert two.workers == 2 and two.computed == 12 and not two.failed
    assert (one / "results.csv").read_bytes() == reference
    assert (tmp_path / "two" / "results.csv").read_bytes() == reference
    rows = list(csv.DictReader(io.StringIO(reference.decode())))
    assert len(rows) == 4 * 2 * 2 * 6  # points x levels x controllers x epochs
    keys = {(r["point"], r["level"], r["controller"], r["epoch"]) for r in rows}
    assert len(keys) == len(rows)
    # the report's statistics are those of the rows
    for name in ("heatmap_collision_rate", "difference_min_distance", "lines_s_obstacle"):
        assert (one / "figures" / f"{name}.png").stat().st_size > 0
        assert (one / "figures" / f"{name}.svg").stat().st_size > 0
    assert (
        "![heatmap_collision_rate](figures/heatmap_collision_rate.png)"
        in (one / "report.md").read_text()
    )
    differences = list(csv.DictReader((one / "differences.csv").open()))
    first = differences[0]
    pick = [r for r in rows if r["point"] == first["point"] and r["level"] == first["level"]]
    aware = np.array(
        [float(r["min_distance"]) for r in pick if r["controller"] == "obstacle_aware"]
    )
    base = np.array([float(r["min_distance"]) for r in pick if r["controller"] == "baseline"])
    assert float(first["min_distance_diff"]) == pytest.approx(np.mean(aware - base), rel=1e-12)
    assert float(first["min_distance_low"]) <= float(first["min_distance_diff"])
    # a finished folder needs no cluster: nothing is computed, the same bytes are written
    again = run_sweep(sweep, one, progress=False, report=False)
    assert (again.skipped, again.computed, again.workers) == (12, 0, 0)
    assert (one / "results.csv").read_bytes() == reference


def test_a_killed_client_resumes_with_only_the_missing_tasks(tmp_path, cluster, reference):
    sweep_path, expected = reference
    sweep = load_sweep(sweep_path)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "passive_avoid.experiments", "sweep", str(sweep_path),
               "--scheduler", cluster.scheduler.address, "--out", str(out)]  # fmt: skip
    client = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not list(out.glob("tasks/*.parquet")) and time.monotonic() < deadline:
            assert client.poll() is None, "the sweep ended before it could be killed"
            time.sleep(0.005)
        os.kill(client.pid, signal.SIGKILL)
    finally:
        client.wait()
    done_before = len(list(out.glob("tasks/*.parquet")))
    assert 0 < done_before < sweep.tasks_count
    assert not (out / "results.csv").exists()
    resumed = run_sweep(sweep, out, client=cluster, progress=False, report=False)
    assert resumed.skipped == done_before and resumed.computed == sweep.tasks_count - done_before
    assert (out / "results.csv").read_bytes() == expected


def test_a_worker_killed_mid_task_has_its_task_retried(tmp_path, cluster):
    # two tasks (one per worker) of ~1.5 s each: 2 levels x 2 controllers x 1500 runs x
    # 400 steps; a start event arrives within milliseconds, so the kill lands mid-task
    changes = {"epochs = 6": "epochs = 1500", "block = 2": "block = 1500"}
    changes["values = [2.0, 4.0]"] = "values = [2.0]"
    sweep = load_sweep(_sweep_file(tmp_path, steps=400, changes=changes))
    out = tmp_path / "out"
    pids = cluster.run(os.getpid)
    killed: dict[str, tuple[int, str]] = {}

    earlier = set(cluster.get_events())  # the topics of the earlier tests' runs

    def kill_a_worker_running_a_task() -> None:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            for topic, log in cluster.get_events().items():
                if topic.startswith("passive-avoid-sweep-") and topic not in earlier and log:
                    started = log[0][1]  # the first task to start, and where it runs
                    os.kill(pids[started["worker"]], signal.SIGKILL)
                    killed[started["worker"]] = (pids[started["worker"]], started["key"])
                    return
            time.sleep(0.005)

    killer = threading.Thread(target=kill_a_worker_running_a_task)
    killer.start()
    run = run_sweep(sweep, out, client=cluster, progress=False, report=False)
    killer.join()
    assert killed, "no worker was killed"
    assert not run.failed and run.computed == 2, run
    assert run.retried >= 1, (run, killed)
    ((pid, task),) = killed.values()
    record = read_table(out / "tasks" / f"{task}.parquet")[1]
    assert not record["worker"].endswith(f":{pid}")  # the killed task finished elsewhere
    # the rows are those of an undisturbed run
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 2 * 2 * 2 * 1500
    retried_task = next(t for t in sweep_tasks(sweep) if t.key == task)
    alone = run_task(retried_task).columns
    keys = zip(alone["level"], alone["controller"], alone["epoch"], strict=True)
    expected = dict(zip(keys, alone["min_distance"], strict=True))
    got = {
        (float(r["level"]), r["controller"], int(r["epoch"])): float(r["min_distance"])
        for r in rows
        if r["point"] == str(retried_task.point)
    }
    assert got == expected
