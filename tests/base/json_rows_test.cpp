// JSON written without a DOM (json_writer.h) prints exactly what nlohmann's dump() prints, and
// rows from a JsonRowSource land exactly where the array they stand for would.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "error.h"
#include "json_rows.h"
#include "json_writer.h"

namespace edgep4 {
namespace {

std::string written(double v) {
  std::string s;
  append_json_double(s, v);
  return s;
}

TEST(JsonWriter, DoublesPrintAsDumpPrintsThem) {
  const double fixed[] = {0.0,    -0.0,     1.0,   -1.0,    10.0,   0.5,       -0.707106781, 0.901303236, 51.340191746,
                          1e-9,   -1e-9,    1e-5,  1e-4,    1e15,   1e16,      1e17,         1e21,        123456789.0,
                          1e300,  -2.5e-300, 5e-324, std::numeric_limits<double>::max(), 0.1 + 0.2};
  for (double v : fixed) EXPECT_EQ(written(v), nlohmann::json(v).dump()) << v;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-20, 20);
  for (int i = 0; i < 20000; ++i) {
    double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    if (i % 2) v = std::round(v * 1e9) / 1e9;  // what gen-table writes: rounded to 1e-9
    ASSERT_EQ(written(v), nlohmann::json(v).dump()) << v;
  }
  EXPECT_EQ(written(std::nan("")), "null");
  EXPECT_EQ(written(std::numeric_limits<double>::infinity()), "null");
}

TEST(JsonWriter, IntegersStringsAndBooleans) {
  std::string s;
  append_json_int(s, -32768);
  s += ' ';
  append_json_uint(s, 18446744073709551615ull);
  s += ' ';
  append_json_bool(s, true);
  s += ' ';
  append_json_string(s, "ingress::pose_correct");
  EXPECT_EQ(s, "-32768 18446744073709551615 true \"ingress::pose_correct\"");
  for (const std::string text : {"a\"b", "back\\slash", "tab\there", "new\nline", "\x01", "caf\xc3\xa9", ""}) {
    std::string out;
    append_json_string(out, text);
    EXPECT_EQ(out, nlohmann::json(text).dump()) << text;
  }
}

nlohmann::ordered_json row(int i) {
  nlohmann::ordered_json r;
  r["i"] = i;
  r["half"] = i / 2.0;
  std::string name = "r";  // not "r" + to_string(i): GCC 12 warns falsely (-Wrestrict) on that
  name += std::to_string(i);
  r["nested"]["name"] = name;
  return r;
}

TEST(JsonRows, RowSourcesPrintWhatTheArrayWould) {
  for (std::size_t count : {0u, 1u, 3u, 1000u}) {
    nlohmann::ordered_json built, streamed;
    built["head"] = {{"a", 1}, {"b", {1, 2}}};
    streamed["head"] = built["head"];
    built["rows"] = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < count; ++i) built["rows"].push_back(row(static_cast<int>(i)));
    streamed["rows"] = json_row_placeholder(1);
    built["tail"]["more"] = nlohmann::ordered_json::array({row(7), row(8)});
    streamed["tail"]["more"] = json_row_placeholder(0);
    const JsonRowSource more{2, [](std::size_t i, std::string& out) { out += row(static_cast<int>(7 + i)).dump(); }};
    const JsonRowSource rows{count, [](std::size_t i, std::string& out) { out += row(static_cast<int>(i)).dump(); }};
    EXPECT_EQ(dump_json_rows(streamed, {more, rows}), dump_json_rows(built)) << count;
  }
}

TEST(JsonRows, APlaceholderWithoutASourceIsABug) {
  nlohmann::ordered_json doc;
  doc["rows"] = json_row_placeholder(2);
  EXPECT_THROW(dump_json_rows(doc, {JsonRowSource{}}), RuntimeError);
}

}  // namespace
}  // namespace edgep4
