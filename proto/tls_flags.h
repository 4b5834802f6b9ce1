// The TLS flags shared by tolgrasp-coordinator, tolgrasp-worker and the `tolgrasp` client
// commands (see proto/tls.h for what each process does with them).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "proto/tls.h"

namespace tolgrasp {

// server: also adds --insecure (consent to plaintext on a non-loopback listener).
inline void AddTlsFlags(CLI::App* app, TlsOptions* options, bool server) {
  app->add_option("--tls-cert", options->cert, "PEM certificate of this process (enables TLS)");
  app->add_option("--tls-key", options->key, "PEM private key of --tls-cert");
  app->add_option("--tls-ca", options->ca,
                  "PEM CA certificate(s) the peer must be signed by (enables TLS)");
  if (server) {
    app->add_flag("--insecure", options->insecure,
                  "Serve plaintext gRPC on a non-loopback address (default only on loopback)");
  }
}

}  // namespace tolgrasp
