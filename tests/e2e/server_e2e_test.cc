// End to end through the real server binary on 127.0.0.1: register a class over RPC,
// upload marked scans, train, recognise the object in a new scan, restart the server and
// recognise it again from the stored model; and every kind of bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "grpc/health/v1/health.grpc.pb.h"
#include "proto/convert.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/testing/built_binary.h"

namespace silhouette {
namespace {

using testing::ServerProcess;

std::string TempStore(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("silhouette_e2e_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  // remove_all: a folder of that name left by an earlier process of the same id is not
  // empty, and remove() would throw.
  std::filesystem::remove_all(path);
  std::filesystem::remove(path.string() + "-wal");
  std::filesystem::remove(path.string() + "-shm");
  return path.string();
}

// A scan of a scene with a person that is not among the training scenes, with the
// centroid of the person's points as the truth.
struct TestScene {
  Scan scan;
  Eigen::Vector3d person_centroid = Eigen::Vector3d::Zero();
};

TestScene MakeTestScene(int index) {
  const DemoScene scene = MakeDemoScene(index, /*seed=*/424242);
  Result<SyntheticScan> s =
      SyntheticScanner({}).Capture(scene.scene, scene.scanner_pose, 99 + index);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  TestScene out;
  out.scan = s->scan;
  int n = 0;
  for (int i = 0; i < s->scan.size(); ++i) {
    if (s->scan.IsValid(i) && s->instance[i] == scene.person_instance) {
      out.person_centroid += s->scan.points[i].cast<double>();
      ++n;
    }
  }
  out.person_centroid /= std::max(n, 1);
  return out;
}

class ServerE2eTest : public ::testing::Test {
 protected:
  static grpc::Status Call(std::function<grpc::Status(grpc::ClientContext*)> f) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    return f(&ctx);
  }

  static void Connect(const ServerProcess& server, std::unique_ptr<v1::Models::Stub>* models,
                      std::unique_ptr<v1::Recognition::Stub>* recognition) {
    auto channel = server.Channel();
    *models = v1::Models::NewStub(channel);
    *recognition = v1::Recognition::NewStub(channel);
  }

  static grpc::Status Train(v1::Models::Stub* models, const std::string& name,
                            v1::TrainResult* result, int* progress_messages = nullptr) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(300));
    v1::TrainClassRequest req;
    req.set_class_name(name);
    auto reader = models->TrainClass(&ctx, req);
    v1::TrainProgress p;
    int n = 0;
    while (reader->Read(&p)) {
      ++n;
      if (p.has_result()) *result = p.result();
    }
    if (progress_messages) *progress_messages = n;
    return reader->Finish();
  }

  static grpc::Status ListClasses(v1::Models::Stub* stub, v1::ListClassesResponse* list) {
    return Call([&](grpc::ClientContext* ctx) {
      return stub->ListClasses(ctx, v1::ListClassesRequest(), list);
    });
  }
  // The sample room recognised by a fresh server started with `args`; false when the server
  // or the call failed (reported).
  static bool RecognizeSampleWith(const std::vector<std::string>& args, const std::string& store,
                                  bool range_image, v1::RecognizeScanResponse* resp) {
    const std::string sample = std::string(SILHOUETTE_SOURCE_DIR) + "/samples/person_scene.pcd";
    Result<Scan> scan = ReadScanFile(sample);
    EXPECT_TRUE(scan.ok()) << scan.status().ToString();
    if (!scan.ok()) return false;
    ServerProcess server(store, args);
    EXPECT_TRUE(server.ok()) << server.log();
    if (!server.ok()) return false;
    v1::RecognizeScanRequest req;
    ScanToProto(*scan, req.mutable_scan());
    req.mutable_options()->set_return_range_image(range_image);
    const auto stub = v1::Recognition::NewStub(server.Channel());
    const grpc::Status st =
        Call([&](grpc::ClientContext* ctx) { return stub->RecognizeScan(ctx, req, resp); });
    EXPECT_TRUE(st.ok()) << st.error_message();
    return st.ok();
  }

  // The classes of `server`, over a channel of its own.
  static grpc::Status ListClasses(const ServerProcess& server, v1::ListClassesResponse* list) {
    return ListClasses(v1::Models::NewStub(server.Channel()).get(), list);
  }
  static grpc::Status Recognize(v1::Recognition::Stub* stub, const Scan& scan,
                                v1::RecognizeScanResponse* resp) {
    v1::RecognizeScanRequest req;
    ScanToProto(scan, req.mutable_scan());
    return Call([&](grpc::ClientContext* ctx) { return stub->RecognizeScan(ctx, req, resp); });
  }

  // The person detection nearest the truth; fails the test when there is none.
  static void ExpectPersonFound(const v1::RecognizeScanResponse& resp, const TestScene& truth,
                                int64_t version) {
    bool found = false;
    for (const auto& d : resp.detections()) {
      if (d.class_name() != "person") continue;
      const Eigen::Vector3d c(d.centroid().x(), d.centroid().y(), d.centroid().z());
      if ((c - truth.person_centroid).norm() < 0.3) {
        found = true;
        EXPECT_EQ(d.model_version(), version);
        EXPECT_GT(d.num_points(), 100);
        EXPECT_GT(d.extent().z(), 1.0);  // a standing person is > 1 m tall
        EXPECT_GE(d.score(), d.threshold());
      }
    }
    EXPECT_TRUE(found) << "no person detection near " << truth.person_centroid.transpose()
                       << " among " << resp.detections_size() << " detections";
  }
};

TEST_F(ServerE2eTest, RegisterTrainRecogniseRestartRecognise) {
  const std::string store = TempStore("flow.db");
  TestScene scene = MakeTestScene(3);
  v1::RecognizeScanResponse before_restart;
  int accepted = 0;
  {
    ServerProcess server(store, {"--no-seed-class"});
    ASSERT_TRUE(server.ok()) << server.log();
    std::unique_ptr<v1::Models::Stub> models;
    std::unique_ptr<v1::Recognition::Stub> recognition;
    Connect(server, &models, &recognition);

    // Health (grpc.health.v1) answers SERVING.
    auto health = grpc::health::v1::Health::NewStub(server.Channel());
    grpc::health::v1::HealthCheckResponse hr;
    ASSERT_TRUE(Call([&](grpc::ClientContext* ctx) {
                  return health->Check(ctx, grpc::health::v1::HealthCheckRequest(), &hr);
                }).ok());
    EXPECT_EQ(hr.status(), grpc::health::v1::HealthCheckResponse::SERVING);

    v1::CreateClassRequest create;
    create.set_name("person");
    v1::ClassInfo info;
    ASSERT_TRUE(Call([&](grpc::ClientContext* ctx) {
                  return models->CreateClass(ctx, create, &info);
                }).ok());
    EXPECT_EQ(info.active_version(), 0);

    // Training scans with the person marked by point indices, one per call. A scan in
    // which the person is not segmented as one contour has no positive and is refused
    // (INVALID_ARGUMENT naming examples[0]) without storing anything.
    Result<std::vector<DemoTrainingScan>> scans = MakeDemoTrainingScans(30, /*seed=*/5);
    ASSERT_TRUE(scans.ok()) << scans.status().ToString();
    int positives = 0;
    for (size_t i = 0; i < scans->size(); ++i) {
      v1::AddExamplesRequest add;
      add.set_class_name("person");
      v1::ScanExample* ex = add.add_examples()->mutable_scan();
      ScanToProto((*scans)[i].scan, ex->mutable_scan());
      for (int k = 0; k < (*scans)[i].scan.size(); ++k) {
        if ((*scans)[i].marked[k]) ex->mutable_indices()->add_indices(k);
      }
      v1::AddExamplesResponse added;
      grpc::Status s =
          Call([&](grpc::ClientContext* ctx) { return models->AddExamples(ctx, add, &added); });
      if (!s.ok()) {
        EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
        EXPECT_NE(s.error_message().find("examples[0]"), std::string::npos) << s.error_message();
        continue;
      }
      EXPECT_EQ(added.example_ids_size(), 1);
      EXPECT_GE(added.positive_contours(), 1);
      positives += added.positive_contours();
      ++accepted;
    }
    EXPECT_GE(accepted, 20) << "most demo scans segment the person as one contour";

    v1::TrainResult result;
    int progress = 0;
    grpc::Status trained = Train(models.get(), "person", &result, &progress);
    ASSERT_TRUE(trained.ok()) << trained.error_message();
    EXPECT_EQ(result.model_version(), 1);
    EXPECT_GT(result.cv_auc(), 0.9);
    EXPECT_GT(progress, 2);  // progress is reported, not just the result
    // By default every descriptor, in the paper's order c1..c6, combined by c7.
    ASSERT_EQ(result.models_size(), 6);
    const char* names[] = {"geometric_hu",     "zernike", "eigen_css",
                           "border_signature", "art",     "orthogonal_art"};
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(result.models(i).descriptor_name(), names[i]);
      // Each stored positive and its mirror (the server's default augmentation).
      EXPECT_EQ(result.models(i).positives(), 2 * positives) << names[i];
    }

    ASSERT_TRUE(Recognize(recognition.get(), scene.scan, &before_restart).ok());
    ExpectPersonFound(before_restart, scene, 1);
    // Every stage reports its time.
    std::set<std::string> stages;
    for (const auto& t : before_restart.timings()) stages.insert(t.stage());
    for (const char* s : {"labelling", "rendering", "binarisation", "opening", "contours",
                          "features", "classification"}) {
      EXPECT_TRUE(stages.count(s)) << s;
    }

    // The same scan streamed in chunks gives the same answer.
    v1::RecognizeScanRequest req;
    ScanToProto(scene.scan, req.mutable_scan());
    v1::RecognizeScanResponse streamed;
    grpc::ClientContext ctx;
    auto writer = recognition->RecognizeScanStream(&ctx, &streamed);
    const std::string data = req.scan().data();
    v1::RecognizeScanChunk first;
    *first.mutable_scan() = req.scan();
    first.mutable_scan()->set_data(data.substr(0, 100000));
    ASSERT_TRUE(writer->Write(first));
    for (size_t off = 100000; off < data.size(); off += 100000) {
      v1::RecognizeScanChunk more;
      more.mutable_scan()->set_data(data.substr(off, 100000));
      ASSERT_TRUE(writer->Write(more));
    }
    writer->WritesDone();
    ASSERT_TRUE(writer->Finish().ok());
    ASSERT_EQ(streamed.detections_size(), before_restart.detections_size());
    for (int i = 0; i < streamed.detections_size(); ++i) {
      EXPECT_DOUBLE_EQ(streamed.detections(i).score(), before_restart.detections(i).score());
    }
    // A later chunk carries only bytes: options or a header field there are refused,
    // named, rather than ignored.
    auto stream_with_second = [&](const v1::RecognizeScanChunk& second) {
      grpc::ClientContext c;
      v1::RecognizeScanResponse r;
      auto w = recognition->RecognizeScanStream(&c, &r);
      w->Write(first);
      w->Write(second);
      w->WritesDone();
      return w->Finish();
    };
    v1::RecognizeScanChunk with_options;
    with_options.mutable_scan()->set_data(data.substr(100000, 100000));
    with_options.mutable_options()->set_min_margin(0.5);
    const grpc::Status options_refused = stream_with_second(with_options);
    EXPECT_EQ(options_refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(options_refused.error_message().find("chunk[1].options"), std::string::npos)
        << options_refused.error_message();
    v1::RecognizeScanChunk with_header;
    with_header.mutable_scan()->set_data(data.substr(100000, 100000));
    with_header.mutable_scan()->set_point_step(12);
    const grpc::Status header_refused = stream_with_second(with_header);
    EXPECT_EQ(header_refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(header_refused.error_message().find("chunk[1].scan.point_step"), std::string::npos)
        << header_refused.error_message();
    EXPECT_EQ(server.Stop(), 0) << "graceful shutdown on SIGTERM exits 0\n" << server.log();
  }
  {
    ServerProcess server(store, {"--no-seed-class"});
    ASSERT_TRUE(server.ok()) << server.log();
    std::unique_ptr<v1::Models::Stub> models;
    std::unique_ptr<v1::Recognition::Stub> recognition;
    Connect(server, &models, &recognition);
    v1::RecognizeScanResponse after;
    ASSERT_TRUE(Recognize(recognition.get(), scene.scan, &after).ok());
    ExpectPersonFound(after, scene, 1);
    ASSERT_EQ(after.detections_size(), before_restart.detections_size());
    for (int i = 0; i < after.detections_size(); ++i) {
      EXPECT_NEAR(after.detections(i).score(), before_restart.detections(i).score(), 1e-9);
    }
    v1::GetClassRequest get;
    get.set_name("person");
    v1::ClassInfo info;
    ASSERT_TRUE(
        Call([&](grpc::ClientContext* ctx) { return models->GetClass(ctx, get, &info); }).ok());
    EXPECT_EQ(info.active_version(), 1);
    EXPECT_EQ(info.num_examples(), accepted);
  }
}

// Each bad input gets the right code and a message naming the field; nothing stored
// changes and the server keeps serving.
// `silhouette examples add --indices` takes indices in the scan file's own point order.
// The same marking on the same scan stored top row first (as tilting scanners and
// cameras write them; the reader reverses the rows) gives the same contours.
TEST_F(ServerE2eTest, CliIndicesAreInTheFilesPointOrder) {
  ServerProcess server(TempStore("cli_indices.db"), {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  const std::string cli = "--server 127.0.0.1:" + std::to_string(server.port()) + " --json ";
  ASSERT_EQ(testing::RunBuiltBinary("silhouette", cli + "class create person").exit_code, 0);
  const std::filesystem::path dir = TempStore("cli_indices");
  std::filesystem::create_directories(dir);
  auto write_indices = [](const std::string& path, const std::vector<int>& indices) {
    std::ofstream out(path);
    for (int i : indices) out << i << "\n";
  };
  Result<std::vector<DemoTrainingScan>> scans = MakeDemoTrainingScans(8, /*seed=*/5);
  ASSERT_TRUE(scans.ok()) << scans.status().ToString();
  int compared = 0;
  for (size_t i = 0; i < scans->size() && compared < 2; ++i) {
    const Scan& up = (*scans)[i].scan;
    Scan top_first = up;
    std::vector<int> up_marks, top_marks;
    for (int r = 0; r < up.height; ++r) {
      for (int c = 0; c < up.width; ++c) {
        const int from = up.Index(r, c), to = up.Index(up.height - 1 - r, c);
        top_first.points[to] = up.points[from];
        top_first.valid[to] = up.valid[from];
        if ((*scans)[i].marked[from]) {
          up_marks.push_back(from);
          top_marks.push_back(to);
        }
      }
    }
    const std::string base = (dir / ("scan" + std::to_string(i))).string();
    ASSERT_TRUE(WritePcdBinary(up, base + "_up.pcd").ok());
    ASSERT_TRUE(WritePcdBinary(top_first, base + "_top.pcd").ok());
    write_indices(base + "_up.indices", up_marks);
    write_indices(base + "_top.indices", top_marks);
    const testing::BinaryRun as_stored =
        testing::RunBuiltBinary("silhouette", cli + "examples add person " + base +
                                                  "_up.pcd --indices " + base + "_up.indices");
    // A scan whose person is not segmented as one contour is refused either way.
    if (as_stored.exit_code != 0) continue;
    const testing::BinaryRun reversed =
        testing::RunBuiltBinary("silhouette", cli + "examples add person " + base +
                                                  "_top.pcd --indices " + base + "_top.indices");
    EXPECT_EQ(reversed.exit_code, 0) << reversed.out;
    EXPECT_EQ(reversed.out, as_stored.out);
    EXPECT_NE(as_stored.out.find("\"refused\": 0"), std::string::npos) << as_stored.out;
    ++compared;
  }
  EXPECT_EQ(compared, 2) << "most demo scans segment the person as one contour";
  // An index that is not a point of the file is the client's own clear error.
  const Scan& first = (*scans)[0].scan;
  write_indices((dir / "bad.indices").string(), {0, first.size()});
  const testing::BinaryRun bad =
      testing::RunBuiltBinary("silhouette",
                              cli + "examples add person " + (dir / "scan0_up.pcd").string() +
                                  " --indices " + (dir / "bad.indices").string(),
                              /*merge_stderr=*/true);
  EXPECT_EQ(bad.exit_code, 1) << bad.out;
  EXPECT_NE(bad.out.find("bad.indices: index " + std::to_string(first.size()) +
                         " is not a point of the scan file"),
            std::string::npos)
      << bad.out;
  // So is a box that is not six numbers: a local error, never a crash of the client.
  for (const char* box : {"1,2", "1,2,3,4,5,x", "1,2,3,4,5,6,"}) {
    const testing::BinaryRun bad_box = testing::RunBuiltBinary(
        "silhouette",
        cli + "examples add person " + (dir / "scan0_up.pcd").string() + " --box " + box,
        /*merge_stderr=*/true);
    EXPECT_EQ(bad_box.exit_code, 1) << box << ": " << bad_box.out;
    EXPECT_NE(bad_box.out.find("--box: expects 6 comma-separated numbers"), std::string::npos)
        << bad_box.out;
  }
}

TEST_F(ServerE2eTest, BadInputsGetClearErrorsAndChangeNothing) {
  const std::string store = TempStore("bad.db");
  ServerProcess server(store, {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  std::unique_ptr<v1::Models::Stub> models;
  std::unique_ptr<v1::Recognition::Stub> recognition;
  Connect(server, &models, &recognition);

  v1::CreateClassRequest create;
  create.set_name("thing");
  v1::ClassInfo info;
  ASSERT_TRUE(
      Call([&](grpc::ClientContext* ctx) { return models->CreateClass(ctx, create, &info); }).ok());

  TestScene scene = MakeTestScene(1);
  v1::RecognizeScanRequest good;
  ScanToProto(scene.scan, good.mutable_scan());

  struct Case {
    std::string name;
    std::function<void(v1::RecognizeScanRequest&)> mutate;
    grpc::StatusCode code;
    std::string message_part;
  };
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Case> cases = {
      {"empty scan", [](auto& r) { r.mutable_scan()->Clear(); }, grpc::StatusCode::INVALID_ARGUMENT,
       "scan.width"},
      {"all NaN",
       [&](auto& r) {
         std::string d = r.scan().data();
         for (size_t i = 0; i + 4 <= d.size(); i += 4) std::memcpy(&d[i], &nan, 4);
         r.mutable_scan()->set_data(d);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "no valid point"},
      {"infinite point",
       [&](auto& r) {
         std::string d = r.scan().data();
         std::memcpy(&d[12 * 1000], &inf, 4);
         r.mutable_scan()->set_data(d);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "infinite"},
      {"absurd point",
       [&](auto& r) {
         std::string d = r.scan().data();
         const float far = 1e7f;
         std::memcpy(&d[12 * 1000], &far, 4);
         r.mutable_scan()->set_data(d);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "scan.data"},
      {"size mismatch", [](auto& r) { r.mutable_scan()->set_width(r.scan().width() + 1); },
       grpc::StatusCode::INVALID_ARGUMENT, "scan.row_step"},
      {"truncated data",
       [](auto& r) {
         r.mutable_scan()->set_data(r.scan().data().substr(0, r.scan().data().size() - 12));
       },
       grpc::StatusCode::INVALID_ARGUMENT, "scan.data"},
      {"no z field", [](auto& r) { r.mutable_scan()->mutable_fields()->RemoveLast(); },
       grpc::StatusCode::INVALID_ARGUMENT, "scan.fields"},
      {"unknown class", [](auto& r) { r.mutable_options()->add_classes("unicorn"); },
       grpc::StatusCode::NOT_FOUND, "unicorn"},
      {"untrained class", [](auto& r) { r.mutable_options()->add_classes("thing"); },
       grpc::StatusCode::FAILED_PRECONDITION, "options.classes[0]"},
      {"unknown descriptor", [](auto& r) { r.mutable_options()->add_descriptors("fourier"); },
       grpc::StatusCode::INVALID_ARGUMENT, "options.descriptors[0]"},
      {"bad view",
       [](auto& r) { r.mutable_options()->add_views()->mutable_orientation()->set_x(3); },
       grpc::StatusCode::INVALID_ARGUMENT, "options.views[0]"},
  };
  for (const Case& c : cases) {
    v1::RecognizeScanRequest req = good;
    c.mutate(req);
    v1::RecognizeScanResponse resp;
    grpc::Status s =
        Call([&](grpc::ClientContext* ctx) { return recognition->RecognizeScan(ctx, req, &resp); });
    EXPECT_EQ(s.error_code(), c.code) << c.name << ": " << s.error_message();
    EXPECT_NE(s.error_message().find(c.message_part), std::string::npos)
        << c.name << ": message '" << s.error_message() << "' should mention '" << c.message_part
        << "'";
  }

  // Class administration errors.
  grpc::Status s =
      Call([&](grpc::ClientContext* ctx) { return models->CreateClass(ctx, create, &info); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::ALREADY_EXISTS) << s.error_message();
  v1::CreateClassRequest empty_name;
  s = Call([&](grpc::ClientContext* ctx) { return models->CreateClass(ctx, empty_name, &info); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  v1::DeleteClassRequest del;
  del.set_name("unicorn");
  v1::DeleteClassResponse del_resp;
  s = Call([&](grpc::ClientContext* ctx) { return models->DeleteClass(ctx, del, &del_resp); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  v1::GetClassRequest get;
  get.set_name("unicorn");
  s = Call([&](grpc::ClientContext* ctx) { return models->GetClass(ctx, get, &info); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);

  // Training with no examples.
  v1::TrainResult result;
  s = Train(models.get(), "thing", &result);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
  s = Train(models.get(), "unicorn", &result);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND) << s.error_message();

  // Examples: unknown class, no marking, out-of-range index, a marking that hits nothing.
  v1::AddExamplesRequest add;
  add.set_class_name("unicorn");
  ScanToProto(scene.scan, add.add_examples()->mutable_scan()->mutable_scan());
  add.mutable_examples(0)->mutable_scan()->mutable_indices()->add_indices(5);
  v1::AddExamplesResponse added;
  s = Call([&](grpc::ClientContext* ctx) { return models->AddExamples(ctx, add, &added); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND) << s.error_message();
  add.set_class_name("thing");
  add.mutable_examples(0)->mutable_scan()->clear_indices();
  s = Call([&](grpc::ClientContext* ctx) { return models->AddExamples(ctx, add, &added); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("examples[0].scan"), std::string::npos) << s.error_message();
  add.mutable_examples(0)->mutable_scan()->mutable_indices()->add_indices(1 << 30);
  s = Call([&](grpc::ClientContext* ctx) { return models->AddExamples(ctx, add, &added); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("examples[0].scan.indices"), std::string::npos)
      << s.error_message();
  v1::Box3* box = add.mutable_examples(0)->mutable_scan()->mutable_box();
  box->mutable_min()->set_x(50);
  box->mutable_min()->set_y(50);
  box->mutable_min()->set_z(50);
  box->mutable_max()->set_x(51);
  box->mutable_max()->set_y(51);
  box->mutable_max()->set_z(51);
  s = Call([&](grpc::ClientContext* ctx) { return models->AddExamples(ctx, add, &added); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  v1::AddExamplesRequest bad_png;
  bad_png.set_class_name("thing");
  bad_png.add_examples()->mutable_silhouette()->mutable_image()->set_png("not a png");
  s = Call([&](grpc::ClientContext* ctx) { return models->AddExamples(ctx, bad_png, &added); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("examples[0].silhouette.image.png"), std::string::npos)
      << s.error_message();

  // Nothing was stored by any of the refused calls, and the server still serves.
  v1::ListClassesResponse list;
  ASSERT_TRUE(ListClasses(models.get(), &list).ok());
  ASSERT_EQ(list.classes_size(), 1);
  EXPECT_EQ(list.classes(0).name(), "thing");
  EXPECT_EQ(list.classes(0).num_examples(), 0);
  v1::RecognizeScanResponse resp;
  EXPECT_TRUE(Recognize(recognition.get(), scene.scan, &resp).ok());
  EXPECT_GT(resp.contours_considered(), 0);
}

// A fresh server imports the shipped person model and recognises the sample scan with it.
TEST_F(ServerE2eTest, FirstStartImportsTheShippedPersonModelThatFindsTheSample) {
  const std::string sample = std::string(SILHOUETTE_SOURCE_DIR) + "/samples/person_scene.pcd";
  ASSERT_TRUE(std::filesystem::exists(sample)) << sample;
  const std::string store = TempStore("demo.db");
  ServerProcess server(store, {});
  ASSERT_TRUE(server.ok()) << server.log();
  std::unique_ptr<v1::Models::Stub> models;
  std::unique_ptr<v1::Recognition::Stub> recognition;
  Connect(server, &models, &recognition);
  v1::ListClassesResponse list;
  ASSERT_TRUE(ListClasses(models.get(), &list).ok());
  ASSERT_EQ(list.classes_size(), 1);
  EXPECT_EQ(list.classes(0).name(), "person");
  EXPECT_EQ(list.classes(0).active_version(), 1);

  Result<Scan> scan = ReadScanFile(sample);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  v1::RecognizeScanResponse resp;
  ASSERT_TRUE(Recognize(recognition.get(), *scan, &resp).ok());
  int persons = 0;
  for (const auto& d : resp.detections()) persons += d.class_name() == "person";
  EXPECT_EQ(persons, 1) << resp.DebugString().substr(0, 2000);
}

// The sample room's walls (19 % of its points) are labelled and left out of the range
// image by default; --no-wall-labels draws them as objects again.
TEST_F(ServerE2eTest, NoWallLabelsDrawsTheWallsAsObjects) {
  const auto drawn_pixels = [&](const std::vector<std::string>& args, const char* store) {
    v1::RecognizeScanResponse resp;
    if (!RecognizeSampleWith(args, TempStore(store), true, &resp) || resp.views_size() == 0) {
      return -1;
    }
    const std::string& png = resp.views(0).range_image().png();
    const cv::Mat gray =
        cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_GRAYSCALE);
    EXPECT_FALSE(gray.empty());
    return gray.empty() ? -1 : cv::countNonZero(gray);
  };
  const int with_walls_removed = drawn_pixels({}, "walls_removed.db");
  const int with_walls_drawn = drawn_pixels({"--no-wall-labels"}, "walls_drawn.db");
  std::printf("range image pixels drawn: %d with the wall labels, %d without\n", with_walls_removed,
              with_walls_drawn);
  ASSERT_GT(with_walls_removed, 1000);
  EXPECT_GT(with_walls_drawn, with_walls_removed + with_walls_removed / 5)
      << with_walls_drawn << " vs " << with_walls_removed << " pixels";
}

// --min-contour-area-px reaches the segmentation: a least area larger than any range
// image leaves no candidate, a small one more than the default.
TEST_F(ServerE2eTest, MinContourAreaSetsWhichContoursAreCandidates) {
  const auto considered = [&](const std::vector<std::string>& args, const char* store) {
    v1::RecognizeScanResponse resp;
    return RecognizeSampleWith(args, TempStore(store), false, &resp)
               ? static_cast<int>(resp.contours_considered())
               : -1;
  };
  const int by_default = considered({}, "area_default.db");
  const int small = considered({"--min-contour-area-px=20"}, "area_small.db");
  const int huge = considered({"--min-contour-area-px=100000"}, "area_huge.db");
  std::printf("contours considered: %d by default, %d at 20 px, %d at 100000 px\n", by_default,
              small, huge);
  ASSERT_GT(by_default, 0);
  EXPECT_GT(small, by_default);
  EXPECT_EQ(huge, 0);
}

// The seed class file is left exactly as it was, with no SQLite side files beside it.
// (That the server needs no write access to it, as in the container image's
// /usr/local/share, is checked by deploy/container-check.sh: this test runs as whoever
// runs the suite, often root, for whom no file is read-only.)
TEST_F(ServerE2eTest, FirstStartLeavesTheSeedClassFileUntouched) {
  const std::filesystem::path seed = TempStore("seed.class");
  std::filesystem::copy_file(std::string(SILHOUETTE_SOURCE_DIR) + "/models/person.class", seed);
  auto bytes = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string before = bytes(seed);
  const auto mtime = std::filesystem::last_write_time(seed);
  {
    ServerProcess server(TempStore("seeded.db"), {"--seed-class", seed.string()});
    ASSERT_TRUE(server.ok()) << server.log();
    v1::ListClassesResponse list;
    ASSERT_TRUE(ListClasses(server, &list).ok());
    ASSERT_EQ(list.classes_size(), 1) << server.log();
    for (const char* side : {"-wal", "-shm", "-journal"}) {
      EXPECT_FALSE(std::filesystem::exists(seed.string() + side)) << side;
    }
  }
  EXPECT_EQ(std::filesystem::last_write_time(seed), mtime);
  EXPECT_TRUE(bytes(seed) == before) << "the seed class file was changed";
}

// A seed class file that is missing costs the first start its class, not the service:
// the server serves an empty store and says why in its log.
TEST_F(ServerE2eTest, MissingSeedClassFileLeavesAnEmptyStoreThatServes) {
  const std::string missing = TempStore("no_such.class");
  ServerProcess server(TempStore("unseeded.db"), {"--seed-class", missing});
  ASSERT_TRUE(server.ok()) << server.log();
  v1::ListClassesResponse list;
  ASSERT_TRUE(ListClasses(server, &list).ok());
  EXPECT_EQ(list.classes_size(), 0);
  EXPECT_NE(server.log().find("seed_class_failed"), std::string::npos) << server.log();
  EXPECT_NE(server.log().find("does not exist"), std::string::npos) << server.log();
}

}  // namespace
}  // namespace silhouette
