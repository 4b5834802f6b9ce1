#include "proto/tls.h"

#include <arpa/inet.h>

#include <fstream>
#include <sstream>

namespace tolgrasp {
namespace {

Result<std::string> ReadPem(const std::string& path, const std::string& flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(flag + ": cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.find("-----BEGIN ") == std::string::npos) {
    return Status::InvalidArgument(flag + ": '" + path + "' is not a PEM file");
  }
  return text;
}

std::string HostOf(const std::string& host_port) {
  std::string host = host_port;
  if (host.starts_with("ipv4:") || host.starts_with("ipv6:")) host = host.substr(5);
  if (!host.empty() && host.front() == '[') {
    const std::size_t close = host.find(']');
    return close == std::string::npos ? host : host.substr(1, close - 1);
  }
  const std::size_t colon = host.rfind(':');
  // More than one colon without brackets: a bare IPv6 address without a port.
  if (colon != std::string::npos && host.find(':') == colon) host = host.substr(0, colon);
  return host;
}

}  // namespace

bool IsLoopbackAddress(const std::string& host_port) {
  const std::string host = HostOf(host_port);
  if (host == "localhost" || host == "::1") return true;
  // 127.0.0.0/8, as a numeric dotted quad only: "127.example.com" is a name, not loopback.
  unsigned char octets[4];
  return inet_pton(AF_INET, host.c_str(), octets) == 1 && octets[0] == 127;
}

Result<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsOptions& options,
                                                                       const std::string& listen,
                                                                       bool require_client_cert,
                                                                       std::string* warning) {
  warning->clear();
  if (!options.enabled()) {
    if (IsLoopbackAddress(listen)) return grpc::InsecureServerCredentials();
    if (!options.insecure) {
      return Status::InvalidArgument(
          "--listen " + listen +
          ": not a loopback address, so TLS is required (--tls-cert, --tls-key, --tls-ca; "
          "scripts/dev-certs makes test certificates) or an explicit --insecure");
    }
    *warning = "WARNING: serving plaintext gRPC without TLS on " + listen +
               " (--insecure): anyone on the network can read and forge requests";
    return grpc::InsecureServerCredentials();
  }
  if (options.insecure) {
    return Status::InvalidArgument(
        "--insecure: cannot be combined with --tls-cert/--tls-key/--tls-ca");
  }
  if (options.cert.empty() || options.key.empty()) {
    return Status::InvalidArgument(
        "--tls-cert/--tls-key: a TLS server needs both its certificate and its key");
  }
  if (require_client_cert && options.ca.empty()) {
    return Status::InvalidArgument(
        "--tls-ca: needed to verify the certificates of the callers (mutual TLS)");
  }
  Result<std::string> cert = ReadPem(options.cert, "--tls-cert");
  if (!cert.ok()) return cert.status();
  Result<std::string> key = ReadPem(options.key, "--tls-key");
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions ssl(
      require_client_cert ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                          : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  if (!options.ca.empty()) {
    Result<std::string> ca = ReadPem(options.ca, "--tls-ca");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = ca.value();
  }
  ssl.pem_key_cert_pairs.push_back({key.value(), cert.value()});
  return grpc::SslServerCredentials(ssl);
}

Result<std::shared_ptr<grpc::ChannelCredentials>> MakeChannelCredentials(const TlsOptions& options,
                                                                         bool require_client_cert) {
  if (!options.enabled()) return grpc::InsecureChannelCredentials();
  if (options.ca.empty()) {
    return Status::InvalidArgument("--tls-ca: needed to verify the server's certificate");
  }
  if (options.cert.empty() != options.key.empty()) {
    return Status::InvalidArgument("--tls-cert/--tls-key: give both or neither");
  }
  if (require_client_cert && options.cert.empty()) {
    return Status::InvalidArgument(
        "--tls-cert/--tls-key: needed to authenticate to the workers (mutual TLS)");
  }
  grpc::SslCredentialsOptions ssl;
  Result<std::string> ca = ReadPem(options.ca, "--tls-ca");
  if (!ca.ok()) return ca.status();
  ssl.pem_root_certs = ca.value();
  if (!options.cert.empty()) {
    Result<std::string> cert = ReadPem(options.cert, "--tls-cert");
    if (!cert.ok()) return cert.status();
    Result<std::string> key = ReadPem(options.key, "--tls-key");
    if (!key.ok()) return key.status();
    ssl.pem_cert_chain = cert.value();
    ssl.pem_private_key = key.value();
  }
  return grpc::SslCredentials(ssl);
}

}  // namespace tolgrasp
