// The classic-pcap reader (lib/wire/pcap_io.cpp, ClassicRecords) against libpcap itself:
// for the same bytes both must give the same frames and the same error, word for word, at
// every place a file can be cut. The one intended difference: a record longer than the
// file's snaplen, which libpcap silently cuts and EdgeP4 refuses.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "error.h"
#include "pcap_io.h"
#include "test_support.h"

namespace edgep4 {
namespace {
using testing::ScratchDir;
using testing::write_text;

struct Layout {
  bool big_endian = false;
  bool nanoseconds = true;
  std::uint16_t major = 2, minor = 4;
  std::uint32_t snaplen = 65535;
};

void put32(std::string& out, std::uint32_t v, bool big) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>(v >> (8 * (big ? 3 - i : i))));
}
void put16(std::string& out, std::uint16_t v, bool big) {
  out.push_back(static_cast<char>(big ? v >> 8 : v));
  out.push_back(static_cast<char>(big ? v : v >> 8));
}

std::string file_header(const Layout& l) {
  std::string h;
  put32(h, l.nanoseconds ? 0xA1B23C4Du : 0xA1B2C3D4u, l.big_endian);
  put16(h, l.major, l.big_endian);
  put16(h, l.minor, l.big_endian);
  put32(h, 0, l.big_endian);
  put32(h, 0, l.big_endian);
  put32(h, l.snaplen, l.big_endian);
  put32(h, 1, l.big_endian);  // Ethernet
  return h;
}

// A record whose header states `caplen` and `len` (swapped in the file for old versions,
// as libpcap expects them) with `stored` bytes after it.
std::string record(const Layout& l, std::uint32_t sec, std::uint32_t frac, std::uint32_t caplen, std::uint32_t len,
                   std::size_t stored, char fill) {
  std::string r;
  put32(r, sec, l.big_endian);
  put32(r, frac, l.big_endian);
  const bool swapped = l.major == 2 && l.minor < 3;
  put32(r, swapped ? len : caplen, l.big_endian);
  put32(r, swapped ? caplen : len, l.big_endian);
  r.append(stored, fill);
  return r;
}

struct Outcome {
  std::vector<std::string> frames;  // "ts len bytes-hash"
  std::string error;
};

Outcome read_all(const std::filesystem::path& file, PcapReader::Backend backend) {
  Outcome o;
  try {
    PcapReader reader(file, backend);
    CapturedFrame f;
    while (reader.next(f)) {
      std::uint64_t sum = 0;
      for (std::uint8_t b : f.bytes) sum = sum * 131 + b;
      o.frames.push_back(std::to_string(f.timestamp_ns) + " " + std::to_string(f.original_length) + " " +
                         std::to_string(f.bytes.size()) + " " + std::to_string(sum));
    }
  } catch (const InputError& e) {
    o.error = e.what();
  }
  return o;
}

void expect_same_as_libpcap(const std::filesystem::path& file, const std::string& what) {
  const Outcome ours = read_all(file, PcapReader::Backend::automatic);
  const Outcome theirs = read_all(file, PcapReader::Backend::libpcap);
  EXPECT_EQ(ours.frames, theirs.frames) << what;
  EXPECT_EQ(ours.error, theirs.error) << what;
}

// Every prefix of a small capture, in each byte order and time unit: truncated headers,
// truncated records, the end of the file at a record boundary.
TEST(PcapReader, EveryCutOfAFileReadsAsLibpcapReadsIt) {
  ScratchDir dir;
  for (bool big : {false, true}) {
    for (bool ns : {false, true}) {
      Layout l;
      l.big_endian = big;
      l.nanoseconds = ns;
      std::string bytes = file_header(l);
      bytes += record(l, 1668384000, 999999, 60, 60, 60, 'a');
      bytes += record(l, 1668384001, 5, 122, 200, 122, 'b');
      bytes += record(l, 7, 999999, 1, 1, 1, 'c');
      for (std::size_t cut = 0; cut <= bytes.size(); ++cut) {
        write_text(dir / "cut.pcap", bytes.substr(0, cut));
        expect_same_as_libpcap(dir / "cut.pcap",
                               "big-endian " + std::to_string(big) + " ns " + std::to_string(ns) + " cut at " +
                                   std::to_string(cut));
      }
    }
  }
}

// The record header's times are unsigned (draft-ietf-opsawg-pcap). libpcap 1.10 sign-extends
// the seconds of a file in the reader's own byte order and not of a swapped one, so a time
// past 2038 read through it became 584 years or a negative second, by byte order; EdgeP4
// reads both as unsigned.
TEST(PcapReader, TimesPast2038AreUnsignedInEitherByteOrder) {
  ScratchDir dir;
  for (bool big : {false, true}) {
    for (bool ns : {false, true}) {
      Layout l;
      l.big_endian = big;
      l.nanoseconds = ns;
      write_text(dir / "late.pcap", file_header(l) + record(l, 0x80000001u, 0xFFFFFFF0u, 60, 60, 60, 'a'));
      const Outcome o = read_all(dir / "late.pcap", PcapReader::Backend::automatic);
      ASSERT_EQ(o.frames.size(), 1u) << o.error;
      const std::uint64_t fraction = ns ? 0xFFFFFFF0ull : 0xFFFFFFF0ull * 1000;
      EXPECT_EQ(o.frames[0].substr(0, o.frames[0].find(' ')), std::to_string(0x80000001ull * 1000000000ull + fraction))
          << "big-endian " << big << " ns " << ns;
    }
  }
}

TEST(PcapReader, OldVersionsWithSwappedLengthsReadAsLibpcapReadsThem) {
  ScratchDir dir;
  for (std::uint16_t minor : {0, 2, 3}) {
    Layout l;
    l.minor = minor;
    std::string bytes = file_header(l) + record(l, 1, 2, 40, 60, 40, 'x') + record(l, 3, 4, 60, 60, 60, 'y');
    write_text(dir / "old.pcap", bytes);
    expect_same_as_libpcap(dir / "old.pcap", "version 2." + std::to_string(minor));
    EXPECT_EQ(read_all(dir / "old.pcap", PcapReader::Backend::automatic).frames.size(), 2u);
  }
}

TEST(PcapReader, RecordsBeyondTheLargestLengthAreDamageInBothReaders) {
  ScratchDir dir;
  for (std::uint32_t snaplen : {0u, 64u, 65535u, 262144u, 300000u}) {
    Layout l;
    l.snaplen = snaplen;
    // 2 GiB claimed, and one just past libpcap's 262144-byte maximum for Ethernet.
    for (std::uint32_t caplen : {0x80000000u, 262145u}) {
      write_text(dir / "huge.pcap", file_header(l) + record(l, 1, 0, 10, 10, 10, 'a') +
                                        record(l, 2, 0, caplen, caplen, 100, 'b'));
      const Outcome ours = read_all(dir / "huge.pcap", PcapReader::Backend::automatic);
      expect_same_as_libpcap(dir / "huge.pcap", "snaplen " + std::to_string(snaplen));
      EXPECT_NE(ours.error.find("damaged capture after frame 1: invalid packet capture length"), std::string::npos)
          << ours.error;
    }
  }
}

// libpcap cuts such a record to the snaplen and reads the rest of the frame as the next
// record; EdgeP4 names the frame and stops.
TEST(PcapReader, ARecordLongerThanTheSnaplenIsRefusedWhereLibpcapCutsIt) {
  ScratchDir dir;
  Layout l;
  l.snaplen = 64;
  write_text(dir / "long.pcap", file_header(l) + record(l, 1, 0, 60, 60, 60, 'a') + record(l, 2, 0, 100, 100, 100, 'b'));
  const Outcome ours = read_all(dir / "long.pcap", PcapReader::Backend::automatic);
  EXPECT_EQ(ours.frames.size(), 1u);
  EXPECT_EQ(ours.error, (dir / "long.pcap").string() +
                            ": frame 2: record of 100 bytes is longer than the file's snaplen 64: the capture is damaged");
  const Outcome theirs = read_all(dir / "long.pcap", PcapReader::Backend::libpcap);
  ASSERT_EQ(theirs.frames.size(), 2u);
  EXPECT_NE(theirs.frames[1].find(" 100 64 "), std::string::npos) << "libpcap: len 100, cut to 64: " << theirs.frames[1];

  // The same record cut short: libpcap first reads the snaplen's worth, and says so.
  for (std::size_t stored : {30u, 80u}) {
    write_text(dir / "short.pcap", file_header(l) + record(l, 2, 0, 100, 100, stored, 'b'));
    expect_same_as_libpcap(dir / "short.pcap", "stored " + std::to_string(stored));
  }
}

// Records across the reader's 1 MiB blocks, up to the largest libpcap allows.
TEST(PcapReader, ManyRecordsOfEverySizeAcrossBlocks) {
  ScratchDir dir;
  Layout l;
  l.snaplen = 262144;
  std::string bytes = file_header(l);
  std::uint32_t size = 1;
  for (int i = 0; bytes.size() < (5u << 20); ++i) {
    size = (size * 7919 + 13) % 70000 + 1;
    if (i % 37 == 0) size = 262144;
    bytes += record(l, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i * 3), size, size + 4, size,
                    static_cast<char>('a' + i % 26));
  }
  write_text(dir / "big.pcap", bytes);
  const Outcome ours = read_all(dir / "big.pcap", PcapReader::Backend::automatic);
  EXPECT_EQ(ours.error, "");
  EXPECT_GT(ours.frames.size(), 100u);
  expect_same_as_libpcap(dir / "big.pcap", "5 MiB of records");
}

}  // namespace
}  // namespace edgep4
