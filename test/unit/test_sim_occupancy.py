"""map_server's loading rules, pinned on an asymmetric image."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from drl_nav.sim import WorldFileError, load_map
from drl_nav.sim.occupancy import FREE, OCCUPIED, UNKNOWN, occupancy_from_image


def write_map(folder, pixels, **keys):
    cv2.imwrite(str(folder / "m.pgm"), pixels)
    fields = {"image": "m.pgm", "resolution": 0.5, "origin": "[-1.0, 2.0, 0.0]", "negate": 0,
              "occupied_thresh": 0.65, "free_thresh": 0.196}
    fields.update(keys)
    text = "".join("%s: %s\n" % (k, v) for k, v in fields.items() if v is not None)
    (folder / "m.yaml").write_text(text)
    return str(folder / "m.yaml")


def test_rows_are_flipped_and_origin_is_the_lower_left_pixel(tmp_path):
    # 3 rows x 4 cols; the only black pixel is the image's TOP-LEFT one.
    pixels = np.full((3, 4), 254, np.uint8)
    pixels[0, 0] = 0
    grid = load_map(write_map(tmp_path, pixels))
    assert grid.values.shape == (3, 4)
    # Row 0 of the grid is the image's bottom row, so the black pixel is at the highest row.
    assert grid.values[2, 0] == OCCUPIED
    assert (grid.values == OCCUPIED).sum() == 1
    # origin = the lower-left pixel's corner: the top-left pixel's centre is at x = -1 + 0.25, y = 2 + 2.5 * 0.5.
    assert grid.world_to_cell(-0.75, 3.25) == (2, 0)
    assert grid.cell_center(2, 0) == pytest.approx((-0.75, 3.25))


def test_trinary_thresholds_and_negate():
    pixels = np.array([[0, 100, 200, 254]], np.uint8)
    values = occupancy_from_image(pixels, negate=False, occupied_thresh=0.65, free_thresh=0.196)
    # p = (255 - v) / 255: 1.0 occupied, 0.61 unknown, 0.22 unknown, 0.004 free.
    assert values.tolist() == [[OCCUPIED, UNKNOWN, UNKNOWN, FREE]]
    negated = occupancy_from_image(pixels, negate=True, occupied_thresh=0.65, free_thresh=0.196)
    assert negated.tolist() == [[FREE, UNKNOWN, OCCUPIED, OCCUPIED]]


def test_unknown_cells_block_the_robot(tmp_path):
    pixels = np.full((2, 2), 254, np.uint8)
    pixels[1, 1] = 205  # map_saver's unknown grey
    grid = load_map(write_map(tmp_path, pixels))
    assert grid.values[0, 1] == UNKNOWN
    assert grid.blocked[0, 1]


def test_missing_image_and_keys_name_the_file(tmp_path):
    path = write_map(tmp_path, np.zeros((2, 2), np.uint8), image="nope.pgm")
    with pytest.raises(WorldFileError, match=r"m\.yaml.*image"):
        load_map(path)
    path = write_map(tmp_path, np.zeros((2, 2), np.uint8), resolution=None)
    with pytest.raises(WorldFileError, match="resolution"):
        load_map(path)
    with pytest.raises(WorldFileError, match="not found"):
        load_map(str(tmp_path / "absent.yaml"))


def test_load_map_reads_rgba_and_16_bit_images_as_map_server_and_the_importer_do(tmp_path):
    """map_server averages alpha in with the colours in trinary mode and keeps a 16-bit PNG's high byte: an
    opaque grey 205 is then free (its average 217.5 gives p = 0.147 < 0.196), as the importer reads it."""
    import cv2

    from drl_nav.sim.importers.map_yaml import read_map_server_map
    from drl_nav.sim.occupancy import load_map

    rgba = np.zeros((2, 2, 4), dtype=np.uint8)
    rgba[..., :3], rgba[..., 3] = 205, 255
    rgba[0, 0, :3] = 0  # one wall pixel
    cv2.imwrite(str(tmp_path / "rgba.png"), rgba)
    cv2.imwrite(str(tmp_path / "deep.png"), rgba[..., 0].astype(np.uint16) * 257)
    for image, expected in (("rgba.png", FREE), ("deep.png", UNKNOWN)):
        path = tmp_path / (image + ".yaml")
        path.write_text("image: %s\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n" % image)
        grid = load_map(str(path))
        assert grid.values[1, 1] == expected and grid.values[1, 0] == OCCUPIED  # rows flipped: image row 0 on top
        np.testing.assert_array_equal(grid.values, read_map_server_map(str(path))[0].values)
