"""A callback that publishes while Ctrl-C closes the node's topics ends quietly; at any other time the error stays."""
from __future__ import annotations

import pytest

rospy = pytest.importorskip("rospy")

from drl_nav.ros import shutdown  # noqa: E402


def closed_topic():
    with shutdown.quiet_at_shutdown():
        raise rospy.ROSException("topic was closed during publish()")


def test_a_closed_topic_during_shutdown_is_quiet(monkeypatch):
    monkeypatch.setattr(shutdown, "is_shutdown_requested", lambda: True)
    closed_topic()


def test_a_closed_topic_while_running_is_raised(monkeypatch):
    monkeypatch.setattr(shutdown, "is_shutdown_requested", lambda: False)
    with pytest.raises(rospy.ROSException):
        closed_topic()


def test_other_errors_are_raised_even_during_shutdown(monkeypatch):
    monkeypatch.setattr(shutdown, "is_shutdown_requested", lambda: True)
    with pytest.raises(ValueError):
        with shutdown.quiet_at_shutdown():
            raise ValueError("a bug in the callback")
