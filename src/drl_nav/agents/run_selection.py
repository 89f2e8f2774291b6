"""Which epoch's checkpoint is best.pt: the score of a log row, and the row it picks."""
from __future__ import annotations

import math
from typing import Any, List, Mapping


def selection_score(row: Mapping[str, Any]) -> float:
    """Order of epochs for best.pt: success rate first, then mean return (|return| < 1e6 for any episode); on the
    selection episodes when the row has them, else on R_epoch's."""
    if has_selection(row):
        return float(row["select_success_rate"]) * 1e7 + float(row["select_return"])
    return float(row["success_rate"]) * 1e7 + float(row["R_epoch"])


def has_selection(row: Mapping[str, Any]) -> bool:
    """True when ``row`` (numbers, or the strings of a read log.csv) was scored on selection episodes."""
    try:
        return not math.isnan(float(row.get("select_success_rate", "nan")))
    except (TypeError, ValueError):
        return False


def best_row(rows: List[Mapping[str, Any]]) -> Mapping[str, Any]:
    """The epoch whose checkpoint is best.pt: the best-scoring row among those scored like the last one (a run
    resumed with selection episodes, from epochs without, chose its best afresh)."""
    scored_alike = [r for r in rows if has_selection(r) == has_selection(rows[-1])]
    return max(scored_alike, key=selection_score)
