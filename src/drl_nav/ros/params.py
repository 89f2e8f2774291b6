"""Reading a node's ``~params`` into a typed config, with the same unknown-key errors as YAML."""
from __future__ import annotations

from typing import Any, Dict, Type, TypeVar

import rospy

from ..config import build_config

T = TypeVar("T")


def private_params() -> Dict[str, Any]:
    """All of this node's private parameters as a nested dict (without the namespace prefix)."""
    prefix = rospy.get_name() + "/"
    values: Dict[str, Any] = {}
    for name in rospy.get_param_names():
        if name.startswith(prefix):
            key = name[len(prefix):].split("/")[0]
            values[key] = rospy.get_param("~" + key)
    return values


def read_config(cls: Type[T], ignore=()) -> T:
    """Build ``cls`` from the node's ``~params``; unknown ones are an error naming the nearest valid key."""
    values = {k: v for k, v in private_params().items() if k not in ignore}
    return build_config(cls, values, source="%s ~params" % rospy.get_name())
