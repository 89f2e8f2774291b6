"""What may and may not change when a run is resumed: the comparison of a ``last.pt``'s configs with today's.

Resuming exactly needs the same hyperparameters; only the number of epochs, the display and the evaluation's
process may change (:data:`RESUMABLE_CHANGES`).  A field missing from an older checkpoint matches when the run
leaves it at its default.
"""
from __future__ import annotations

from typing import Any, Callable, Dict, Mapping, Optional

from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.config import config_to_dict

RESUMABLE_CHANGES = ("epochs", "progress", "torch_threads", "select_episodes", "select_seed", "async_evaluation")
"""Trainer fields that may differ between a run and its resumption (none of them changes what is trained, but
another ``torch_threads`` changes the last bits of torch's sums, so such a resume warns)."""
RESUMABLE_EXTRA = ("commit", "commits", "init_checkpoint", "env_overrides")
"""Sections of the run's config beside ``agent`` and ``trainer`` that a resumption may change: the code's commit,
the warm start (read from last.pt, not again), and the recipe's ``env:`` overrides (their effect is in ``env``
and ``sim``, which must match, as must the world or ``worlds:`` mix)."""


def resume_differences(agent_config: AgentConfig, trainer_config: TrainerConfig, run_config: Mapping[str, Any],
                       stored_agent: Mapping[str, Any], stored_trainer: Mapping[str, Any],
                       stored_run: Optional[Mapping[str, Any]],
                       read_stored_config: Optional[Callable[[Mapping[str, Any]], Mapping[str, Any]]] = None) -> list:
    """``section.field expected X found Y`` for each setting of today's run that the checkpoint's differs in.

    ``run_config`` and ``stored_run`` are the sections beside ``agent`` and ``trainer`` (env, sim, world...);
    ``stored_run`` is None for checkpoints of versions that did not store them (not compared).
    ``read_stored_config`` re-reads the stored sections through today's typed configs, so that a field added
    since the run started takes its default instead of reading as a difference.
    """
    wrong = _differences("agent", config_to_dict(agent_config), stored_agent, (),
                         config_to_dict(AgentConfig(agent=agent_config.agent)))
    wrong += _differences("trainer", config_to_dict(trainer_config), stored_trainer, RESUMABLE_CHANGES,
                          config_to_dict(TrainerConfig()))
    if stored_run is not None:
        current = read_stored_config(stored_run) if read_stored_config else stored_run
        wrong += _nested_differences("", _without(run_config, RESUMABLE_EXTRA), _without(current, RESUMABLE_EXTRA))
    return wrong


def _differences(section: str, expected: Mapping[str, Any], found: Mapping[str, Any], allowed: tuple,
                 defaults: Mapping[str, Any] = None) -> list:
    """Fields that differ; a field missing from an older checkpoint matches if the run leaves it at its default."""
    defaults = defaults or {}
    return ["%s.%s expected %r found %r" % (section, key, value, found.get(key))
            for key, value in expected.items()
            if key not in allowed and found.get(key, defaults.get(key, object())) != value]


def _without(config: Mapping[str, Any], keys: tuple) -> Dict[str, Any]:
    return {key: value for key, value in config.items() if key not in keys}


def _nested_differences(prefix: str, expected: Any, found: Any) -> list:
    """``env.max_steps expected 50 found 500`` for every leaf where two config trees differ."""
    if isinstance(expected, Mapping) and isinstance(found, Mapping):
        wrong = []
        for key in list(expected) + [k for k in found if k not in expected]:
            wrong += _nested_differences("%s%s." % (prefix, key), expected.get(key, _ABSENT), found.get(key, _ABSENT))
        return wrong
    if _plain(expected) == _plain(found):
        return []
    shown = ["(absent)" if value is _ABSENT else "{...}" if isinstance(value, Mapping) else _short(repr(_plain(value)))
             for value in (expected, found)]
    return ["%s expected %s found %s" % (prefix[:-1], shown[0], shown[1])]


_ABSENT = object()


def _short(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _plain(value: Any) -> Any:
    """Tuples as lists, so that a config read back from a checkpoint compares equal to the one in memory."""
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value
