# silhouette_node's counters for one input ("scan" or "stereo"), published after each
# message it handles or drops.
std_msgs/Header header
string input
# Messages taken from the subscription.
uint64 received
# Messages pushed out of the full queue by newer ones before being sent (never queued
# without bound: the queue holds queue_size messages).
uint64 dropped
# Messages that never reached the node: gaps in a publisher's header.seq, lost in
# roscpp's queues on the way (for stereo: of the left image).
uint64 lost
# Detection arrays published.
uint64 published
# Calls that failed (the server's status is logged).
uint64 failed
uint32 queue_size
