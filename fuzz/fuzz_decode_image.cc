// libFuzzer target: the image decoders a request reaches: a silhouette or
// mask as PNG (GrayImageFromProto) and a stereo image as PNG or JPEG
// (ColorImageFromProto, which reads the header's size before decoding).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_limits.h"
#include "proto/convert.h"
#include "proto/stereo_convert.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace silhouette;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  v1::GrayImage gray;
  gray.set_png(bytes);
  // The size a PNG claims must match the message's; take it from the header if any.
  if (Result<cv::Size> claimed = EncodedImageSize(bytes, "image"); claimed.ok()) {
    gray.set_width(static_cast<uint32_t>(claimed->width));
    gray.set_height(static_cast<uint32_t>(claimed->height));
    if (static_cast<int64_t>(claimed->width) * claimed->height <= kFuzzLimits.max_image_pixels) {
      (void)GrayImageFromProto(gray, "image");
    }
  }
  v1::ColorImage colour;
  colour.set_encoded(bytes);
  (void)ColorImageFromProto(colour, kFuzzLimits, "image");
  return 0;
}
