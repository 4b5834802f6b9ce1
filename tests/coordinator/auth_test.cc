// The tokens file (coordinator/auth.h) and --retain durations (coordinator/retention.h):
// hand-checkable parses and errors naming the file, line and flag; a token is accepted only by
// the hash of exactly its bytes.
#include "coordinator/auth.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "coordinator/retention.h"

namespace tolgrasp::coordinator {
namespace {

std::string Hex(const std::array<std::uint8_t, 32>& digest) {
  std::string out;
  char byte[3];
  for (std::uint8_t b : digest) {
    std::snprintf(byte, sizeof(byte), "%02x", b);
    out += byte;
  }
  return out;
}

class AuthTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    std::ofstream(path_) << text;
    return path_;
  }
  ~AuthTest() override { unlink(path_.c_str()); }
  std::string path_ = "/tmp/tolgrasp-auth-test-" + std::to_string(getpid()) + ".tokens";
};

TEST_F(AuthTest, Sha256OfAKnownString) {
  // printf %s abc | sha256sum
  EXPECT_EQ(Hex(Sha256("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_F(AuthTest, ParsesNamesHashesAdminsAndComments) {
  const auto auth = Authenticator::Load(Write("# clients\n\nalice " + Hex(Sha256("a")) +
                                              "\nroot " + Hex(Sha256("r")) + " admin # ops\n"));
  ASSERT_TRUE(auth.ok()) << auth.status().message();
  EXPECT_TRUE(auth.value().enabled());
  EXPECT_EQ(auth.value().size(), 2u);
  EXPECT_TRUE(Authenticator::MayAccess({"alice", false}, "alice"));
  EXPECT_FALSE(Authenticator::MayAccess({"alice", false}, "bob"));
  EXPECT_TRUE(Authenticator::MayAccess({"root", true}, "bob"));
  EXPECT_FALSE(Authenticator().enabled());
}

TEST_F(AuthTest, BadLinesNameTheLine) {
  const std::string h = Hex(Sha256("a"));
  const std::pair<std::string, std::string> cases[] = {
      {"alice\n", "line 1: expected NAME SHA256HEX"},
      {"alice abc\n", "64 hex digits, got 3"},
      {"alice " + h + " root\n", "expected 'admin'"},
      {"ok " + h + "\nalice " + std::string(63, 'a') + "g\n", "line 2: not a hex digit"},
      {"alice " + h + "\nalice " + h + "\n", "'alice' repeated"},
      {"# nothing\n", "lists no token"},
  };
  for (const auto& [text, expected] : cases) {
    const auto auth = Authenticator::Load(Write(text));
    ASSERT_FALSE(auth.ok()) << text;
    EXPECT_NE(auth.status().message().find(expected), std::string::npos)
        << auth.status().message();
    EXPECT_NE(auth.status().message().find("--tokens"), std::string::npos);
  }
  EXPECT_FALSE(Authenticator::Load("/nonexistent/tokens").ok());
}

TEST(RetainDuration, UnitsAndErrors) {
  EXPECT_EQ(ParseDuration("7d", "--retain").value().count(), 7 * 86400);
  EXPECT_EQ(ParseDuration("12h", "--retain").value().count(), 12 * 3600);
  EXPECT_EQ(ParseDuration("30m", "--retain").value().count(), 1800);
  EXPECT_EQ(ParseDuration("45s", "--retain").value().count(), 45);
  EXPECT_EQ(ParseDuration("90", "--retain").value().count(), 90);
  EXPECT_EQ(ParseDuration("0", "--retain").value().count(), 0);
  for (const char* bad : {"", "d", "7w", "-1d", "1.5h", "7dd"}) {
    const auto parsed = ParseDuration(bad, "--retain");
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_NE(parsed.status().message().find("--retain"), std::string::npos);
  }
}

}  // namespace
}  // namespace tolgrasp::coordinator
