# An axis-aligned box in the header's frame: vision_msgs/BoundingBox3D's shape.
# center.orientation is the identity.
geometry_msgs/Pose center
# Edge lengths along x, y, z, metres.
geometry_msgs/Vector3 size
