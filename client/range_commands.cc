#include "client/range_commands.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "client/annotate.h"
#include "client/bag_clouds.h"
#include "proto/convert.h"
#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/v1/silhouette.grpc.pb.h"

namespace silhouette {
namespace {

// Reads a scan file; camera-style (optical frame) clouds are turned into REP-103 (x
// forward, z up). A file without a pose (identity) then has the camera taken as level,
// and the server levels by the pose sent (ConvertOpticalToRep103, organizer.h).
// cell_of_file_point (optional): each file point's index in the scan sent.
Result<Scan> LoadScan(const std::string& path, bool optical,
                      std::vector<int>* cell_of_file_point = nullptr) {
  SILHOUETTE_ASSIGN_OR_RETURN(Scan scan, ReadScanFile(path, cell_of_file_point));
  if (optical) scan = ConvertOpticalToRep103(std::move(scan), cell_of_file_point);
  return scan;
}

// Reads an --indices file: point indices in the scan file's own order (as labels made
// on the file are), whitespace-separated. They are sent as indices into the cloud the
// client sends, whose rows the reader may have reversed or which it organized; points
// the organized grid does not hold are left out. False (message on stderr) when the
// file cannot be read, holds a non-integer, or an index is not a point of the file.
bool ReadIndicesFile(const std::string& path, const std::vector<int>& cell_of_file_point,
                     v1::PointIndices* out) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "error: " << path << ": cannot open\n";
    return false;
  }
  const auto points = static_cast<int64_t>(cell_of_file_point.size());
  int64_t index;
  while (in >> index) {
    if (index < 0 || index >= points) {
      std::cerr << "error: " << path << ": index " << index << " is not a point of the scan file ("
                << points << " points)\n";
      return false;
    }
    const int cell = cell_of_file_point[static_cast<size_t>(index)];
    if (cell >= 0) out->add_indices(cell);
  }
  if (!in.eof()) {
    std::cerr << "error: " << path << ": not a list of integers\n";
    return false;
  }
  return true;
}

// The labels file beside a scan: FILE.labels, else the scan's name with .labels for its
// extension (scan007.pcd -> scan007.labels).
std::string LabelsBeside(const std::string& scan_file) {
  const std::string appended = scan_file + ".labels";
  if (std::filesystem::exists(appended)) return appended;
  return std::filesystem::path(scan_file).replace_extension(".labels").string();
}

// Reads a --labels file: one integer per point of the scan file, in its order. Each
// selected label (`values`; empty: every nonzero one) becomes one instance, numbered
// from 1 in the order first seen, placed at the point's cell in the scan sent. False
// (message on stderr) when the file cannot be read, holds a non-integer, or has not one
// label per file point.
bool ReadLabelsFile(const std::string& path, const std::vector<int>& cell_of_file_point,
                    int scan_cells, const std::vector<int64_t>& values, v1::PointLabels* out) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "error: " << path << ": cannot open\n";
    return false;
  }
  std::map<int64_t, uint32_t> instance_of;
  for (int64_t v : values) instance_of.emplace(v, 0);
  uint32_t next_instance = 1;
  std::vector<uint32_t> labels(static_cast<size_t>(std::max(0, scan_cells)), 0);
  size_t point = 0;
  int64_t label;
  while (in >> label) {
    if (point >= cell_of_file_point.size()) {
      std::cerr << "error: " << path << ": more labels than the scan file's "
                << cell_of_file_point.size() << " points\n";
      return false;
    }
    const bool wanted = values.empty() ? label != 0 : instance_of.count(label) != 0;
    const int cell = cell_of_file_point[point++];
    if (!wanted || cell < 0 || cell >= scan_cells) continue;
    uint32_t& k = instance_of[label];
    if (k == 0) k = next_instance++;
    labels[static_cast<size_t>(cell)] = k;
  }
  if (!in.eof()) {
    std::cerr << "error: " << path << ": not a list of integers\n";
    return false;
  }
  if (point != cell_of_file_point.size()) {
    std::cerr << "error: " << path << ": " << point << " labels for the scan file's "
              << cell_of_file_point.size() << " points\n";
    return false;
  }
  for (uint32_t k : labels) out->add_labels(k);
  return true;
}

// `n` comma-separated finite numbers, or InvalidArgument naming `flag` (a typo in a
// flag is a local error, not an uncaught exception).
Result<std::vector<double>> ParseNumbers(const std::string& text, size_t n,
                                         const std::string& flag) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(x)) break;
    v.push_back(x);
  }
  if (v.size() != n || std::count(text.begin(), text.end(), ',') + 1 != static_cast<long>(n)) {
    return Status::InvalidArgument(flag + ": expects " + std::to_string(n) +
                                   " comma-separated numbers, got '" + text + "'");
  }
  return v;
}

// Sends a recognition request: unary, or in chunks (RecognizeScanStream) when it would
// pass the message size limit or `force_stream`.
grpc::Status SendRecognize(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel,
                           const v1::RecognizeScanRequest& req, bool force_stream,
                           v1::RecognizeScanResponse* resp) {
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  const bool stream = force_stream || req.ByteSizeLong() + (1 << 16) >
                                          (static_cast<size_t>(g.max_message_mb) << 20);
  auto recog = v1::Recognition::NewStub(channel);
  if (!stream) return recog->RecognizeScan(&ctx, req, resp);
  auto writer = recog->RecognizeScanStream(&ctx, resp);
  const std::string& data = req.scan().data();
  const size_t chunk = 1 << 20;
  v1::RecognizeScanChunk first;
  *first.mutable_scan() = req.scan();
  first.mutable_scan()->set_data(data.substr(0, chunk));
  *first.mutable_options() = req.options();
  bool ok = writer->Write(first);
  for (size_t off = chunk; ok && off < data.size(); off += chunk) {
    v1::RecognizeScanChunk more;
    more.mutable_scan()->set_data(data.substr(off, chunk));
    ok = writer->Write(more);
  }
  writer->WritesDone();
  return writer->Finish();
}

bool IsBag(const std::string& path) { return std::filesystem::path(path).extension() == ".bag"; }

}  // namespace

RangeCommands::RangeCommands(CLI::App& app) {
  recognize_ = app.add_subcommand(
      "recognize", "Recognise objects in a scan file (.3d .pcd .ply .bin) or a ROS bag (.bag)");
  recognize_->add_option("FILE", scan_file_, "Scan file, or a ROS 1 bag with --topic")
      ->required()
      ->check(CLI::ExistingFile);
  recognize_->add_option("--topic", bag_topic_,
                         "With a .bag: the sensor_msgs/PointCloud2 topic; prints one JSON line "
                         "per message");
  recognize_->add_option("--class", only_classes_, "Only try these classes (repeatable)");
  recognize_->add_option("--descriptor", descriptors_, "Only use these descriptors (repeatable)");
  recognize_->add_option("--min-margin", min_margin_, "Report when score - threshold >= this")
      ->capture_default_str();
  recognize_->add_option("--annotate", annotate_path_,
                         "Write the range image with contours and detections (PNG)");
  recognize_->add_flag("--optical-frame", optical_,
                       "The file is in a camera optical frame (z forward, y down)");
  recognize_->add_flag("--stream", force_stream_, "Send the scan in chunks (RecognizeScanStream)");

  examples_ = app.add_subcommand("examples", "Manage training examples");
  examples_->require_subcommand(1);
  add_ =
      examples_->add_subcommand("add", "Upload labelled scans (or silhouette images) to a class");
  add_->add_option("CLASS", class_name_)->required();
  add_->add_option("FILES", example_files_, "Scan files, or PNG silhouettes with --silhouette")
      ->required()
      ->check(CLI::ExistingFile);
  add_->add_option("--box", box_text_,
                   "Object box in the sensor frame: xmin,ymin,zmin,xmax,ymax,zmax (m)");
  add_->add_option("--indices", indices_file_,
                   "File of point indices (the scan file's point order) marking the object "
                   "(for one scan; or FILE.indices beside each scan when 'auto')");
  add_->add_option("--mask", mask_file_, "PNG mask over the scanner's own range image (one scan)");
  add_->add_option("--labels", labels_file_,
                   "File of one integer label per point in the scan file's order, marking "
                   "several instances (for one scan; or FILE.labels beside each scan when "
                   "'auto')");
  add_->add_option("--label-values", label_values_,
                   "With --labels: the labels that are instances of the class, one instance "
                   "each (default: every nonzero label)")
      ->delimiter(',');
  add_->add_flag("--silhouette", silhouettes_, "FILES are binary silhouette images");
  add_->add_flag("--optical-frame", examples_optical_, "Scans are in a camera optical frame");

  train_ = app.add_subcommand("train", "Train a class from its examples");
  train_->add_option("CLASS", class_name_)->required();
  train_->add_option("--descriptor", train_descriptors_,
                     "Descriptors to train (repeatable; default all six)");
  train_->add_option("--target-fp-rate", target_fp_rate_,
                     "False positives per candidate the decision threshold allows on held-out "
                     "negatives (server default 0.002; 0: the paper's margin 0)");
  train_
      ->add_option("--other-classes", other_classes_,
                   "Other classes' positives as negatives: distinct (all but those of the same "
                   "kind of object), all, none")
      ->check(CLI::IsMember({"distinct", "all", "none"}));
}

int RangeCommands::Run(const GlobalFlags& g, const std::shared_ptr<grpc::Channel>& channel) const {
  if (recognize_->parsed()) return Recognize(g, channel);
  if (add_->parsed()) return AddExamples(g, channel);
  if (train_->parsed()) return Train(g, channel);
  return 0;
}

v1::RecognizeOptions RangeCommands::Options() const {
  v1::RecognizeOptions opts;
  for (const auto& c : only_classes_) opts.add_classes(c);
  for (const auto& d : descriptors_) opts.add_descriptors(d);
  opts.set_min_margin(min_margin_);
  opts.set_return_range_image(!annotate_path_.empty());
  return opts;
}

int RangeCommands::Recognize(const GlobalFlags& g,
                             const std::shared_ptr<grpc::Channel>& channel) const {
  if (IsBag(scan_file_)) return RecognizeBag(g, channel);
  if (!bag_topic_.empty()) {
    return Fail(Status::InvalidArgument("--topic: only for a .bag file, not " + scan_file_));
  }
  Result<Scan> scan = LoadScan(scan_file_, optical_);
  if (!scan.ok()) return Fail(scan.status());
  v1::RecognizeScanRequest req;
  ScanToProto(*scan, req.mutable_scan());
  *req.mutable_options() = Options();
  v1::RecognizeScanResponse resp;
  const grpc::Status s = SendRecognize(g, channel, req, force_stream_, &resp);
  if (!s.ok()) return Fail(s);
  if (!annotate_path_.empty()) {
    if (Status a = WriteAnnotatedImage(resp, 0, annotate_path_); !a.ok()) return Fail(a);
  }
  if (g.json) {
    v1::RecognizeScanResponse brief = resp;
    brief.clear_views();  // the image goes to --annotate, not the terminal
    PrintJson(brief);
    return 0;
  }
  std::printf("%d valid points, %d contours, %d detections\n", resp.valid_points(),
              resp.contours_considered(), resp.detections_size());
  if (resp.detections_size() > 0) {
    std::printf("%-16s %8s %8s %6s  %-22s %-22s %s\n", "class", "score", "thresh", "view",
                "centroid [m]", "extent [m]", "bbox [px]");
  }
  for (const auto& d : resp.detections()) {
    std::printf(
        "%-16s %8.3f %8.3f %6d  (%5.2f,%5.2f,%5.2f)    (%4.2f,%4.2f,%4.2f)     %d,%d %dx%d\n",
        d.class_name().c_str(), d.score(), d.threshold(), d.view_index(), d.centroid().x(),
        d.centroid().y(), d.centroid().z(), d.extent().x(), d.extent().y(), d.extent().z(),
        d.bbox().x(), d.bbox().y(), d.bbox().width(), d.bbox().height());
  }
  std::printf("stages:");
  for (const auto& t : resp.timings()) std::printf(" %s %.2f ms", t.stage().c_str(), t.ms());
  std::printf("\n");
  return 0;
}

int RangeCommands::RecognizeBag(const GlobalFlags& g,
                                const std::shared_ptr<grpc::Channel>& channel) const {
  if (bag_topic_.empty()) return Fail(Status::InvalidArgument("--topic: needed for a .bag file"));
  if (!annotate_path_.empty()) {
    return Fail(Status::InvalidArgument("--annotate: not for a .bag file (one image per scan)"));
  }
  if (optical_) {
    return Fail(Status::InvalidArgument(
        "--optical-frame: not for a .bag file (a cloud is sent as it was published)"));
  }
  v1::RecognizeScanRequest req;
  *req.mutable_options() = Options();
  int failed = 0;
  const Status read = ForEachBagCloud(scan_file_, bag_topic_, [&](const BagCloud& item) {
    *req.mutable_scan() = item.cloud;
    v1::RecognizeScanResponse resp;
    const grpc::Status s = SendRecognize(g, channel, req, force_stream_, &resp);
    nlohmann::json line = {{"message", item.index},
                           {"stamp", item.stamp_s},
                           {"seq", item.seq},
                           {"frame_id", item.cloud.frame_id()},
                           {"topic", bag_topic_}};
    if (s.ok()) {
      std::string response;
      google::protobuf::util::JsonPrintOptions opts;
      opts.preserve_proto_field_names = true;
      (void)google::protobuf::util::MessageToJsonString(resp, &response, opts);
      line["response"] = nlohmann::json::parse(response);
    } else {
      ++failed;
      line["error"] = {{"code", StatusCodeName(static_cast<StatusCode>(s.error_code()))},
                       {"message", s.error_message()}};
    }
    std::cout << line.dump() << "\n" << std::flush;
    return true;
  });
  if (!read.ok()) return Fail(read);
  // As for `examples add`: the messages the server took are answered, the command fails.
  return failed > 0 ? 1 : 0;
}

int RangeCommands::AddExamples(const GlobalFlags& g,
                               const std::shared_ptr<grpc::Channel>& channel) const {
  const int marks =
      !box_text_.empty() + !indices_file_.empty() + !mask_file_.empty() + !labels_file_.empty();
  if (!silhouettes_ && marks != 1) {
    std::cerr << "error: scans need exactly one of --box, --indices, --labels or --mask\n";
    return 1;
  }
  if ((!mask_file_.empty() || (!indices_file_.empty() && indices_file_ != "auto") ||
       (!labels_file_.empty() && labels_file_ != "auto")) &&
      example_files_.size() != 1) {
    std::cerr << "error: --mask, --indices FILE and --labels FILE mark one scan; use "
                 "--indices auto or --labels auto for several\n";
    return 1;
  }
  auto models = v1::Models::NewStub(channel);
  int positives = 0, negatives = 0, refused = 0;
  for (size_t i = 0; i < example_files_.size(); ++i) {
    const std::string& file = example_files_[i];
    v1::AddExamplesRequest req;
    req.set_class_name(class_name_);
    v1::TrainingExample* ex = req.add_examples();
    if (silhouettes_) {
      std::ifstream in(file, std::ios::binary);
      std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      ex->mutable_silhouette()->mutable_image()->set_png(png);
    } else {
      std::vector<int> cell_of_file_point;
      Result<Scan> scan = LoadScan(file, examples_optical_, &cell_of_file_point);
      if (!scan.ok()) return Fail(scan.status());
      v1::ScanExample* se = ex->mutable_scan();
      ScanToProto(*scan, se->mutable_scan());
      if (!box_text_.empty()) {
        const Result<std::vector<double>> parsed = ParseNumbers(box_text_, 6, "--box");
        if (!parsed.ok()) return Fail(parsed.status());
        const std::vector<double>& b = *parsed;
        se->mutable_box()->mutable_min()->set_x(b[0]);
        se->mutable_box()->mutable_min()->set_y(b[1]);
        se->mutable_box()->mutable_min()->set_z(b[2]);
        se->mutable_box()->mutable_max()->set_x(b[3]);
        se->mutable_box()->mutable_max()->set_y(b[4]);
        se->mutable_box()->mutable_max()->set_z(b[5]);
      } else if (!indices_file_.empty()) {
        const std::string path = indices_file_ == "auto" ? file + ".indices" : indices_file_;
        if (!ReadIndicesFile(path, cell_of_file_point, se->mutable_indices())) return 1;
      } else if (!labels_file_.empty()) {
        const std::string path = labels_file_ == "auto" ? LabelsBeside(file) : labels_file_;
        if (!ReadLabelsFile(path, cell_of_file_point, scan->size(), label_values_,
                            se->mutable_labels())) {
          return 1;
        }
      } else {
        std::ifstream in(mask_file_, std::ios::binary);
        std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        se->mutable_mask()->set_png(png);
      }
    }
    grpc::ClientContext ctx;
    PrepareCall(ctx, g);
    v1::AddExamplesResponse resp;
    grpc::Status s = models->AddExamples(&ctx, req, &resp);
    if (!s.ok()) {
      std::cerr << "\n" << file << ": ";
      // A scan whose object is not segmented as one contour is refused on its own;
      // carry on with the others and report at the end. Anything else stops.
      if (s.error_code() != grpc::StatusCode::INVALID_ARGUMENT) return Fail(s);
      (void)Fail(s);
      ++refused;
      continue;
    }
    positives += resp.positive_contours();
    negatives += resp.negative_contours();
    if (!g.json) {
      const int width = 30;
      const int done = static_cast<int>(width * (i + 1) / example_files_.size());
      std::fprintf(stderr, "\r[%s%s] %zu/%zu  +%d/-%d contours", std::string(done, '#').c_str(),
                   std::string(width - done, ' ').c_str(), i + 1, example_files_.size(), positives,
                   negatives);
    }
  }
  if (g.json) {
    std::printf(
        "{\"examples\": %zu, \"refused\": %d, \"positive_contours\": %d, \"negative_contours\": "
        "%d}\n",
        example_files_.size() - refused, refused, positives, negatives);
  } else {
    std::fprintf(stderr, "\n");
    std::printf("added %zu examples to %s: %d positive, %d negative contours\n",
                example_files_.size() - refused, class_name_.c_str(), positives, negatives);
  }
  if (refused > 0) {
    std::fprintf(stderr, "%d of %zu files refused (see above)\n", refused, example_files_.size());
    return 1;
  }
  return 0;
}

int RangeCommands::Train(const GlobalFlags& g,
                         const std::shared_ptr<grpc::Channel>& channel) const {
  grpc::ClientContext ctx;
  PrepareCall(ctx, g);
  v1::TrainClassRequest req;
  req.set_class_name(class_name_);
  for (const auto& d : train_descriptors_) req.add_descriptors(d);
  if (target_fp_rate_) req.set_target_fp_rate(*target_fp_rate_);
  req.set_other_class_negatives(other_classes_ == "all" ? v1::TrainClassRequest::OTHER_CLASSES_ALL
                                : other_classes_ == "none"
                                    ? v1::TrainClassRequest::OTHER_CLASSES_NONE
                                    : v1::TrainClassRequest::OTHER_CLASSES_DISTINCT);
  auto reader = v1::Models::NewStub(channel)->TrainClass(&ctx, req);
  v1::TrainProgress p, last;
  while (reader->Read(&p)) {
    if (!g.json)
      std::fprintf(stderr, "\r%5.1f%% %-60s", 100 * p.fraction(), p.stage().substr(0, 60).c_str());
    last = p;
  }
  grpc::Status s = reader->Finish();
  if (!g.json) std::fprintf(stderr, "\n");
  if (!s.ok()) return Fail(s);
  if (g.json) {
    PrintJson(last.result());
    return 0;
  }
  const auto& r = last.result();
  std::printf("trained %s: version %lld, cv_auc %.4f in %.0f ms\n", class_name_.c_str(),
              static_cast<long long>(r.model_version()), r.cv_auc(), r.duration_ms());
  if (r.target_fp_rate() > 0) {
    std::printf(
        "    combined threshold %.3f for %.2f %% false positives per candidate "
        "(held-out): expected recall %.1f %%\n",
        r.decision_threshold(), 100 * r.target_fp_rate(), 100 * r.expected_recall());
  }
  for (const auto& n : r.negative_classes()) {
    std::printf("    negatives also from class %s\n", n.c_str());
  }
  for (const auto& same : r.same_kind_classes()) {
    std::printf(
        "    class %s left out of the negatives: the same kind of object (%.0f %% of "
        "its positives taken for %s)\n",
        same.name().c_str(), 100 * same.share_taken(), class_name_.c_str());
  }
  for (const auto& m : r.models()) {
    std::printf(
        "    %-12s kernel %-10s C %-7g gamma %-8.4g threshold %-8.4f cv_auc %.4f cv_acc %.4f\n",
        m.descriptor_name().c_str(), m.kernel().c_str(), m.c(), m.gamma(), m.threshold(),
        m.cv_auc(), m.cv_accuracy());
  }
  return 0;
}

}  // namespace silhouette
