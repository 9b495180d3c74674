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
        if (!std::isfinite(v) || errno == ERANGE) return fmt::format("{} is not a finite number", text);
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

}  // namespace edgep4::cli
