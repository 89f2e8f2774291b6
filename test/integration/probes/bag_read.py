#!/usr/bin/env python3
"""Read bags with ROS's own rosbag Python API and print what it found as one JSON line.

    bag_read.py BAG [BAG ...]

Per bag: each topic's type, md5sum (from the connection headers), message count (from the index) and the
number of messages actually deserialised; the bag's time range; and the md5sum of the installed message
class of each type, which rospy compares when the bag is played.
"""
import json
import sys

import rosbag
import roslib.message


def main():
    found = {}
    for path in sys.argv[1:]:
        with rosbag.Bag(path) as bag:
            info = bag.get_type_and_topic_info()
            read, read_types = {}, {}
            for topic, message, _ in bag.read_messages():
                read[topic] = read.get(topic, 0) + 1
                read_types[topic] = message._type
            found[path] = {
                "topics": {topic: {"type": t.msg_type, "count": t.message_count, "md5sum": info.msg_types[t.msg_type],
                                   "read": read.get(topic, 0),
                                   "read_type": read_types.get(topic)} for topic, t in info.topics.items()},
                "installed_md5": {t.msg_type: roslib.message.get_message_class(t.msg_type)._md5sum
                                  for t in info.topics.values()},
                "start": bag.get_start_time(), "end": bag.get_end_time(), "messages": bag.get_message_count(),
            }
    print(json.dumps(found))


if __name__ == "__main__":
    main()
