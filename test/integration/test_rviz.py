"""rviz as a person sees it: test.launch rviz:=true on test2 under Xvfb, a screenshot, its colours counted.

The screenshot is kept as test/artifacts/rviz_test2.png (git-ignored; docs/images/ has a copy). The colours
are the ones chosen in rviz/drl_nav.rviz (scan cyan, path magenta, goal arrow red) and by gazebo_env's
markers (goal-tolerance disc green, status text white); the map is light grey with near-black obstacles.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from ros_fixtures import REPO_ROOT

pytestmark = [pytest.mark.ros, pytest.mark.slow]
PROBE = str(REPO_ROOT / "test" / "integration" / "probes" / "launch_probe.py")
ARTIFACT = REPO_ROOT / "test" / "artifacts" / "rviz_test2.png"
SCREEN = (1280, 800)
#: Global Options / Background Color of rviz/drl_nav.rviz: marks the 3D view in the screenshot.
BACKGROUND = (30, 32, 40)


@pytest.fixture
def xvfb():
    """A virtual X display; Xvfb picks a free display number itself (-displayfd)."""
    for tool in ("Xvfb", "import", "rviz"):
        if shutil.which(tool) is None:
            pytest.skip("%s is not installed (make setup installs xvfb, imagemagick and rviz)" % tool)
    read_end, write_end = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_end), "-screen", "0", "%dx%dx24" % SCREEN, "-nolisten", "tcp"],
        pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    with os.fdopen(read_end) as pipe:
        number = pipe.readline().strip()
    try:
        assert number, "Xvfb did not start"
        yield ":" + number
    finally:
        server.terminate()
        server.wait(timeout=10)


def colour_mask(image, rgb, tolerance):
    return (np.abs(image.astype(int) - np.array(rgb)).max(axis=2) <= tolerance)


def view_region(image):
    """The 3D view: the bounding box of the background colour (the map and the panels are not that colour)."""
    rows, cols = np.nonzero(colour_mask(image, BACKGROUND, 3))
    assert rows.size > 1000, "no rviz background in the screenshot: rviz did not render"
    return image[rows.min():rows.max() + 1, cols.min():cols.max() + 1]


RVIZ_CRASH = re.compile(r"\[rviz[^\]]*\] process has died \[pid \d+, exit code -\d+")
"""roslaunch's line when rviz died by a signal (its exit code is minus the signal's number)."""


def launch_rviz_and_shoot(roscore, xvfb, model, shot):
    """test.launch with rviz on test2; once the robot has moved, screenshots until rviz has drawn (30 s at
    most: on a loaded CPU software GL can take long for the first frame); returns the running launch."""
    import cv2

    launch = roscore.launch("test.launch", dict(world="test2", model=model, episodes=0, rviz=True))
    roscore.wait_for_node("/rviz", timeout=60)
    moved = roscore.run([sys.executable, PROBE, "moved", "1.0", "15", "--timeout", "90"], timeout=120, check=False)
    assert moved.returncode == 0, moved.stderr[-2000:] + roscore.logs()
    deadline = time.monotonic() + 30
    while launch.is_running():
        time.sleep(1.0)
        subprocess.run(["import", "-display", xvfb, "-window", "root", str(shot)], check=True, timeout=30)
        drawn = colour_mask(cv2.imread(str(shot))[:, :, ::-1], BACKGROUND, 3).sum() > 1000  # as view_region
        if drawn or time.monotonic() > deadline:
            break
    return launch


def test_rviz_shows_map_scan_robot_path_and_goal(roscore, xvfb, tmp_path):
    import cv2

    from drl_nav.agents.config import AgentConfig
    from drl_nav.agents.td3 import TD3

    model = REPO_ROOT / "models" / "gru_attention_td3"  # the shipped model
    if not (model / "MANIFEST").is_file():  # none shipped (a fork without models/): an untrained one drives too
        model = tmp_path / "gru_att.pt"
        TD3(AgentConfig(agent="gru_attention_td3"), 24, 2, seed=0).save(str(model))
    roscore.env.update(DISPLAY=xvfb, LIBGL_ALWAYS_SOFTWARE="1")
    shot = tmp_path / "rviz.png"
    for attempt in (1, 2):
        launch = launch_rviz_and_shoot(roscore, xvfb, model, shot)
        crash = RVIZ_CRASH.search(launch.output())
        if crash is None or attempt == 2:
            break
        # Mesa's software GL (llvmpipe) has crashed inside its LLVM JIT a few times on a loaded CPU (a
        # general protection fault in libLLVM); that is not drl_nav's view: start the launch once more.
        print("rviz crashed (%s): once more" % crash.group(0))
        launch.stop()
    assert launch.is_running() and shot.exists(), launch.output()[-3000:]
    ARTIFACT.parent.mkdir(exist_ok=True)
    shutil.copyfile(str(shot), str(ARTIFACT))
    publishers, subscribers, _ = roscore.master.getSystemState()
    subscribed = {topic for topic, nodes in subscribers if "/rviz" in nodes}
    for topic in ("/map", "/scan", "/odom", "/goal", "/r1/path", "/r1/goal_marker", "/r1/status_marker", "/tf"):
        assert topic in subscribed, (topic, sorted(subscribed))
    assert "/rviz" in dict(publishers).get("/move_base_simple/goal", []), "no 2D Nav Goal tool on the goal topic"

    image = cv2.imread(str(shot))[:, :, ::-1]  # RGB
    view = view_region(image)
    area = view.shape[0] * view.shape[1]
    counts = {
        "map free (light grey)": int(colour_mask(view, (165, 165, 168), 12).sum()),
        "map obstacles (near black)": int(colour_mask(view, (12, 13, 16), 12).sum()),
        "scan (cyan)": int(colour_mask(view, (0, 255, 255), 60).sum()),
        "path (magenta)": int(colour_mask(view, (255, 0, 255), 60).sum()),
        "goal arrow (red)": int(colour_mask(view, (255, 0, 0), 70).sum()),
        "goal disc (green)": int(colour_mask(view, (26, 204, 51), 60).sum()),
        "status text (white)": int(colour_mask(view, (255, 255, 255), 20).sum()),
    }
    (tmp_path / "counts.json").write_text(json.dumps(counts))
    print("rviz screenshot %s, view %dx%d px: %s" % (ARTIFACT, view.shape[1], view.shape[0], counts))
    assert counts["map free (light grey)"] > 0.3 * area, counts  # a 20 x 20 m map fills most of the view
    assert counts["map obstacles (near black)"] > 0.02 * area, counts
    for name in ("scan (cyan)", "path (magenta)", "goal arrow (red)", "status text (white)"):
        assert counts[name] > 30, (name, counts)
    assert counts["goal disc (green)"] > 10, counts  # 0.2 m across (the goal tolerance): a few pixels
