"""gazebo_env's rviz status text: two short lines north of the robot."""
from __future__ import annotations

from drl_nav.ros.env_core import NavStateData
from drl_nav.ros.env_msgs import STATUS_HEIGHT_M, STATUS_OFFSET_M, status_marker_msg
from drl_nav.sim.types import Pose2D, Twist2D


def test_the_status_text_is_two_short_lines_clear_of_the_robot():
    data = NavStateData(stamp=1_500_000_000, episode=3, step=29, state=None, reward=0.44, terminated=False,
                        truncated=False, outcome="running", distance_to_goal=2.0, pose=Pose2D(4.0, 5.0, 0.3),
                        twist=Twist2D(1.0, 0.56))
    marker = status_marker_msg(data, "map")
    assert marker.text.splitlines() == ["ep 3  step 29  running", "v 1.00 m/s  w +0.56 rad/s  r +0.44"]
    assert (marker.pose.position.x, marker.pose.position.y) == (4.0, 5.0 + STATUS_OFFSET_M)
    assert STATUS_OFFSET_M - STATUS_HEIGHT_M >= 0.25 + 0.1  # the two lines' lower edge above the 0.25 m footprint
    assert marker.header.frame_id == "map" and (marker.header.stamp.secs, marker.header.stamp.nsecs) == (1, 500_000_000)
