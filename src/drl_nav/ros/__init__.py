"""Thin rospy nodes around the drl_nav core. The only package that imports rospy."""
import os

#: The process that started this one, read when a node's executable first imports this package: before rospy
#: and torch load, which take seconds in which a launcher stopped by Ctrl-C may already have exited.
#: See :func:`drl_nav.ros.shutdown.shutdown_when_launcher_exits`.
STARTED_BY = os.getppid()
