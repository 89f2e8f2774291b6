"""``bench_ros`` runs end to end: private roscore, env.launch in lockstep, the constant agent (not a timed test)."""
from __future__ import annotations

import pytest

pytestmark = pytest.mark.ros


def test_bench_ros_reports_steps_per_second(tmp_path, monkeypatch):
    from drl_nav.ros.bench_ros import bench_ros

    # PrivateRosMaster points this process's environment at its master; monkeypatch restores it.
    for key, value in (("ROS_HOME", tmp_path), ("ROS_LOG_DIR", tmp_path), ("ROS_MASTER_URI", ""), ("ROS_IP", "")):
        monkeypatch.setenv(key, str(value))
    figures = bench_ros(steps=300, timeout=120.0, log_dir=str(tmp_path))
    assert figures["steps"] == 300 and figures["episodes"] >= 1
    assert figures["steps_per_s"] > 0 and figures["step_ms_p99"] >= figures["step_ms_median"] > 0
    assert figures["mode"] == "lockstep" and figures["world"] == "train"
