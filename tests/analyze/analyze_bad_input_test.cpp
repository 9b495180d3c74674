// edgep4 analyze: every bad-input class through the binary (exit code and message).
#include <gtest/gtest.h>

#include <fstream>

#include "analyze_captures.h"
#include "test_support.h"

using namespace edgep4;
using namespace edgep4::testing;

namespace {

void put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xFF);
}
void put16(std::string& s, std::uint16_t v) {
  s += static_cast<char>(v & 0xFF);
  s += static_cast<char>(v >> 8);
}

// A little-endian pcapng: section header, one interface per link type, one packet on each.
std::string pcapng_with_interfaces(const std::vector<std::uint16_t>& link_types, const std::vector<std::uint8_t>& frame) {
  std::string s;
  put32(s, 0x0A0D0D0A), put32(s, 28), put32(s, 0x1A2B3C4D), put16(s, 1), put16(s, 0);
  put32(s, 0xFFFFFFFF), put32(s, 0xFFFFFFFF), put32(s, 28);
  for (auto lt : link_types) {
    put32(s, 1), put32(s, 20), put16(s, lt), put16(s, 0), put32(s, 65535), put32(s, 20);
  }
  const std::uint32_t padded = (static_cast<std::uint32_t>(frame.size()) + 3) & ~3u;
  for (std::uint32_t i = 0; i < link_types.size(); ++i) {
    put32(s, 6), put32(s, 32 + padded), put32(s, i), put32(s, 0), put32(s, 1000 + i);
    put32(s, static_cast<std::uint32_t>(frame.size())), put32(s, static_cast<std::uint32_t>(frame.size()));
    s.append(reinterpret_cast<const char*>(frame.data()), frame.size());
    s.append(padded - frame.size(), '\0');
    put32(s, 32 + padded);
  }
  return s;
}

}  // namespace

TEST(AnalyzeBadInput, MissingFile) {
  ScratchDir dir;
  auto r = run_edgep4({"analyze", (dir / "nope.pcap").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.pcap: no such file"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(AnalyzeBadInput, NotACapture) {
  ScratchDir dir;
  write_text(dir / "notes.pcap", "this is a text file, not a capture\n");
  auto r = run_edgep4({"analyze", "--json", (dir / "r.json").string(), (dir / "notes.pcap").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("notes.pcap: not a readable pcap/pcapng capture"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "r.json"));
}

TEST(AnalyzeBadInput, TruncatedLastRecordFailsWithoutWritingOutputs) {
  ScratchDir dir;
  std::vector<TestFrame> frames(3);
  write_capture(dir / "cut.pcap", frames);
  std::filesystem::resize_file(dir / "cut.pcap", std::filesystem::file_size(dir / "cut.pcap") - 20);
  auto r = run_edgep4({"analyze", "--csv", (dir / "f.csv").string(), "--json", (dir / "r.json").string(),
                       (dir / "cut.pcap").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cut.pcap: damaged capture after frame 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "f.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "r.json"));
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))  // no temp files left behind
    EXPECT_EQ(e.path().filename().string().find("f.csv"), std::string::npos) << e.path();
}

TEST(AnalyzeBadInput, PcapngWithInterfacesOfDifferentLinkTypes) {
  ScratchDir dir;
  const auto frame = test_frame_bytes(TestFrame{});
  {
    std::ofstream out(dir / "mixed.pcapng", std::ios::binary);
    out << pcapng_with_interfaces({1, 101}, frame);  // Ethernet, then raw IP
  }
  auto r = run_edgep4({"analyze", (dir / "mixed.pcapng").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("mixed.pcapng"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("link type"), std::string::npos) << r.err;
  // The same file with two Ethernet interfaces is fine.
  {
    std::ofstream out(dir / "two.pcapng", std::ios::binary);
    out << pcapng_with_interfaces({1, 1}, frame);
  }
  auto ok = run_edgep4({"analyze", "--quiet", (dir / "two.pcapng").string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("two.pcapng"), std::string::npos);
}

TEST(AnalyzeBadInput, ZeroMatchingFramesIsAnEmptyReportWithExitZero) {
  ScratchDir dir;
  TestFrame f;
  f.dst_port = 9999;
  write_capture(dir / "other.pcap", {f, f});
  auto r = run_edgep4({"analyze", "--json", (dir / "r.json").string(), (dir / "other.pcap").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("No EdgeP4 frames matched (UDP destination ports 18007)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning: no EdgeP4 frames matched"), std::string::npos) << r.err;
  const std::string j = slurp(dir / "r.json");
  EXPECT_NE(j.find("\"decoded_frames\": 0"), std::string::npos);
  EXPECT_NE(j.find("\"wrong_port\": 2"), std::string::npos);
}

TEST(AnalyzeBadInput, BadConfigAndOptionCombinations) {
  ScratchDir dir;
  write_capture(dir / "a.pcap", {TestFrame{}});
  write_text(dir / "cfg.json", R"({"clock": {"format": "sundial"}})");
  auto r = run_edgep4({"analyze", "--config", (dir / "cfg.json").string(), (dir / "a.pcap").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cfg.json: field 'clock.format'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sundial"), std::string::npos) << r.err;

  auto pair = run_edgep4({"analyze", "--before", (dir / "a.pcap").string(), (dir / "a.pcap").string(),
                          (dir / "a.pcap").string()});
  EXPECT_EQ(pair.exit_code, 2);
  EXPECT_NE(pair.err.find("--before"), std::string::npos) << pair.err;

  auto none = run_edgep4({"analyze"});
  EXPECT_EQ(none.exit_code, 2);
}

// libpcap turns LINKTYPE_RAW (101 in the file) into DLT_RAW, which is 12 on Linux and 14 on
// OpenBSD; the message names the number the file holds.
TEST(AnalyzeBadInput, NonEthernetLinkTypeIsReportedAsTheFileStatesIt) {
  ScratchDir dir;
  std::string classic;
  put32(classic, 0xA1B23C4D), put16(classic, 2), put16(classic, 4), put32(classic, 0), put32(classic, 0);
  put32(classic, 65535), put32(classic, 101);
  {
    std::ofstream out(dir / "raw.pcap", std::ios::binary);
    out << classic;
    std::ofstream ng(dir / "raw.pcapng", std::ios::binary);
    ng << pcapng_with_interfaces({101}, test_frame_bytes(TestFrame{}));
  }
  for (const char* file : {"raw.pcap", "raw.pcapng"}) {
    auto r = run_edgep4({"analyze", (dir / file).string()});
    EXPECT_EQ(r.exit_code, 2) << file;
    EXPECT_NE(r.err.find(std::string(file) + ": unsupported link type 101 (RAW)"), std::string::npos) << r.err;
  }
}
