// FormatRangeMarkdown of range_evaluation.h: our tables beside Stiene 2006's
// (../shared/REFERENCE.md C; human standing frontal, Pentium IV 3 GHz); FormatFloorMarkdown of
// floor_evaluation.h: our floor labelling beside the targets and the figures the
// issue gives for ground segmentation on SemanticKITTI.
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "silhouette/detect/segmenter.h"
#include "tools/eval/range_evaluation.h"

namespace silhouette::eval {
namespace {

std::string F(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

struct PaperRow {
  const char* time;  // per contour
  const char* kernel;
  const char* auc;
  const char* accuracy;
  const char* tp_fp;       // Table 2, of 30 images
  const char* feature_ms;  // Table 2, per image
};

const std::map<DescriptorKind, PaperRow>& Paper() {
  static const std::map<DescriptorKind, PaperRow> rows = {
      {DescriptorKind::kGeometricHu, {"7 ms", "poly", "0.685", "0.964", "22/1", "146"}},
      {DescriptorKind::kZernike, {"187 ms", "poly", "0.980", "0.982", "23/2", "3876"}},
      {DescriptorKind::kEigenCss, {"4 ms", "linear", "0.986", "0.989", "27/11", "87"}},
      {DescriptorKind::kBorderSignature, {"0.4 ms", "radial", "0.990", "0.963", "26/1", "5.4"}},
      {DescriptorKind::kArt, {"32 ms", "poly", "0.991", "0.990", "28/3", "658"}},
      {DescriptorKind::kOrthogonalArt, {"32 ms", "radial", "0.999", "0.995", "29/0", "-"}},
  };
  return rows;
}

// Measured on this machine with the protocol of floor_metrics.h, one core.
struct Reference {
  const char* name;
  const char* precision;
  const char* recall;
  const char* f1;
  const char* ms;
};
constexpr Reference kReferences[] = {
    {"Patchwork++", "0.991", "0.978", "0.984", "20.5"},
    {"linefit ground segmentation", "-", "-", "0.852", "10.7"},
};

std::string RowName(const KernelRow& row) {
  return row.combination ? row.combination_name : std::string(DescriptorName(row.kind));
}

const KernelRow* FindCombination(const RangeReport& r, const std::string& name) {
  for (const KernelRow& row : r.rows) {
    if (row.combination && row.combination_name == name) return &row;
  }
  return nullptr;
}

// The figures to quote: c7 over all test positives, Table 2's count, one-candidate share.
std::string Headline(const RangeReport& r, const RangeOptions& o) {
  std::ostringstream md;
  md << "### Headline\n\n| protocol | split | c7 test AUC, all positives | c7 test AUC, whole "
        "persons | c7 persons found | c7 false positives | persons that come out as one "
        "candidate |\n|---|---|---|---|---|---|---|\n";
  const KernelRow* c7 = FindCombination(r, "combined c7");
  const DetectionRow* det = nullptr;
  for (const DetectionRow& row : r.detections) {
    if (row.name == "c7") det = &row;
  }
  const DetectionConditions& c = r.detection_conditions;
  md << "| " << ProtocolName(o.scenes.protocol) << " | " << SplitName(o.scenes.split) << " | "
     << (c7 ? F(c7->test_auc, 4) : "-") << " | " << (c7 ? F(c7->test_auc_whole, 4) : "-") << " | "
     << (det ? std::to_string(det->tp) + "/" + std::to_string(det->scans) : "-") << " | "
     << (det ? std::to_string(det->fp) : "-") << " | "
     << (c.scans > 0 ? std::to_string(c.one_candidate) + "/" + std::to_string(c.scans) : "-")
     << " |\n\n";
  md << "All positives: every test contour that is mostly the person, fragments of a split "
        "person included (the headline); whole persons: without the fragments. Persons "
        "found / false positives: Detector::Run on the detection scans, a detection scored "
        "as the person when most of its contour's pixels show person points. One candidate: "
        "some contour of the scan is >= 50 % person and holds >= 70 % of the person's "
        "rendered pixels.\n\n";
  return md.str();
}

}  // namespace

std::string FormatRangeMarkdown(const RangeReport& r, const RangeOptions& o) {
  std::ostringstream md;
  const bool wild = o.scenes.protocol == Protocol::kWild;
  const bool lidar = o.scenes.sensor == Sensor::kLidar64;
  const bool camera = o.scenes.sensor == Sensor::kDepthCamera;
  md << "## Range scans: class person (Stiene 2006 sec. 5), protocol "
     << ProtocolName(o.scenes.protocol) << ", split " << SplitName(o.scenes.split)
     << (o.scenes.sensor == Sensor::k3dls ? ""
                                          : std::string(", sensor ") + SensorName(o.scenes.sensor))
     << "\n\n";
  md << Headline(r, o);
  if (lidar) {
    const LidarConditions& l = o.scenes.lidar;
    md << "Data: 64-beam spinning lidar scans (SyntheticScanner::Params::Hdl64e(): 64 x 2048, "
          "360 deg, "
       << F(l.mount_height_m, 2) << " m above the ground), " << F(100 * l.outdoor_share, 0)
       << " % in open outdoor spaces (" << F(l.outdoor_min_size_m, 0) << "-"
       << F(l.outdoor_max_size_m, 0) << " m a side, no walls, " << l.outdoor_objects
       << " objects), the rest in the rooms (" << o.scenes.objects
       << " objects) centred on the sensor; objects " << F(l.min_range_m, 0) << "-"
       << F(l.max_range_m, 0) << " m away all around, one person ";
  } else if (camera) {
    const DepthCameraConditions& d = o.scenes.depth_camera;
    md << "Data: depth camera frames (SyntheticScanner::Params::DepthCamera(): 640 x 480, "
          "f 525 px, "
       << F(d.mount_height_m, 2) << " m above the floor, level) in the generated mesh rooms ("
       << o.scenes.objects << " objects each, within " << F(d.min_range_m, 1) << "-"
       << F(d.max_range_m, 1) << " m and " << F(d.max_azimuth.degrees(), 0)
       << " deg of the optical axis), one person ";
  } else {
    md << "Data: generated mesh rooms (" << o.scenes.points_per_line << " x " << o.scenes.lines
       << " scans, " << o.scenes.objects << " objects each, one person ";
  }
  if (wild) {
    md << "of any heading, the wild conditions of range_protocol.h";
  } else {
    md << "facing the scanner within +-" << F(o.scenes.heading_spread.degrees(), 0)
       << " deg, never occluded";
  }
  md << ", seed " << o.seed << "). Training: " << r.train_scans << " scans";
  if (o.train_scans > 0) md << " (few-shot: --train-scans " << o.train_scans << ")";
  md << ", three views each, " << r.train_positives << " positive + " << r.train_negatives
     << " negative contours, meshes of role train. Test: " << r.test_scans
     << " other scans, meshes of role " << RoleName(StreamRole(o.scenes.split, false))
     << ", one view, " << r.test_positives << " positive + " << r.test_negatives
     << " negative contours (" << r.test_fragment_positives
     << " of the positives are fragments holding < 70 % of the person). Scan simulation "
     << F(r.scan_ms, 0) << " ms per scan.\n\n";
  const DetectionConditions& c = r.detection_conditions;
  if (c.scans > 0) {
    md << "Detection scans' conditions: " << c.short_persons << " of " << c.scans
       << " persons 1.5 m or shorter, " << c.carrying << " carrying an object, " << c.in_contact
       << " touching a wall or an object, " << c.occluded << " more than 10 % hidden (mean "
       << F(100 * c.mean_occlusion, 0) << " %, largest " << F(100 * c.max_occlusion, 0) << " %), "
       << c.ceilings << " rooms with a ceiling, floor tilt up to " << F(c.max_floor_tilt_deg, 1)
       << " deg" << (wild ? ", scan pose not given" : "") << ".\n\n";
  }
  if (lidar && c.scans > 0) {
    md << "c7 persons found by range (" << c.outdoor << " of " << c.scans
       << " detection scans outdoors):\n\n| person range | scans | found |\n|---|---|---|\n";
    for (size_t b = 0; b < c.scans_by_range.size(); ++b) {
      md << "| " << F(kRangeBinM * b, 0) << "-" << F(kRangeBinM * (b + 1), 0) << " m | "
         << c.scans_by_range[b] << " | " << c.found_by_range[b] << " |\n";
    }
    md << "\n";
  }

  md << "### Table 1: per descriptor, the CV-chosen kernel\n\n";
  md << "| descriptor | time/contour | best kernel | threshold | test accuracy | test AUC | "
        "test AUC, whole persons | paper: time | kernel | AUC | accuracy |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const KernelRow& row : r.rows) {
    if (!row.cv_choice && !row.combination) continue;
    const auto it = Paper().find(row.kind);
    const bool paper = !row.combination && it != Paper().end();
    // The paper's c7 figures belong to the full combination only, not to our variants.
    const bool paper_c7 = row.combination_name == "combined c7";
    md << "| " << RowName(row) << " | " << F(row.ms_per_contour, 2) << " ms | "
       << (row.combination ? "-" : KernelName(row.kernel)) << " | " << F(row.threshold, 3) << " | "
       << F(row.test_accuracy, 3) << " | " << F(row.test_auc, 4) << " | "
       << F(row.test_auc_whole, 4) << " | "
       << (paper      ? it->second.time
           : paper_c7 ? "sum"
                      : "-")
       << " | " << (paper ? it->second.kernel : "-") << " | "
       << (paper      ? it->second.auc
           : paper_c7 ? "0.999"
                      : "-")
       << " | "
       << (paper      ? it->second.accuracy
           : paper_c7 ? "0.996"
                      : "-")
       << " |\n";
  }
  md << "\nThreshold: best accuracy on the training cross-validation scores (c7: margin 0); "
        "accuracy and AUC on the test set. Whole persons: the same test set without the "
        "fragment positives (pieces of a person split by the segmentation).\n\n";

  md << "### Table 1, every kernel (`*` = chosen by CV AUC)\n\n";
  md << "| descriptor | kernel | CV AUC | threshold | test accuracy | test AUC | "
        "test AUC, whole persons | degenerate |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (const KernelRow& row : r.rows) {
    if (row.combination) continue;
    md << "| " << RowName(row) << " | " << KernelName(row.kernel) << (row.cv_choice ? " *" : "")
       << " | " << F(row.cv_auc, 4) << " | " << F(row.threshold, 3) << " | "
       << F(row.test_accuracy, 3) << " | " << F(row.test_auc, 4) << " | "
       << F(row.test_auc_whole, 4) << " | " << row.test_degenerate << " |\n";
  }
  md << "\n";

  if (!r.detections.empty()) {
    md << "### Table 2: " << r.detections.front().scans << " test scans, one person each\n\n";
    md << "| classifier | tp | fp | features ms/scan | paper tp/fp | paper features ms/image |\n";
    md << "|---|---|---|---|---|---|\n";
    for (const DetectionRow& row : r.detections) {
      const std::optional<DescriptorKind> kind = DescriptorFromName(row.name);
      const auto it = kind ? Paper().find(*kind) : Paper().end();
      const bool paper = it != Paper().end();
      md << "| " << row.name << " | " << row.tp << "/" << row.scans << " | " << row.fp << " | "
         << F(row.feature_ms_per_scan, 1) << " | " << (paper ? it->second.tp_fp : "-") << " | "
         << (paper ? it->second.feature_ms : "-") << " |\n";
    }
    md << "\nc7 row: Detector::Run's own decisions (all six descriptors, margin >= 0); its "
          "feature time is the detector's `features` stage. Descriptor rows: each SVM alone "
          "on the same contours (thread CPU time).\n\n";
    md << "| stage (Detector::Run StageTimes) | ms per scan | paper ms per image "
          "|\n|---|---|---|\n";
    md << "| scan simulation (not in the paper) | " << F(r.detection_capture_ms, 1) << " | - |\n";
    const std::map<std::string, std::string> paper_stage = {{kStageRendering, "286"},
                                                            {kStageClassification, "12.6"}};
    double extraction = 0;
    for (const auto& [stage, ms] : r.stage_ms.ms) {
      auto p = paper_stage.find(stage);
      md << "| " << stage << " | " << F(ms, 1) << " | "
         << (p == paper_stage.end() ? "-" : p->second) << " |\n";
      if (stage == kStageBinarisation || stage == kStageOpening || stage == kStageSplitting ||
          stage == kStageContours) {
        extraction += ms;
      }
    }
    md << "| contour extraction (binarisation + opening + splitting + contours) | "
       << F(extraction, 1) << " | 193 |\n\n";
    if (!r.missed.empty()) {
      md << "c7 misses and false positives:\n\n";
      for (const std::string& m : r.missed) md << "- " << m << "\n";
      md << "\n";
    }
  }

  if (!r.basis_auc.empty()) {
    md << "### Fig. 8: Eigen-CSS test AUC against basis vectors\n\n| basis vectors |";
    for (const auto& [n, auc] : r.basis_auc) md << " " << n << " |";
    md << "\n|---|";
    for (size_t i = 0; i < r.basis_auc.size(); ++i) md << "---|";
    md << "\n| test AUC |";
    for (const auto& [n, auc] : r.basis_auc) md << " " << F(auc, 4) << " |";
    md << "\n\nPaper: fast rise from 5 to 20 vectors, a plateau, a jump to 0.98 between 100 "
          "and 150. The basis cannot exceed the number of training positives.\n\n";
  }

  if (!r.occlusion.empty()) {
    md << "### Fig. 9: share of the " << (r.detections.empty() ? 0 : r.detections.front().scans)
       << " detection scans still recognised with the person cut away\n\n";
    for (int dir = 0; dir < 2; ++dir) {
      md << "Cut from " << (dir == 0 ? "below" : "above") << ":\n\n| classifier |";
      for (double f : o.cut_fractions) md << " " << F(100 * f, 0) << " % |";
      md << " mean largest cut |\n|---|";
      for (size_t i = 0; i <= o.cut_fractions.size(); ++i) md << "---|";
      md << "\n";
      for (const OcclusionRow& row : r.occlusion) {
        md << "| " << row.name << " |";
        for (double v : dir == 0 ? row.below : row.above) md << " " << F(v, 2) << " |";
        md << " " << F(100 * (dir == 0 ? row.mean_max_below : row.mean_max_above), 0) << " % |\n";
      }
      md << "\n";
    }
    md << "Recognised: a contour that is mostly the (remaining) person is decided positive. "
          "Mean largest cut: per scan the largest fraction up to which every smaller cut is "
          "recognised (0 when even the whole person is not), averaged. Paper: Eigen-CSS was "
          "the most robust.\n\n";
  }
  if (r.floor) md << FormatFloorMarkdown(*r.floor);
  for (const std::string& note : r.notes) md << note << "\n";
  md << "Wall time: " << F(r.wall_seconds, 0) << " s with " << o.threads << " threads.\n";
  return md.str();
}

std::string FormatFloorMarkdown(const FloorReport& r) {
  const FloorEvalOptions& o = r.options;
  std::ostringstream md;
  md << "### Floor labelling against ground truth\n\n";
  md << "| data | labeller | scans | points | TP | FP | FN | precision | recall | F1 | target F1 | "
        "ms/scan |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const FloorCase& c : r.cases) {
    const FloorScore& s = c.score;
    md << "| " << c.name << " | " << c.labeller << " | " << c.scans << " | " << c.points << " | "
       << s.true_positives << " | " << s.false_positives << " | " << s.false_negatives << " | "
       << F(s.precision(), 4) << " | " << F(s.recall(), 4) << " | " << F(s.f1(), 4) << " | "
       << (c.target_f1 < 0
               ? std::string("-")
               : ">= " + F(c.target_f1, 3) + (s.f1() >= c.target_f1 ? " met" : " missed"))
       << " | " << F(c.ms_per_scan, 2) << " |\n";
  }
  if (r.kitti_missing.empty()) {
    for (const Reference& ref : kReferences) {
      md << "| SemanticKITTI, same protocol | " << ref.name << " | - | - | - | - | - | "
         << ref.precision << " | " << ref.recall << " | " << ref.f1 << " | - | " << ref.ms
         << " |\n";
    }
  }
  md << "\n";
  if (!r.kitti_missing.empty()) {
    md << "SemanticKITTI rows left out: " << r.kitti_missing << ".\n\n";
  }
  md << "Generated: " << o.scans_per_shape << " seeded mesh rooms per floor shape ("
     << o.points_per_line << " x " << o.lines << " scans, " << o.objects
     << " objects each, 1 cm range noise; tilted: up to 3 deg; uneven: tilted plus two "
        "undulations up to 1 cm), labelled by FloorLabeller with the paper's Params (tau "
     << F(o.scanner_labeller.tau.degrees(), 0)
     << " deg). Points: cells with a return; ground truth floor = the scanner's SurfaceKind "
        "floor, everything else (ceiling, wall, object) not floor, nothing ignored. "
        "SemanticKITTI: every point of "
     << o.kitti_scan
     << ".bin, labelled from its raw points by CloudFloorLabeller (organizing included); "
        "ground truth ground = classes 40, 44, 48, 49, 60, 72 (label & 0xFFFF); precision "
        "leaves out the points labelled floor of classes 0, 1 and 70 (Patchwork++'s protocol "
        "without vegetation, floor_metrics.h). Counts summed over a row's scans, then P, R, "
        "F1. ms/scan: thread CPU time of the labelling call (KITTI: mean of "
     << o.kitti_repeats
     << " runs); the reference rows are the issue's figures on one core. KittiHdl64() was "
        "chosen on this same scan (no held-out scan). Section wall time "
     << F(r.wall_seconds, 1) << " s with " << o.threads
     << " threads (scan simulation included).\n\n";
  return md.str();
}

}  // namespace silhouette::eval
