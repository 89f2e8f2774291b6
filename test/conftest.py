"""Shared test setup.

* ``drl_nav`` imports from ``src/`` when no devel space is sourced. When one is (``make test``), its
  ``drl_nav/__init__.py`` comes first on PYTHONPATH and joins ``src/drl_nav`` with the generated
  ``drl_nav.msg`` / ``drl_nav.srv``; ``src/`` is therefore only appended, never put in front.
* Tests marked ``ros`` need that devel space and Debian's ROS tools. Without them they are skipped
  with the reason, or fail when ``DRL_NAV_REQUIRE_ROS=1`` (``make test`` sets it, so CI cannot
  pass by skipping them).
* The ``one_torch_thread`` fixture (``pytestmark = pytest.mark.usefixtures("one_torch_thread")``).
* The ``roscore`` fixture: a real roscore on a free port; see ``test/ros_fixtures.py``.
"""
from __future__ import annotations

import importlib.util
import os
import shutil
import sys
import tempfile

import pytest

import ros_fixtures

if importlib.util.find_spec("drl_nav") is None:
    sys.path.append(str(ros_fixtures.SRC_DIR))

_devel_space_problem = []  # memo: [reason or None], filled on first use


def pytest_configure(config):
    # rospack, roslaunch and rospy write caches and logs to ROS_HOME (default ~/.ros); keep them in a
    # tmp dir for the session. The roscore fixture points them at each test's own tmp dir.
    config.drl_nav_ros_home = tempfile.mkdtemp(prefix="drl_nav-ros-home-")
    os.environ["ROS_HOME"] = config.drl_nav_ros_home
    os.environ["ROS_LOG_DIR"] = os.path.join(config.drl_nav_ros_home, "log")


def pytest_unconfigure(config):
    shutil.rmtree(getattr(config, "drl_nav_ros_home", ""), ignore_errors=True)


def _ros_unavailable_reason():
    if not _devel_space_problem:
        _devel_space_problem.append(ros_fixtures.devel_space_problem())
    return _devel_space_problem[0]


def pytest_runtest_setup(item):
    if item.get_closest_marker("ros") is None:
        return
    reason = _ros_unavailable_reason()
    if reason is None:
        return
    if os.environ.get("DRL_NAV_REQUIRE_ROS") == "1":
        pytest.fail("ROS test cannot run: %s" % reason, pytrace=False)
    pytest.skip(reason)


@pytest.fixture
def one_torch_thread():
    """One torch thread for the test (tiny tensors: a second thread only adds synchronisation, and stalls on a
    busy machine); the previous count is restored after it."""
    import torch

    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


@pytest.fixture
def roscore(tmp_path, monkeypatch):
    """A fresh ``roscore`` on a free port for this test (a :class:`ros_fixtures.RosCore`).

    Use ``roscore.launch(...)`` to start launch files, nodes or commands against it, and
    ``roscore.env`` for any other subprocess. ROS_MASTER_URI, ROS_HOME and ROS_LOG_DIR are also set
    in this process's environment for the test (for ``rosgraph`` clients), and logs stay in the
    test's tmp dir. Teardown stops every launched process, then the master.
    """
    core = ros_fixtures.RosCore.start(tmp_path / "ros")
    for key in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME", "ROS_LOG_DIR"):
        monkeypatch.setenv(key, core.env[key])
    monkeypatch.delenv("ROS_HOSTNAME", raising=False)
    try:
        yield core
    finally:
        core.shutdown()
