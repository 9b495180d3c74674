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
MapsFile parse_maps_file(const std::string& text, const std::string& origin);

struct TestRunResult {
  std::uint32_t retval = 0;        // TC_ACT_*
  std::vector<std::uint8_t> data;  // the frame as the program left it
  std::uint32_t reason = 0;        // skb->cb[0]: the model's Reason
  std::optional<std::uint16_t> out_port, clone_port;  // cb[1], cb[2] (port + 1; 0 = none)
  std::uint32_t duration_ns = 0;   // the kernel's mean per run
};

// The maps of one program, by name: a freshly loaded object's, or those a deploy pinned
// (bpffs), which `task` and unload open without the object.
class MapSet {
 public:
  MapSet() = default;
  ~MapSet();
  MapSet(MapSet&& other) noexcept;
  MapSet& operator=(MapSet&&) = delete;
  MapSet(const MapSet&) = delete;
  MapSet& operator=(const MapSet&) = delete;

  // Opens DIR/<name> for every layout not filled by the program alone (counters are opened
  // too: they are read). RuntimeError naming the pin that is missing.
  static MapSet open_pinned(const std::filesystem::path& dir, const std::vector<MapLayout>& layouts);

  void add(std::string name, int fd, bool owned);
  int fd(std::string_view name) const;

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

 private:
  struct Map {
    std::string name;
    int fd;
    bool owned;
  };
  std::vector<Map> maps_;
};

class LoadedProgram {
 public:
  // Opens and loads `object` (the verifier runs here).
  explicit LoadedProgram(const std::filesystem::path& object);
  ~LoadedProgram();
  LoadedProgram(const LoadedProgram&) = delete;
  LoadedProgram& operator=(const LoadedProgram&) = delete;

  int program_fd() const;
  MapSet& maps() { return maps_; }
  const MapSet& maps() const { return maps_; }
  // The object's key and value sizes of a map must be those maps.json declares (a rendered
  // directory of another edgep4 version, or a hand-edited program, fails here).
  void check_layouts(const std::vector<MapLayout>& layouts) const;

  // BPF_PROG_TEST_RUN on one frame arriving on `ingress_ifindex` (skb->ingress_ifindex).
  TestRunResult test_run(std::span<const std::uint8_t> frame, std::uint32_t ingress_ifindex,
                         std::uint32_t repeat = 1) const;

  // Pins every map as DIR/<name> and the program as DIR/program.
  void pin(const std::filesystem::path& dir);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  MapSet maps_;
};

// BPF_PROG_TEST_RUN on a program fd (LoadedProgram::test_run; any loaded or pinned program).
TestRunResult test_run_program(int program_fd, std::span<const std::uint8_t> frame, std::uint32_t ingress_ifindex,
                               std::uint32_t repeat = 1);

// The pinned program DIR/program (a new fd; the caller closes it).
int open_pinned_program(const std::filesystem::path& dir);
// Removes DIR/<name> pins this layout set names, DIR/program and DIR itself (missing is fine).
void unpin_all(const std::filesystem::path& dir, const std::vector<MapLayout>& layouts);

// tc clsact ingress: attach `program_fd` to `ifindex` (creating the clsact qdisc when the
// interface has none: `created_hook` says so, for detach to remove it again).
struct TcAttachment {
  std::uint32_t ifindex = 0;
  std::uint32_t handle = 0, priority = 0;
  bool created_hook = false;
};
// `replace_id`: the program id attached there now that may be replaced (0: the filter must
// be free); attaching over another program is refused, naming it.
TcAttachment tc_attach(std::uint32_t ifindex, int program_fd, std::uint32_t replace_id = 0);
void tc_detach(const TcAttachment& attachment);
// The id of the program at (handle, priority) of ifindex's tc ingress; 0 when none.
std::uint32_t tc_attached_program(std::uint32_t ifindex, std::uint32_t handle = 1, std::uint32_t priority = 1);
std::uint32_t program_id(int program_fd);

// Number of possible CPUs (the per-CPU maps' value count).
unsigned possible_cpus();

}  // namespace edgep4::ebpf
