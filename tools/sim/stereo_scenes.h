// The stereo evaluation's scenes (Byeon 2010 sec. 4.1): one non-textured
// object of StereoObjects() (a catalogue mesh at real size, flat-painted in one or two
// colours) in front of a cluttered background, seen by the StereoRenderer rig under one
// StereoConditions step.
//
// Layout (world: z up, floor z = 0; the object's base centre at the origin, its front
// facing the rig along -x): the rig looks along +x, level, its optical axis through the
// middle of the object's height (but at least half the baseline plus 2 cm above the
// floor, so that a rolled rig stays above it: the cup); its centre stands
// base_distance / scale before the object, turned by the roll about its axis.
// Base distance (our rule, from the mesh): the nearest at which the object, seen
// frontally from half that distance (the 2x step), lies within the central 2 base_fill
// of both images' width and height, and, from that distance, within a circle of
// roll_fill times half the image height about the principal point (so every roll
// fits); clamped to [min_base_distance_m, max_base_distance_m]. With the defaults the
// objects stand 0.6 m (cup) to 3 m away; door, person and robot hit the upper clamp and
// their largest scale steps (door from 1.47x, person from 1.71x, robot at 2x) are cut
// by the image border (StereoSample::target_clipped), which the thesis also met: "the
// large objects need a long distance between the camera and the object" (sec. 4.2).
// Background: a back wall behind the object and a floor, with wall rectangles and
// distractor meshes from the catalogue of comparable size (other classes, on the floor
// beside or behind the object, never in front of it). Colours are a real room's: walls
// and floors of any hue at low saturation, with a random-noise texture; rectangles,
// distractors and the occluder of any colour; and any surface may wear a shade of one of
// the object's colours (a grey chair before a grey wall, a beige cup on a beige floor),
// which the recogniser must cope with. One exception: a distractor never wears a shade
// of the evaluation object of its own class (that would put a second evaluation object
// in the room, which the recogniser may rightly name).
// The occluder (occlusion condition) is a long plank in front of the object, its
// straight inner edge leaning occluder_lean from the vertical, slid in from one side
// (seeded) until the wanted share of the object's left-image pixels is hidden (to the
// pixel: the edge is placed from the rays themselves); the share is measured on the
// rendered masks and reported.
//
// The seed and the object's name fix the room (wall, clutter, colours, occluder side)
// for every condition and step, so the 10 steps of a condition differ only by the
// condition; the noise differs per (seed, condition, step). Different seeds give the
// thesis's 20 images per step. MakeStereoSample is a function of its arguments; thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_types.h"
#include "tools/sim/embree_geometry.h"
#include "tools/sim/mesh_catalog.h"
#include "tools/sim/stereo_conditions.h"
#include "tools/sim/stereo_renderer.h"

namespace silhouette::sim {

// One object of the evaluation.
struct StereoObject {
  std::string name;      // "cup", ..., unique
  std::string model_id;  // MeshModel::id in the catalogue (catalog.tsv obj_path)
  // RGB albedo, 1 or 2: colours[0] below split_height_fraction of the object's height,
  // colours[1] above (a height split: the meshes' material groups are not kept by the
  // loader, and a height split gives the thesis's "1 or 2 colour regions", sec. 4.1.1).
  std::vector<Rgb> colours;
  double split_height_fraction = 0.5;
};

// The evaluation's two object sets: development (the objects the pipeline is built and
// tuned on) and test (other meshes of the same classes in other colours, only ever run
// to report).
enum class StereoSplit { kDevelopment = 0, kTest = 1 };
const char* StereoSplitName(StereoSplit split);  // "development", "test"

// The 11 objects of a split (the thesis's count; classes of the catalogue plus the
// robot), in a fixed order; stereo_scenes.cc lists the models and colours.
const std::vector<StereoObject>& StereoObjects(StereoSplit split = StereoSplit::kDevelopment);
// nullptr when unknown.
const StereoObject* FindStereoObject(const std::string& name,
                                     StereoSplit split = StereoSplit::kDevelopment);

struct StereoSceneParams {
  // ---- Framing (see the file comment) ----
  // At the 2x step the object stays within the central 2 base_fill (90 %) of each
  // image's width and height: its whole outline, with a margin, at every scale step.
  // Larger brings objects nearer (better depth) but lets the 2x step touch the border.
  double base_fill = 0.45;
  // At scale 1 the object stays within roll_fill of half the image height around the
  // principal point, so no roll step cuts it.
  double roll_fill = 0.9;
  // Small objects come no nearer than this at scale 1 (0.3 m at 2x, about the near
  // limit of a 12 cm rig): nearer, the disparity (fx B / Z = 210 px at 0.3 m) pushes
  // them out of one image.
  double min_base_distance_m = 0.6;
  // Large objects go no farther (a room's depth); the 0.5x step doubles it.
  double max_base_distance_m = 3.0;
  // The rig comes no nearer than the distance at which the object's base centre has a
  // disparity (fx B / Z) of this share of the image width: half, the nearest the
  // library's matcher searches at 640 px (StereoMatcher::Params::max_disparity_px 320).
  // Only the close condition's steps reach it.
  double max_disparity_width_fraction = 0.5;

  // ---- Room ----
  // The back wall stands max(min_wall_gap_m, wall_gap_fraction * base distance) behind
  // the object's footprint: room for the distractors behind it.
  double min_wall_gap_m = 0.3;
  double wall_gap_fraction = 0.5;

  // ---- Clutter ----
  // Distractor meshes per room, drawn uniformly in [min, max] (fewer when they do not
  // fit): a few things around the object, as on a furnished floor or a desk.
  int min_distractors = 2;
  int max_distractors = 4;
  // Distractor models: the largest of width and height within these multiples of the
  // object's (comparable things: bottles and lamps around a cup, furniture around a
  // door); other classes than the object's, standing on the floor (elevation 0).
  double distractor_min_size_ratio = 0.4;
  double distractor_max_size_ratio = 2.0;
  // Up to this many flat coloured rectangles on the back wall (posters, frames).
  int max_wall_rectangles = 4;

  // ---- Colours (HSV, see the file comment) ----
  // Walls and floors: saturation up to this (painted plaster, wood, carpet); clutter
  // takes any saturation. Values of every surface within [min_value, max_value].
  double wall_max_saturation = 0.35;
  double min_value = 0.2;
  double max_value = 0.95;
  // The chance that a surface instead wears a shade of one of the object's colours:
  // the colour times U[0.6, 1.4], each channel then moved by up to shade_jitter (RGB
  // units). Ours: one surface in five, so most rooms hold one look-alike.
  double object_shade_probability = 0.2;
  double shade_jitter = 20;
  // Walls and floors carry a noise texture (FlatPaint) of an amplitude drawn in [min,
  // max], in cells of texture_cell_m: from a smooth painted wall to a speckled carpet.
  double min_texture_amplitude = 0.05;
  double max_texture_amplitude = 0.3;
  double texture_cell_m = 0.01;
  // The distractor rule: colours within min_background_colour_distance (RGB albedo
  // units) of a shade k o of its class's evaluation object colour o, k in [shade_min,
  // shade_max], or within min_background_colour_angle_deg of o, are redrawn. A surface
  // and the object differ in light by their orientation as well as by the segmenter's
  // gain range, hence the wide 0.25-4; 45 is the segmenter's tolerance (30) with room
  // for noise; 15 degrees is about that tolerance seen from a mid-grey.
  double min_background_colour_distance = 45.0;
  double shade_min = 0.25;
  double shade_max = 4.0;
  double min_background_colour_angle_deg = 15.0;

  // ---- Occluder ----
  // Its front face stands this fraction of the way from the rig to the object's near
  // side (near the object: similar disparity, like a thing on the same table).
  double occluder_depth_fraction = 0.6;
  // Its inner edge leans this much from the vertical (a vertical edge hides whole image
  // columns, too coarse to meet the wanted share on a thin object).
  Angle occluder_lean = Degrees(15);

  // The room without its object (placed for the layout, not rendered; empty masks, no
  // occluder): a pair that shows none of the registered objects.
  bool omit_object = false;

  StereoLight light;  // its factor is multiplied by the conditions' light_factor
  EmbreeGeometry::Params embree;

  // OK, or InvalidArgument naming the bad field.
  Status Validate() const;
};

struct StereoSample {
  StereoFrame frame;
  StereoScene scene;  // scene.target_object is the object
  std::string object_name, class_name, model_id;
  StereoConditions conditions;
  // Ground-truth 3D scale: the maximum distance between two vertices of the placed mesh
  // (MaxVertexDistance, tools/sim/mesh_extent.h), metres.
  double true_scale_m = 0.0;
  double base_distance_m = 0.0;  // rig centre to the object's base centre at scale 1
  double distance_m = 0.0;  // this sample's: base_distance_m / scale (max_disparity_width_fraction)
  // Measured share of the object's left-image pixels hidden by the occluder: 1 - mask
  // pixels / mask pixels of the same view without it (0 without an occluder).
  double occlusion_fraction = 0.0;
  int target_pixels = 0;        // left mask pixels
  bool target_clipped = false;  // the left or right mask touches the image border
  double build_seconds = 0.0;   // Embree scene build(s), for reports
};

// The base distance (file comment) of `mesh` (object frame, as MeshCatalog::Mesh gives
// it) seen through `calibration`: the largest of the distances each vertex fits at.
double StereoBaseDistance(const TriangleMesh& mesh, const StereoCalibration& calibration,
                          const StereoSceneParams& params);

// Renders `object` under `conditions`. InvalidArgument for bad params, a model id not
// in `catalog`, or bad object colours; FailedPrecondition when the object is not seen
// (occlusion cannot be measured); errors of the mesh readers, EmbreeGeometry::Build and
// StereoRenderer::Render.
Result<StereoSample> MakeStereoSample(const StereoObject& object,
                                      const StereoConditions& conditions,
                                      const MeshCatalog& catalog, const StereoRenderer& renderer,
                                      uint64_t seed, const StereoSceneParams& params = {});

}  // namespace silhouette::sim
