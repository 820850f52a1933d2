#include "tools/eval/segment_command.h"

#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/eval/real_scan_segmentation.h"
#include "tools/eval/report_output.h"

namespace silhouette::eval {
namespace {

struct SegmentFlags {
  std::vector<std::string> scans;
  std::string image_dir;
  std::string output;
  bool optical_frame = false;
  // "png" (lossless) or "jpg" (a tenth of the size, for docs).
  std::string image_format = "png";
  // Pictures wider than this are scaled down (docs stay small).
  int max_width = 1000;
};

SegmentFlags& Flags() {
  static SegmentFlags flags;
  return flags;
}

}  // namespace

CLI::App* AddSegmentCommand(CLI::App& app) {
  SegmentFlags& f = Flags();
  CLI::App* cmd = app.add_subcommand(
      "segment", "Segment real scan files (.3d .pcd .ply .bin): pictures and a table");
  cmd->add_option("scans", f.scans, "Scan files")->required()->check(CLI::ExistingFile);
  cmd->add_option("--image-dir", f.image_dir, "Write <scan>.<format> pictures here");
  cmd->add_option("--max-width", f.max_width, "Scale pictures down to this width")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--output", f.output, "Also write the markdown table to this file");
  cmd->add_option("--image-format", f.image_format, "png or jpg")
      ->capture_default_str()
      ->check(CLI::IsMember({"png", "jpg"}));
  cmd->add_flag("--optical-frame", f.optical_frame,
                "The clouds are camera-style (z forward, y down), e.g. Kinect");
  return cmd;
}

int RunSegmentCommand() {
  const SegmentFlags& f = Flags();
  std::vector<RealScanSegmentation> rows;
  int failures = 0;
  for (const std::string& path : f.scans) {
    Result<RealScanSegmentation> r = SegmentRealScan(path, Segmenter::Params{}, f.optical_frame);
    if (!r.ok()) {
      std::cerr << "error: " << r.status().ToString() << "\n";
      ++failures;
      continue;
    }
    if (!f.image_dir.empty()) {
      std::filesystem::create_directories(f.image_dir);
      cv::Mat picture = r->picture;
      if (picture.cols > f.max_width) {
        const double s = static_cast<double>(f.max_width) / picture.cols;
        cv::resize(picture, picture, cv::Size(), s, s, cv::INTER_AREA);
      }
      const std::string out = f.image_dir + "/" + r->name + "." + f.image_format;
      // JPEG quality 75: the panels are noisy, and docs stay small.
      if (!cv::imwrite(out, picture, {cv::IMWRITE_JPEG_QUALITY, 75})) {
        std::cerr << "error: cannot write " << out << "\n";
        ++failures;
      }
    }
    rows.push_back(std::move(r).value());
  }
  if (!PrintReport(SegmentationTable(rows), f.output)) ++failures;
  return failures == 0 ? 0 : 1;
}

}  // namespace silhouette::eval
