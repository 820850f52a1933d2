// The thesis's 30 fixed model colours and nearest-colour assignment to them (Byeon 2010
// sec. 3.1.2, eq. 3.1: a pixel x joins S_i when dist(x, M_i) <= dist(x, M_j) for all j,
// dist Euclidean in RGB). The thesis chose its 30 colours "according to the RGB colour
// value and HSV colour value" (Fig. 3.2, whose list did not survive); ours spread over
// hue, saturation and value, plus greys (docs/STEREO_PALETTE.md shows them):
//
//   index  name           R    G    B     index  name           R    G    B
//   greys (S = 0)                         dark (S = 1, V = 0.5), every 60 deg of hue
//    0     black          0    0    0      17    maroon       128    0    0
//    1     dark grey     64   64   64      18    olive        128  128    0
//    2     grey         128  128  128      19    dark green     0  128    0
//    3     light grey   192  192  192      20    teal           0  128  128
//    4     white        255  255  255      21    navy           0    0  128
//   vivid (S = 1, V = 1), every 30 deg     22    purple       128    0  128
//    5     red          255    0    0     pastel (S = 0.5, V = 1), every 60 deg
//    6     orange       255  128    0      23    pink         255  128  128
//    7     yellow       255  255    0      24    light yellow 255  255  128
//    8     chartreuse   128  255    0      25    light green  128  255  128
//    9     green          0  255    0      26    light cyan   128  255  255
//   10     spring green   0  255  128      27    light blue   128  128  255
//   11     cyan           0  255  255      28    light magenta 255 128  255
//   12     azure          0  128  255     earth (H = 30 deg, S = 1, V = 0.6)
//   13     blue           0    0  255      29    brown        153   77    0
//   14     violet       128    0  255
//   15     magenta      255    0  255
//   16     rose         255    0  128
//
// The indices are stored (ColourDescriptor::Region::palette_index, in the model store):
// never reorder or change the list; a different palette is a new ModelPalette::Create.
//
// Assignment of whole images goes through a lookup table over RGB quantised to
// `lut_bits` per channel, built once per palette. A cell whose centre's nearest colour
// is nearer than its second by more than the cell's diameter gives every colour in it
// the same answer (triangle inequality); a cell on a Voronoi border (17 % of cells at
// the default) keeps the few colours that can be nearest somewhere in it (within the
// nearest distance + the diameter of its centre) and decides per pixel among those. So
// AssignImage gives exactly Assign's answer for every pixel (ties: the lower index).
// Cost at 640x480 on one core of a 2.1 GHz AMD EPYC (bench/stereo_colour_bench.cc):
// 0.63 ms (drawn scene), 0.89 ms (a natural photograph), 1.5 ms (uniform random
// colours); building the table 20 ms, once (Default() is built on first use).
// Immutable after construction and cheap to copy (the tables are shared): thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

struct ModelColour {
  std::string name;
  std::array<uint8_t, 3> rgb;  // R, G, B
};

// The 30 model colours above, in index order.
const std::vector<ModelColour>& ThesisModelColours();

class ModelPalette {
 public:
  struct Params {
    // Bits per channel of the lookup table's quantised RGB (64^3 cells of 2 bytes =
    // 512 KiB at 6). Ours, measured on a photograph at 640x480: 5 bits leaves 33 % of
    // cells on borders (1.5 ms), 6 bits 17 % (0.9 ms), 7 bits 5.5 % (0.5 ms, but a
    // 4 MiB table built in 120 ms). Results never depend on it.
    int lut_bits = 6;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  // The thesis's palette (ThesisModelColours()) at default Params, built on first use.
  static const ModelPalette& Default();

  // A palette of 1..255 colours (kMaxColours). InvalidArgument for bad Params or a bad list.
  static Result<ModelPalette> Create(std::vector<ModelColour> colours, const Params& params);

  int size() const { return static_cast<int>(tables_->colours.size()); }
  // REQUIRES: 0 <= index < size().
  const ModelColour& colour(int index) const { return tables_->colours[index]; }
  Rgb rgb(int index) const;

  // The index of the model colour nearest `rgb` (R, G, B, any reals), ties to the lower
  // index. Brute force over the palette: the reference that AssignImage agrees with.
  int Assign(const Rgb& rgb) const;

  // Each pixel's model colour index (CV_8UC1, same size) of a CV_8UC3 BGR image.
  // InvalidArgument for an empty image or another type.
  Result<cv::Mat> AssignImage(const cv::Mat& bgr) const;

  // Share of lookup-table cells on a Voronoi border, decided per pixel among their
  // candidates (for the benchmark).
  double FallbackCellFraction() const;

  const Params& params() const { return params_; }

 private:
  struct Tables {
    std::vector<ModelColour> colours;
    // Per quantised cell (index (r >> s) << 2b | (g >> s) << b | (b >> s), s = 8 - bits):
    // the model colour index (< kCandidateBase); for a cell on a Voronoi border,
    // kCandidateBase + the offset in `pool` of its candidate list; kFullSearch when the
    // pool is full.
    std::vector<uint16_t> lut;
    // Candidate lists, shared between cells: a count, then that many ascending indices.
    std::vector<uint8_t> pool;
  };
  static constexpr int kMaxColours = 255;
  static constexpr uint16_t kCandidateBase = 256;
  static constexpr uint16_t kFullSearch = 0xFFFF;

  ModelPalette(const Params& params, std::shared_ptr<const Tables> tables)
      : params_(params), tables_(std::move(tables)) {}
  // The nearest of `n` colours: candidates[0..n), or the first n when null.
  int AssignAmong(int r, int g, int b, const uint8_t* candidates, int n) const;

  Params params_;
  std::shared_ptr<const Tables> tables_;
};

}  // namespace silhouette
