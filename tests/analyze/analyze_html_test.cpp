// The HTML report renders in a real browser: headless Chromium takes a screenshot and dumps
// the DOM; the page's own error hook and Chromium's console log must both stay silent.
#include <gtest/gtest.h>

#include <regex>

#include "analyze_captures.h"
#include "test_support.h"

using namespace edgep4;
using namespace edgep4::testing;

namespace {

constexpr std::uint64_t kHtmlMs = 1000000;

std::string chromium_command(const ScratchDir& dir, const std::string& mode, const std::filesystem::path& page) {
  return "chromium --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking "
         "--disable-component-update --disable-sync --enable-logging=stderr --v=0 --user-data-dir=" +
         shell_quote((dir / ("profile-" + mode.substr(2, 6))).string()) + " --window-size=1200,900 " + mode + " " +
         shell_quote("file://" + page.string());
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(AnalyzeHtml, SelfContainedPageRendersInChromiumWithoutErrors) {
  ScratchDir dir;
  std::vector<TestFrame> before, after;
  for (int k = 0; k < 2000; ++k) {  // a circle with a little tremor, suppressed to every 5th command
    TestFrame f;
    f.sid = static_cast<std::uint16_t>(k);
    f.capture_ns = k * kHtmlMs;
    f.x = static_cast<std::int16_t>(3000 * std::cos(k / 318.0) + 20 * std::sin(k * 0.9));
    f.y = static_cast<std::int16_t>(3000 * std::sin(k / 318.0) + 20 * std::cos(k * 1.3));
    before.push_back(f);
    if (k % 5 == 0) {
      f.capture_ns += 40000;
      f.telemetry = telemetry_with(0, 150 + (k % 97), wire::TaskKind::tremor_suppression);
      after.push_back(f);
      TestFrame clone = f;  // a correction arriving at the same host, for the loop plot
      clone.sid = static_cast<std::uint16_t>(30000 + k);
      clone.dst_port = 18008;
      clone.telemetry = telemetry_with(0, 320, wire::TaskKind::pose_correction, wire::kFlagClone, 1, 1);
      TestFrame feedback = clone;
      feedback.telemetry.reset();
      feedback.capture_ns = f.capture_ns + 100000;
      clone.capture_ns = feedback.capture_ns + 60000 + 100 * (k % 50);
      after.push_back(feedback);
      after.push_back(clone);
    }
  }
  write_capture(dir / "before.pcap", before);
  write_capture(dir / "after.pcap", after);
  write_text(dir / "cfg.json", R"({"udp_ports": [18007, 18008], "port_classes": {"18007": "operator_command", "18008": "robot_feedback"}})");
  const auto page = dir / "report.html";
  auto r = run_edgep4({"analyze", "--quiet", "--config", (dir / "cfg.json").string(), "--html", page.string(),
                       "--before", (dir / "before.pcap").string(), (dir / "after.pcap").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = slurp(page);
  // Self-contained: no scripts, styles or images from elsewhere.
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(std::regex_search(html, std::regex("href=\"(https?:|//)")), false);
  EXPECT_EQ(std::regex_search(html, std::regex("url\\(")), false);
  EXPECT_GE(count(html, "<svg "), 4u);  // residence histogram + CDF, loop CDF, trajectory
  EXPECT_NE(html.find("Residence time CDF: operator_command"), std::string::npos);
  EXPECT_NE(html.find("Pose-correction loop delay CDF"), std::string::npos);
  EXPECT_NE(html.find("before suppression"), std::string::npos);
  EXPECT_NE(html.find("after suppression"), std::string::npos);

  if (run_shell("command -v chromium").exit_code != 0)
    GTEST_SKIP() << "chromium is not installed (scripts/install-deps installs it): browser rendering not checked";

  const auto shot = dir / "shot.png";
  auto s = run_shell(chromium_command(dir, "--screenshot=" + shell_quote(shot.string()), page));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  ASSERT_TRUE(std::filesystem::exists(shot)) << s.err;
  EXPECT_GT(std::filesystem::file_size(shot), 20000u);  // a blank 1200x900 PNG is a few KiB
  EXPECT_EQ(slurp(shot).substr(1, 3), "PNG");
  EXPECT_EQ(s.err.find(":CONSOLE"), std::string::npos) << s.err;

  auto dom = run_shell(chromium_command(dir, "--dump-dom", page));
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  EXPECT_NE(dom.out.find("data-rendered=\"yes\""), std::string::npos);  // the last script ran
  EXPECT_EQ(dom.out.find("data-errors=\""), std::string::npos);         // the error hook never fired
  EXPECT_EQ(dom.err.find(":CONSOLE"), std::string::npos) << dom.err;
  EXPECT_GE(count(dom.out, "<svg "), 4u);
}
