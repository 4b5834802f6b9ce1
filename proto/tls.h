// TLS for every tolgrasp channel, with gRPC's own credentials (no transport of our own):
//   coordinator  server: TLS with --tls-cert/--tls-key; clients need not present a certificate
//                (they authenticate with a bearer token, coordinator/auth.h).
//                client of the workers: verifies each worker's certificate against --tls-ca and
//                presents its own --tls-cert (mutual TLS).
//   worker       server: TLS with --tls-cert/--tls-key and REQUIRES a client certificate signed
//                by --tls-ca, so only the coordinator (holding a certificate of the cluster's
//                CA) can call it.
//   tolgrasp     client of the coordinator: verifies it against --tls-ca (and presents
//                --tls-cert/--tls-key if given).
// Plaintext ("insecure") stays available: it is the default for a listener on loopback
// (127.0.0.1, localhost, [::1]); on any other address it needs an explicit --insecure, and a
// warning is printed.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "core/status.h"

namespace tolgrasp {

struct TlsOptions {
  std::string cert;       // PEM file: this process's certificate (chain)
  std::string key;        // PEM file: its private key
  std::string ca;         // PEM file: the CA certificates the peer must be signed by
  bool insecure = false;  // explicit consent to plaintext on a non-loopback listener

  bool enabled() const { return !cert.empty() || !key.empty() || !ca.empty(); }
};

// True for 127.x.y.z, localhost, [::1] and ::1 (with a port).
bool IsLoopbackAddress(const std::string& host_port);

// Server credentials for a listener on `listen`. require_client_cert: mutual TLS (worker).
// Errors name the flag: missing --tls-key, unreadable file, no TLS on a public address
// without --insecure, --insecure together with TLS flags. `warning` receives a message to print
// when plaintext is used on a non-loopback address.
Result<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsOptions& options,
                                                                       const std::string& listen,
                                                                       bool require_client_cert,
                                                                       std::string* warning);

// Channel credentials: TLS verifying the server against --tls-ca (required when TLS is on),
// presenting --tls-cert/--tls-key when given; plaintext when no TLS flag is set.
// require_client_cert: the caller must present a certificate (the coordinator to workers).
Result<std::shared_ptr<grpc::ChannelCredentials>> MakeChannelCredentials(const TlsOptions& options,
                                                                         bool require_client_cert);

}  // namespace tolgrasp
