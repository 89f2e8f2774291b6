"""The one checkpoint resolver: a .pt file, a model or run directory, a shipped model's name."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from drl_nav.agents.checkpoint import CheckpointError as AgentsCheckpointError
from drl_nav.checkpoint_paths import CheckpointError, resolve_checkpoint, shipped_model_dir
from drl_nav.config import UserError


def test_a_model_directory_gives_best_then_last(tmp_path):
    (tmp_path / "checkpoints").mkdir()
    with pytest.raises(CheckpointError, match="%s: no checkpoints/best.pt or checkpoints/last.pt" % tmp_path):
        resolve_checkpoint(str(tmp_path))
    (tmp_path / "checkpoints" / "last.pt").write_bytes(b"x")
    assert resolve_checkpoint(str(tmp_path)) == str(tmp_path / "checkpoints" / "last.pt")
    (tmp_path / "checkpoints" / "best.pt").write_bytes(b"x")
    assert resolve_checkpoint(str(tmp_path)) == str(tmp_path / "checkpoints" / "best.pt")


def test_a_checkpoint_file_is_itself(tmp_path):
    path = tmp_path / "any_name.pt"
    path.write_bytes(b"x")
    assert resolve_checkpoint(str(path)) == str(path)


def test_a_missing_path_is_a_user_error_naming_it_and_the_argument(tmp_path, monkeypatch):
    missing = tmp_path / "nowhere"
    with pytest.raises(CheckpointError) as raised:
        resolve_checkpoint(str(missing), "~model")
    assert str(raised.value) == "~model %s: no such checkpoint or model directory" % missing
    assert isinstance(raised.value, UserError) and AgentsCheckpointError is CheckpointError
    monkeypatch.chdir(tmp_path)
    with pytest.raises(CheckpointError, match="relative to the working directory %s" % tmp_path):
        resolve_checkpoint("not_a_shipped_model")


def test_a_shipped_models_name_resolves_to_its_best_checkpoint_unless_a_path_of_that_name_exists(
        tmp_path, monkeypatch):
    if not os.path.isfile(os.path.join(shipped_model_dir("td3"), "checkpoints", "best.pt")):
        pytest.skip("no shipped td3 model")
    monkeypatch.chdir(tmp_path)
    assert resolve_checkpoint("td3") == os.path.join(shipped_model_dir("td3"), "checkpoints", "best.pt")
    (tmp_path / "td3" / "checkpoints").mkdir(parents=True)
    (tmp_path / "td3" / "checkpoints" / "last.pt").write_bytes(b"x")
    assert resolve_checkpoint("td3") == os.path.join("td3", "checkpoints", "last.pt")


def test_a_shipped_generalists_name_resolves_from_any_working_directory(tmp_path, monkeypatch):
    name = os.path.join("generalist", "gru_td3")
    if not os.path.isfile(os.path.join(shipped_model_dir(name), "checkpoints", "best.pt")):
        pytest.skip("no shipped generalist gru_td3 model")
    monkeypatch.chdir(tmp_path)
    assert resolve_checkpoint(name) == os.path.join(shipped_model_dir(name), "checkpoints", "best.pt")


def test_resolving_imports_neither_torch_nor_rospy():
    code = ("import sys; from drl_nav.checkpoint_paths import resolve_checkpoint; "
            "print([m for m in ('torch', 'rospy') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_a_name_that_is_no_model_suggests_the_nearest_shipped_one(tmp_path, monkeypatch):
    from drl_nav.checkpoint_paths import shipped_model_names

    names = shipped_model_names()
    if "generalist/gru_attention_td3" not in names:
        pytest.skip("no shipped generalist models")
    assert {"td3", "gru_td3", "gru_attention_td3", "generalist/td3"} <= set(names)
    monkeypatch.chdir(tmp_path)
    for given, meant in (("generalist/gru_att", "generalist/gru_attention_td3"), ("gru_attention", "gru_attention_td3"),
                         ("dynamic/td3", "generalist/td3")):
        with pytest.raises(CheckpointError, match="did you mean '%s'.*; shipped models: generalist/" % meant):
            resolve_checkpoint(given)
    with pytest.raises(CheckpointError) as raised:
        resolve_checkpoint(str(tmp_path / "x.pt"))  # a path: nothing shipped to suggest
    assert "shipped models" not in str(raised.value)
