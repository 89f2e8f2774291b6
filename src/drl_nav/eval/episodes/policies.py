"""What the evaluation drives: a small :class:`Policy` protocol, trained agents and the DWA baseline.

A policy gets the env's observation (the paper's 24-value state) and its info dict after every
reset and step, and returns an action in [-1, 1]^2 (``drl_nav.env.action_to_velocity`` maps it).
No exploration noise is ever added here.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Protocol, Sequence, Set

import numpy as np

from ...baselines.dwa import DWAConfig, DWAPolicy
from ...checkpoint_paths import checkpoint_in, resolve_checkpoint, shipped_model_dir
from ...config import ConfigError
from ...env.config import EnvConfig
from ..outputs.colours import FALLBACK_COLOURS, agent_colour

AGENT_LABELS = {
    "td3": "TD3",
    "gru_td3": "GRU-TD3",
    "gru_attention_td3": "GRU-Attention TD3",
    "dwa": "DWA",
}
"""Display names, as the paper writes them (DWA is our classical baseline)."""

DWA_SPEC = "dwa"
"""The model argument that selects the DWA baseline instead of a model directory."""


class Policy(Protocol):
    """Anything :func:`drl_nav.eval.episodes.runner.run_episode` can drive."""

    name: str
    """Unique key of this policy in the outputs (an agent name such as 'td3', or 'dwa')."""
    kind: str
    """Agent type for labels and the paper's figures: 'td3', 'gru_td3', 'gru_attention_td3' or 'dwa'."""

    def reset(self) -> None:
        """Forget the last episode (history window, filters)."""

    def act(self, obs: np.ndarray, info: Mapping[str, Any]) -> np.ndarray:
        """The action in [-1, 1]^2 for the observation after a reset or step."""


class LearnedPolicy:
    """A trained TD3-family agent acting deterministically on the episode's window of recent states.

    Wraps :class:`drl_nav.agents.policy.HistoryPolicy` (the same history handling as in training:
    the last L states, left-padded with zeros and masked).
    """

    def __init__(self, history_policy: Any, name: Optional[str] = None, source: str = "") -> None:
        self.history_policy = history_policy
        self.learner = history_policy.learner
        self.kind = str(self.learner.agent)
        self.name = name or self.kind
        self.source = source
        """The checkpoint it came from."""
        self.trained_global_path: Optional[Dict[str, Any]] = None
        """The recipe's ``global_path`` section when it was trained along a global route, else None."""

    @classmethod
    def from_model_dir(cls, path: str, name: Optional[str] = None) -> LearnedPolicy:
        """Load the checkpoint that ``path`` names (:func:`drl_nav.checkpoint_paths.resolve_checkpoint`: a model
        directory's ``checkpoints/best.pt``, else ``last.pt``, a ``.pt`` file, or a shipped model's name)."""
        from ...agents.policy import HistoryPolicy  # torch is imported only when a learned policy is used

        checkpoint = resolve_checkpoint(path)
        policy = cls(HistoryPolicy.from_checkpoint(checkpoint), name=name, source=checkpoint)
        policy.trained_global_path = checkpoint_global_path(checkpoint)
        return policy

    @property
    def attention(self) -> Optional[np.ndarray]:
        """(L,) attention weights of the last action (gru_attention_td3), else None."""
        return self.history_policy.attention

    def reset(self) -> None:
        self.history_policy.reset()

    def act(self, obs: np.ndarray, info: Mapping[str, Any]) -> np.ndarray:
        return np.asarray(self.history_policy.act(np.asarray(obs, dtype=np.float32)), dtype=np.float64)


def load_policy(spec: str, env_config: EnvConfig = None, dwa_config: DWAConfig = None) -> Any:
    """``'dwa'`` -> :class:`DWAPolicy`; anything else is a model directory (or checkpoint) to load."""
    if spec == DWA_SPEC:
        return DWAPolicy(dwa_config or DWAConfig(), env_config or EnvConfig())
    return LearnedPolicy.from_model_dir(spec)


def pin_eval_numerics(torch_threads: Optional[int] = 1) -> None:
    """Fix what torch computes with in an evaluating process: ``torch_threads`` threads (None: leave as is)
    and denormals kept, as in a fresh process.  ``evaluate`` calls it in its own process and in every worker,
    so an episode's record does not depend on ``--jobs`` or on a training run (which flushes denormals, see
    :mod:`drl_nav.agents.cpu`) earlier in the same process."""
    import torch

    if torch_threads is not None:
        torch.set_num_threads(int(torch_threads))
    torch.set_flush_denormal(False)


def numerics_description() -> Dict[str, Any]:
    """What the float results of an evaluation depend on beyond its settings (run.json's ``numerics``): the
    library versions, the CPU, the vector instructions torch uses and the ray caster in use.  Two runs that
    agree here play bit-identical episodes; across CPUs, float32 rounding may differ (docs/reliability.md)."""
    import platform
    import sys

    from ...sim._raycast_c import cast_function

    described: Dict[str, Any] = {
        "python": platform.python_version(), "numpy": np.__version__,
        "cpu": _cpuinfo("model name") or platform.processor() or platform.machine(),
        "cpu_vendor": _cpuinfo("vendor_id"), "ray_caster": "c" if cast_function() is not None else "numpy"}
    torch = sys.modules.get("torch")
    if torch is not None:
        described["torch"] = torch.__version__
        described["torch_threads"] = torch.get_num_threads()
        capability = getattr(getattr(torch.backends, "cpu", None), "get_cpu_capability", None)
        if capability is not None:
            described["torch_cpu_capability"] = capability()
    return described


def _cpuinfo(key: str) -> str:
    """The first ``key`` line of /proc/cpuinfo ('' where there is none)."""
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                name, _, value = line.partition(":")
                if name.strip() == key:
                    return value.strip()
    except OSError:
        pass
    return ""


def agent_label(kind: str) -> str:
    """The paper's name for an agent type ('gru_attention_td3' -> 'GRU-Attention TD3')."""
    return AGENT_LABELS.get(kind, kind)


@dataclass
class EvaluatedAgent:
    """A policy under test with what the outputs need to name, colour and trace it."""

    name: str
    """Unique key in metrics.json and file names."""
    kind: str
    label: str
    """Display name (the paper's spelling)."""
    colour: str
    """Hex colour of its lines and paths."""
    policy: Any
    model: str
    """The ``--model`` argument it came from ('dwa' for the baseline)."""
    checkpoint: str = ""
    training_log: Optional[str] = None
    """``log.csv`` of its training run, if there is one."""

    def describe(self) -> dict:
        return {"name": self.name, "kind": self.kind, "label": self.label, "model": self.model,
                "checkpoint": self.checkpoint, "training_log": self.training_log}


def training_log_path(model: str) -> Optional[str]:
    """``MODEL_DIR/log.csv`` of a model directory or of its checkpoint ``MODEL_DIR/checkpoints/x.pt``, or None."""
    folder = model
    if os.path.isfile(model):
        folder = os.path.dirname(os.path.dirname(os.path.abspath(model)))
    path = os.path.join(folder, "log.csv")
    return path if os.path.isfile(path) else None


def model_suffixes(model: str, kind: str) -> List[str]:
    """What may tell a second model of one agent type apart in names and labels, in order of preference: the
    innermost folder of its path that is not the agent's name, ``checkpoints`` or a checkpoint file
    (models/generalist/td3: generalist), then that folder with its parent (runs/a/seed_0: a-seed_0)."""
    parts = [p for p in os.path.normpath(model).split(os.sep)
             if p and p not in (".", "..", kind, "checkpoints") and not p.endswith(".pt")]
    return ["-".join(parts[-n:]) for n in (1, 2) if len(parts) >= n]


def _unique_suffix(model: str, kind: str, index: int, taken: Set[str]) -> str:
    for suffix in model_suffixes(model, kind):
        if "%s@%s" % (kind, suffix) not in taken:
            return suffix
    return "%s-%d" % ((model_suffixes(model, kind) or [kind])[0], index)


def _plain_named(policies: Sequence[Any]) -> Dict[str, int]:
    """Per agent type, the index of the model that keeps the plain name: its shipped paper model
    (``models/<agent>``) if it is among them, else the first."""
    plain: Dict[str, int] = {}
    for index, policy in enumerate(policies):
        plain.setdefault(policy.kind, index)
        source = getattr(policy, "source", "")
        paper = checkpoint_in(shipped_model_dir(policy.kind))
        if source and paper and os.path.exists(source) and os.path.samefile(source, paper):
            plain[policy.kind] = index
    return plain


def _refuse_repeats(models: Sequence[str], policies: Sequence[Any]) -> None:
    """:class:`ConfigError` when two model arguments name one checkpoint (``td3`` and ``models/td3``) or both
    are ``dwa``: the agent would be played twice and listed twice under two names."""
    seen: List[tuple] = []
    for model, policy in zip(models, policies):
        source = getattr(policy, "source", "") or model
        for earlier_model, earlier_source in seen:
            same = source == earlier_source or (os.path.exists(source) and os.path.exists(earlier_source)
                                                and os.path.samefile(source, earlier_source))
            if same:
                raise ConfigError("--model %s and --model %s are the same model%s; give it once"
                                  % (earlier_model, model, "" if source == DWA_SPEC else " (%s)" % source))
        seen.append((model, source))


def checkpoint_global_path(checkpoint: str) -> Optional[Dict[str, Any]]:
    """The ``global_path`` section of the run's config.yaml beside ``checkpoints/`` (None without one)."""
    import yaml

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(checkpoint))), "config.yaml")
    if not os.path.isfile(path):
        return None
    with open(path) as handle:
        stored = yaml.safe_load(handle) or {}
    return stored.get("global_path") if isinstance(stored, dict) else None


def refuse_unrouted(agents: Sequence[EvaluatedAgent], global_path: Any) -> None:
    """:class:`ConfigError` when a model trained along a global route would be played without one: its goal
    components would then mean something else than in training."""
    if global_path is not None:
        return
    for agent in agents:
        trained = getattr(agent.policy, "trained_global_path", None)
        if trained is not None:
            mode = "map" if trained.get("use_map", True) else "scan"
            raise ConfigError("%s was trained along a global path (%s): evaluate it with --global-path %s, over "
                              "ROS with global_path:=%s" % (agent.model, mode, mode,
                                                            "true" if mode == "map" else mode))


def load_agents(models: Sequence[str], env_config: EnvConfig = None, dwa_config: DWAConfig = None
                ) -> List[EvaluatedAgent]:
    """Load every model (or 'dwa'). Of several models of one agent type, the shipped paper model (else the first)
    keeps the agent's name and the others get their folder's name appended (see :func:`model_suffixes`);
    every name differs from the others."""
    policies = [load_policy(model, env_config, dwa_config) for model in models]
    _refuse_repeats(models, policies)
    plain = _plain_named(policies)
    agents: List[EvaluatedAgent] = []
    for index, (model, policy) in enumerate(zip(models, policies)):
        kind = policy.kind
        name, label = kind, agent_label(kind)
        if index != plain[kind]:  # every name must differ: results are kept per name
            suffix = _unique_suffix(model, kind, index, {a.name for a in agents})
            name, label = "%s@%s" % (kind, suffix), "%s (%s)" % (label, suffix)
        policy.name = name
        agents.append(EvaluatedAgent(
            name=name, kind=kind, label=label, colour=agent_colour(kind, index) if index == plain[kind] else
            FALLBACK_COLOURS[index % len(FALLBACK_COLOURS)], policy=policy, model=model,
            checkpoint=getattr(policy, "source", ""), training_log=None if model == DWA_SPEC else
            training_log_path(policy.source)))
    return agents
