// Counts the messages that never reached a subscription: ROS 1 publishers number each
// topic's messages in header.seq, so a jump from one message of a publisher to its next
// is that many lost on the way (in roscpp's publisher or subscriber queues). A seq that
// goes back is a restarted publisher, not a loss. Not thread-safe: one callback thread.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace silhouette {

class SequenceGaps {
 public:
  // The messages lost between the previous message of `publisher` and this one.
  uint64_t Lost(const std::string& publisher, uint32_t seq) {
    auto [it, first] = last_seq_.try_emplace(publisher, seq);
    if (first) return 0;
    const uint32_t previous = it->second;
    it->second = seq;
    return seq > previous ? seq - previous - 1 : 0;
  }

 private:
  std::map<std::string, uint32_t> last_seq_;
};

}  // namespace silhouette
