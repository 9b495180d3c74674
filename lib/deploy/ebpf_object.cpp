#include "ebpf_object.h"

#include <bpf/bpf.h>
#include <bpf/libbpf.h>
#include <linux/bpf.h>
#include <net/if.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <mutex>

#include <unistd.h>

#include "error.h"
#include "identifier.h"
#include "json_input.h"

namespace edgep4::ebpf {
namespace fs = std::filesystem;

namespace {

// libbpf reports through one process-wide print callback; the messages of the call in
// progress are collected here so an error can quote the kernel (the verifier's log).
std::mutex g_log_mutex;
std::string* g_log = nullptr;

int collect_libbpf_output(enum libbpf_print_level level, const char* format, va_list args) {
  if (level == LIBBPF_DEBUG || !g_log) return 0;
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  if (n > 0) {
    // A verifier log arrives as one message of up to megabytes.
    std::string text(static_cast<std::size_t>(n) + 1, '\0');
    std::vsnprintf(text.data(), text.size(), format, args);
    text.pop_back();
    g_log->append(text);
  }
  return 0;
}

class LibbpfLog {
 public:
  LibbpfLog() : lock_(g_log_mutex) {
    g_log = &text_;
    previous_ = libbpf_set_print(collect_libbpf_output);
  }
  ~LibbpfLog() {
    libbpf_set_print(previous_);
    g_log = nullptr;
  }
  // The last `lines` lines: a verifier log is long, its reason is at the end.
  std::string tail(std::size_t lines = 25) const {
    std::size_t at = text_.size(), seen = 0;
    while (at > 0 && seen <= lines) {
      at = text_.rfind('\n', at - 1);
      if (at == std::string::npos) {
        at = 0;
        break;
      }
      ++seen;
    }
    return text_.substr(at);
  }

 private:
  std::lock_guard<std::mutex> lock_;
  std::string text_;
  libbpf_print_fn_t previous_ = nullptr;
};

std::string errno_text(int err) { return std::strerror(err < 0 ? -err : err); }

MapKind kind_from_name(const JsonField& f) {
  const std::string s = f.as_string();
  for (MapKind k : {MapKind::hash, MapKind::array, MapKind::percpu_array})
    if (map_kind_name(k) == s) return k;
  f.fail("unknown map type (expected hash, array or percpu_array)");
}

std::vector<MapField> fields_from(const JsonField& list) {
  std::vector<MapField> out;
  for (const auto& f : list.items()) {
    MapField m;
    m.name = f.at("name").as_string();
    m.offset = static_cast<unsigned>(f.at("offset").as_int(0, 4096));
    m.bytes = static_cast<unsigned>(f.at("bytes").as_int(1, 8));
    if (m.bytes != 1 && m.bytes != 2 && m.bytes != 4 && m.bytes != 8) f.at("bytes").fail("must be 1, 2, 4 or 8");
    m.is_signed = f.get_bool("signed", false);
    m.is_lock = f.get_bool("lock", false);
    m.is_padding = f.get_bool("padding", false);
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<FieldValue> values_from(const JsonField& object) {
  std::vector<FieldValue> out;
  for (const auto& key : object.keys()) out.push_back({key, object.at(key).as_int()});
  return out;
}

std::string hex(std::span<const std::uint8_t> bytes) {
  std::string s;
  for (auto b : bytes) s += fmt::format("{:02x}", b);
  return s;
}

std::string describe(const std::vector<FieldValue>& fields) {
  std::string s;
  for (const auto& f : fields) s += fmt::format("{}{}={}", s.empty() ? "" : " ", f.field, f.value);
  return s;
}

}  // namespace

std::vector<std::string> compile_command(const fs::path& source, const fs::path& object, const std::string& clang) {
  std::vector<std::string> argv = {clang, "-O2", "-g", "-target", "bpf", "-Wall", "-Werror"};
  // Debian and Ubuntu keep <asm/types.h>, which <linux/bpf.h> includes, under the host's
  // multiarch directory; clang's BPF target does not search it.
#if defined(__x86_64__)
  const char* multiarch = "/usr/include/x86_64-linux-gnu";
#elif defined(__aarch64__)
  const char* multiarch = "/usr/include/aarch64-linux-gnu";
#else
  const char* multiarch = nullptr;
#endif
  if (multiarch && fs::exists(multiarch)) argv.insert(argv.end(), {"-I", multiarch});
  argv.insert(argv.end(), {"-c", source.string(), "-o", object.string()});
  return argv;
}

void compile_program(ProcessRunner& runner, const fs::path& source, const fs::path& object, const std::string& clang) {
  ProcessRequest request;
  request.argv = compile_command(source, object, clang);
  const ProcessResult r = runner.run(request);
  if (!r.ok())
    throw RuntimeError(fmt::format("compiling {} failed ({}):\n{}{}", source.string(), fmt::join(request.argv, " "),
                                   r.out, r.err));
}

MapsFile load_maps_file(const fs::path& file) { return parse_maps_file(read_text_file(file), file.string()); }

MapsFile parse_maps_file(const std::string& text, const std::string& origin) {
  const fs::path file = origin;
  const JsonDocument doc = JsonDocument::parse(text, origin);
  const JsonField root = doc.root();
  if (root.at("format").as_string() != "edgep4.ebpf-maps/1")
    root.at("format").fail("not an edgep4 eBPF maps file of format edgep4.ebpf-maps/1");
  MapsFile out;
  out.fsr_cells = static_cast<unsigned>(root.at("fsr_cells").as_int(1, 256));
  out.udp_port = static_cast<std::uint16_t>(root.at("udp_port").as_int(0, 65535));
  for (const auto& m : root.at("maps").items()) {
    MapLayout l;
    l.name = m.at("name").as_string();
    // The name becomes a pin path under the pin directory: a plain identifier, as the kernel
    // keeps (15 characters), never a path.
    if (!is_code_identifier(l.name) || l.name.size() > 15)
      m.at("name").fail("not a map name (a plain identifier of at most 15 characters)");
    l.kind = kind_from_name(m.at("type"));
    l.max_entries = static_cast<std::size_t>(m.at("max_entries").as_int(1, 0xFFFFFFFF));
    l.key_size = static_cast<unsigned>(m.at("key_size").as_int(1, 512));
    l.value_size = static_cast<unsigned>(m.at("value_size").as_int(1, 65536));
    l.key = fields_from(m.at("key"));
    l.value = fields_from(m.at("value"));
    const std::string filler = m.at("filled_by").as_string();
    if (filler == "deploy") l.filled_by = MapFiller::deploy;
    else if (filler == "program") l.filled_by = MapFiller::program;
    else if (filler == "maps.json") l.filled_by = MapFiller::maps_json;
    else m.at("filled_by").fail("expected maps.json, deploy or program");
    l.description = m.get_string("description", "");
    out.layouts.push_back(std::move(l));
  }
  const auto entries = root.at("entries").items();
  out.entries.reserve(entries.size());
  for (const auto& e : entries) {
    MapEntry entry{e.at("map").as_string(), values_from(e.at("key")), values_from(e.at("value"))};
    const auto layout = std::find_if(out.layouts.begin(), out.layouts.end(),
                                     [&](const MapLayout& l) { return l.name == entry.map; });
    if (layout == out.layouts.end()) e.at("map").fail("no map of that name in \"maps\"");
    if (layout->filled_by != MapFiller::maps_json) e.at("map").fail("this map is filled by " + std::string(map_filler_name(layout->filled_by)));
    // Encoding checks every field now, so a bad entry fails before anything is loaded.
    encode_fields(layout->key, entry.key, fmt::format("{}: {}.key", file.string(), e.path()));
    encode_fields(layout->value, entry.value, fmt::format("{}: {}.value", file.string(), e.path()));
    out.entries.push_back(std::move(entry));
  }
  return out;
}

unsigned possible_cpus() {
  const int n = libbpf_num_possible_cpus();
  if (n <= 0) throw RuntimeError("libbpf cannot count the possible CPUs: " + errno_text(n));
  return static_cast<unsigned>(n);
}

struct LoadedProgram::Impl {
  bpf_object* object = nullptr;
  bpf_program* program = nullptr;
  fs::path path;
};

LoadedProgram::LoadedProgram(const fs::path& object) : impl_(std::make_unique<Impl>()) {
  impl_->path = object;
  LibbpfLog log;
  impl_->object = bpf_object__open_file(object.c_str(), nullptr);
  if (!impl_->object)
    throw RuntimeError(fmt::format("opening {} with libbpf failed: {}\n{}", object.string(), errno_text(errno), log.tail()));
  impl_->program = bpf_object__find_program_by_name(impl_->object, std::string(kProgramName).c_str());
  if (!impl_->program) {
    bpf_object__close(impl_->object);
    throw RuntimeError(fmt::format("{} has no program {}", object.string(), kProgramName));
  }
  const int err = bpf_object__load(impl_->object);
  if (err) {
    const std::string tail = log.tail();
    bpf_object__close(impl_->object);
    throw RuntimeError(fmt::format("loading {} failed ({}); the kernel said:\n{}", object.string(), errno_text(err), tail));
  }
  bpf_map* m = nullptr;
  bpf_object__for_each_map(m, impl_->object) maps_.add(bpf_map__name(m), bpf_map__fd(m), false);
}

LoadedProgram::~LoadedProgram() {
  if (impl_ && impl_->object) bpf_object__close(impl_->object);
}

int LoadedProgram::program_fd() const { return bpf_program__fd(impl_->program); }

MapSet::~MapSet() {
  for (const auto& m : maps_)
    if (m.owned && m.fd >= 0) ::close(m.fd);
}

MapSet::MapSet(MapSet&& other) noexcept : maps_(std::move(other.maps_)) { other.maps_.clear(); }

MapSet MapSet::open_pinned(const fs::path& dir, const std::vector<MapLayout>& layouts) {
  MapSet set;
  for (const auto& l : layouts) {
    if (l.name == kScanScratchMap) continue;
    const fs::path pin = dir / l.name;
    const int fd = bpf_obj_get(pin.c_str());
    if (fd < 0) throw RuntimeError(fmt::format("opening the pinned map {} failed: {}", pin.string(), errno_text(errno)));
    set.add(l.name, fd, true);
  }
  return set;
}

void MapSet::add(std::string name, int fd, bool owned) { maps_.push_back({std::move(name), fd, owned}); }

int MapSet::fd(std::string_view name) const {
  for (const auto& m : maps_)
    if (m.name == name) return m.fd;
  throw RuntimeError(fmt::format("no map {}", name));
}

void LoadedProgram::check_layouts(const std::vector<MapLayout>& layouts) const {
  for (const auto& l : layouts) {
    bpf_map* m = bpf_object__find_map_by_name(impl_->object, l.name.c_str());
    if (!m) throw RuntimeError(fmt::format("{} has no map {} (maps.json declares it)", impl_->path.string(), l.name));
    if (bpf_map__key_size(m) != l.key_size || bpf_map__value_size(m) != l.value_size ||
        bpf_map__max_entries(m) != l.max_entries)
      throw RuntimeError(fmt::format("{}: map {} has key {} B, value {} B, {} entries; maps.json says {} B, {} B, {}: "
                                     "the program and maps.json are not from one render",
                                     impl_->path.string(), l.name, bpf_map__key_size(m), bpf_map__value_size(m),
                                     bpf_map__max_entries(m), l.key_size, l.value_size, l.max_entries));
  }
}

void MapSet::update(const MapLayout& map, std::span<const std::uint8_t> key, std::span<const std::uint8_t> value) {
  // The kernel reads key_size and value_size bytes whatever the buffers hold.
  if (key.size() != map.key_size || value.size() != map.value_size)
    throw RuntimeError(fmt::format("map {}: a {}-byte key and {}-byte value for a map of {} and {} bytes", map.name,
                                   key.size(), value.size(), map.key_size, map.value_size));
  if (bpf_map_update_elem(fd(map.name), key.data(), value.data(), BPF_ANY) != 0)
    throw RuntimeError(fmt::format("writing map {} key {} failed: {}", map.name, hex(key), errno_text(errno)));
}

std::optional<std::vector<std::uint8_t>> MapSet::lookup(const MapLayout& map, std::span<const std::uint8_t> key) const {
  if (key.size() != map.key_size)
    throw RuntimeError(fmt::format("map {}: a {}-byte key for a map of {}-byte keys", map.name, key.size(), map.key_size));
  const std::size_t per_cpu = (map.value_size + 7) / 8 * 8;
  std::vector<std::uint8_t> value(map.kind == MapKind::percpu_array ? per_cpu * possible_cpus() : map.value_size);
  if (bpf_map_lookup_elem(fd(map.name), key.data(), value.data()) != 0) {
    if (errno == ENOENT) return std::nullopt;
    throw RuntimeError(fmt::format("reading map {} key {} failed: {}", map.name, hex(key), errno_text(errno)));
  }
  return value;
}

bool MapSet::erase(const MapLayout& map, std::span<const std::uint8_t> key) {
  if (key.size() != map.key_size)
    throw RuntimeError(fmt::format("map {}: a {}-byte key for a map of {}-byte keys", map.name, key.size(), map.key_size));
  if (bpf_map_delete_elem(fd(map.name), key.data()) == 0) return true;
  if (errno == ENOENT) return false;
  throw RuntimeError(fmt::format("deleting map {} key {} failed: {}", map.name, hex(key), errno_text(errno)));
}

std::vector<std::vector<std::uint8_t>> MapSet::keys(const MapLayout& map) const {
  std::vector<std::vector<std::uint8_t>> out;
  std::vector<std::uint8_t> key(map.key_size), next(map.key_size);
  const int map_fd = fd(map.name);
  const void* previous = nullptr;
  while (bpf_map_get_next_key(map_fd, previous, next.data()) == 0) {
    out.push_back(next);
    key = next;
    previous = key.data();
  }
  return out;
}

std::vector<std::uint64_t> MapSet::percpu_sums(const MapLayout& map, std::uint32_t key) const {
  std::vector<std::uint8_t> k(map.key_size, 0);
  std::memcpy(k.data(), &key, std::min<std::size_t>(sizeof key, k.size()));
  const auto value = lookup(map, k);
  std::vector<std::uint64_t> sums(map.value.size(), 0);
  if (!value) return sums;
  const std::size_t per_cpu = (map.value_size + 7) / 8 * 8;
  for (std::size_t cpu = 0; cpu * per_cpu < value->size(); ++cpu) {
    const auto fields = decode_fields(map.value, std::span<const std::uint8_t>(*value).subspan(cpu * per_cpu, map.value_size));
    for (std::size_t i = 0; i < fields.size() && i < sums.size(); ++i) sums[i] += static_cast<std::uint64_t>(fields[i].value);
  }
  return sums;
}

void MapSet::write_entries(const std::vector<MapLayout>& layouts, const std::vector<MapEntry>& entries) {
  for (const auto& e : entries) {
    const MapLayout& l = find_layout(layouts, e.map);
    const auto key = encode_fields(l.key, e.key, "map " + e.map + " key");
    const auto value = encode_fields(l.value, e.value, "map " + e.map + " value");
    update(l, key, value);
  }
}

std::vector<std::string> MapSet::verify_entries(const std::vector<MapLayout>& layouts,
                                                       const std::vector<MapEntry>& entries) const {
  std::vector<std::string> diffs;
  for (const auto& e : entries) {
    const MapLayout& l = find_layout(layouts, e.map);
    const auto key = encode_fields(l.key, e.key, "map " + e.map + " key");
    const auto expected = encode_fields(l.value, e.value, "map " + e.map + " value");
    const auto found = lookup(l, key);
    if (!found) {
      diffs.push_back(fmt::format("map {} {}: missing", e.map, describe(e.key)));
      continue;
    }
    const auto got = decode_fields(l.value, *found), want = decode_fields(l.value, expected);
    if (got.size() != want.size() ||
        !std::equal(got.begin(), got.end(), want.begin(), [](const FieldValue& a, const FieldValue& b) { return a.value == b.value; }))
      diffs.push_back(fmt::format("map {} {}: expected {}, found {}", e.map, describe(e.key), describe(want), describe(got)));
  }
  return diffs;
}

TestRunResult LoadedProgram::test_run(std::span<const std::uint8_t> frame, std::uint32_t ingress_ifindex,
                                      std::uint32_t repeat) const {
  return test_run_program(program_fd(), frame, ingress_ifindex, repeat);
}

TestRunResult test_run_program(int program_fd, std::span<const std::uint8_t> frame, std::uint32_t ingress_ifindex,
                               std::uint32_t repeat) {
  TestRunResult r;
  std::vector<std::uint8_t> out(frame.size() + 256);
  __sk_buff ctx_in{}, ctx_out{};
  ctx_in.ingress_ifindex = ingress_ifindex;
  LIBBPF_OPTS(bpf_test_run_opts, opts);
  opts.data_in = frame.data();
  opts.data_size_in = static_cast<__u32>(frame.size());
  opts.data_out = out.data();
  opts.data_size_out = static_cast<__u32>(out.size());
  opts.ctx_in = &ctx_in;
  opts.ctx_size_in = sizeof ctx_in;
  opts.ctx_out = &ctx_out;
  opts.ctx_size_out = sizeof ctx_out;
  opts.repeat = repeat;
  if (bpf_prog_test_run_opts(program_fd, &opts) != 0)
    throw RuntimeError(fmt::format("BPF_PROG_TEST_RUN on a {}-byte frame failed: {}", frame.size(), errno_text(errno)));
  r.retval = opts.retval;
  out.resize(opts.data_size_out);
  r.data = std::move(out);
  r.reason = ctx_out.cb[0];
  if (ctx_out.cb[1]) r.out_port = static_cast<std::uint16_t>(ctx_out.cb[1] - 1);
  if (ctx_out.cb[2]) r.clone_port = static_cast<std::uint16_t>(ctx_out.cb[2] - 1);
  r.duration_ns = opts.duration;
  return r;
}

void LoadedProgram::pin(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RuntimeError(fmt::format("creating {} failed: {}", dir.string(), ec.message()));
  bpf_map* m = nullptr;
  bpf_object__for_each_map(m, impl_->object) {
    const std::string name = bpf_map__name(m);
    if (name.find('.') != std::string::npos) continue;  // .rodata/.bss: none in this program
    const fs::path pin = dir / name;
    if (bpf_obj_pin(bpf_map__fd(m), pin.c_str()) != 0)
      throw RuntimeError(fmt::format("pinning map {} at {} failed: {}", name, pin.string(), errno_text(errno)));
  }
  const fs::path program = dir / "program";
  if (bpf_obj_pin(program_fd(), program.c_str()) != 0)
    throw RuntimeError(fmt::format("pinning the program at {} failed: {}", program.string(), errno_text(errno)));
}

int open_pinned_program(const fs::path& dir) {
  const fs::path pin = dir / "program";
  const int fd = bpf_obj_get(pin.c_str());
  if (fd < 0) throw RuntimeError(fmt::format("opening the pinned program {} failed: {}", pin.string(), errno_text(errno)));
  return fd;
}

void unpin_all(const fs::path& dir, const std::vector<MapLayout>& layouts) {
  std::error_code ec;
  // Only the names this program pins: a user's file in the directory stays (and so does the
  // directory, which remove() then leaves).
  for (const auto& l : layouts) fs::remove(dir / l.name, ec);
  fs::remove(dir / "program", ec);
  fs::remove(dir, ec);
}

std::uint32_t program_id(int program_fd) {
  bpf_prog_info info{};
  __u32 len = sizeof info;
  if (bpf_obj_get_info_by_fd(program_fd, &info, &len) != 0) return 0;
  return info.id;
}

std::uint32_t tc_attached_program(std::uint32_t ifindex, std::uint32_t handle, std::uint32_t priority) {
  LIBBPF_OPTS(bpf_tc_hook, hook);
  hook.ifindex = static_cast<int>(ifindex);
  hook.attach_point = BPF_TC_INGRESS;
  LIBBPF_OPTS(bpf_tc_opts, opts);
  opts.handle = handle;
  opts.priority = priority;
  LibbpfLog quiet;
  if (bpf_tc_query(&hook, &opts) != 0) return 0;
  return opts.prog_id;
}

namespace {
// Whether the interface's clsact qdisc holds any filter, ingress or egress (libbpf queries one
// filter by handle and priority, not the list: iproute2's tc lists them). When tc cannot
// tell, the answer is yes, so nothing unknown is removed.
bool clsact_holds_filters(std::uint32_t ifindex) {
  char name[IF_NAMESIZE] = {};
  if (!::if_indextoname(ifindex, name)) return true;
  for (const char* hook : {"ingress", "egress"}) {
    const std::string command = fmt::format("tc filter show dev {} {} 2>/dev/null", name, hook);
    std::FILE* p = ::popen(command.c_str(), "r");
    if (!p) return true;
    std::string out;
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    if (::pclose(p) != 0 || out.find("filter") != std::string::npos) return true;
  }
  return false;
}
}  // namespace

TcAttachment tc_attach(std::uint32_t ifindex, int program_fd, std::uint32_t replace_id) {
  const std::uint32_t there = tc_attached_program(ifindex);
  if (there != 0 && there != replace_id)
    throw RuntimeError(fmt::format("ifindex {} already runs BPF program id {} at tc ingress (handle 1, priority 1), "
                                   "which edgep4 did not attach: remove it first (tc filter del dev IFACE ingress)",
                                   ifindex, there));
  LibbpfLog log;
  TcAttachment a;
  a.ifindex = ifindex;
  LIBBPF_OPTS(bpf_tc_hook, hook);
  hook.ifindex = static_cast<int>(ifindex);
  hook.attach_point = BPF_TC_INGRESS;
  const int created = bpf_tc_hook_create(&hook);
  if (created != 0 && created != -EEXIST)
    throw RuntimeError(fmt::format("creating the clsact qdisc on ifindex {} failed: {}", ifindex, errno_text(created)));
  a.created_hook = created == 0;
  LIBBPF_OPTS(bpf_tc_opts, opts);
  opts.prog_fd = program_fd;
  opts.handle = 1;
  opts.priority = 1;
  opts.flags = BPF_TC_F_REPLACE;
  const int err = bpf_tc_attach(&hook, &opts);
  if (err != 0) {
    if (a.created_hook) {
      hook.attach_point = static_cast<bpf_tc_attach_point>(BPF_TC_INGRESS | BPF_TC_EGRESS);
      bpf_tc_hook_destroy(&hook);
    }
    throw RuntimeError(fmt::format("attaching the program at tc ingress of ifindex {} failed: {}\n{}", ifindex,
                                   errno_text(err), log.tail()));
  }
  a.handle = opts.handle;
  a.priority = opts.priority;
  return a;
}

void tc_detach(const TcAttachment& a) {
  LibbpfLog log;
  LIBBPF_OPTS(bpf_tc_hook, hook);
  hook.ifindex = static_cast<int>(a.ifindex);
  hook.attach_point = BPF_TC_INGRESS;
  LIBBPF_OPTS(bpf_tc_opts, opts);
  opts.handle = a.handle;
  opts.priority = a.priority;
  const int err = bpf_tc_detach(&hook, &opts);
  if (err != 0 && err != -ENOENT && err != -ENODEV)
    throw RuntimeError(fmt::format("detaching the program from ifindex {} failed: {}", a.ifindex, errno_text(err)));
  if (a.created_hook && !clsact_holds_filters(a.ifindex)) {
    // Removes the clsact qdisc this attach created, which restores the interface; not while
    // it holds filters someone added since, which would go with it.
    hook.attach_point = static_cast<bpf_tc_attach_point>(BPF_TC_INGRESS | BPF_TC_EGRESS);
    const int d = bpf_tc_hook_destroy(&hook);
    if (d != 0 && d != -ENOENT && d != -ENODEV)
      throw RuntimeError(fmt::format("removing the clsact qdisc of ifindex {} failed: {}", a.ifindex, errno_text(d)));
  }
}

}  // namespace edgep4::ebpf
