# One object found in a scan or a stereo pair: vision_msgs/Detection3D's shape.
# The input's header.
std_msgs/Header header
# Best first; one per detection today.
ObjectHypothesis[] results
BoundingBox3D bbox
# Range scans: the scan points behind the detection's contour. Stereo pairs: the
# triangulated curve-feature matches.
uint32 num_points
