// The pure parts of the server's exposure: the tokens file, the loopback
// rule, and the TLS flag checks.
#include <gtest/gtest.h>

#include "server/grpc/server_security.h"
#include "server/grpc/token_table.h"

namespace silhouette {
namespace {

const std::string kA = "aaaaaaaaaaaaaaaa-admin", kR = "rrrrrrrrrrrrrrrr-robot";

TEST(TokenTableTest, ParsesScopesCommentsAndBlankLines) {
  Result<TokenTable> t =
      TokenTable::Parse("# operators\n" + kA + " admin   # full access\n\n" + kR + " recognize\n");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->size(), 2u);
  EXPECT_TRUE(t->Grants(kA, Scope::kAdmin));
  EXPECT_TRUE(t->Grants(kA, Scope::kRecognize));  // admin includes recognize
  EXPECT_TRUE(t->Grants(kR, Scope::kRecognize));
  EXPECT_FALSE(t->Grants(kR, Scope::kAdmin));
  EXPECT_TRUE(t->Known(kR));
  EXPECT_FALSE(t->Known("rrrrrrrrrrrrrrrr-robo"));  // a prefix is not the token
  EXPECT_FALSE(t->Known(kR + "x"));
  EXPECT_FALSE(t->Grants("", Scope::kRecognize));
  Result<TokenTable> both = TokenTable::Parse(kR + " recognize,admin\n");
  ASSERT_TRUE(both.ok());
  EXPECT_TRUE(both->Grants(kR, Scope::kAdmin));
}

TEST(TokenTableTest, BadLinesNameTheLineAndTheProblem) {
  auto message = [](const std::string& text) { return TokenTable::Parse(text).status().message(); };
  EXPECT_NE(message(kA + "\n").find("line 1: a token without a scope"), std::string::npos);
  EXPECT_NE(message("# x\n" + kA + " root\n").find("line 2: unknown scope 'root'"),
            std::string::npos);
  EXPECT_NE(message("short admin\n").find("shorter than 16"), std::string::npos);
  EXPECT_NE(message(kA + " admin\n" + kA + " recognize\n").find("line 2: this token was given"),
            std::string::npos);
  EXPECT_NE(message(kA + " admin recognize\n").find("commas"), std::string::npos);
  EXPECT_NE(message("# only comments\n\n").find("no token"), std::string::npos);
  EXPECT_EQ(TokenTable::Load("/nonexistent/tokens.txt").status().code(), StatusCode::kNotFound);
}

TEST(ServerSecurityTest, LoopbackOnlyKeepsLoopbackAndRewritesOtherHosts) {
  bool changed = true;
  EXPECT_EQ(*LoopbackOnly("127.0.0.1:50051", &changed), "127.0.0.1:50051");
  EXPECT_FALSE(changed);
  EXPECT_EQ(*LoopbackOnly("localhost:7", &changed), "localhost:7");
  EXPECT_FALSE(changed);
  EXPECT_EQ(*LoopbackOnly("[::1]:7", &changed), "[::1]:7");
  EXPECT_FALSE(changed);
  EXPECT_EQ(*LoopbackOnly("0.0.0.0:50051", &changed), "127.0.0.1:50051");
  EXPECT_TRUE(changed);
  EXPECT_EQ(*LoopbackOnly("[::]:0", &changed), "127.0.0.1:0");
  EXPECT_TRUE(changed);
  EXPECT_EQ(LoopbackOnly("0.0.0.0", &changed).status().code(), StatusCode::kInvalidArgument);
}

TEST(ServerSecurityTest, TlsFlagsMustComeInWorkingSets) {
  EXPECT_TRUE(MakeServerCredentials({}).ok());  // plaintext
  auto message = [](const TlsFiles& f) { return MakeServerCredentials(f).status().message(); };
  EXPECT_NE(message({.cert = "c.pem"}).find("give both"), std::string::npos);
  EXPECT_NE(message({.client_ca = "ca.pem"}).find("needs --tls-cert"), std::string::npos);
  EXPECT_NE(message({.cert = "/nonexistent/c.pem", .key = "/nonexistent/k.pem"})
                .find("--tls-cert: cannot read"),
            std::string::npos);
}

}  // namespace
}  // namespace silhouette
