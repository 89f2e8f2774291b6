"""The speed bench runs and reports what it promises (the numbers themselves are machine-dependent)."""
from __future__ import annotations

import torch

from drl_nav.agents.bench import bench_train, bench_training_wall, fast_overrides, format_results, naive_gru_baseline


def test_bench_reports_update_rates_inference_latency_and_speedup():
    threads = torch.get_num_threads()
    results = bench_train(agents=("td3", "gru_td3"), batch_size=16, history_length=4, seconds=0.05)
    assert torch.get_num_threads() == threads  # restored
    assert set(results) == {"td3", "sfujim_td3", "gru_td3", "naive_gru_td3"}
    for name, entry in results.items():
        assert entry["updates_per_s"] > 0 and entry["updates_per_s_cpu"] > 0
        assert entry["updates_per_s_best"] >= entry["updates_per_s"]
        assert entry["batch_size"] == 16 and entry["history_length"] == 4
        assert ("infer_ms" in entry) == (name in ("td3", "gru_td3"))
    assert results["gru_td3"]["speedup_vs_naive"] > 0
    assert "gru_td3" in format_results(results)


def test_naive_baseline_alone():
    entry = naive_gru_baseline(batch_size=16, history_length=4, seconds=0.05, attention=True)
    assert entry["updates_per_s"] > 0 and "infer_ms" not in entry


def test_training_wall_time_of_the_recipe_and_the_fast_setting_side_by_side():
    assert fast_overrides()["trainer"]["async_evaluation"] is True
    results = bench_training_wall(agents=("td3",), epochs=2, steps_per_epoch=150)
    entry = results["td3"]
    assert entry["wall_s_per_100k_steps"] > 0 and entry["wall_s_per_100k_steps_fast"] > 0
    assert entry["wall_speedup_fast"] == entry["wall_s_per_100k_steps"] / entry["wall_s_per_100k_steps_fast"]
    assert entry["wall_bench_steps"] == 300 and entry["cpu_s_per_100k_steps_fast"] > 0
    merged = dict(bench_train(agents=("td3",), batch_size=16, history_length=4, seconds=0.05, naive=False))
    merged["td3"].update(entry)
    assert "s/100k recipe" in format_results(merged)
