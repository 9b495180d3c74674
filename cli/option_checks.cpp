#include "option_checks.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace edgep4::cli {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

CLI::Validator number_check(double min, bool min_open, double max, const std::string& what) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size()) return fmt::format("'{}' is not a number", text);
        if (!std::isfinite(v)) return fmt::format("{} is not a finite number", text);
        if (errno == ERANGE && v != 0 && std::fabs(v) < 1) return fmt::format("{} is too small to represent", text);
        if (v < min || (min_open && v == min) || v > max) return fmt::format("{} is out of range: must be {}", text, what);
        return {};
      },
      what);
}

}  // namespace

CLI::Validator number_in(double min, double max, const std::string& what) {
  return number_check(min, false, max, what);
}
CLI::Validator positive_number() { return number_check(0, true, kInf, "> 0"); }
CLI::Validator non_negative_number() { return number_check(0, false, kInf, ">= 0"); }
CLI::Validator finite_number() { return number_check(-kInf, false, kInf, "a finite number"); }

CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        // CLI11 reads "-1" into an unsigned option as 2^64 - 1 and saturates what overflows.
        if (text.empty() || text.size() > 20 || text.find_first_not_of("0123456789") != std::string::npos)
          return fmt::format("'{}' is not a whole number >= 0", text);
        if (text.size() == 20 && text > "18446744073709551615") return fmt::format("{} is too large", text);
        return {};
      },
      "0 .. 2^64-1");
}

}  // namespace edgep4::cli
