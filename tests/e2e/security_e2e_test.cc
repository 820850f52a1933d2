// The server binary's exposure end to end: bearer tokens and scopes, TLS and
// mutual TLS with certificates made in the test (openssl), the concurrency limit, the
// default deadline, and the per-upload example limit. Each refusal is checked to store
// nothing.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/testing/built_binary.h"

namespace silhouette {
namespace {

using testing::ServerProcess;
namespace fs = std::filesystem;

const std::string kAdminToken = "admin-token-0123456789abcdef";
const std::string kRobotToken = "robot-token-0123456789abcdef";

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class SecurityE2eTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("silhouette_security_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tokens.txt") << "# test tokens\n"
                                       << kAdminToken << " admin\n"
                                       << kRobotToken << " recognize\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A CA, a server certificate for localhost / 127.0.0.1 and a client certificate,
  // all signed by the CA (EC P-256 keys: quick to make).
  void MakeCertificates() {
    const std::string d = dir_.string();
    const std::string key = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
    std::ofstream(dir_ / "san.ext") << "subjectAltName=DNS:localhost,IP:127.0.0.1\n";
    const std::string script =
        "cd '" + d + "' && openssl req -x509 " + key +
        " -keyout ca.key -out ca.pem -days 2 -subj /CN=silhouette-test-ca && openssl req " + key +
        " -keyout server.key -out server.csr -subj /CN=localhost && openssl x509 -req -in "
        "server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -out server.pem -days 2 -extfile "
        "san.ext && openssl req " +
        key +
        " -keyout client.key -out client.csr -subj /CN=robot && openssl x509 -req -in "
        "client.csr -CA ca.pem -CAkey ca.key -CAcreateserial -out client.pem -days 2";
    ASSERT_EQ(std::system((script + " > openssl.log 2>&1").c_str()), 0)
        << Read(dir_ / "openssl.log");
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Makes the certificates, and the server flags for tokens with TLS (mutual: client
  // certificates from the test CA required).
  std::vector<std::string> TlsServerFlags(bool mutual) {
    MakeCertificates();
    std::vector<std::string> flags = {"--no-seed-class",  "--tokens-file",    Path("tokens.txt"),
                                      "--tls-cert",      Path("server.pem"), "--tls-key",
                                      Path("server.key")};
    if (mutual) flags.insert(flags.end(), {"--tls-client-ca", Path("ca.pem")});
    return flags;
  }

  std::shared_ptr<grpc::Channel> TlsChannel(const ServerProcess& server, bool client_cert) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = Read(dir_ / "ca.pem");
    if (client_cert) {
      ssl.pem_cert_chain = Read(dir_ / "client.pem");
      ssl.pem_private_key = Read(dir_ / "client.key");
    }
    return grpc::CreateChannel("localhost:" + std::to_string(server.port()),
                               grpc::SslCredentials(ssl));
  }

  fs::path dir_;
};

// A call context with a deadline and, when given, the bearer token.
std::unique_ptr<grpc::ClientContext> Call(const std::string& token = "") {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
  return ctx;
}

grpc::Status ListClasses(v1::Models::Stub& models, const std::string& token,
                         v1::ListClassesResponse* out) {
  v1::ListClassesRequest req;
  return models.ListClasses(Call(token).get(), req, out);
}

TEST_F(SecurityE2eTest, TokensAndScopesAreCheckedAndRefusedCallsStoreNothing) {
  ServerProcess server((dir_ / "store.db").string(),
                       {"--no-seed-class", "--tokens-file", Path("tokens.txt")});
  ASSERT_TRUE(server.ok()) << server.log();
  auto models = v1::Models::NewStub(server.Channel());
  v1::ListClassesResponse list;

  grpc::Status s = ListClasses(*models, "", &list);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << s.error_message();
  EXPECT_NE(s.error_message().find("Bearer"), std::string::npos) << s.error_message();
  s = ListClasses(*models, "not-a-known-token-at-all", &list);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << s.error_message();
  ASSERT_TRUE(ListClasses(*models, kRobotToken, &list).ok());
  EXPECT_EQ(list.classes_size(), 0);

  // The recognize scope may not change the models; nothing is stored.
  v1::CreateClassRequest create;
  create.set_name("chair");
  v1::ClassInfo info;
  s = models->CreateClass(Call(kRobotToken).get(), create, &info);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED) << s.error_message();
  EXPECT_NE(s.error_message().find("admin"), std::string::npos) << s.error_message();
  ASSERT_TRUE(ListClasses(*models, kAdminToken, &list).ok());
  EXPECT_EQ(list.classes_size(), 0);

  ASSERT_TRUE(models->CreateClass(Call(kAdminToken).get(), create, &info).ok());
  v1::AddStereoExamplesRequest add;
  add.set_class_name("chair");
  add.add_examples();
  v1::AddStereoExamplesResponse added;
  s = models->AddStereoExamples(Call(kRobotToken).get(), add, &added);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED) << s.error_message();
  v1::DeleteClassRequest del;
  del.set_name("chair");
  v1::DeleteClassResponse deleted;
  s = models->DeleteClass(Call(kRobotToken).get(), del, &deleted);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED) << s.error_message();
  v1::GetClassRequest get;
  get.set_name("chair");
  ASSERT_TRUE(models->GetClass(Call(kRobotToken).get(), get, &info).ok());
  EXPECT_EQ(info.num_stereo_examples(), 0);
  EXPECT_EQ(info.num_examples(), 0);

  // Health stays open for probes.
  auto health = grpc::health::v1::Health::NewStub(server.Channel());
  grpc::health::v1::HealthCheckRequest hreq;
  grpc::health::v1::HealthCheckResponse hresp;
  EXPECT_TRUE(health->Check(Call().get(), hreq, &hresp).ok());
}

TEST_F(SecurityE2eTest, WithoutTokensTheServerSaysItListensOnLoopbackOnly) {
  ServerProcess server((dir_ / "store.db").string(), {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  EXPECT_NE(server.log().find("\"event\":\"no_authentication\""), std::string::npos)
      << server.log();
  EXPECT_NE(server.log().find("loopback only"), std::string::npos) << server.log();
  auto models = v1::Models::NewStub(server.Channel());
  v1::ListClassesResponse list;
  EXPECT_TRUE(ListClasses(*models, "", &list).ok());
}

TEST_F(SecurityE2eTest, TlsServesTlsClientsAndRefusesPlaintext) {
  ServerProcess server((dir_ / "store.db").string(), TlsServerFlags(/*mutual=*/false));
  ASSERT_TRUE(server.ok()) << server.log();
  EXPECT_NE(server.log().find("\"tls\":\"tls\""), std::string::npos) << server.log();
  v1::ListClassesResponse list;
  auto tls = v1::Models::NewStub(TlsChannel(server, false));
  grpc::Status s = ListClasses(*tls, kRobotToken, &list);
  EXPECT_TRUE(s.ok()) << s.error_message();
  auto plain = v1::Models::NewStub(server.Channel());
  s = ListClasses(*plain, kRobotToken, &list);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << s.error_message();
}

TEST_F(SecurityE2eTest, MutualTlsRequiresAClientCertificateFromTheCa) {
  ServerProcess server((dir_ / "store.db").string(), TlsServerFlags(/*mutual=*/true));
  ASSERT_TRUE(server.ok()) << server.log();
  EXPECT_NE(server.log().find("\"tls\":\"mutual\""), std::string::npos) << server.log();
  v1::ListClassesResponse list;
  auto with_cert = v1::Models::NewStub(TlsChannel(server, true));
  grpc::Status s = ListClasses(*with_cert, kRobotToken, &list);
  EXPECT_TRUE(s.ok()) << s.error_message();
  auto without = v1::Models::NewStub(TlsChannel(server, false));
  s = ListClasses(*without, kRobotToken, &list);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << s.error_message();
}

// The CLI's matching flags: --tls-ca, --tls-cert / --tls-key and --token (or
// $SILHOUETTE_TOKEN); exit code 2 + the gRPC code on a refusal.
TEST_F(SecurityE2eTest, CliConnectsWithTlsClientCertificateAndToken) {
  ServerProcess server((dir_ / "store.db").string(), TlsServerFlags(/*mutual=*/true));
  ASSERT_TRUE(server.ok()) << server.log();
  const std::string tls = "--server localhost:" + std::to_string(server.port()) + " --tls-ca '" +
                          Path("ca.pem") + "' --tls-cert '" + Path("client.pem") + "' --tls-key '" +
                          Path("client.key") + "'";
  testing::BinaryRun run = testing::RunBuiltBinary(
      "silhouette", tls + " --token " + kAdminToken + " class create cup", true);
  EXPECT_EQ(run.exit_code, 0) << run.out;
  run = testing::RunBuiltBinary("silhouette", tls + " class list", true);
  EXPECT_EQ(run.exit_code, 2 + static_cast<int>(grpc::StatusCode::UNAUTHENTICATED)) << run.out;
  EXPECT_NE(run.out.find("UNAUTHENTICATED"), std::string::npos) << run.out;
  run = testing::RunBuiltBinary(
      "silhouette", "--server localhost:" + std::to_string(server.port()) + " class list", true);
  EXPECT_NE(run.exit_code, 0) << run.out;  // plaintext to a TLS port
  run = testing::RunBuiltBinary("silhouette", tls + " --token " + kRobotToken + " class delete cup",
                                true);
  EXPECT_EQ(run.exit_code, 2 + static_cast<int>(grpc::StatusCode::PERMISSION_DENIED)) << run.out;
  ::setenv("SILHOUETTE_TOKEN", kRobotToken.c_str(), 1);  // the child inherits it
  run = testing::RunBuiltBinary("silhouette", tls + " class list", true);
  ::unsetenv("SILHOUETTE_TOKEN");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("cup"), std::string::npos) << run.out;
}

TEST_F(SecurityE2eTest, BusyServerRefusesAtOnceAndForgottenStreamsEndAtTheDefaultDeadline) {
  ServerProcess server((dir_ / "store.db").string(), {"--no-seed-class", "--max-concurrent-requests",
                                                      "1", "--default-deadline-s", "2"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto recognition = v1::Recognition::NewStub(server.Channel());
  auto models = v1::Models::NewStub(server.Channel());

  // A client opens a scan stream without a deadline and never finishes it.
  grpc::ClientContext stream_ctx;
  v1::RecognizeScanResponse stream_resp;
  std::unique_ptr<grpc::ClientWriter<v1::RecognizeScanChunk>> writer =
      recognition->RecognizeScanStream(&stream_ctx, &stream_resp);
  v1::RecognizeScanChunk chunk;
  chunk.mutable_scan()->set_width(4);
  ASSERT_TRUE(writer->Write(chunk));

  // While it holds the only slot, another call is refused at once (polled: the stream's
  // call may not have reached the server yet).
  grpc::Status busy;
  v1::ListClassesResponse list;
  for (int i = 0; i < 100 && busy.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED; ++i) {
    busy = ListClasses(*models, "", &list);
    if (busy.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  EXPECT_EQ(busy.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << busy.error_message();
  EXPECT_NE(busy.error_message().find("--max-concurrent-requests"), std::string::npos);

  // The server ends the forgotten stream at its default deadline (bounded here, so a
  // broken deadline fails the test instead of hanging it).
  std::future<grpc::Status> finished =
      std::async(std::launch::async, [&]() { return writer->Finish(); });
  if (finished.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
    stream_ctx.TryCancel();
    ADD_FAILURE() << "the stream was not ended by the server's default deadline";
  }
  const grpc::Status ended = finished.get();
  EXPECT_EQ(ended.error_code(), grpc::StatusCode::CANCELLED) << ended.error_message();

  // The slot is free again.
  grpc::Status after;
  for (int i = 0; i < 100 && !after.ok(); ++i) {
    after = ListClasses(*models, "", &list);
    if (!after.ok()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(after.ok()) << after.error_message();
}

TEST_F(SecurityE2eTest, TooManyExamplesInOneUploadAreRefusedBeforeAnyIsStored) {
  ServerProcess server((dir_ / "store.db").string(),
                       {"--no-seed-class", "--max-examples-per-upload", "2"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto models = v1::Models::NewStub(server.Channel());
  v1::CreateClassRequest create;
  create.set_name("cup");
  v1::ClassInfo info;
  ASSERT_TRUE(models->CreateClass(Call().get(), create, &info).ok());
  v1::AddExamplesRequest add;
  add.set_class_name("cup");
  for (int i = 0; i < 3; ++i) add.add_examples();
  v1::AddExamplesResponse added;
  grpc::Status s = models->AddExamples(Call().get(), add, &added);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
  EXPECT_NE(s.error_message().find("at most 2"), std::string::npos) << s.error_message();
  v1::AddStereoExamplesRequest stereo;
  stereo.set_class_name("cup");
  for (int i = 0; i < 3; ++i) stereo.add_examples();
  v1::AddStereoExamplesResponse stereo_added;
  s = models->AddStereoExamples(Call().get(), stereo, &stereo_added);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
  v1::GetClassRequest get;
  get.set_name("cup");
  ASSERT_TRUE(models->GetClass(Call().get(), get, &info).ok());
  EXPECT_EQ(info.num_examples(), 0);
  EXPECT_EQ(info.num_stereo_examples(), 0);
}

}  // namespace
}  // namespace silhouette
