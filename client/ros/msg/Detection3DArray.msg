# Everything the service found in one input message: vision_msgs/Detection3DArray's
# shape. The header is the input's (stamp and frame), copied.
std_msgs/Header header
Detection3D[] detections
# The RecognizeScan / RecognizeStereo call as the node timed it, milliseconds.
float64 call_ms
