"""The examples run (so that they cannot rot)."""

import subprocess
import sys

from conftest import ROOT


def test_pink_style_example():
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "pink_style.py")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "step: median" in done.stdout and "tracking error" in done.stdout


def test_pose_around_obstacle_example():
    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / "pose_around_obstacle.py")],
        capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "closest to the ball" in done.stdout
