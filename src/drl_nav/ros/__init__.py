"""Thin rospy nodes around the drl_nav core. The only package that imports rospy."""
