// silhouette-fuzz-corpus DIR: writes the small seed corpus of every fuzz target into
// DIR/<target>/ (committed as fuzz/corpus/): tiny valid inputs of each format and
// request, made with the project's own writers and converters, so the fuzzers start
// from inputs that reach deep into the parsers.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "proto/convert.h"
#include "proto/stereo_convert.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/v1/silhouette.pb.h"

namespace {

namespace fs = std::filesystem;
using namespace silhouette;

void Write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A 4 x 3 organized scan of a wall with one invalid point.
Scan SmallScan() {
  Scan scan;
  scan.width = 4;
  scan.height = 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      scan.points.emplace_back(2.0f, 0.1f * c - 0.15f, 0.1f * r);
      scan.valid.push_back(r == 1 && c == 2 ? 0 : 1);
    }
  }
  scan.points[6] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  return scan;
}

std::string Encoded(const cv::Mat& image, const char* ext) {
  std::vector<uchar> buf;
  cv::imencode(ext, image, buf);
  return std::string(buf.begin(), buf.end());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: silhouette-fuzz-corpus DIR\n");
    return 2;
  }
  const fs::path root(argv[1]);
  const fs::path tmp = fs::temp_directory_path() / "silhouette-fuzz-corpus";
  fs::create_directories(tmp);
  const Scan scan = SmallScan();

  // Scan files, through the project's writers where it has one.
  if (!Write3dtk(scan, (tmp / "s.3d").string()).ok()) return 1;
  Write(root / "fuzz_read_3dtk", "grid.3d", ReadAll(tmp / "s.3d"));
  Write(root / "fuzz_read_3dtk", "plain.3d", "100 0 200\n110 0 200\n100 10 200\n");
  if (!WritePcdBinary(scan, (tmp / "s.pcd").string()).ok()) return 1;
  Write(root / "fuzz_read_pcd", "binary.pcd", ReadAll(tmp / "s.pcd"));
  Write(root / "fuzz_read_pcd", "ascii.pcd",
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        "WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
        "1 0 0\n1 0.1 0\n1 0 0.1\nnan nan nan\n");
  // Unorganized with beam ids: the RingOrganizer path.
  Write(root / "fuzz_read_pcd", "ring.pcd",
        "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\n"
        "WIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA ascii\n"
        "1 0 -0.1 0\n0 1 -0.1 0\n1 0 0.1 1\n0 1 0.1 1\n");
  Write(root / "fuzz_read_ply", "ring.ply",
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nproperty ushort ring\nend_header\n"
        "1 0 -0.1 0\n0 1 -0.1 0\n1 0 0.1 1\n0 1 0.1 1\n");
  Write(root / "fuzz_read_ply", "ascii.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n1 0 0\n1 0.1 0\n1 0 0.1\n3 0 1 2\n");
  {
    std::string ply =
        "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\n"
        "property double y\nproperty double z\nend_header\n";
    for (double v : {1.0, 0.0, 0.5, 1.0, 0.25, 0.5}) {
      ply.append(reinterpret_cast<const char*>(&v), sizeof(v));
    }
    Write(root / "fuzz_read_ply", "binary.ply", ply);
  }
  {
    std::string bin;
    for (int i = 0; i < 8; ++i) {
      const float rec[4] = {5.0f + i, 0.5f * i, -1.5f, 0.3f};
      bin.append(reinterpret_cast<const char*>(rec), sizeof(rec));
    }
    Write(root / "fuzz_read_kitti", "points.bin", bin);
  }

  // Images: a grey PNG, a colour PNG and a JPEG.
  cv::Mat1b gray(6, 8, uchar{0});
  gray(cv::Rect(2, 1, 4, 4)).setTo(255);
  cv::Mat3b colour(6, 8, cv::Vec3b(30, 120, 200));
  Write(root / "fuzz_decode_image", "gray.png", Encoded(gray, ".png"));
  Write(root / "fuzz_decode_image", "colour.png", Encoded(colour, ".png"));
  Write(root / "fuzz_decode_image", "colour.jpg", Encoded(colour, ".jpg"));

  // Requests: the selector byte, then the message.
  const fs::path requests = root / "fuzz_convert_requests";
  const auto write_request = [&](const char* name, uint8_t which,
                                 const google::protobuf::Message& m) {
    Write(requests, name, std::string(1, static_cast<char>(which)) + m.SerializeAsString());
  };
  {
    v1::RecognizeScanRequest req;
    ScanToProto(scan, req.mutable_scan());
    req.mutable_options()->add_descriptors("zernike");
    write_request("recognize_scan", 0, req);
  }
  {
    v1::AddExamplesRequest req;
    req.set_class_name("box");
    v1::ScanExample* by_indices = req.add_examples()->mutable_scan();
    ScanToProto(scan, by_indices->mutable_scan());
    for (int i : {0, 1, 4, 5}) by_indices->mutable_indices()->add_indices(i);
    v1::ScanExample* by_box = req.add_examples()->mutable_scan();
    ScanToProto(scan, by_box->mutable_scan());
    by_box->mutable_box()->mutable_min()->set_x(1);
    by_box->mutable_box()->mutable_max()->set_x(3);
    by_box->mutable_box()->mutable_max()->set_y(1);
    by_box->mutable_box()->mutable_max()->set_z(1);
    PoseToProto(Eigen::Isometry3d::Identity(), by_box->add_views());
    GrayImageToProto(gray, req.add_examples()->mutable_silhouette()->mutable_image());
    write_request("add_examples", 1, req);
  }
  {
    v1::RecognizeStereoRequest req;
    ColorImageToProto(colour, req.mutable_pair()->mutable_left());
    ColorImageToProto(colour, req.mutable_pair()->mutable_right());
    auto* values = req.mutable_pair()->mutable_calibration()->mutable_values();
    values->set_fx(500);
    values->set_fy(500);
    values->set_cx(4);
    values->set_cy(3);
    values->set_baseline_m(0.12);
    values->set_width(8);
    values->set_height(6);
    req.set_rule(v1::STEREO_RULE_THESIS);
    write_request("recognize_stereo", 2, req);
    v1::AddStereoExamplesRequest add;
    add.set_class_name("cup");
    v1::StereoExample* ex = add.add_examples();
    *ex->mutable_pair() = req.pair();
    GrayImageToProto(gray, ex->mutable_mask());
    write_request("add_stereo_examples", 3, add);
  }
  fs::remove_all(tmp);
  std::printf("corpus written to %s\n", root.c_str());
  return 0;
}
