"""Evaluation of trained agents and the DWA baseline under the paper's test protocol (section 3.4).

* :func:`evaluate`: every agent in every test world; writes metrics, figures, bags and ``report.md``.
* :func:`noise_sweep`: success rate against laser noise and dropout (beyond the paper).
* :class:`Policy`, :class:`LearnedPolicy`: what the episodes are driven by (the DWA baseline,
  :class:`drl_nav.baselines.DWAPolicy`, is one too).

The subpackages, by job: ``episodes/`` plays them (protocol, policies, in-process and parallel runners,
records), ``metrics/`` measures them, ``outputs/`` writes reports, figures and bags, and ``suites/`` holds the
evaluations beyond the protocol (the suite registry, BARN, generalization, the noise sweep); ``evaluate.py`` ties
them together.

Never imports rospy; torch is imported only to load a learned policy, rosbags only to write bags.
"""
from .episodes.policies import LearnedPolicy, Policy, load_policy
from .episodes.protocol import DEFAULT_EVAL_SEED, EpisodeSpec, ProtocolConfig, episode_plan
from .evaluate import evaluate
from .metrics.aggregate import collect_metrics, spl, summarise
from .outputs.report import format_main_table, write_report
from .suites.noise_sweep import noise_sweep

__all__ = [
    "DEFAULT_EVAL_SEED", "EpisodeSpec", "LearnedPolicy", "Policy",
    "ProtocolConfig", "collect_metrics", "episode_plan", "evaluate", "format_main_table",
    "load_policy", "noise_sweep", "spl", "summarise", "write_report",
]
