"""passive-avoid verify: the checks pass where they should and fail where they should."""

import json

import numpy as np
import pytest

import passive_avoid as pa
from passive_avoid.experiments.cli import main
from passive_avoid.experiments.scenes import load_scene
from passive_avoid.experiments.verify import verify_scene
from passive_avoid.experiments.verify.continuity import check_continuity
from passive_avoid.experiments.verify.passivity import check_passivity
from passive_avoid.experiments.verify.sampling import sample_states


@pytest.fixture(scope="module")
def velocity_noise_checks():
    return verify_scene(load_scene("velocity_noise"), samples=600, seed=1)


def test_every_check_comes_out_as_expected(velocity_noise_checks):
    unexpected = [r for r in velocity_noise_checks if not r.as_expected]
    assert unexpected == []
    kinds = {r.check for r in velocity_noise_checks}
    assert kinds == {
        "passivity",
        "discrete bound",
        "energy",
        "continuity",
        "collision lemma",
        "energy tank",
    }
    # gains above the bound and on the bound are expected to fail, and do
    failures = [r for r in velocity_noise_checks if r.expected == "fails"]
    assert len(failures) >= 4 and all(r.outcome == "fails" for r in failures)


def test_passivity_check_detects_an_active_controller():
    """A damping matrix with a negative eigenvalue injects energy: the check must say so."""
    scene = load_scene("velocity_noise")
    obstacles = scene.build_obstacles()
    field = scene.dynamics.build(obstacles)
    states = sample_states(scene, field, 300, np.random.default_rng(0))

    class Active(pa.VelocityPreservingController):
        def damping(self, x, xdot, f, geometry=None):
            d = super().damping(x, xdot, f)
            return d - 60.0 * np.eye(2)  # eigenvalues 40 - 60 and 5 - 60

    rows = check_passivity("broken", Active(40.0, 5.0), states)
    assert rows[0].outcome == "fails"
    assert rows[0].details["violations_outside_region"] > 10
    assert rows[0].details["states_with_indefinite_damping"] == 300
    honest = check_passivity("ours", pa.VelocityPreservingController(40.0, 5.0), states)
    assert honest[0].outcome == "holds" and honest[0].details["violations_outside_region"] == 0


def test_continuity_check_detects_a_jump():
    """A force that switches S_1 without the (f - xdot) . n factor jumps: it must fail."""
    obstacles = pa.ObstacleSet([pa.Cuboid([0, 0], [1, 1])])

    class Jumpy(pa.ObstacleAwareController):
        def force(self, x, xdot, f, geometry=None):
            force = super().force(x, xdot, f)
            normal = self.obstacles.normal(x)[..., 0, :]
            pushed = np.einsum("...i,...i->...", np.asarray(f) - xdot, normal) > 0
            return force + 5.0 * pushed[..., None] * normal

    rows = check_continuity("jumpy", Jumpy(obstacles, 50, 40, 5), np.random.default_rng(0))
    leaving = next(r for r in rows if "leaving" in r.claim)
    assert leaving.outcome == "fails"
    honest = check_continuity("ours", pa.ObstacleAwareController(obstacles, 50, 40, 5),
                              np.random.default_rng(0))  # fmt: skip
    assert all(r.outcome == "holds" for r in honest)


def test_cli_verify_writes_the_report(tmp_path, capsys):
    out = tmp_path / "verify"
    assert main(["verify", "position_noise", "--samples", "300", "--out", str(out)]) == 0
    report = (out / "verification.md").read_text()
    assert "0 unexpected" in report.replace("**", "")
    record = json.loads((out / "verification.json").read_text())
    assert record["unexpected"] == 0 and record["samples"] == 300 and record["version"]
    assert "unexpected" in capsys.readouterr().out
