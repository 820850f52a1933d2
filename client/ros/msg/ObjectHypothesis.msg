# One class's hypothesis for a detection: vision_msgs/ObjectHypothesis's shape, with the
# class named as the model store names it.
string class_id
# Range scans: the class's combined SVM vote (Stiene et al. 2006, rule c7). Stereo pairs:
# the recognition rule's ranking value (higher = better).
float64 score
# Range scans: score minus the class model's decision threshold (>= the node's
# min_margin). Stereo pairs: 0.
float64 margin
# The class model that decided (range scans); 0 for stereo pairs.
int64 model_version
