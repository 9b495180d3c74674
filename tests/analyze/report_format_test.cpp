// The one duration format of every analyze report: the unit follows the value as printed.
#include <gtest/gtest.h>

#include "report_output.h"

namespace edgep4 {
namespace {

TEST(FormatDuration, AValueThatRoundsUpToAThousandTakesTheNextUnit) {
  EXPECT_EQ(format_duration_ns(340), "340 ns");
  EXPECT_EQ(format_duration_ns(999.4), "999 ns");
  EXPECT_EQ(format_duration_ns(999.5), "1.00 µs");         // not "1000 ns"
  EXPECT_EQ(format_duration_ns(999994), "999.99 µs");
  EXPECT_EQ(format_duration_ns(999995), "1.000 ms");       // not "1000.00 µs"
  EXPECT_EQ(format_duration_ns(999999499), "999.999 ms");
  EXPECT_EQ(format_duration_ns(999999500), "1.000 s");     // 999.9995 ms, not "1000.000 ms"
  EXPECT_EQ(format_duration_ns(1e9), "1.000 s");
  EXPECT_EQ(format_duration_ns(-999999500), "-1.000 s");
  EXPECT_EQ(format_duration_ns(4.2e12), "4200.000 s");    // seconds are the largest unit
}

}  // namespace
}  // namespace edgep4
