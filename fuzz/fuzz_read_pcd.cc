// libFuzzer target: the pcd scan reader's parser on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "silhouette/scan/readers/scan_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  (void)silhouette::ParsePcd(bytes, "fuzz.pcd");
  return 0;
}
