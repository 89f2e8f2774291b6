"""Classical controllers that drive the robot as the learned agents do, for comparison.

* :class:`DWAPolicy` (:mod:`drl_nav.baselines.dwa`): the dynamic window approach on the agents' own inputs (the
  laser scan and the 24-value state), behind the evaluation's ``Policy`` interface (``reset``, ``act(obs, info)``).

Never imports rospy or torch.
"""
from .dwa import DWAConfig, DWAPolicy

__all__ = ["DWAConfig", "DWAPolicy"]
