"""drl_nav: deep-RL navigation (TD3, GRU-TD3, GRU-Attention TD3) for a differential-drive robot.

The core (``drl_nav.sim``, ``drl_nav.env``, ``drl_nav.agents``, ``drl_nav.eval``) is plain
Python, numpy and torch and never imports rospy; only ``drl_nav.ros`` does.
"""
__version__ = "0.1.0"

# The catkin devel space holds the generated drl_nav.msg / drl_nav.srv in a second directory of this
# package; extend_path joins the two whichever comes first on sys.path.
__path__ = __import__("pkgutil").extend_path(__path__, __name__)
