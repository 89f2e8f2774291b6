"""worlds import of SLAM / map_saver maps: map_server's trinary, scale and raw rules, negate, PGM and PNG."""
from __future__ import annotations

import subprocess
import sys

import cv2
import numpy as np
import pytest

from drl_nav.sim import World
from drl_nav.sim.importers import ImportConfig, ScenarioSpec, import_world
from drl_nav.sim.importers.map_yaml import decode_map_image, read_map_server_map
from drl_nav.sim.importers.sdf import WorldImportError
from drl_nav.sim.occupancy import FREE, OCCUPIED, UNKNOWN


def _room(size=80):
    """A map_saver-style room: unknown outside, a wall ring, free inside, a pillar; rows top-down."""
    pixels = np.full((size, size), 205, dtype=np.uint8)
    pixels[5:-5, 5:-5] = 0
    pixels[7:-7, 7:-7] = 254
    pixels[30:40, 50:60] = 0
    return pixels


def _write_map(tmp_path, pixels, name="room", suffix=".pgm", **keys):
    cv2.imwrite(str(tmp_path / (name + suffix)), pixels)
    fields = {"image": name + suffix, "resolution": 0.05, "origin": "[-2.0, -1.0, 0.0]", "negate": 0,
              "occupied_thresh": 0.65, "free_thresh": 0.196}
    fields.update(keys)
    path = tmp_path / (name + ".yaml")
    path.write_text("".join("%s: %s\n" % item for item in fields.items()))
    return str(path)


def test_trinary_decoding_and_negate():
    pixels = np.array([[254, 0, 205, 128]], dtype=np.uint8)
    assert decode_map_image(pixels, "trinary", False, 0.65, 0.196).tolist() == [[FREE, OCCUPIED, UNKNOWN, UNKNOWN]]
    # negate: dark is free, light is occupied (205 reads as p = 205 / 255 = 0.80).
    assert decode_map_image(pixels, "trinary", True, 0.65, 0.196).tolist() == [[OCCUPIED, FREE, OCCUPIED, UNKNOWN]]


def test_scale_and_raw_decoding():
    pixels = np.array([[254, 0, 128]], dtype=np.uint8)
    scaled = decode_map_image(pixels, "scale", False, 0.65, 0.196)
    p = (255 - 128) / 255.0
    assert scaled.tolist() == [[FREE, OCCUPIED, int(round(1 + 98 * (p - 0.196) / (0.65 - 0.196)))]]
    # A transparent pixel is unknown in scale mode; its colour channels alone are averaged.
    rgba = np.zeros((1, 2, 4), dtype=np.uint8)
    rgba[0, 0] = (128, 128, 128, 0)
    rgba[0, 1] = (128, 128, 128, 255)
    assert decode_map_image(rgba, "scale", False, 0.65, 0.196).tolist() == [[UNKNOWN, scaled[0, 2]]]
    assert decode_map_image(np.array([[0, 50, 100, 250]], dtype=np.uint8), "raw", False, 0.65, 0.196).tolist() == \
        [[FREE, 50, 100, UNKNOWN]]


def test_read_map_rows_flipped_origin_kept(tmp_path):
    pixels = _room()
    grid, _, warnings = read_map_server_map(_write_map(tmp_path, pixels, extra_key=1))
    assert warnings and "extra_key" in warnings[0]
    assert grid.origin == (-2.0, -1.0, 0.0)
    # Image row 30 (top-down) is grid row 80 - 1 - 30; the pillar's cells are occupied there.
    assert grid.values[80 - 1 - 30, 55] == OCCUPIED and grid.values[0, 0] == UNKNOWN and grid.values[40, 20] == FREE


@pytest.mark.parametrize("mode,suffix", [("trinary", ".pgm"), ("scale", ".png")])
def test_import_slam_map_random_scenario(tmp_path, mode, suffix):
    source = _write_map(tmp_path, _room(), suffix=suffix, mode=mode)
    result = import_world(source, str(tmp_path / "out"))
    world = World.load(result.yaml_path)
    scenario = world.scenario
    assert scenario.start is None and scenario.goal is None
    # The spawn region is the free room inside the walls (image columns 7-72), shrunk by the footprint.
    xmin, ymin, xmax, ymax = scenario.spawn_region
    assert -2.0 + 7 * 0.05 < xmin < -2.0 + 7 * 0.05 + 0.3 and -2.0 + 73 * 0.05 - 0.3 < xmax < -2.0 + 73 * 0.05
    # Step limit from the map's size: 2 x (width + height) over 0.1 m per step.
    assert scenario.max_steps == pytest.approx(2 * ((xmax - xmin) + (ymax - ymin)) / 0.1, abs=1)
    # The written PGM keeps the same free / blocked cells.
    original, _, _ = read_map_server_map(source)
    assert np.array_equal(world.grid.values == FREE, original.values == FREE)
    assert "scenario: start random" in result.summary


def test_import_map_negate_and_fixed_start_goal(tmp_path):
    source = _write_map(tmp_path, 255 - _room(), negate=1)
    config = ImportConfig(scenario=ScenarioSpec(start=(-1.0, 0.0, 0.0), goal=(1.0, 2.0), max_steps=321))
    world = import_world(source, str(tmp_path / "out"), config).world
    assert world.scenario.start == (-1.0, 0.0, 0.0) and world.scenario.max_steps == 321
    row, col = world.grid.world_to_cell(-2.0 + 55 * 0.05, -1.0 + (80 - 35) * 0.05)
    assert world.grid.values[row, col] == OCCUPIED  # the pillar, through negate


def test_bad_map_inputs_name_the_file(tmp_path):
    missing_image = tmp_path / "lost.yaml"
    missing_image.write_text("image: lost.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(WorldImportError, match=r"lost.yaml: key 'image': image file 'lost.pgm' not found"):
        import_world(str(missing_image), str(tmp_path / "out"))
    not_a_map = tmp_path / "settings.yaml"
    not_a_map.write_text("speed: 3\n")
    with pytest.raises(WorldImportError, match="settings.yaml: not a map_server map: missing key 'image'"):
        import_world(str(not_a_map), str(tmp_path / "out"))
    solid = _write_map(tmp_path, np.zeros((20, 20), dtype=np.uint8), name="solid")
    with pytest.raises(WorldImportError, match="solid.yaml: no free space"):
        import_world(solid, str(tmp_path / "out"))


def test_cli_errors_without_traceback(tmp_path):
    bad = tmp_path / "bad.world"
    bad.write_text("not xml at all")
    missing_image = tmp_path / "lost.yaml"
    missing_image.write_text("image: lost.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    for source in (bad, missing_image):
        done = subprocess.run([sys.executable, "-m", "drl_nav", "worlds", "import", str(source), "--out",
                               str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
        assert done.returncode != 0
        assert source.name in done.stderr and "Traceback" not in done.stderr


def test_16_bit_png_read_like_map_server(tmp_path):
    # map_server's SDL_image strips a 16-bit PNG to its high byte; the same map at 8 and 16 bits decodes alike.
    room = _room()
    eight, _, _ = read_map_server_map(_write_map(tmp_path, room, name="room8", suffix=".png"))
    sixteen_bit = room.astype(np.uint16) * 256 + 200  # the low byte is dropped
    sixteen, _, _ = read_map_server_map(_write_map(tmp_path, sixteen_bit, name="room16", suffix=".png"))
    assert np.array_equal(sixteen.values, eight.values)


def test_import_never_overwrites_its_own_source(tmp_path):
    # `worlds import maps/lab.yaml --out maps/` would replace the source YAML (and lab.pgm, its image) with the
    # trinary copy: a scale map's grey cells and its mode would be lost.  It is refused, naming the file.
    pixels = _room()
    pixels[20:30, 20:30] = 120
    source = _write_map(tmp_path, pixels, name="lab", mode="scale")
    before = {name: (tmp_path / name).read_bytes() for name in ("lab.yaml", "lab.pgm")}
    with pytest.raises(WorldImportError, match="lab.yaml: .*would overwrite"):
        import_world(source, str(tmp_path))
    picture = _write_map(tmp_path, pixels, name="office", suffix=".pgm")
    with pytest.raises(WorldImportError, match="would overwrite"):
        import_world(picture, str(tmp_path / "out"), name="../office")
    assert {name: (tmp_path / name).read_bytes() for name in before} == before
    result = import_world(source, str(tmp_path), name="lab_world")  # another name in the same folder is fine
    assert result.yaml_path.endswith("lab_world.yaml")
