"""A person's forearm on a mocap body in the Panda scene (experiments/moving/world.py and
experiments/moving/panda.py): the path played in MuJoCo, the controllers' tracked view of
it, the TCP distances to where it was, the speed sweep, the outputs and the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from passive_avoid.robots.panda import simulation_available

pytestmark = pytest.mark.skipif(not simulation_available(), reason="needs the [sim] extra")

if simulation_available():
    import mujoco

    from passive_avoid.exceptions import InvalidParameterError
    from passive_avoid.experiments import cli
    from passive_avoid.experiments.moving.panda import (
        moving_panda_claims,
        reach_at_speed,
        run_moving_panda,
    )
    from passive_avoid.experiments.moving.world import MovingWorld, has_moving_obstacles
    from passive_avoid.experiments.panda.experiment import run_experiment
    from passive_avoid.experiments.panda.trial import OBSTACLE_NAME, build_model
    from passive_avoid.experiments.reporting.verdicts import BEYOND
    from passive_avoid.experiments.scenes import PANDA_MOVING_SCENE, load_scene, with_values
    from passive_avoid.robots.panda.arm import PandaArm


@pytest.fixture(scope="module")
def scene():
    return load_scene(PANDA_MOVING_SCENE)


@pytest.fixture(scope="module")
def short(scene):
    """The scene cut to 2.4 s (the reach is over by 2.1 s)."""
    return with_values(scene, {"experiment.duration": 2.4})


def test_the_forearm_is_a_mocap_body_and_the_cube_is_not(scene):
    assert has_moving_obstacles(scene)
    model = build_model(scene)
    assert model.body(OBSTACLE_NAME.format(1)).mocapid[0] >= 0
    assert model.body(OBSTACLE_NAME.format(0)).mocapid[0] == -1
    assert not has_moving_obstacles(load_scene("panda_whole_arm"))


def test_the_world_plays_the_path_and_the_tracker_sees_it(scene):
    arm = PandaArm(build_model(scene))
    world = MovingWorld(scene, arm, seed=4)
    dt = scene.timestep
    times = dt * np.arange(1200)
    shift = world.start(7, times)
    assert abs(shift) <= 0.1 and world.start(7, times) == shift  # same draw per trial
    forearm = scene.build_obstacles(without_margin=True)[1]
    data = arm.data
    for k in range(700):  # through the reach in (1.1 .. 1.45 s at 1 m/s)
        world.move(data)
        mujoco.mj_step1(arm.model, data)
        world.observe(data)
        np.testing.assert_allclose(
            data.mocap_pos[world.mocap[0]], forearm.center_at(k * dt - shift)
        )
        mujoco.mj_step2(arm.model, data)
    tracked = world.tracked[1]
    np.testing.assert_allclose(tracked.center, forearm.center_at(699 * dt - shift), atol=1e-12)
    np.testing.assert_allclose(tracked.linear_velocity, forearm.motion.velocity(1.3), atol=1e-9)
    assert tracked.margin == 0.12 and tracked.distance_scaling == 0.1
    assert world.body[1].margin == 0.03 and world.body[1].distance_scaling == 0.05
    # the TCP's distance to where the forearm was, against a capsule built there
    points = np.array([[0.3, -0.06, 0.3], [0.2, 0.0, 0.55]])
    distances = world.distances(np.repeat(points[:1], 700, axis=0))
    for k in (0, 350, 699):
        moved = with_values(scene, {"obstacles[1].motion": None})
        start = np.array(moved.obstacles[1].data["start"]) - [0.475, -0.06, 0.55]
        centre = forearm.center_at(k * dt - shift)
        capsule = with_values(moved, {"obstacles[1].start": (centre + start).tolist(),
                                      "obstacles[1].end": (centre - start).tolist()})  # fmt: skip
        expected = capsule.build_obstacles(without_margin=True).distance(points[0])
        np.testing.assert_allclose(distances[k], expected, atol=1e-12)


def test_reach_at_speed_keeps_the_arrival_and_the_pause(scene):
    for speed in (0.5, 1.0, 2.0):
        variant = reach_at_speed(scene, speed)
        times = variant.obstacles[1].data["motion"]["times"]
        np.testing.assert_allclose(times, [1.45 - 0.35 / speed, 1.45, 1.75, 1.75 + 0.35 / speed])
        motion = variant.build_obstacles()[1].motion
        assert motion.max_speed == pytest.approx(speed)
    with pytest.raises(ValueError, match="speed: must be > 0"):
        reach_at_speed(scene, 0.0)
    linear = with_values(scene, {"obstacles[1].motion": {"type": "linear", "velocity": [1, 0, 0]}})
    with pytest.raises(ValueError, match="waypoint paths only"):
        reach_at_speed(linear, 1.0)


def test_a_trial_logs_the_forearm_and_the_tcp_distance_to_where_it_was(short):
    results = run_experiment(trials=1, seed=0, progress=None, scene=short)
    for trial in results.trials:
        log = trial.log
        assert log.mocap_pos.shape == (len(log.time), 1, 3)
        forearm = short.build_obstacles(without_margin=True)[1]
        # the trial's shift is the same for every condition
        world = MovingWorld(short, PandaArm(build_model(short)), 0)
        shift = world.start(0, log.time)
        np.testing.assert_allclose(log.mocap_pos[:, 0], forearm.center_at(log.time - shift))
        # the TCP distance is measured to the forearm ([metrics] obstacles = [1]) where it
        # was, not where it started
        np.testing.assert_allclose(log.box_distance, world.distances(log.position)[:, 1])
        static = short.build_obstacles(without_margin=True).distance(log.position)[:, 1]
        assert np.max(np.abs(static - log.box_distance)) > 0.1
    by_name = {s.condition: s for s in results.summaries}
    assert set(by_name) == {"whole-arm", "obstacle-aware", "velocity-preserving"}
    # the whole-arm arm's body spheres saw the forearm: some sphere's w rose above 0
    whole = results.condition_trials("whole-arm")[0]
    assert whole.log.body_weight.max() > 0.1


@pytest.fixture(scope="module")
def two_speeds(short, tmp_path_factory):
    """The study at two speeds, two trials, in one process (with its outputs)."""
    out = tmp_path_factory.mktemp("moving_panda")
    return out, run_moving_panda(short, speeds=(2.0, 0.5), trials=2, seed=1, out_dir=out,
                                 progress=None)  # fmt: skip


def test_run_moving_panda_writes_its_outputs(two_speeds):
    tmp_path, output = two_speeds
    assert [r.speed for r in output.runs] == [0.5, 2.0] and output.workers == 1
    section = moving_panda_claims(output)
    assert section.origin == BEYOND and len(section.claims) == 8
    report = (tmp_path / "report.md").read_text()
    assert "## Beyond the paper: a person's forearm reaches into the Panda's path" in report
    assert "SPEC" not in report
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary["speeds"]) == {"0.5", "2"}
    assert summary["claim_sections"]["panda_moving"]["origin"] == BEYOND
    for name in ("panda_moving_distance.png", "panda_moving_speeds.svg", "panda_table_2.md"):
        assert (tmp_path / name).is_file()


def test_worker_processes_do_not_change_the_results(short, two_speeds):
    _, serial = two_speeds
    lines = []
    parallel = run_moving_panda(short, speeds=(0.5, 2.0), trials=2, seed=1, progress=lines.append,
                                workers=2)  # fmt: skip
    assert parallel.workers == 2 and len(lines) == 2 and lines[0].startswith("0.5 m/s: ")
    for a, b in zip(serial.runs, parallel.runs, strict=True):
        assert a.speed == b.speed
        for s, p in zip(a.results.trials, b.results.trials, strict=True):
            np.testing.assert_equal(tuple(s.metrics), tuple(p.metrics))  # NaN == NaN
            np.testing.assert_array_equal(s.log.geom_distance, p.log.geom_distance)
    with pytest.raises(InvalidParameterError, match="workers"):
        run_moving_panda(short, speeds=(0.5,), trials=1, progress=None, workers=0)


def test_cli_errors_are_one_line(capsys, tmp_path):
    argv = ["panda", "--experiment", "moving", "--rerun", "x.rrd", "--out", str(tmp_path)]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--rerun: not available for --experiment moving" in err
