#include "connection.h"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <fstream>
#include <sstream>

namespace terralux::client {

namespace {

using options::Option;
using options::UsageError;

std::string readFile(const options::Options& o, const std::string& option) {
  std::string text = options::readRegularFile(option, o.text(option));
  if (text.empty()) throw UsageError("--" + option + ": " + o.text(option) + " is empty");
  return text;
}

// A TLS 1.2 ClientHello offering ECDHE with AES-GCM and ALPN "h2", as gRPC's would: any TLS
// server answers it with a handshake or an alert record.
std::string clientHello() {
  auto u16 = [](std::string& s, std::size_t v) {
    s += static_cast<char>(v >> 8), s += static_cast<char>(v & 0xff);
  };
  auto ext = [&](std::string& s, int type, const std::string& data) {
    u16(s, type), u16(s, data.size()), s += data;
  };
  std::string exts;
  ext(exts, 0x000a, std::string("\x00\x04\x00\x1d\x00\x17", 6));          // x25519, P-256
  ext(exts, 0x000b, std::string("\x01\x00", 2));                          // uncompressed points
  ext(exts, 0x000d, std::string("\x00\x06\x04\x01\x04\x03\x08\x04", 8));  // RSA, ECDSA, PSS
  ext(exts, 0x0010, std::string("\x00\x03\x02h2", 5));                    // ALPN h2
  std::string body("\x03\x03", 2);
  for (int i = 0; i < 32; ++i) body += static_cast<char>(i * 37 + 11);  // "random"
  body += '\0';                                                        // no session id
  u16(body, 6), body += std::string("\xc0\x2f\xc0\x2b\xc0\x30", 6);
  body += std::string("\x01\x00", 2);  // no compression
  u16(body, exts.size()), body += exts;
  std::string hs("\x01\x00", 2);
  u16(hs, body.size()), hs += body;
  std::string record("\x16\x03\x01", 3);
  u16(record, hs.size());
  return record + hs;
}

// The HTTP/2 client preface and an empty SETTINGS frame, as a plaintext gRPC client opens.
std::string http2Preface() {
  return std::string("PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n") +
         std::string("\x00\x00\x00\x04\x00\x00\x00\x00\x00", 9);
}

enum class Probe { kRefused, kSilent, kAnswered };

// Connects to host:port, sends `hello` and keeps what comes back within about a second.
Probe probe(const std::string& host, const std::string& port, const std::string& hello,
            std::string& reply) {
  reply.clear();
  addrinfo hints{}, *found = nullptr;
  hints.ai_socktype = SOCK_STREAM;
  if (getaddrinfo(host.c_str(), port.c_str(), &hints, &found) != 0 || !found) return Probe::kSilent;
  const int fd = socket(found->ai_family, found->ai_socktype | SOCK_NONBLOCK, found->ai_protocol);
  Probe result = Probe::kSilent;
  if (fd >= 0) {
    pollfd p{fd, POLLOUT, 0};
    int err = connect(fd, found->ai_addr, found->ai_addrlen) == 0 ? 0 : errno;
    if (err == EINPROGRESS && poll(&p, 1, 1000) == 1) {
      socklen_t len = sizeof err;
      getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    }
    if (err == ECONNREFUSED) {
      result = Probe::kRefused;
    } else if (err == 0 && send(fd, hello.data(), hello.size(), MSG_NOSIGNAL) > 0) {
      p.events = POLLIN;
      char buf[64];
      ssize_t n = 0;
      if (poll(&p, 1, 1000) == 1 && (n = recv(fd, buf, sizeof buf, 0)) > 0) {
        reply.assign(buf, static_cast<std::size_t>(n));
        result = Probe::kAnswered;
      }
    }
    close(fd);
  }
  freeaddrinfo(found);
  return result;
}

bool isTls(const std::string& r) {  // a handshake or alert record
  return r.size() >= 2 && (r[0] == 0x16 || r[0] == 0x15) && r[1] == 0x03;
}

bool isHttp2(const std::string& r) {  // a SETTINGS or GOAWAY frame
  return r.size() >= 9 && (r[3] == 0x04 || r[3] == 0x07);
}

}  // namespace

std::vector<Option> connectionOptions() {
  return {
      Option("tls-ca", "FILE", "TLS: the CA certificate (PEM) that signed the server's "
                               "certificate; without it the connection is plaintext"),
      Option("tls-cert", "FILE", "TLS: this client's certificate (PEM), for a server that "
                                 "requires client certificates; with --tls-key"),
      Option("tls-key", "FILE", "TLS: the private key (PEM) of --tls-cert"),
      Option("token-file", "FILE", "the server's bearer token, sent with every mutating call "
                                   "(deform)"),
      Option("connect-timeout", "S", "give up when the server cannot be reached within S seconds")
          .integer(1, 3600)
          .byDefault(10),
  };
}

std::vector<Option> withConnectionOptions(std::vector<Option> own) {
  for (Option& o : connectionOptions()) own.push_back(std::move(o));
  return own;
}

Connection connectionFrom(const options::Options& o) {
  Connection c;
  if (o.has("tls-cert") != o.has("tls-key"))
    throw UsageError(o.has("tls-cert") ? "--tls-cert: needs --tls-key"
                                       : "--tls-key: needs --tls-cert");
  if (o.has("tls-cert") && !o.has("tls-ca")) throw UsageError("--tls-cert: needs --tls-ca");
  if (o.has("tls-ca")) {
    c.caPem = readFile(o, "tls-ca");
    options::requirePem("tls-ca", o.text("tls-ca"), c.caPem, "CERTIFICATE");
  }
  if (o.has("tls-cert")) {
    c.certPem = readFile(o, "tls-cert"), c.keyPem = readFile(o, "tls-key");
    options::requirePem("tls-cert", o.text("tls-cert"), c.certPem, "CERTIFICATE");
    options::requirePem("tls-key", o.text("tls-key"), c.keyPem, "PRIVATE KEY");
  }
  if (o.has("token-file")) {
    std::istringstream in(readFile(o, "token-file"));
    std::getline(in, c.token);
    while (!c.token.empty() && std::isspace(static_cast<unsigned char>(c.token.back())))
      c.token.pop_back();
    c.token.erase(0, c.token.find_first_not_of(" \t\r"));
    if (c.token.empty()) throw UsageError("--token-file: " + o.text("token-file") + " is empty");
  }
  c.connectTimeout = std::chrono::seconds(o.integer("connect-timeout"));
  return c;
}

std::string diagnose(const std::string& target, bool tls) {
  // The first address of the target: "host:port", "[v6]:port", after any scheme.
  std::string address = target;
  for (const char* scheme : {"dns:///", "dns:", "ipv4:", "ipv6:"})
    if (address.rfind(scheme, 0) == 0) address = address.substr(std::string(scheme).size());
  address = address.substr(0, address.find(','));
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos) return "";
  std::string host = address.substr(0, colon);
  const std::string port = address.substr(colon + 1);
  if (host.size() > 2 && host.front() == '[') host = host.substr(1, host.size() - 2);
  std::string reply;
  const Probe first = probe(host, port, tls ? http2Preface() : clientHello(), reply);
  if (first == Probe::kRefused) return "nothing listens there (connection refused)";
  if (!tls) return isTls(reply) ? "the port answers TLS (is it a TLS port? use --tls-ca)" : "";
  if (isHttp2(reply)) return "the port answers plaintext gRPC, not TLS (drop --tls-ca)";
  if (probe(host, port, clientHello(), reply) == Probe::kAnswered && isTls(reply))
    return "the TLS handshake fails (is --tls-ca the CA of the server's certificate? does the "
           "server require a client certificate, --tls-cert and --tls-key?)";
  return "";
}

}  // namespace terralux::client
