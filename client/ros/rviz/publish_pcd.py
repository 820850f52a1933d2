#!/usr/bin/python3
"""Publishes a binary x y z float32 PCD as sensor_msgs/PointCloud2, again and again.

Usage: publish_pcd.py FILE.pcd [TOPIC] [FRAME] [RATE_HZ]   (defaults: cloud laser 2)
The publisher is latched and restamps every message, so RViz and silhouette_node both
get the scan whenever they connect. FRAME is also put on /tf_static, as a child of
base_link at the PCD's VIEWPOINT, so that RViz knows it (a fixed frame nobody
broadcasts is a warning in RViz). Needs Debian's python3-rospy and python3-sensor-msgs.
"""
import sys

import genpy.dynamic
import numpy as np
import rospy
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import PointCloud2, PointField


def tf_message_class():
    """tf2_msgs/TFMessage without python3-tf2-msgs: built from its definition, as rosbag
    builds the types it has no module for."""
    text = ("geometry_msgs/TransformStamped[] transforms\n" + "=" * 80 +
            "\nMSG: geometry_msgs/TransformStamped\n" + TransformStamped._full_text)
    return genpy.dynamic.generate_dynamic("tf2_msgs/TFMessage", text)["tf2_msgs/TFMessage"]


def read_pcd(path):
    raw = open(path, "rb").read()
    end = raw.index(b"DATA binary\n") + len(b"DATA binary\n")
    header = {}
    for line in raw[:end].decode("ascii").splitlines():
        if line and not line.startswith("#"):
            key, _, value = line.partition(" ")
            header[key] = value.split()
    if header["FIELDS"] != ["x", "y", "z"] or header["TYPE"] != ["F", "F", "F"]:
        sys.exit("%s: only binary x y z float32 PCDs are handled" % path)
    width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
    points = np.frombuffer(raw[end:], dtype="<f4", count=width * height * 3)
    viewpoint = [float(v) for v in header.get("VIEWPOINT", "0 0 0 1 0 0 0".split())]
    return width, height, points.tobytes(), viewpoint


def main():
    args = rospy.myargv(sys.argv)[1:]
    path = args[0]
    topic = args[1] if len(args) > 1 else "cloud"
    frame = args[2] if len(args) > 2 else "laser"
    rate_hz = float(args[3]) if len(args) > 3 else 2.0
    width, height, data, viewpoint = read_pcd(path)

    rospy.init_node("pcd_publisher", anonymous=True)
    tf_type = tf_message_class()
    mount = TransformStamped()
    mount.header.stamp = rospy.Time.now()
    mount.header.frame_id = "base_link"
    mount.child_frame_id = frame
    t, q = mount.transform.translation, mount.transform.rotation
    t.x, t.y, t.z = viewpoint[0:3]
    q.w, q.x, q.y, q.z = viewpoint[3:7]
    tf_pub = rospy.Publisher("/tf_static", tf_type, queue_size=1, latch=True)
    tf_pub.publish(tf_type(transforms=[mount]))

    pub = rospy.Publisher(topic, PointCloud2, queue_size=1, latch=True)
    msg = PointCloud2()
    msg.header.frame_id = frame
    msg.height, msg.width = height, width
    msg.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, n in enumerate("xyz")]
    msg.is_bigendian = False
    msg.point_step = 12
    msg.row_step = 12 * width
    msg.data = data
    msg.is_dense = True
    rate = rospy.Rate(rate_hz)
    while not rospy.is_shutdown():
        msg.header.stamp = rospy.Time.now()
        msg.header.seq += 1
        pub.publish(msg)
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break


if __name__ == "__main__":
    main()
