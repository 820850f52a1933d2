// The training side of the thesis's colour feature (Byeon 2010 sec. 3.1.2, Fig. 3.1):
// every pixel is assigned to its nearest model colour (ModelPalette, eq. 3.1), the
// connected regions of each model colour are found, small ones removed, and the one or
// two largest colours kept; the descriptor is each kept colour's mean original colour.
//
// Ours where the thesis is silent:
// - A "region" of the descriptor is one model colour: the union of that colour's
//   connected regions (8-connected) that survive the size rule. Two parts of one colour
//   (a handle, a part cut off by a shadow line) add to one region instead of filling the
//   second slot with the same colour twice.
// - The kept pixels are then re-split into one or two shading lines { k m } (k-means
//   under the segmenter's distance to the line, from the kept colours' means; one kept
//   colour is first split in two along its pixels' main chromaticity axis). Lines that
//   are shades of each other are one colour (shade_merge_tolerance), and a line below
//   second_region_min_ratio of the first is dropped. The descriptor's means are the
//   lines', so each lies on one paint's shading line, as the segmenter matches colours.
// - Without an object mask (the labelled region of a training pair) the object is the
//   whole image minus the background, and the background is every connected region
//   that touches the image border: a training shot frames the object with a margin, as
//   the thesis's do (Fig. 4.1), and its backdrop runs off the picture.
// Immutable after construction: Cluster() is thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "silhouette/core/result.h"
#include "silhouette/stereo/colour/model_palette.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

struct ColourClustering {
  ColourDescriptor descriptor;  // 1 or 2 regions, largest first
  cv::Mat mask;                 // CV_8UC1, 255 on the kept regions' pixels
  cv::Mat palette_index;        // CV_8UC1, every pixel's model colour (thesis Fig. 4.3)
};

class ColourClusterer {
 public:
  struct Params {
    // Odd aperture of a median filter applied before the assignment (0 or 1: none; the
    // means are always taken from the unfiltered image). Ours, thesis silent: sensor
    // noise near a border between two model colours otherwise breaks a flat surface
    // into speckle of both; 3 removes one-pixel speckle and moves edges by < 1 px.
    int median_blur_px = 3;
    // Connected regions smaller than this share of the object's pixels (the mask's
    // count; without a mask, the count left by the background rule) are removed (sec. 3.1.2 step 4,
    // "remove the small proportion of regions"; no figure given). Ours: 2 % keeps a bottle's cap
    // (~5-10 % of the bottle) and drops highlights, seams and noise.
    double min_region_fraction = 0.02;
    // The second colour is kept only if its area is at least this share of the first's
    // (step 4, "one or two portions of the largest pixel regions"; no figure given).
    // Ours: 5 % keeps the thesis's example, the blue cap of a green bottle (~7 % of it
    // in the tests), and drops highlights, seams and labels smaller than that.
    double second_region_min_ratio = 0.05;
    // Ours: a colour whose mean lies within this distance (RGB units at full light) of a
    // shade k m (1/3 <= k <= 3) of a larger colour's mean m is folded into it before the
    // two are chosen: a wooden table's lit top and shaded legs fall into two model
    // colours, and the segmenter's shading-tolerant match labels each pixel with the
    // nearer shade, so under dimmer light the whole table took the second colour and
    // was lost. 20 is below the segmenter's tolerance (30); 0: the thesis's regions.
    double shade_merge_tolerance = 20;
    // Ours: the kept pixels are re-split into one or two shading lines { k m }, the
    // colours the segmenter matches (see the header). A model colour can hold two
    // paints (a grey table top and its wooden legs fall into one), and its mean is then
    // neither: the segmenter, whose tolerance is the sensor noise, matched neither, and
    // heldout_dev's table and lamp were never found. false: the thesis's means.
    bool refit_shading_lines = true;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit ColourClusterer(const Params& params,
                           const ModelPalette& palette = ModelPalette::Default())
      : params_(params), palette_(palette) {}

  // The colour descriptor and mask of the object in `bgr` (CV_8UC3, BGR). `object_mask`
  // (CV_8UC1, same size, nonzero = object) restricts it to the labelled region; empty =
  // the background rule above. Region area_fraction is of the kept regions' pixels (the
  // fractions sum to 1). InvalidArgument for bad Params, an empty or non-CV_8UC3 image,
  // a mask of another size or type or without any pixel; NotFound when no region
  // survives the size rule, or without a mask when every region touches the border.
  Result<ColourClustering> Cluster(const cv::Mat& bgr,
                                   const cv::Mat& object_mask = cv::Mat()) const;

  const Params& params() const { return params_; }
  const ModelPalette& palette() const { return palette_; }

 private:
  Params params_;
  ModelPalette palette_;
};

}  // namespace silhouette
