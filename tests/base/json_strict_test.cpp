#include <gtest/gtest.h>

#include <string>

#include "error.h"
#include "json_input.h"

namespace edgep4 {
namespace {

std::string json_error_of(const std::string& text) {
  try {
    parse_json_strictly(text, "f.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StrictJson, DuplicateKeyNamesTheFieldPath) {
  EXPECT_EQ(json_error_of(R"({"a": {"b": 1, "b": 2}})"),
            "f.json: field 'a.b': duplicate key (JSON readers disagree on which one counts, so EdgeP4 refuses both)");
  EXPECT_NE(json_error_of(R"({"t": [{"x": 1}, {"x": 2, "x": 3}]})").find("field 't[1].x'"), std::string::npos);
}

TEST(StrictJson, SameKeyInSiblingObjectsIsFine) {
  EXPECT_EQ(json_error_of(R"({"t": [{"x": 1}, {"x": 2}], "u": {"x": 3}})"), "");
}

TEST(StrictJson, DepthLimitIsExact) {
  const auto nested = [](int levels) { return std::string(levels, '[') + std::string(levels, ']'); };
  EXPECT_EQ(json_error_of(nested(kMaxJsonDepth)), "");
  EXPECT_NE(json_error_of(nested(kMaxJsonDepth + 1)).find("nested deeper than 64 levels"), std::string::npos);
  // Far deeper than any stack allows recursion for: refused, not a crash.
  EXPECT_NE(json_error_of(nested(200000)).find("nested deeper"), std::string::npos);
}

TEST(StrictJson, NumberOverflowNamesFieldAndValue) {
  EXPECT_EQ(json_error_of(R"({"scales": {"x": [1, 2, 1e999]}})"),
            "f.json: field 'scales.x[2]' = 1e999: number out of range (JSON numbers here must fit a double, about "
            "±1.8e308)");
  EXPECT_NE(json_error_of("-1e400").find("field '(top level)' = -1e400"), std::string::npos);
}

TEST(StrictJson, SyntaxErrorHasLineColumnAndField) {
  EXPECT_EQ(json_error_of("{\n  \"a\": [1,\n  x]\n}"), "f.json:3:3: invalid JSON (in field 'a[1]')");
}

TEST(StrictJson, ParsesOrdinaryDocumentsUnchanged) {
  const auto j = parse_json_strictly(R"({"a": [1, 2.5, "s", null, true], "b": {}})", "f.json");
  EXPECT_EQ(j.dump(), R"({"a":[1,2.5,"s",null,true],"b":{}})");
}

}  // namespace
}  // namespace edgep4
