#pragma once
// The eBPF target's one seam to the kernel: a compiled edgep4.bpf.o opened and loaded with
// libbpf, its maps filled from maps.json and read back, its program run on a frame with
// BPF_PROG_TEST_RUN, attached at tc ingress and pinned. Errors are RuntimeErrors naming
// the step and the kernel's reason (for a verifier rejection, the end of its log).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ebpf_maps.h"
#include "process_runner.h"

namespace edgep4::ebpf {

// clang -O2 -g -target bpf -c SOURCE -o OBJECT, with the host's multiarch include
// directory (Debian keeps asm/types.h there). Throws RuntimeError with clang's output.
std::vector<std::string> compile_command(const std::filesystem::path& source, const std::filesystem::path& object,
                                         const std::string& clang = "clang");
void compile_program(ProcessRunner& runner, const std::filesystem::path& source, const std::filesystem::path& object,
                     const std::string& clang = "clang");

// maps.json as read back: the layouts it declares and the entries it holds.
struct MapsFile {
  std::vector<MapLayout> layouts;
  std::vector<MapEntry> entries;
  unsigned fsr_cells = 0;
  std::uint16_t udp_port = 0;
};
MapsFile load_maps_file(const std::filesystem::path& file);  // InputError naming file and field

struct TestRunResult {
  std::uint32_t retval = 0;        // TC_ACT_*
  std::vector<std::uint8_t> data;  // the frame as the program left it
  std::uint32_t reason = 0;        // skb->cb[0]: the model's Reason
  std::optional<std::uint16_t> out_port, clone_port;  // cb[1], cb[2] (port + 1; 0 = none)
  std::uint32_t duration_ns = 0;   // the kernel's mean per run
};

class LoadedProgram {
 public:
  // Opens and loads `object` (the verifier runs here).
  explicit LoadedProgram(const std::filesystem::path& object);
  ~LoadedProgram();
  LoadedProgram(const LoadedProgram&) = delete;
  LoadedProgram& operator=(const LoadedProgram&) = delete;

  int program_fd() const;
  int map_fd(std::string_view name) const;
  // The object's key and value sizes of a map must be those maps.json declares (a rendered
  // directory of another edgep4 version, or a hand-edited program, fails here).
  void check_layouts(const std::vector<MapLayout>& layouts) const;

  void update(const MapLayout& map, std::span<const std::uint8_t> key, std::span<const std::uint8_t> value);
  std::optional<std::vector<std::uint8_t>> lookup(const MapLayout& map, std::span<const std::uint8_t> key) const;
  bool erase(const MapLayout& map, std::span<const std::uint8_t> key);
  std::vector<std::vector<std::uint8_t>> keys(const MapLayout& map) const;
  // Per-CPU maps: the values of every CPU summed field by field.
  std::vector<std::uint64_t> percpu_sums(const MapLayout& map, std::uint32_t key) const;

  // Writes `entries` (encoded with their map's layout); throws naming the entry on failure.
  void write_entries(const std::vector<MapLayout>& layouts, const std::vector<MapEntry>& entries);
  // Entries whose map value differs from what the entry says ("map key: expected ..., found ...").
  std::vector<std::string> verify_entries(const std::vector<MapLayout>& layouts,
                                          const std::vector<MapEntry>& entries) const;

  // BPF_PROG_TEST_RUN on one frame arriving on `ingress_ifindex` (skb->ingress_ifindex).
  TestRunResult test_run(std::span<const std::uint8_t> frame, std::uint32_t ingress_ifindex,
                         std::uint32_t repeat = 1) const;

  void pin_maps(const std::filesystem::path& dir);
  void pin_program(const std::filesystem::path& file);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// tc clsact ingress: attach `program_fd` to `ifindex` (creating the clsact qdisc when the
// interface has none: `created_hook` says so, for detach to remove it again).
struct TcAttachment {
  std::uint32_t ifindex = 0;
  std::uint32_t handle = 0, priority = 0;
  bool created_hook = false;
};
TcAttachment tc_attach(std::uint32_t ifindex, int program_fd);
void tc_detach(const TcAttachment& attachment);

// Number of possible CPUs (the per-CPU maps' value count).
unsigned possible_cpus();

}  // namespace edgep4::ebpf
