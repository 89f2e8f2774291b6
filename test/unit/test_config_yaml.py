"""The one YAML reader (drl_nav.config.read_yaml_mapping): a recipe is reported as a config file, a world as a
world file."""
from __future__ import annotations

import pytest

from drl_nav.config import ConfigError, read_yaml_mapping
from drl_nav.sim.families.cli import recipe_family_values
from drl_nav.sim.occupancy import WorldFileError, read_yaml


def test_a_missing_recipe_of_worlds_generate_is_a_config_file_not_a_world_file(tmp_path):
    missing = tmp_path / "recipe.yaml"
    with pytest.raises(ConfigError) as raised:
        recipe_family_values(str(missing), "forest")
    assert str(raised.value) == "config file not found: %s" % missing
    assert not isinstance(raised.value, WorldFileError)


def test_a_recipes_family_ranges_are_read_without_their_weight(tmp_path):
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text("worlds:\n  families:\n    forest: {weight: 2.0, trees: [3, 5]}\n")
    assert recipe_family_values(str(recipe), "forest") == {"trees": [3, 5]}
    assert recipe_family_values(str(recipe), "maze") == {}


def test_the_world_reader_names_a_world_file(tmp_path):
    with pytest.raises(WorldFileError, match="world file not found: "):
        read_yaml(str(tmp_path / "nowhere.yaml"))


@pytest.mark.parametrize("text, message", [
    ("a: [1, 2\n", "not valid YAML"),
    ("- 1\n- 2\n", r"expected a mapping of keys at the top level, got \[1, 2\] \(a list\)"),
])
def test_a_file_that_is_not_a_mapping_is_named(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message) as raised:
        read_yaml_mapping(str(path))
    assert str(path) in str(raised.value)
