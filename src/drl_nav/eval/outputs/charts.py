"""Charts of the paper's Figs 8-13 and of the noise sweep, with matplotlib (Agg backend, PNG files)."""
from __future__ import annotations

import csv
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np

REWARD_COLUMNS = ("R_epoch", "r_epoch", "epoch_reward", "eval_return", "mean_return")
"""Column of ``log.csv`` holding the epoch reward, the first one present wins."""


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def moving_average(values: Sequence[float], window: int) -> np.ndarray:
    """Trailing mean over the last ``window`` values (fewer at the start), same length as ``values``."""
    values = np.asarray(values, dtype=np.float64)
    if window < 1:
        raise ValueError("window must be >= 1")
    sums = np.cumsum(np.insert(values, 0, 0.0))
    idx = np.arange(1, values.size + 1)
    start = np.maximum(idx - window, 0)
    return (sums[idx] - sums[start]) / (idx - start)


def read_training_log(path: str) -> Dict[str, np.ndarray]:
    """``epoch`` and ``reward`` (the epoch reward, R_epoch) columns of a model's ``log.csv``."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    if not rows:
        raise ValueError("%s: no rows" % path)
    column = next((c for c in REWARD_COLUMNS if c in rows[0]), None)
    if column is None:
        raise ValueError("%s: no epoch-reward column (one of %s); columns: %s"
                         % (path, ", ".join(REWARD_COLUMNS), ", ".join(rows[0])))
    epochs = [float(r.get("epoch", k + 1)) for k, r in enumerate(rows)]
    return {"epoch": np.asarray(epochs), "reward": np.asarray([float(r[column]) for r in rows])}


def _save(plt, fig, path: str) -> str:
    """Lay ``fig`` out, write it to ``path`` (PNG, 110 dpi), close it; returns ``path``."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_training_curve(log: Mapping[str, np.ndarray], label: str, colour: str, path: str, window: int = 10) -> str:
    """Epoch reward and its moving average over the epochs of one agent (Figs 8-10)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(log["epoch"], log["reward"], color=colour, alpha=0.35, linewidth=1, marker=".", label="epoch reward")
    ax.plot(log["epoch"], moving_average(log["reward"], window), color=colour, linewidth=2.2,
            label="moving average (%d epochs)" % window)
    ax.set_title("%s: epoch reward in the training world" % label)
    ax.set_xlabel("epoch")
    ax.set_ylabel("mean evaluation return per episode, R_epoch (reward units)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    return _save(plt, fig, path)


def plot_training_comparison(logs: Mapping[str, Mapping[str, np.ndarray]], colours: Mapping[str, str], path: str,
                             window: int = 10) -> str:
    """The moving averages of every agent together (Fig 11)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, log in logs.items():
        ax.plot(log["epoch"], moving_average(log["reward"], window), color=colours[label], linewidth=2.2, label=label)
    ax.set_title("Moving average (%d epochs) of the epoch reward" % window)
    ax.set_xlabel("epoch")
    ax.set_ylabel("R_epoch, moving average (reward units)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    return _save(plt, fig, path)


def plot_block_rewards(blocks: Mapping[str, Sequence[float]], colours: Mapping[str, str], path: str,
                       block: int = 10, world: str = "test1", paper: Optional[Mapping[str, float]] = None) -> str:
    """Mean return per block of ``block`` episodes, one line per agent (Fig 12); dashed: the paper's means."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    n_blocks = max(len(means) for means in blocks.values())
    for label, means in blocks.items():
        x = np.arange(1, len(means) + 1)
        ax.plot(x, means, color=colours[label], marker="o", linewidth=2, label="%s (ours)" % label)
        if paper and label in paper:
            ax.axhline(paper[label], color=colours[label], linestyle="--", linewidth=1,
                       label="%s, paper's mean (%.2f)" % (label, paper[label]))
    ax.set_xticks(np.arange(1, n_blocks + 1))
    ax.set_xticklabels(["%d-%d" % (k * block + 1, (k + 1) * block) for k in range(n_blocks)])
    ax.set_xlim(0.5, n_blocks + 0.5)
    ax.set_title("Mean reward per block of %d test episodes in %s" % (block, world))
    ax.set_xlabel("episodes (block of %d)" % block)
    ax.set_ylabel("mean return per episode, R_ep (reward units)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return _save(plt, fig, path)


def plot_collisions(counts: Mapping[str, int], n_episodes: Mapping[str, int], colours: Mapping[str, str], path: str,
                    world: str = "test1", paper: Optional[Mapping[str, int]] = None) -> str:
    """Collision episodes per agent (Fig 13); hatched bars: the paper's counts where it has them."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    labels = list(counts)
    x = np.arange(len(labels))
    width = 0.38 if paper else 0.6
    ours = ax.bar(x - (width / 2 if paper else 0.0), [counts[k] for k in labels], width,
                  color=[colours[k] for k in labels], label="ours")
    for rect, label in zip(ours, labels):
        ax.annotate("%d / %d" % (counts[label], n_episodes[label]), (rect.get_x() + rect.get_width() / 2,
                    rect.get_height()), ha="center", va="bottom", fontsize=9)
    if paper:
        values = [paper.get(k, np.nan) for k in labels]
        bars = ax.bar(x + width / 2, values, width, color="white", edgecolor=[colours[k] for k in labels],
                      hatch="//", label="paper (of 100)")
        for rect, value in zip(bars, values):
            if np.isfinite(value):
                ax.annotate("%d" % value, (rect.get_x() + rect.get_width() / 2, value), ha="center", va="bottom",
                            fontsize=9)
    ax.set_xticks(x)
    ax.set_xticklabels(labels)
    ax.set_title("Collision episodes in %s" % world)
    ax.set_xlabel("agent")
    ax.set_ylabel("number of episodes ending in a collision, N_coll")
    ax.grid(alpha=0.3, axis="y")
    ax.legend()
    return _save(plt, fig, path)


def plot_noise_robustness(sweep: Mapping[str, List[Mapping[str, float]]], colours: Mapping[str, str], path: str,
                          world: str = "test1") -> str:
    """Success rate against laser noise sigma, one panel per dropout rate, one line per agent."""
    plt = _pyplot()
    dropouts = sorted({row["dropout"] for rows in sweep.values() for row in rows})
    fig, axes = plt.subplots(1, len(dropouts), figsize=(5.5 * len(dropouts), 4.5), sharey=True, squeeze=False)
    markers = "osD^v<>"
    for ax, dropout in zip(axes[0], dropouts):
        for k, (label, rows) in enumerate(sweep.items()):
            chosen = sorted((r for r in rows if r["dropout"] == dropout), key=lambda r: r["noise_std"])
            # Shrinking markers keep agents with identical rates visible on top of each other.
            ax.plot([r["noise_std"] for r in chosen], [100.0 * r["success_rate"] for r in chosen],
                    marker=markers[k % len(markers)], markersize=max(11 - 2 * k, 4), linewidth=2,
                    color=colours[label], label=label)
        ax.set_title("%s, beam dropout %g %%" % (world, 100.0 * dropout))
        ax.set_xlabel("laser range noise sigma (m)")
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0][0].set_ylabel("success rate (%)")
    fig.suptitle("Robustness to laser noise")
    return _save(plt, fig, path)
