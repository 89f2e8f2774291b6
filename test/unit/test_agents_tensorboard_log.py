"""TensorBoard event files mirror log.csv, also across a resume."""
from __future__ import annotations

import os

import pytest

pytest.importorskip("tensorboard")
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator  # noqa: E402

from drl_nav.agents.runlog import write_log_csv  # noqa: E402
from drl_nav.agents.tensorboard_log import TENSORBOARD_DIR, TensorBoardLog, mirror_rows, scalar_tag  # noqa: E402


def make_row(epoch: int, r_epoch: float) -> dict:
    return {"epoch": epoch, "env_steps": 1000 * epoch, "R_epoch": r_epoch, "success_rate": 0.1 * epoch,
            "critic_loss": 2.0 / epoch, "mean_q": float(epoch), "select_success_rate": float("nan"),
            "env_steps_per_s": 500.0}


def read_scalars(run_dir) -> dict:
    accumulator = EventAccumulator(os.path.join(str(run_dir), TENSORBOARD_DIR))
    accumulator.Reload()
    return {tag: [(e.step, e.value) for e in accumulator.Scalars(tag)] for tag in accumulator.Tags()["scalars"]}


def test_tags_group_the_columns():
    assert scalar_tag("R_epoch") == "eval/R_epoch" and scalar_tag("success_rate") == "eval/success_rate"
    assert scalar_tag("critic_loss") == "train/critic_loss" and scalar_tag("mean_q") == "train/mean_q"
    assert scalar_tag("train_success_rate") == "train/train_success_rate"
    assert scalar_tag("select_return") == "select/select_return"
    assert scalar_tag("wall_time_s") == "speed/wall_time_s"


def test_rows_become_scalars_at_env_steps(tmp_path):
    log = TensorBoardLog(str(tmp_path))
    rows = [make_row(1, -50.0)]
    log.write(rows)
    rows.append(make_row(2, 10.0))
    log.write(rows)
    log.close()
    scalars = read_scalars(tmp_path)
    assert scalars["eval/R_epoch"] == [(1000, -50.0), (2000, 10.0)]
    assert scalars["train/critic_loss"] == [(1000, 2.0), (2000, 1.0)]
    assert "select/select_success_rate" not in scalars  # nan: no point
    assert "eval/epoch" not in scalars and "eval/env_steps" not in scalars


def test_a_resume_hides_the_epochs_past_the_checkpoint(tmp_path):
    first = TensorBoardLog(str(tmp_path))
    first.write([make_row(1, -50.0), make_row(2, 10.0), make_row(3, 99.0)])  # epoch 3: not checkpointed
    first.close()
    resumed = TensorBoardLog(str(tmp_path))
    resumed.write([make_row(1, -50.0), make_row(2, 10.0)])  # the rows of last.pt
    resumed.write([make_row(1, -50.0), make_row(2, 10.0), make_row(3, 20.0)])
    resumed.close()
    assert read_scalars(tmp_path)["eval/R_epoch"] == [(1000, -50.0), (2000, 10.0), (3000, 20.0)]


def test_a_run_written_over_hides_all_of_the_old_runs_events(tmp_path):
    """--overwrite with another steps_per_epoch: the old run's epochs fall before the new run's first."""
    old = TensorBoardLog(str(tmp_path))
    old.write([{"epoch": 1, "env_steps": 100, "R_epoch": -1.0}, {"epoch": 2, "env_steps": 200, "R_epoch": -2.0}])
    old.close()
    new = TensorBoardLog(str(tmp_path))
    new.write([{"epoch": 1, "env_steps": 300, "R_epoch": 5.0}])
    new.close()
    assert read_scalars(tmp_path)["eval/R_epoch"] == [(300, 5.0)]


def test_write_log_csv_writes_the_events_beside_it(tmp_path, monkeypatch):
    monkeypatch.delenv("DRL_NAV_TENSORBOARD", raising=False)
    rows = [make_row(1, 5.0), make_row(2, 6.0)]
    write_log_csv(rows, str(tmp_path / "log.csv"))
    mirror_rows([], str(tmp_path / "another_run"))  # closes (and flushes) this run's writer
    assert read_scalars(tmp_path)["eval/R_epoch"] == [(1000, 5.0), (2000, 6.0)]


def test_off_switch(tmp_path, monkeypatch):
    monkeypatch.setenv("DRL_NAV_TENSORBOARD", "0")
    assert mirror_rows([make_row(1, 5.0)], str(tmp_path)) is None
    assert not (tmp_path / TENSORBOARD_DIR).exists()


def test_an_unwritable_directory_does_not_stop_the_run(tmp_path, monkeypatch, caplog):
    monkeypatch.delenv("DRL_NAV_TENSORBOARD", raising=False)
    (tmp_path / TENSORBOARD_DIR).write_text("a file where the directory should be")
    assert mirror_rows([make_row(1, 5.0)], str(tmp_path)) is None
    assert "TensorBoard events not written" in caplog.text


def test_an_old_event_file_whose_name_sorts_after_the_new_one_is_not_shown(tmp_path):
    """The same second, a writer number with more digits (writer 10 after writer 9): the old file's name
    sorts after the new one's, and TensorBoard, reading files by name, would show it after the purge."""
    old = TensorBoardLog(str(tmp_path))
    old.write([{"epoch": 1, "env_steps": 100, "R_epoch": -1.0}])
    old.close()
    folder = tmp_path / TENSORBOARD_DIR
    (name,) = os.listdir(str(folder))
    fields = name.split(".")
    fields[3] = "9" * len(fields[3])  # the time field: now it sorts after whatever the new writer is named
    os.rename(str(folder / name), str(folder / ".".join(fields)))
    new = TensorBoardLog(str(tmp_path))
    new.write([{"epoch": 1, "env_steps": 300, "R_epoch": 5.0}])
    new.close()
    assert read_scalars(tmp_path)["eval/R_epoch"] == [(300, 5.0)]
