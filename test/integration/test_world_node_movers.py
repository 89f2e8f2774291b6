"""The world node in a world with movers: their markers and ground truth over a real roscore."""
from __future__ import annotations

import pytest

from drl_nav.sim import World

pytestmark = pytest.mark.ros


def test_movers_are_published_as_markers_and_ground_truth(roscore):
    count = World.load("test4").scenario.movers.count
    roscore.launch("world.launch", {"world": "test4", "mode": "realtime", "real_time_factor": 1.0, "seed": 4})
    roscore.wait_for_topic("/movers")
    roscore.wait_for_topic("/movers/ground_truth")
    markers = roscore.echo_once("/movers")["markers"]
    assert len(markers) == count  # a tick's array: one marker per mover (DELETEALL only at a reset)
    assert {m["ns"] for m in markers} == {"movers"}
    assert sorted(m["id"] for m in markers) == list(range(count))
    assert {m["type"] for m in markers} <= {1, 3}  # CUBE, CYLINDER
    assert all(m["header"]["frame_id"] == "map" for m in markers)
    first = roscore.echo_once("/movers/ground_truth")
    assert first["header"]["frame_id"] == "map" and len(first["movers"]) == count
    later = roscore.echo_once("/movers/ground_truth")
    for a, b in zip(first["movers"], later["movers"]):
        assert a["id"] == b["id"] and a["shape"] == b["shape"] in ("disc", "box")
        assert a["size_x"] > 0 and a["size_y"] > 0
        speed = (a["velocity"]["x"] ** 2 + a["velocity"]["y"] ** 2) ** 0.5
        assert 0.0 < speed <= 0.6 + 1e-9  # test4's speed range
    moved = [abs(a["pose"]["x"] - b["pose"]["x"]) + abs(a["pose"]["y"] - b["pose"]["y"])
             for a, b in zip(first["movers"], later["movers"])]
    assert max(moved) > 0.0
    # The map stays the static map (with the episode's boxes): same size as test1's.
    grid = roscore.echo_once("/map")
    assert (grid["info"]["width"], grid["info"]["height"]) == (200, 200)
