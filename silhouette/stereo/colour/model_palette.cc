#include "silhouette/stereo/colour/model_palette.h"

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "silhouette/stereo/colour/colour_image.h"

namespace silhouette {
namespace {

int SquaredDistance(const std::array<uint8_t, 3>& a, int r, int g, int b) {
  const int dr = r - a[0], dg = g - a[1], db = b - a[2];
  return dr * dr + dg * dg + db * db;
}

// Nearest and second-nearest Euclidean distance from `c` to the palette; index of the
// nearest (ties: the lower index).
struct TwoNearest {
  int index = -1;
  double first = std::numeric_limits<double>::infinity();
  double second = std::numeric_limits<double>::infinity();
};

TwoNearest FindTwoNearest(const std::vector<ModelColour>& colours, const Rgb& c) {
  TwoNearest out;
  for (size_t i = 0; i < colours.size(); ++i) {
    const Rgb m(colours[i].rgb[0], colours[i].rgb[1], colours[i].rgb[2]);
    const double d = (c - m).squaredNorm();  // squared: exact for integer colours
    if (d < out.first) {
      out.second = out.first;
      out.first = d;
      out.index = static_cast<int>(i);
    } else if (d < out.second) {
      out.second = d;
    }
  }
  out.first = std::sqrt(out.first);
  out.second = std::sqrt(out.second);
  return out;
}

}  // namespace

const std::vector<ModelColour>& ThesisModelColours() {
  // The table of model_palette.h; index order is stored: never reorder.
  static const std::vector<ModelColour> colours = {
      {"black", {0, 0, 0}},
      {"dark grey", {64, 64, 64}},
      {"grey", {128, 128, 128}},
      {"light grey", {192, 192, 192}},
      {"white", {255, 255, 255}},
      {"red", {255, 0, 0}},
      {"orange", {255, 128, 0}},
      {"yellow", {255, 255, 0}},
      {"chartreuse", {128, 255, 0}},
      {"green", {0, 255, 0}},
      {"spring green", {0, 255, 128}},
      {"cyan", {0, 255, 255}},
      {"azure", {0, 128, 255}},
      {"blue", {0, 0, 255}},
      {"violet", {128, 0, 255}},
      {"magenta", {255, 0, 255}},
      {"rose", {255, 0, 128}},
      {"maroon", {128, 0, 0}},
      {"olive", {128, 128, 0}},
      {"dark green", {0, 128, 0}},
      {"teal", {0, 128, 128}},
      {"navy", {0, 0, 128}},
      {"purple", {128, 0, 128}},
      {"pink", {255, 128, 128}},
      {"light yellow", {255, 255, 128}},
      {"light green", {128, 255, 128}},
      {"light cyan", {128, 255, 255}},
      {"light blue", {128, 128, 255}},
      {"light magenta", {255, 128, 255}},
      {"brown", {153, 77, 0}},
  };
  return colours;
}

Status ModelPalette::Params::Validate() const {
  if (lut_bits < 1 || lut_bits > 8) {
    return Status::InvalidArgument("model_palette.lut_bits: must be in [1, 8], got " +
                                   std::to_string(lut_bits));
  }
  return Status::Ok();
}

const ModelPalette& ModelPalette::Default() {
  static const ModelPalette palette = *Create(ThesisModelColours(), Params{});
  return palette;
}

Result<ModelPalette> ModelPalette::Create(std::vector<ModelColour> colours, const Params& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (colours.empty() || colours.size() > kMaxColours) {
    return Status::InvalidArgument("model_palette.colours: need 1.." + std::to_string(kMaxColours) +
                                   " colours, got " + std::to_string(colours.size()));
  }
  auto tables = std::make_shared<Tables>();
  tables->colours = std::move(colours);
  const int bits = params.lut_bits, shift = 8 - bits, cells = 1 << bits;
  const int width = 1 << shift;
  // Integer colours in a cell lie within (width - 1) / 2 of its centre per channel; a
  // small margin keeps rounding from deciding a near-tie.
  const double h = 0.5 * (width - 1) * std::sqrt(3.0) + 1e-9;
  tables->lut.resize(static_cast<size_t>(cells) * cells * cells);
  std::map<std::vector<uint8_t>, uint16_t> pooled;  // candidate list -> its entry
  std::vector<double> d(tables->colours.size());
  size_t cell = 0;
  for (int r = 0; r < cells; ++r) {
    for (int g = 0; g < cells; ++g) {
      for (int b = 0; b < cells; ++b, ++cell) {
        const Rgb centre =
            Rgb((r << shift), (g << shift), (b << shift)).array() + 0.5 * (width - 1);
        const TwoNearest n = FindTwoNearest(tables->colours, centre);
        if (n.second - n.first > 2 * h) {  // the same nearest colour for the whole cell
          tables->lut[cell] = static_cast<uint16_t>(n.index);
          continue;
        }
        // Any colour nearest to some x in the cell is within first + 2h of the centre
        // (triangle inequality twice); ascending order keeps ties to the lower index.
        std::vector<uint8_t> candidates;
        for (size_t i = 0; i < tables->colours.size(); ++i) {
          const auto& c = tables->colours[i].rgb;
          if ((centre - Rgb(c[0], c[1], c[2])).norm() <= n.first + 2 * h) {
            candidates.push_back(static_cast<uint8_t>(i));
          }
        }
        auto it = pooled.find(candidates);
        if (it == pooled.end()) {
          const size_t at = tables->pool.size();
          if (at + kCandidateBase + candidates.size() + 1 >= kFullSearch) {
            tables->lut[cell] = kFullSearch;  // the pool is full: search every colour
            continue;
          }
          tables->pool.push_back(static_cast<uint8_t>(candidates.size()));
          tables->pool.insert(tables->pool.end(), candidates.begin(), candidates.end());
          it = pooled.emplace(candidates, static_cast<uint16_t>(kCandidateBase + at)).first;
        }
        tables->lut[cell] = it->second;
      }
    }
  }
  return ModelPalette(params, std::move(tables));
}

Rgb ModelPalette::rgb(int index) const {
  const auto& c = tables_->colours[index].rgb;
  return Rgb(c[0], c[1], c[2]);
}

int ModelPalette::Assign(const Rgb& rgb) const {
  return FindTwoNearest(tables_->colours, rgb).index;
}

int ModelPalette::AssignAmong(int r, int g, int b, const uint8_t* candidates, int n) const {
  // Integer arithmetic: exact, so ties resolve as in Assign (lower index wins).
  int best = 0, best_d = std::numeric_limits<int>::max();
  const auto& colours = tables_->colours;
  for (int k = 0; k < n; ++k) {
    const int i = candidates ? candidates[k] : k;
    const int d = SquaredDistance(colours[i].rgb, r, g, b);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

Result<cv::Mat> ModelPalette::AssignImage(const cv::Mat& bgr) const {
  SILHOUETTE_RETURN_IF_ERROR(internal::CheckBgrImage(bgr, "model_palette"));
  const int bits = params_.lut_bits, shift = 8 - bits;
  const uint16_t* lut = tables_->lut.data();
  const uint8_t* pool = tables_->pool.data();
  const int n = size();
  cv::Mat out(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* in = bgr.ptr<uint8_t>(y);
    uint8_t* dst = out.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, in += 3) {
      const int b = in[0], g = in[1], r = in[2];
      const uint16_t v = lut[(((r >> shift) << bits | (g >> shift)) << bits) | (b >> shift)];
      if (v < kCandidateBase) {
        dst[x] = static_cast<uint8_t>(v);
      } else if (v != kFullSearch) {
        const uint8_t* list = pool + (v - kCandidateBase);
        dst[x] = static_cast<uint8_t>(AssignAmong(r, g, b, list + 1, list[0]));
      } else {
        dst[x] = static_cast<uint8_t>(AssignAmong(r, g, b, nullptr, n));
      }
    }
  }
  return out;
}

double ModelPalette::FallbackCellFraction() const {
  size_t n = 0;
  for (uint16_t v : tables_->lut) n += v >= kCandidateBase;
  return static_cast<double>(n) / tables_->lut.size();
}

}  // namespace silhouette
