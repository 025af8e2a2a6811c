// How a client reaches terralux-server: TLS (the CA that signed the server's certificate and,
// where the server requires one, a client certificate), the bearer token that mutating calls
// carry, and how long to wait for the first connection before saying the server is not there.
// Declared once here for terralux and terralux-view.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "options.h"

namespace terralux::client {

struct Connection {
  std::string caPem;             // TLS when not empty
  std::string certPem, keyPem;   // the client's certificate chain and key (both or neither)
  std::string token;             // sent with every mutating call
  std::chrono::seconds connectTimeout{10};
  bool tls() const { return !caPem.empty(); }
};

// --tls-ca, --tls-cert, --tls-key, --token-file and --connect-timeout.
std::vector<options::Option> connectionOptions();
// A program's own options followed by those.
std::vector<options::Option> withConnectionOptions(std::vector<options::Option> own);
// Reads the files those options name. Throws UsageError naming the option for a file that
// cannot be read, a certificate without its key (or the reverse) or a certificate without a CA.
Connection connectionFrom(const options::Options& o);

// Why `target` ("host:port", "dns:///host:port", "ipv4:a:p,...") did not connect, as a clause
// for the "cannot reach" line: nothing listens, or the port speaks the other protocol (TLS to
// a plaintext client, plaintext to a TLS one), or a TLS handshake that fails. Empty when it
// cannot tell. Probes the first address for about a second.
std::string diagnose(const std::string& target, bool tls);

}  // namespace terralux::client
