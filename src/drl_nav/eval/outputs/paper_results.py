"""The paper's test results (section 3.4), quoted to be set beside ours in ``report.md``.

Its reward totals come from its own Gazebo set-up; ours from the Stage-like simulator with the
reward of 3.5.  They are not comparable across simulators: compare orderings, steps and collisions.
"""
from __future__ import annotations

from typing import Dict

PAPER_TEST1: Dict[str, Dict[str, float]] = {
    "gru_attention_td3": {"n_coll": 5, "mean_block_reward": 64.24},
    "td3": {"n_coll": 10, "mean_block_reward": 52.91},
    "gru_td3": {"n_coll": 37, "mean_block_reward": 8.15},
}
"""Test world I, 100 episodes (Figs 12 and 13): collision episodes and mean reward per 10-episode block."""
PAPER_TEST1_EPISODES = 100

PAPER_FIXED_WORLDS: Dict[str, Dict[str, Dict[str, object]]] = {
    "test2": {  # Table 3
        "gru_attention_td3": {"steps": 242, "reward": 82.48, "collision": False},
        "td3": {"steps": 393, "reward": 52.90, "collision": False},
        "gru_td3": {"steps": 12, "reward": -102.73, "collision": True},
    },
    "test3": {  # Table 4
        "gru_attention_td3": {"steps": 153, "reward": 84.96, "collision": False},
        "td3": {"steps": 207, "reward": 60.81, "collision": False},
        "gru_td3": {"steps": 5, "reward": -100.75, "collision": True},
    },
}
"""Test worlds II and III (Tables 3 and 4): steps, total reward and collision of the one test run."""
PAPER_TABLE_NAMES = {"test2": "Table 3", "test3": "Table 4"}
PAPER_FIGURES = {"test1": "Figs 12-13", "test2": "Figs 14-17", "test3": "Figs 18-21"}

REWARD_NOTE = ("The paper's reward totals come from its Gazebo simulator; ours from the Stage-like simulator "
               "with the reward of section 3.5 (r_g = 80, r_c = -100, else v - |omega|). Totals are not comparable "
               "across simulators: compare orderings, steps and collisions.")
