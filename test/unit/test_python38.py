"""The source is Python 3.8 (stock ROS Noetic on Ubuntu 20.04), and the pure core without torch runs there.

The interpreter: ``$DRL_NAV_PYTHON38``, else a pyenv 3.8 or ``python3.8`` on PATH that works; the tests skip
without one.  The episode test also needs numpy, PyYAML and OpenCV in that interpreter (the tested pins:
requirements-py38-core.txt); it skips without them.
"""
from __future__ import annotations

import glob
import os
import shutil
import subprocess

import pytest

from ros_fixtures import SRC_DIR

COMPILE_EVERY_FILE = """
import pathlib, sys
failed = []
for path in sorted(pathlib.Path(sys.argv[1]).rglob("*.py")):
    try:
        compile(path.read_text(encoding="utf-8"), str(path), "exec", dont_inherit=True)
    except SyntaxError as error:
        failed.append("%s:%s: %s" % (path, error.lineno, error.msg))
print("\\n".join(failed))
print("compiled under %d.%d" % sys.version_info[:2])
"""

RUN_EPISODES = """
import sys
from drl_nav.env import NavEnv
for world in ("train", "test1", "test2", "test3"):
    env = NavEnv.from_world(world, seed=0)
    state, info = env.reset()
    done, steps = False, 0
    while not done:
        state, reward, terminated, truncated, info = env.step([0.5, 0.1])
        done, steps = terminated or truncated, steps + 1
    assert state.shape == (24,) and info["outcome"] in ("goal", "collision", "timeout"), (world, info["outcome"])
print("torch" in sys.modules, "rospy" in sys.modules)
"""


def python38() -> str:
    candidates = [os.environ.get("DRL_NAV_PYTHON38", "")]
    candidates += sorted(glob.glob(os.path.expanduser("~/.pyenv/versions/3.8*/bin/python3.8")))
    candidates.append(shutil.which("python3.8") or "")
    for candidate in filter(None, candidates):
        probe = subprocess.run([candidate, "-c", "import sys; print(sys.version_info[:2] == (3, 8))"],
                               capture_output=True, text=True)
        if probe.returncode == 0 and probe.stdout.strip() == "True":
            return candidate
    pytest.skip("no Python 3.8 interpreter (set DRL_NAV_PYTHON38)")


def test_every_source_file_compiles_under_python38():
    result = subprocess.run([python38(), "-c", COMPILE_EVERY_FILE, str(SRC_DIR)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    *failures, last = result.stdout.strip().split("\n")
    assert last == "compiled under 3.8" and not [f for f in failures if f], "\n".join(failures)


def test_pure_core_runs_episodes_under_python38():
    interpreter = python38()
    missing = subprocess.run([interpreter, "-c", "import numpy, yaml, cv2"], capture_output=True, text=True)
    if missing.returncode != 0:
        pytest.skip("%s lacks numpy, PyYAML or OpenCV: %s" % (interpreter, missing.stderr.strip().splitlines()[-1]))
    env = dict(os.environ, PYTHONPATH=str(SRC_DIR), PYTHONDONTWRITEBYTECODE="1")
    result = subprocess.run([interpreter, "-c", RUN_EPISODES], env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split() == ["False", "False"]  # neither torch nor rospy was needed
