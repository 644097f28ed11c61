"""Every script in ``examples/`` runs and prints what its docstring promises."""

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run(name: str, *args: str) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / f"{name}.py"), *args],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_every_example_is_listed_and_tested():
    listed = (EXAMPLES / "README.md").read_text(encoding="utf-8")
    scripts = sorted(p.stem for p in EXAMPLES.glob("*.py"))
    assert len(scripts) >= 5
    tested = set(re.findall(r'run\("(\w+)"', Path(__file__).read_text(encoding="utf-8")))
    for name in scripts:
        assert f"`{name}.py`" in listed and name in tested, name


def test_scene_3d():
    out = run("scene_3d", "--agents", "20")
    assert "20 agents, 3-D, 3 obstacles" in out
    assert len(re.findall(r"closest distance: mean [+-]\d", out)) == 2


def test_room_3d():
    out = run("room_3d", "--agents", "4")
    assert "3-D room with 5 obstacles (Boundary, Cuboid, Capsule, Cylinder, PointCloud)" in out
    assert len(re.findall(r"forearm [+-]\d+ mm", out)) == 2


def test_torque_loop():
    out = run("torque_loop", "--seconds", "1.2")
    assert "recommended for m = 2.0 kg" in out and "control step (ds + force)" in out


def test_custom_plant():
    out = run("custom_plant", "--agents", "50")
    rates = [int(r) for r in re.findall(r"(\d+)% of 50 runs collide", out)]
    assert len(rates) == 2


def test_passivity_plots(tmp_path):
    pytest.importorskip("matplotlib")
    run("passivity_plots", "--out", str(tmp_path))
    for name in ("passivity_region", "damping_basis"):
        assert (tmp_path / f"{name}.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="needs [sim]")
def test_panda_mujoco_loop():
    out = run("panda_mujoco_loop", "--seconds", "0.4")
    assert re.search(r"closest TCP distance to the box \d+ mm", out)
