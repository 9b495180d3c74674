#include "tcp_probe.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <thread>

#include "error.h"

namespace edgep4 {
using Clock = std::chrono::steady_clock;

std::string Endpoint::str() const {
  if (host.find(':') != std::string::npos) return fmt::format("[{}]:{}", host, port);
  return fmt::format("{}:{}", host, port);
}

namespace {

// RFC 1123 host names: dot-separated labels of letters, digits and '-', no label starting or
// ending with '-'. Checked because the host is passed to rtecli and simple_switch_CLI as an
// argument: "-x" would become an option there, and "host;rm -rf /" is no host at all.
bool valid_host_name(const std::string& host) {
  if (host.empty() || host.size() > 253) return false;
  std::size_t label = 0;
  char previous = '.';
  for (char c : host) {
    if (c == '.') {
      if (label == 0 || previous == '-') return false;
      label = 0;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '-') {
      if (label == 0 && c == '-') return false;
      if (++label > 63) return false;
    } else {
      return false;
    }
    previous = c;
  }
  return label > 0 && previous != '-';
}

bool valid_ipv6(const std::string& host) {
  in6_addr address{};
  return ::inet_pton(AF_INET6, host.c_str(), &address) == 1;
}

}  // namespace

Endpoint parse_endpoint(const std::string& text, std::uint16_t default_port, const std::string& origin) {
  auto bad = [&](const std::string& why) -> Endpoint {
    throw InputError(fmt::format("{} = '{}': {} (expected HOST:PORT, e.g. 127.0.0.1:{})", origin, text, why,
                                 default_port));
  };
  if (text.empty()) return bad("empty");
  std::string host = text;
  std::string port_text;
  if (text.front() == '[') {  // [v6]:port
    const auto close = text.find(']');
    if (close == std::string::npos) return bad("unterminated '['");
    host = text.substr(1, close - 1);
    if (close + 1 < text.size()) {
      if (text[close + 1] != ':') return bad("expected ':' after ']'");
      port_text = text.substr(close + 2);
    }
  } else if (const auto colon = text.rfind(':'); colon != std::string::npos) {
    if (text.find(':') != colon) return bad("IPv6 addresses need brackets");
    host = text.substr(0, colon);
    port_text = text.substr(colon + 1);
  }
  if (host.empty()) return bad("no host");
  const bool dotted_numbers = host.find_first_not_of("0123456789.") == std::string::npos;
  in_addr v4{};
  if (text.front() == '[' ? !valid_ipv6(host)
                          : (dotted_numbers ? ::inet_pton(AF_INET, host.c_str(), &v4) != 1 : !valid_host_name(host)))
    return bad(fmt::format("'{}' is not a host name or IP address", host));
  if (port_text.empty())
    return bad(text.back() == ':' ? "no port after ':'" : fmt::format("no port (the default is {})", default_port));
  Endpoint e{host, default_port};
  {
    unsigned long value = 0;
    std::size_t used = 0;
    try {
      value = std::stoul(port_text, &used);
    } catch (const std::exception&) {
      return bad("port is not a number");
    }
    if (used != port_text.size() || port_text.find_first_not_of("0123456789") != std::string::npos ||
        (port_text.size() > 1 && port_text[0] == '0'))
      return bad("port is not a number");
    if (value == 0 || value > 65535) return bad("port out of range 1..65535");
    e.port = static_cast<std::uint16_t>(value);
  }
  return e;
}

std::optional<std::string> tcp_connect_error(const Endpoint& endpoint, std::chrono::milliseconds timeout) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(endpoint.port);
  const int gai = ::getaddrinfo(endpoint.host.c_str(), port.c_str(), &hints, &found);
  if (gai != 0) return fmt::format("cannot resolve host '{}': {}", endpoint.host, ::gai_strerror(gai));
  std::string why = "no address";
  const auto deadline = Clock::now() + timeout;
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, a->ai_protocol);
    if (fd < 0) {
      why = std::strerror(errno);
      continue;
    }
    int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      pollfd p{fd, POLLOUT, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(std::max<long long>(left, 0)));
      if (ready == 1) {
        int err = 0;
        socklen_t len = sizeof err;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
        rc = err == 0 ? 0 : -1;
        if (err != 0) why = std::strerror(err);
      } else {
        why = fmt::format("no answer within {} ms", timeout.count());
        rc = -1;
      }
    } else if (rc != 0) {
      why = std::strerror(errno);
    }
    ::close(fd);
    if (rc == 0) {
      ::freeaddrinfo(found);
      return std::nullopt;
    }
  }
  ::freeaddrinfo(found);
  return why;
}

bool wait_for_tcp(const Endpoint& endpoint, std::chrono::milliseconds deadline,
                  const std::function<bool()>& give_up, std::string* last_error) {
  const auto end = Clock::now() + deadline;
  auto pause = std::chrono::milliseconds(20);
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
    auto error = tcp_connect_error(endpoint, std::max(std::min(left, std::chrono::milliseconds(1000)),
                                                      std::chrono::milliseconds(1)));
    if (!error) return true;
    if (last_error) *last_error = *error;
    if (Clock::now() >= end || (give_up && give_up())) return false;
    std::this_thread::sleep_for(std::min(pause, std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now())));
    pause = std::min(pause * 2, std::chrono::milliseconds(250));
  }
}

}  // namespace edgep4
