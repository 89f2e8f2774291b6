"""worlds import of Gazebo SDF worlds: poses composed, shapes rasterised conservatively, skips counted."""
from __future__ import annotations

import math
import os
import tarfile

import numpy as np
import pytest

from drl_nav.sim import World
from drl_nav.sim.importers import ImportConfig, ScenarioSpec, import_world
from drl_nav.sim.importers.raster import rasterise_footprints
from drl_nav.sim.importers.sdf import Footprint, WorldImportError, pose_matrix, read_sdf_obstacles

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BARN_TARBALL = os.path.join(REPO, "data", "barn", "barn_static_250.tar.xz")


def _model(name, pose, geometry, static=1, link_pose="0 0 0 0 0 0", collision_pose="0 0 0 0 0 0"):
    return """
    <model name='%s'>
      <static>%d</static>
      <pose>%s</pose>
      <link name='link'>
        <pose>%s</pose>
        <collision name='collision'>
          <pose>%s</pose>
          <geometry>%s</geometry>
        </collision>
        <visual name='visual'><geometry>%s</geometry></visual>
      </link>
    </model>""" % (name, static, pose, link_pose, collision_pose, geometry, geometry)


HAND_WORLD = """<?xml version='1.0'?>
<sdf version='1.6'>
  <world name='default'>
    <light name='sun' type='directional'><pose>0 0 10 0 0 0</pose></light>
    <include><uri>model://ground_plane</uri></include>
    <include><uri>model://no_such_model_here</uri><pose>9 9 0 0 0 0</pose></include>
    %s
    <state world_name='default'>
      <model name='wall'><pose>1 1 0.5 0 0 0</pose></model>
    </state>
  </world>
</sdf>
""" % "".join([
    # An axis-aligned wall: x in [0.5, 1.5], y in [0.75, 1.25].
    _model("wall", "1 1 0.5 0 0 0", "<box><size>1 0.5 1</size></box>"),
    # A thin bar rotated by 45 degrees about its centre (3, 1): 1.0 m long, 0.2 m wide.
    _model("bar", "3 1 0.5 0 0 0.7853981633974483", "<box><size>1.0 0.2 1</size></box>"),
    # Model yawed by 90 degrees with its link 1 m ahead: the cylinder lands at (4, 1), not (5, 0).
    _model("post", "4 0 0 0 0 1.5707963267948966", "<cylinder><radius>0.2</radius><length>1</length></cylinder>",
           link_pose="1 0 0.5 0 0 0"),
    # Link yawed 90 degrees, collision 0.5 m ahead in the link frame: the sphere lands at (0.5, 3.5).
    _model("ball", "0.5 3 0 0 0 0", "<sphere><radius>0.15</radius></sphere>",
           link_pose="0 0 0.3 0 0 1.5707963267948966", collision_pose="0.5 0 0 0 0 0"),
    _model("pushable", "3 3 0.5 0 0 0", "<box><size>0.5 0.5 0.5</size></box>", static=0),
    _model("statue", "4 3 0 0 0 0", "<mesh><uri>model://statue/mesh.dae</uri></mesh>"),
    _model("lamp", "4 4 3 0 0 0", "<box><size>0.2 0.2 0.2</size></box>"),
])


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _occupied(grid, x, y):
    row, col = grid.world_to_cell(x, y)
    return bool(grid.blocked[row, col])


def test_pose_matrix_composes_yaw():
    model = pose_matrix([5, 0, 0, 0, 0, math.pi / 2])
    link = pose_matrix([1, 0, 0, 0, 0, 0])
    np.testing.assert_allclose((model @ link)[:3, 3], [5, 1, 0], atol=1e-12)


def test_hand_world_shapes_poses_and_skips(tmp_path):
    source = _write(tmp_path, "hand.world", HAND_WORLD)
    obstacles = read_sdf_obstacles(source)
    names = sorted(f.name.split("::")[0] for f in obstacles.footprints)
    assert names == ["ball", "bar", "post", "wall"]
    assert obstacles.skipped["collision of a non-static model"] == 1
    assert obstacles.skipped["mesh geometry (drawn: box, cylinder, sphere)"] == 1
    assert obstacles.skipped["outside the height band 0.05-2.00 m"] == 1
    assert obstacles.skipped["include not found"] == 1
    assert obstacles.skipped["ground plane (plane geometry)"] == 1
    assert obstacles.ignored["light"] == 1
    assert len(obstacles.warnings) == 1 and "model://no_such_model_here" in obstacles.warnings[0]
    summary = obstacles.summary()
    assert "4 obstacles" in summary and "non-static" in summary and "include not found" in summary

    post = next(f for f in obstacles.footprints if f.name.startswith("post"))
    assert post.is_disc and post.centre == pytest.approx((4.0, 1.0)) and post.radius == 0.2
    ball = next(f for f in obstacles.footprints if f.name.startswith("ball"))
    assert ball.centre == pytest.approx((0.5, 3.5))


def test_hand_world_raster_cells(tmp_path):
    source = _write(tmp_path, "hand.world", HAND_WORLD)
    config = ImportConfig(resolution=0.1, margin=0.5, scenario=ScenarioSpec(start=(1.0, 2.2, 0.0), goal=(5.5, 2.2)))
    result = import_world(source, str(tmp_path / "out"), config)
    grid = World.load(result.yaml_path).grid
    # Lower-left: the sphere's x 0.35 and the bar's y 0.576, minus the margin, down to a multiple of 0.1 m.
    assert grid.origin[:2] == pytest.approx((-0.2, 0.0))
    # The axis-aligned wall covers exactly 10 x 6 cells of 0.1 m (y 0.75-1.25 spans six rows).
    r0, c0 = grid.world_to_cell(0.55, 0.75)
    assert grid.blocked[r0:r0 + 6, c0:c0 + 10].all()
    assert not grid.blocked[r0 - 1, c0:c0 + 10].any() and not grid.blocked[r0 + 6, c0:c0 + 10].any()
    assert not grid.blocked[r0:r0 + 6, c0 - 1].any() and not grid.blocked[r0:r0 + 6, c0 + 10].any()
    # The rotated bar lies along the diagonal, not along x.
    for t in (-0.4, 0.0, 0.4):
        assert _occupied(grid, 3 + t * math.cos(math.pi / 4), 1 + t * math.sin(math.pi / 4))
    assert not _occupied(grid, 3.45, 1.0) and not _occupied(grid, 2.55, 1.0)
    assert not _occupied(grid, 3.283, 0.717) and not _occupied(grid, 2.717, 1.283)  # the other diagonal
    # The composed poses: cylinder at (4, 1), sphere at (0.5, 3.5); nothing where the poses would be uncomposed.
    assert _occupied(grid, 4.0, 1.0) and _occupied(grid, 4.15, 1.0) and not _occupied(grid, 4.3, 1.0)
    assert not _occupied(grid, 5.0, 0.0)
    assert _occupied(grid, 0.5, 3.5) and not _occupied(grid, 1.0, 3.0)
    # Skipped models are not drawn: the movable box, the mesh, the lamp above the band.
    assert not _occupied(grid, 3.0, 3.0) and not _occupied(grid, 4.0, 3.0) and not _occupied(grid, 4.0, 4.0)
    assert result.world.scenario.start == (1.0, 2.2, 0.0) and result.world.scenario.goal == (5.5, 2.2)


def test_disc_raster_is_conservative_but_exact_on_a_lattice():
    # A 0.075 m disc centred in a 3 x 3 block of 0.05 m cells fills the block and nothing beyond it.
    disc = Footprint("d", "cylinder", (0.0, 1.0), centre=(0.075, 0.075), radius=0.075)
    grid = rasterise_footprints([disc], 0.05, margin=0.1)
    assert grid.blocked.sum() == 9
    rows, cols = np.nonzero(grid.blocked)
    assert rows.max() - rows.min() == 2 and cols.max() - cols.min() == 2


def test_random_scenario_when_no_start_and_goal(tmp_path):
    source = _write(tmp_path, "hand.world", HAND_WORLD)
    result = import_world(source, str(tmp_path / "out"), ImportConfig(resolution=0.1, margin=1.0))
    scenario = result.world.scenario
    assert scenario.start is None and scenario.goal is None and scenario.spawn_region is not None
    assert scenario.max_steps > 100  # from the map's size
    assert "start random" in result.summary


def test_real_barn_world_from_the_shipped_tarball(tmp_path):
    with tarfile.open(BARN_TARBALL) as archive:
        data = archive.extractfile("worlds/world_1.world").read()
    source = tmp_path / "world_1.world"
    source.write_bytes(data)
    config = ImportConfig(margin=2.0, scenario=ScenarioSpec(start=(-2.25, 3.0, math.pi / 2), goal=(-2.25, 13.0),
                                                            max_steps=1000))
    result = import_world(str(source), str(tmp_path / "out"), config)
    assert "237 obstacles" in result.summary and "237 cylinder" in result.summary
    grid = result.world.grid
    # Cylinders of radius 0.075 m on the 0.15 m lattice: 3 x 3 cells each at 0.05 m, none overlapping.
    assert int(grid.blocked.sum()) == 237 * 9
    # The channel's side walls (x = -4.425 and -0.075) and back wall (y = 0.075) are closed ...
    for y in np.arange(0.075, 9.5, 0.15):
        assert _occupied(grid, -4.425, y) and _occupied(grid, -0.075, y)
    for x in np.arange(-4.425, 0.0, 0.15):
        assert _occupied(grid, x, 0.075)
    # ... and it is open towards +y: start, the channel's mouth and the goal are free.
    assert not _occupied(grid, -2.25, 3.0) and not _occupied(grid, -2.25, 9.7) and not _occupied(grid, -2.25, 13.0)
    assert result.world.scenario.max_steps == 1000


def test_bad_sdf_inputs_name_the_file(tmp_path):
    not_xml = _write(tmp_path, "notes.world", "this is not xml")
    with pytest.raises(WorldImportError, match="notes.world: not an SDF world"):
        import_world(not_xml, str(tmp_path / "out"))
    other_xml = _write(tmp_path, "robot.urdf", "<robot name='r'/>")
    with pytest.raises(WorldImportError, match=r"robot.urdf: not an SDF world \(the root element is <robot>"):
        import_world(other_xml, str(tmp_path / "out"))
    empty = _write(tmp_path, "empty.world", "<sdf version='1.6'><world name='w'>"
                   "<include><uri>model://ground_plane</uri></include></world></sdf>")
    with pytest.raises(WorldImportError, match="empty.world: no obstacles to draw"):
        import_world(empty, str(tmp_path / "out"))
    with pytest.raises(WorldImportError, match="missing.world: file not found"):
        import_world(str(tmp_path / "missing.world"), str(tmp_path / "out"))
    hand = _write(tmp_path, "hand.world", HAND_WORLD)
    blocked_start = ImportConfig(resolution=0.1, scenario=ScenarioSpec(start=(1.0, 1.0, 0.0), goal=(4.5, 2.2)))
    with pytest.raises(WorldImportError, match="hand.world: start"):
        import_world(hand, str(tmp_path / "out"), blocked_start)


def _box_model(name, pose, size="1 1 1", extra="", pose_attrs=""):
    return ("<model name='%s'><static>1</static><pose%s>%s</pose>%s<link name='l'><collision name='c'>"
            "<geometry><box><size>%s</size></box></geometry></collision></link></model>"
            % (name, pose_attrs, pose, extra, size))


def _world(body, version="1.7"):
    return "<sdf version='%s'><world name='w'>%s</world></sdf>" % (version, body)


def _centre(footprint):
    if footprint.is_disc:
        return tuple(footprint.centre)
    return tuple(np.mean(np.asarray(footprint.vertices), axis=0))


def _centres(obstacles):
    return {f.name: _centre(f) for f in obstacles.footprints}


def test_state_section_places_models_as_gazebo_does(tmp_path):
    # Gazebo classic applies a world's first <state> when it loads it: model and link poses (world frame),
    # its insertions and its deletions.  A model moved in the state is where the robot meets it.
    state = """<state world_name='w'>
      <model name='moved'><pose frame=''>5 5 0.5 0 0 0</pose><scale>1 1 1</scale>
        <link name='l'><pose frame=''>5 5 0.5 0 0 0</pose></link></model>
      <model name='pose_only'><pose>-4 0 0.5 0 0 0</pose></model>
      <model name='kept'><pose>0 3 0.5 0 0 0</pose><link name='l'><pose>0 3 0.5 0 0 0</pose></link></model>
      <insertions>%s</insertions>
      <deletions><name>gone</name></deletions>
    </state>""" % _box_model("inserted", "7 -2 0.5 0 0 0")
    source = _write(tmp_path, "saved.world", _world(
        _box_model("moved", "0 0 0.5 0 0 0") + _box_model("pose_only", "0 -3 0.5 0 0 0")
        + _box_model("kept", "0 3 0.5 0 0 0") + _box_model("gone", "9 9 0.5 0 0 0") + state, version="1.6"))
    obstacles = read_sdf_obstacles(source)
    centres = _centres(obstacles)
    assert sorted(centres) == ["inserted::l::c", "kept::l::c", "moved::l::c", "pose_only::l::c"]
    assert centres["moved::l::c"] == pytest.approx((5.0, 5.0))
    assert centres["pose_only::l::c"] == pytest.approx((-4.0, 0.0))  # links follow their model's state pose
    assert centres["kept::l::c"] == pytest.approx((0.0, 3.0))
    assert centres["inserted::l::c"] == pytest.approx((7.0, -2.0))
    assert obstacles.skipped["deleted by the <state> section"] == 1
    assert any("<state>" in w and "2 models" in w for w in obstacles.warnings)


def test_sdf_1_9_quaternion_pose(tmp_path):
    # rotation_format quat_xyzw (SDF 1.9): a 2 x 0.2 m bar turned 90 degrees about z lies along y.
    source = _write(tmp_path, "quat.sdf", _world(_box_model(
        "bar", "1 2 0.5 0 0 0.7071068 0.7071068", size="2 0.2 1", pose_attrs=" rotation_format='quat_xyzw'"),
        version="1.9"))
    bar = read_sdf_obstacles(source).footprints[0]
    xmin, ymin, xmax, ymax = bar.bounds()
    assert (xmin, xmax) == pytest.approx((0.9, 1.1), abs=1e-6) and (ymin, ymax) == pytest.approx((1.0, 3.0), abs=1e-6)
    zero = _box_model("b", "0 0 0 0 0 0 0", pose_attrs=" rotation_format='quat_xyzw'")
    bad = _write(tmp_path, "bad.sdf", _world(zero))
    with pytest.raises(WorldImportError, match="bad.sdf: model 'b' <pose>: .*quaternion"):
        read_sdf_obstacles(bad)


def test_pose_relative_to_any_frame_in_its_scope(tmp_path):
    sphere = "<collision name='c'><pose>0 0 0.5 0 0 0</pose><geometry><sphere><radius>0.2</radius></sphere>" \
             "</geometry></collision>"
    body = """
      <frame name='corner'><pose>10 0 0 0 0 0</pose></frame>
      %s
      %s
      <model name='robotless'><static>1</static><pose>0 20 0 0 0 1.5707963267948966</pose>
        <link name='early'><pose relative_to='late'>1 0 0 0 0 0</pose>%s</link>
        <link name='late'><pose>3 0 0 0 0 0</pose></link>
        <frame name='mount' attached_to='late'><pose>0 2 0 0 0 0</pose></frame>
        <link name='on_mount'><pose relative_to='mount'>0 0 0 0 0 0</pose>%s</link>
        <model name='inner'><pose>0 -5 0 0 0 0</pose>
          <link name='l'><pose>1 0 0 0 0 0</pose></link></model>
        <link name='by_nested'><pose relative_to='inner::l'>0 1 0 0 0 0</pose>%s</link>
      </model>""" % (_box_model("at_corner", "1 0 0.5 0 0 0", pose_attrs=" relative_to='corner'"),
                     _box_model("beside", "0 3 0 0 0 0", pose_attrs=" relative_to='at_corner'"),
                     sphere, sphere, sphere)
    obstacles = read_sdf_obstacles(_write(tmp_path, "frames.sdf", _world(body, version="1.8")))
    centres = _centres(obstacles)
    assert centres["at_corner::l::c"] == pytest.approx((11.0, 0.0))  # a world <frame>
    assert centres["beside::l::c"] == pytest.approx((11.0, 3.0))  # another model, declared before it
    # In the model yawed 90 degrees at (0, 20): model-frame points (x, y) land at (-y, 20 + x).
    assert centres["robotless::early::c"] == pytest.approx((0.0, 24.0))  # a link declared after it
    assert centres["robotless::on_mount::c"] == pytest.approx((-2.0, 23.0))  # a <frame> attached to a link
    assert centres["robotless::by_nested::c"] == pytest.approx((4.0, 21.0))  # a nested model's link (SDF 1.8)
    assert obstacles.warnings == []
    cycle = _world("<model name='m'><static>1</static><link name='a'><pose relative_to='b'>0 0 0 0 0 0</pose>"
                   "</link><link name='b'><pose relative_to='a'>0 0 0 0 0 0</pose>%s</link></model>" % sphere)
    with pytest.raises(WorldImportError, match="cycle.sdf: model 'm'.*relative_to.*cycle"):
        read_sdf_obstacles(_write(tmp_path, "cycle.sdf", cycle))


def test_fixed_start_and_goal_step_limit_covers_the_route(tmp_path):
    # Start and goal 2 m apart on either side of a 6 m wall: the route around it is nearly 7 m, so a limit
    # drawn from the 2 m between them (40 steps of 0.1 m) would time every episode out.
    wall = _model("wall", "0 0 0.5 0 0 0", "<box><size>0.2 6 1</size></box>")
    source = _write(tmp_path, "wall.world", "<sdf version='1.6'><world name='w'>%s</world></sdf>" % wall)
    spec = ScenarioSpec(start=(-1.0, 0.0, 0.0), goal=(1.0, 0.0))
    scenario = import_world(source, str(tmp_path / "out"), ImportConfig(resolution=0.05, margin=1.5,
                                                                         scenario=spec)).world.scenario
    route = 2 * math.hypot(1.0, 3.25)  # around the wall's end, beyond the footprint
    assert scenario.max_steps * 0.1 >= route
    # A goal right behind the robot still leaves time to turn round (pi rad at 1 rad/s).
    behind = ScenarioSpec(start=(-1.0, 0.0, 0.0), goal=(-1.5, 0.0))
    scenario = import_world(source, str(tmp_path / "out2"), ImportConfig(resolution=0.05, margin=1.5,
                                                                          scenario=behind)).world.scenario
    assert scenario.max_steps * 0.1 >= math.pi / 1.0 + 0.5
