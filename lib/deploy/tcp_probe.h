#pragma once
// "Is anything listening there?" for the RTE Thrift port and BMv2's Thrift port: a plain
// TCP connect with a deadline. Readiness is polled this way, never guessed with a sleep.
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace edgep4 {

struct Endpoint {
  std::string host;
  std::uint16_t port = 0;
  std::string str() const;  // "host:port"
};

// "HOST:PORT" or "[IPv6]:PORT"; the port is required (`default_port` is named in the message
// when it is missing). `origin` names the option or field for errors.
Endpoint parse_endpoint(const std::string& text, std::uint16_t default_port, const std::string& origin);

// nullopt when a connection was accepted within `timeout`; otherwise why not
// ("connection refused", "timed out after 3 s", "unknown host").
std::optional<std::string> tcp_connect_error(const Endpoint& endpoint, std::chrono::milliseconds timeout);

// Connects repeatedly until one succeeds (true), the deadline passes, or `give_up` says so
// (false). `last_error` receives the reason of the last failed attempt.
bool wait_for_tcp(const Endpoint& endpoint, std::chrono::milliseconds deadline,
                  const std::function<bool()>& give_up, std::string* last_error = nullptr);

}  // namespace edgep4
