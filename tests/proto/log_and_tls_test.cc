// Hand-checkable cases for the escaping of logged values and terminal text (proto/log.h) and
// for which listen addresses count as loopback (proto/tls.h: plaintext needs no --insecure
// there) and the TLS flag errors.
#include <gtest/gtest.h>

#include "proto/log.h"
#include "proto/tls.h"

namespace tolgrasp {
namespace {

TEST(LogEscape, ControlCharactersNewlinesAndQuotesAreEscaped) {
  EXPECT_EQ(log::Escape("plain name"), "plain name");
  EXPECT_EQ(log::Escape("a\nb"), "a\\nb");
  EXPECT_EQ(log::Escape("tab\there\r"), "tab\\there\\r");
  EXPECT_EQ(log::Escape("\x1b[31mred"), "\\x1b[31mred");
  EXPECT_EQ(log::Escape("say \"hi\" \\ bye"), "say \\\"hi\\\" \\\\ bye");
  EXPECT_EQ(log::Escape(std::string("nul\0x", 5)), "nul\\x00x");
  EXPECT_EQ(log::Escape("\x7f"), "\\x7f");
  EXPECT_EQ(log::Escape("größe"), "größe");  // UTF-8 passes unchanged
}

TEST(LogEscape, TerminalTextHasNoControlCharacters) {
  EXPECT_EQ(log::TerminalSafe("\x1b[2Jwiped\r\nrow"), "?[2Jwiped??row");
  EXPECT_EQ(log::TerminalSafe("ok name"), "ok name");
}

TEST(LogFormat, OnlyTextAndJsonAreAccepted) {
  EXPECT_TRUE(log::SetFormat("json").ok());
  EXPECT_EQ(log::CurrentFormat(), log::Format::kJson);
  EXPECT_TRUE(log::SetFormat("text").ok());
  const Status bad = log::SetFormat("xml");
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("--log-format"), std::string::npos);
  EXPECT_EQ(log::CurrentFormat(), log::Format::kText);
}

TEST(Tls, LoopbackAddresses) {
  EXPECT_TRUE(IsLoopbackAddress("127.0.0.1:50050"));
  EXPECT_TRUE(IsLoopbackAddress("127.1.2.3:0"));
  EXPECT_TRUE(IsLoopbackAddress("localhost:1"));
  EXPECT_TRUE(IsLoopbackAddress("[::1]:50050"));
  EXPECT_FALSE(IsLoopbackAddress("0.0.0.0:50050"));
  EXPECT_FALSE(IsLoopbackAddress("[::]:50050"));
  EXPECT_FALSE(IsLoopbackAddress("10.0.0.7:50051"));
  EXPECT_FALSE(IsLoopbackAddress("127example.com:1"));  // a name, not 127.x
}

TEST(Tls, FlagErrorsNameTheFlag) {
  std::string warning;
  TlsOptions none;
  EXPECT_TRUE(MakeServerCredentials(none, "127.0.0.1:0", true, &warning).ok());
  EXPECT_TRUE(warning.empty());
  const auto refused = MakeServerCredentials(none, "0.0.0.0:0", true, &warning);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("--insecure"), std::string::npos);
  TlsOptions insecure;
  insecure.insecure = true;
  EXPECT_TRUE(MakeServerCredentials(insecure, "0.0.0.0:0", true, &warning).ok());
  EXPECT_NE(warning.find("WARNING"), std::string::npos);

  TlsOptions cert_only;
  cert_only.cert = "/nonexistent/node.pem";
  const auto no_key = MakeServerCredentials(cert_only, "127.0.0.1:0", false, &warning);
  ASSERT_FALSE(no_key.ok());
  EXPECT_NE(no_key.status().message().find("--tls-key"), std::string::npos);
  cert_only.key = "/nonexistent/node.key";
  const auto unreadable = MakeServerCredentials(cert_only, "127.0.0.1:0", false, &warning);
  ASSERT_FALSE(unreadable.ok());
  EXPECT_NE(unreadable.status().message().find("--tls-cert: cannot read"), std::string::npos);
  const auto mutual_without_ca = MakeServerCredentials(cert_only, "127.0.0.1:0", true, &warning);
  ASSERT_FALSE(mutual_without_ca.ok());
  EXPECT_NE(mutual_without_ca.status().message().find("--tls-ca"), std::string::npos);

  // Brace-initialised: assigning short literals member by member trips GCC 12's false
  // -Wrestrict at -O3.
  const TlsOptions client_no_ca{std::string("cert.pem"), std::string("key.pem"), std::string(),
                                false};
  const auto channel = MakeChannelCredentials(client_no_ca, false);
  ASSERT_FALSE(channel.ok());
  EXPECT_NE(channel.status().message().find("--tls-ca"), std::string::npos);
  EXPECT_TRUE(MakeChannelCredentials(TlsOptions{}, false).ok());  // plaintext
}

}  // namespace
}  // namespace tolgrasp
