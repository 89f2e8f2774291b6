"""The speed bench runs and reports what it promises (the numbers themselves are machine-dependent)."""
from __future__ import annotations

import torch

from drl_nav.agents.bench import bench_train, format_results, naive_gru_baseline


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
