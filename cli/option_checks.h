#pragma once
// Checks for numeric options. CLI11's own Range and PositiveNumber let NaN through (every
// comparison with NaN is false) and word their errors for programmers ("Value abc not in
// range", DBL_MAX in the bounds); these refuse NaN and infinities, and say what was given
// and what is allowed.
#include <CLI/CLI.hpp>

#include <string>

namespace edgep4::cli {

// A finite number in [min, max]; `what` words the bound for the message ("> 0", "0 .. 7").
CLI::Validator number_in(double min, double max, const std::string& what);
CLI::Validator positive_number();      // finite, > 0
CLI::Validator non_negative_number();  // finite, >= 0
CLI::Validator finite_number();
CLI::Validator unsigned_integer();  // digits only, fits 64 bits

}  // namespace edgep4::cli
