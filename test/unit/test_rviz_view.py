"""nodes/rviz_view: rviz's top-down view framed on the world being launched, every other argument passed on."""
from __future__ import annotations

import pytest
import yaml

from drl_nav.ros.rviz_view import framed_view, rviz_arguments
from ros_fixtures import REPO_ROOT

TEMPLATE = str(REPO_ROOT / "rviz" / "drl_nav.rviz")


@pytest.fixture(autouse=True)
def ros_home(tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_HOME", str(tmp_path))
    return tmp_path


def view(path):
    with open(path) as handle:
        return yaml.safe_load(handle)["Visualization Manager"]["Views"]["Current"]


def test_the_view_is_centred_on_each_world_and_scaled_to_fill_the_panel():
    small = rviz_arguments(["--world", "test4", "--config", TEMPLATE])
    large = rviz_arguments(["--world", "test2", "--config", TEMPLATE])
    assert small[:2] == ["rviz", "-d"] and small[2] != TEMPLATE
    a, b = view(small[2]), view(large[2])
    assert (a["X"], a["Y"]) == (5.0, 5.0) and (b["X"], b["Y"]) == (10.0, 10.0)
    assert a["Scale"] == 2 * b["Scale"]  # half the size, twice the px per m
    assert 10 * a["Scale"] == 0.9 * 710  # 90 % of the 710 px high 3D panel of the 1280 x 800 window
    with open(small[2]) as handle, open(TEMPLATE) as original:
        framed, template = yaml.safe_load(handle), yaml.safe_load(original)
    framed["Visualization Manager"]["Views"]["Current"] = template["Visualization Manager"]["Views"]["Current"]
    assert framed == template  # nothing but the view changes


def test_an_off_centre_origin_and_a_wide_map():
    config = {"Window Geometry": {"Width": 1280, "Height": 800},
              "Visualization Manager": {"Views": {"Current": {"X": 0, "Y": 0, "Scale": 1, "Angle": 0}}}}
    current = framed_view(config, origin=(-3.0, 2.0), size=(20.0, 2.5))["Visualization Manager"]["Views"]["Current"]
    assert (current["X"], current["Y"], current["Angle"]) == (7.0, 3.25, 0)
    assert current["Scale"] == round(0.9 * 940 / 20.0, 2)  # the width limits a 20 x 2.5 m corridor
    assert config["Visualization Manager"]["Views"]["Current"]["X"] == 0  # the template is not changed


def test_remaps_and_other_arguments_pass_to_rviz_and_an_unreadable_world_keeps_the_template(capsys):
    args = rviz_arguments(["--config", TEMPLATE, "-f", "odom", "r1/path:=r2/path", "__name:=rviz"])
    assert args == ["rviz", "-d", TEMPLATE, "-f", "odom", "r1/path:=r2/path", "__name:=rviz"]
    args = rviz_arguments(["--world", "no_such_world", "--config", TEMPLATE, "__name:=rviz"])
    assert args == ["rviz", "-d", TEMPLATE, "__name:=rviz"] and "keeping the default view" in capsys.readouterr().err


def test_the_framed_copy_is_one_file_per_world_under_ros_home_rewritten_at_each_launch(ros_home):
    first = rviz_arguments(["--world", "test4", "--config", TEMPLATE])[2]
    again = rviz_arguments(["--world", "test4", "--config", TEMPLATE])[2]
    other = rviz_arguments(["--world", "test2", "--config", TEMPLATE])[2]
    folder = ros_home / "drl_nav" / "rviz"
    assert first == again != other and first.startswith(str(folder))
    assert sorted(p.name for p in folder.iterdir()) == sorted([first.split("/")[-1], other.split("/")[-1]])
    assert view(again)["X"] == 5.0 and view(other)["X"] == 10.0
