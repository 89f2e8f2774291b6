"""Open rviz with drl_nav's display config, its top-down view framed on the world being launched.

``rviz/drl_nav.rviz`` holds one fixed view; a 10 x 10 m world would fill a quarter of a view made for
20 x 20 m.  The launch files start rviz through ``nodes/rviz_view``, which reads the world's map (size and
origin, the world node's own files), writes a copy of the config whose ``Views/Current`` centres the map and
scales it to fill the 3D panel, and then becomes rviz (``exec``), with every other argument (roslaunch's
remaps, ``__name``, ``-f FRAME``) passed on::

    rviz_view --world test4 --config rviz/drl_nav.rviz [rviz arguments...]

The copy lives in ``$ROS_HOME/drl_nav/rviz/`` (``~/.ros`` without ``ROS_HOME``, as for ROS's logs), one file
per world and template, rewritten at each launch.  Without ``--world`` (a real robot) the config is used as it
is.  No rospy: it only prepares rviz's arguments.
"""
from __future__ import annotations

import argparse
import hashlib
import os
import sys
import tempfile
from typing import Dict, List, Optional, Sequence, Tuple

import yaml

VIEW_FILL = 0.9
"""Share of the 3D panel's shorter fit that the map takes (a margin round it)."""
DOCK_WIDTH_PX = 340
"""Width of the config's Displays dock beside the 3D panel, px (rviz/drl_nav.rviz)."""
CHROME_HEIGHT_PX = 90
"""Menu, toolbar and status bar above and below the 3D panel, px."""


def framed_view(config: Dict, origin: Tuple[float, float], size: Tuple[float, float]) -> Dict:
    """``config`` (a parsed .rviz file) with its current top-down view centred on the map, whose lower-left
    corner is ``origin`` and whose size is ``size`` (m), and scaled (px/m) so that the map fills the panel."""
    window = config.get("Window Geometry", {})
    panel_w = max(float(window.get("Width", 1280)) - DOCK_WIDTH_PX, 100.0)
    panel_h = max(float(window.get("Height", 800)) - CHROME_HEIGHT_PX, 100.0)
    view = dict(config["Visualization Manager"]["Views"]["Current"])
    view["X"] = float(origin[0] + size[0] / 2.0)
    view["Y"] = float(origin[1] + size[1] / 2.0)
    view["Scale"] = round(VIEW_FILL * min(panel_w / size[0], panel_h / size[1]), 2)
    out = dict(config)
    manager = dict(out["Visualization Manager"])
    manager["Views"] = dict(manager["Views"], Current=view)
    out["Visualization Manager"] = manager
    return out


def map_extent(world: str) -> Tuple[Tuple[float, float], Tuple[float, float]]:
    """(origin, size) of a world's map, m: a shipped name or a world YAML, as the world node loads it."""
    from ..sim.world import World

    grid = World.load(world).grid
    return (float(grid.origin[0]), float(grid.origin[1])), grid.size_m


def rviz_arguments(argv: Sequence[str]) -> List[str]:
    """rviz's command line for this wrapper's ``argv`` (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="rviz_view", add_help=False)
    parser.add_argument("--world", default="")
    parser.add_argument("--config", required=True)
    ours, rest = parser.parse_known_args(list(argv))
    config_path = ours.config
    if ours.world:
        config_path = framed_config(ours.config, ours.world) or ours.config
    return ["rviz", "-d", config_path] + rest


def framed_config(template: str, world: str) -> Optional[str]:
    """Write the framed copy of ``template`` for ``world``; None (rviz gets the template) when the world cannot
    be read here, since the world node reports that itself."""
    try:
        origin, size = map_extent(world)
        with open(template) as handle:
            config = yaml.safe_load(handle)
    except Exception as error:  # noqa: BLE001 - the view is a convenience; rviz must still open
        sys.stderr.write("rviz_view: keeping the default view (%s)\n" % error)
        return None
    path = framed_config_path(template, world)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    handle, partial = tempfile.mkstemp(prefix=".drl_nav_", suffix=".rviz", dir=os.path.dirname(path))
    with os.fdopen(handle, "w") as stream:
        yaml.safe_dump(framed_view(config, origin, size), stream, default_flow_style=False, sort_keys=False)
    os.replace(partial, path)  # whole, even when two launches of one world write it at once
    return path


def framed_config_path(template: str, world: str) -> str:
    """Where the framed copy of ``template`` for ``world`` goes: one file per (world, template) pair under
    ``$ROS_HOME/drl_nav/rviz``, so launches overwrite it instead of leaving a file each."""
    from rospkg import get_ros_home  # ROS's own rule: $ROS_HOME, else ~/.ros

    ros_home = get_ros_home()
    key = "%s\n%s" % (os.path.abspath(world) if os.path.exists(world) else world, os.path.abspath(template))
    stem = os.path.splitext(os.path.basename(world))[0] or "world"
    name = "%s_%s.rviz" % (stem, hashlib.sha1(key.encode("utf-8")).hexdigest()[:10])
    return os.path.join(ros_home, "drl_nav", "rviz", name)


def main(argv: Optional[Sequence[str]] = None) -> None:
    args = rviz_arguments(sys.argv[1:] if argv is None else argv)
    os.execvp(args[0], args)
