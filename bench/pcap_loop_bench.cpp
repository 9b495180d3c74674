// The baseline for the analyze benchmark: a bare libpcap read loop (open with nanosecond
// precision, pcap_next_ex until the end, touch each frame's first byte). Prints frames,
// seconds and frames per second. Usage: pcap_loop_bench CAPTURE
#include <pcap/pcap.h>

#include <chrono>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CAPTURE\n", argv[0]);
    return 2;
  }
  char err[PCAP_ERRBUF_SIZE] = {0};
  const auto start = std::chrono::steady_clock::now();
  pcap_t* p = pcap_open_offline_with_tstamp_precision(argv[1], PCAP_TSTAMP_PRECISION_NANO, err);
  if (!p) {
    std::fprintf(stderr, "%s: %s\n", argv[1], err);
    return 2;
  }
  pcap_pkthdr* h = nullptr;
  const u_char* data = nullptr;
  unsigned long long frames = 0, bytes = 0, checksum = 0;
  while (pcap_next_ex(p, &h, &data) == 1) {
    ++frames;
    bytes += h->caplen;
    checksum += data[h->caplen / 2];  // read the frame, so the loop cannot be optimised into nothing
  }
  pcap_close(p);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("pcap_loop: %llu frames, %llu bytes in %.3f s: %.0f frames/s (checksum %llu)\n", frames, bytes, s,
              frames / s, checksum);
  return 0;
}
