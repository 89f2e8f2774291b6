"""One colour per agent, shared by the matplotlib charts and the OpenCV map drawings."""
from __future__ import annotations

from typing import Tuple

AGENT_COLOURS = {
    "td3": "#1f77b4",
    "gru_td3": "#ff7f0e",
    "gru_attention_td3": "#2ca02c",  # green, as in the paper's Figs 17 and 21
    "dwa": "#9467bd",
}
"""Hex RGB colour of each agent type."""
FALLBACK_COLOURS = ("#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#d62728")
"""Colours of further policies (a second model of one agent type, ...), in order."""


def agent_colour(kind: str, index: int = 0) -> str:
    """Hex colour of an agent type; unknown kinds cycle through :data:`FALLBACK_COLOURS`."""
    return AGENT_COLOURS.get(kind, FALLBACK_COLOURS[index % len(FALLBACK_COLOURS)])


def hex_to_bgr(colour: str) -> Tuple[int, int, int]:
    """'#rrggbb' -> OpenCV (b, g, r)."""
    value = colour.lstrip("#")
    r, g, b = (int(value[i: i + 2], 16) for i in (0, 2, 4))
    return b, g, r
