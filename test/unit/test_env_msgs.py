"""gazebo_env's rviz status text: two short lines north of the robot, inside the map."""
from __future__ import annotations

from nav_msgs.msg import OccupancyGrid

from drl_nav.ros.env_core import NavStateData
from drl_nav.ros.env_msgs import (
    STATUS_CHAR_WIDTH,
    STATUS_HEIGHT_M,
    STATUS_OFFSET_M,
    MapBounds,
    map_bounds_msg,
    status_marker_msg,
)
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


def _data_at(x: float, y: float) -> NavStateData:
    return NavStateData(stamp=0, episode=12, step=345, state=None, reward=-0.5, terminated=False, truncated=False,
                        outcome="running", distance_to_goal=2.0, pose=Pose2D(x, y, 0.0), twist=Twist2D(0.5, -0.25))


def _text_extent(marker):
    half_width = 0.5 * STATUS_CHAR_WIDTH * STATUS_HEIGHT_M * max(len(line) for line in marker.text.splitlines())
    x = marker.pose.position.x
    return x - half_width, x + half_width


def test_the_status_text_stays_inside_the_map_near_its_edges():
    bounds = MapBounds(0.0, 0.0, 10.0, 10.0)
    for x in (0.3, 5.0, 9.7):
        marker = status_marker_msg(_data_at(x, 5.0), "map", bounds)
        left, right = _text_extent(marker)
        assert 0.0 <= left and right <= 10.0
        assert marker.pose.position.y == 5.0 + STATUS_OFFSET_M
    centre = status_marker_msg(_data_at(5.0, 5.0), "map", bounds)
    assert centre.pose.position.x == 5.0  # away from the edges it stays above the robot
    north = status_marker_msg(_data_at(9.7, 9.7), "map", bounds)
    assert north.pose.position.y == 9.7 - STATUS_OFFSET_M  # no room north of the robot: south of it


def test_a_map_narrower_than_the_text_centres_it_and_no_map_keeps_it_above_the_robot():
    narrow = status_marker_msg(_data_at(1.0, 1.0), "map", MapBounds(-2.0, -2.0, 2.0, 8.0))
    assert narrow.pose.position.x == 0.0
    free = status_marker_msg(_data_at(9.9, 9.9), "map")
    assert (free.pose.position.x, free.pose.position.y) == (9.9, 9.9 + STATUS_OFFSET_M)


def test_map_bounds_come_from_the_occupancy_grid_origin_and_size():
    grid = OccupancyGrid()
    grid.info.resolution = 0.05
    grid.info.width, grid.info.height = 200, 300
    grid.info.origin.position.x, grid.info.origin.position.y = -1.0, -2.5
    assert map_bounds_msg(grid) == MapBounds(-1.0, -2.5, 9.0, 12.5)
