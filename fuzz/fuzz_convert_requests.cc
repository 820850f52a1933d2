// libFuzzer target: the conversion of every request message that carries data into
// library types. The first byte picks the message, the rest is its wire
// form: RecognizeScanRequest (scan, options), AddExamplesRequest (scans with their
// markings, resolved into their points as the service core does, silhouettes, views),
// RecognizeStereoRequest (pair, calibration, rule), AddStereoExamplesRequest (pairs with
// masks or boxes).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_limits.h"
#include "proto/convert.h"
#include "proto/stereo_convert.h"
#include "server/core/example_marking.h"
#include "server/grpc/request_convert.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace silhouette;
  if (size < 1) return 0;
  static const Segmenter segmenter{Segmenter::Params{}};
  const uint8_t which = data[0] % 4;
  const void* wire = data + 1;
  const int n = static_cast<int>(size - 1);
  switch (which) {
    case 0: {
      v1::RecognizeScanRequest req;
      if (!req.ParseFromArray(wire, n)) return 0;
      (void)ScanFromProto(req.scan(), kFuzzLimits, "scan");
      Detector::Options options;
      (void)ApplyRecognizeOptions(req.options(), &options);
      break;
    }
    case 1: {
      v1::AddExamplesRequest req;
      if (!req.ParseFromArray(wire, n)) return 0;
      Result<std::vector<ServiceCore::Example>> examples = ExamplesFromProto(req, kFuzzLimits);
      if (!examples.ok()) return 0;
      for (const ServiceCore::Example& e : *examples) {
        if (!e.is_silhouette) {
          (void)MarkCells(e.scan, e.cell_of_point, e.marking, segmenter, "examples[0].scan");
        }
      }
      break;
    }
    case 2: {
      v1::RecognizeStereoRequest req;
      if (!req.ParseFromArray(wire, n)) return 0;
      (void)StereoPairFromProto(req.pair(), kFuzzLimits, "pair");
      (void)StereoRuleFromProto(req.rule(), "rule");
      break;
    }
    case 3: {
      v1::AddStereoExamplesRequest req;
      if (!req.ParseFromArray(wire, n)) return 0;
      for (int i = 0; i < req.examples_size(); ++i) {
        (void)StereoExampleFromProto(req.examples(i), kFuzzLimits, "examples");
      }
      break;
    }
  }
  return 0;
}
