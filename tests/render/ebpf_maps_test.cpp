// The eBPF map layouts and entries: every byte of a key and value belongs to one field (the
// control plane writes exactly the kernel's value_size), encode/decode round-trip and refuse
// what does not fit, and maps.json carries the bindings of a tasks file the way the program
// looks them up.
#include <gtest/gtest.h>

#include <set>

#include "ebpf_maps.h"
#include "ebpf_object.h"
#include "error.h"
#include "task_config.h"
#include "test_support.h"

namespace edgep4::testing {
namespace {

using ebpf::FieldValue;
using ebpf::MapField;

void expect_tiles(const std::vector<MapField>& fields, unsigned size, const std::string& what) {
  unsigned at = 0;
  std::set<std::string> names;
  for (const auto& f : fields) {
    EXPECT_EQ(f.offset, at) << what << "." << f.name << ": a gap or an overlap before it";
    EXPECT_EQ(f.offset % f.bytes, 0u) << what << "." << f.name << " is not naturally aligned";
    EXPECT_TRUE(names.insert(f.name).second) << what << ": field " << f.name << " twice";
    at = f.offset + f.bytes;
  }
  EXPECT_EQ(at, size) << what << ": the fields do not end at the size";
}

TEST(EbpfMaps, EveryByteOfEveryKeyAndValueIsAField) {
  const auto config = load_tasks(source_path("examples/tasks-robot.json"));
  for (const auto& m : ebpf::map_layouts(config, 225)) {
    expect_tiles(m.key, m.key_size, m.name + " key");
    expect_tiles(m.value, m.value_size, m.name + " value");
    EXPECT_LE(m.name.size(), 15u) << m.name << ": the kernel keeps 15 characters of a map name";
    if (m.kind != ebpf::MapKind::hash) {
      EXPECT_EQ(m.key_size, 4u) << m.name << ": an array's key is a __u32";
    }
  }
  // binding_value: 8 + 10 x 4 = 48 bytes, the last 4 named padding (it was sent 4 bytes short
  // of value_size once, which the kernel read past the buffer).
  const auto layouts = ebpf::map_layouts(config, 225);
  const auto& binding = ebpf::find_layout(layouts, ebpf::kTaskMap);
  EXPECT_EQ(binding.value_size, 48u);
  EXPECT_TRUE(binding.value.back().is_padding);
}

TEST(EbpfMaps, EncodeDecodeRoundTripsAndRefusesWhatDoesNotFit) {
  const auto layouts = ebpf::map_layouts(TaskConfig{}, 1);
  const auto& pose = ebpf::find_layout(layouts, ebpf::kPoseMap);
  const std::vector<FieldValue> value = {{"action", 0}, {"dx", -32768}, {"dy", 32767}, {"dz", -1},
                                         {"qx", 0},     {"qy", 7},      {"qz", -7},    {"qw", 10000}};
  const auto bytes = ebpf::encode_fields(pose.value, value, "pose value");
  ASSERT_EQ(bytes.size(), pose.value_size);
  EXPECT_EQ(bytes[4], 0x00);  // dx = -32768, little-endian (the BPF target is the host's order)
  EXPECT_EQ(bytes[5], 0x80);
  const auto back = ebpf::decode_fields(pose.value, bytes);
  ASSERT_EQ(back.size(), value.size());
  for (std::size_t i = 0; i < value.size(); ++i) EXPECT_EQ(back[i].value, value[i].value) << value[i].field;

  auto too_big = value;
  too_big[1].value = 32768;
  try {
    ebpf::encode_fields(pose.value, too_big, "maps.json: entries[3].value");
    FAIL() << "32768 in an int16 field was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("entries[3].value: field 'dx' = 32768 does not fit signed 16-bit"),
              std::string::npos)
        << e.what();
  }
  const std::vector<FieldValue> action_only = {{"action", 0}};
  EXPECT_THROW(ebpf::encode_fields(pose.value, action_only, "v"), InputError);  // dx.. missing
  auto unknown = value;
  unknown.push_back({"speed", 1});
  EXPECT_THROW(ebpf::encode_fields(pose.value, unknown, "v"), InputError);
  auto padding = value;
  padding.push_back({"pad", 1});
  EXPECT_THROW(ebpf::encode_fields(pose.value, padding, "v"), InputError);
}

TEST(EbpfMaps, BindingsAreLookedUpAsTheModelBindsThem) {
  // tasks-operator: TID 1 tremor on port 0 only, TID 2 forward everywhere.
  const auto config = load_tasks(source_path("examples/tasks-operator.json"));
  const auto entries = ebpf::config_map_entries(config);
  auto value_of = [&](const std::string& map, const std::vector<FieldValue>& key, const std::string& field) -> std::int64_t {
    for (const auto& e : entries) {
      if (e.map != map || e.key.size() != key.size()) continue;
      bool same = true;
      for (std::size_t i = 0; i < key.size(); ++i) same = same && e.key[i].value == key[i].value;
      if (!same) continue;
      for (const auto& v : e.value)
        if (v.field == field) return v.value;
    }
    return -1;
  };
  EXPECT_EQ(value_of("task_bind_port", {{"task_id", 1}, {"port", 0}}, "kind"), 2);       // tremor_suppression
  EXPECT_EQ(value_of("task_bind_port", {{"task_id", 1}, {"port", 0}}, "threshold"), 50);  // 0.5 mm
  EXPECT_EQ(value_of("task_binding", {{"task_id", 1}}, "valid"), 0);       // no task-id-only binding ...
  EXPECT_EQ(value_of("task_binding", {{"task_id", 1}}, "port_bound"), 1);  // ... but look on the port
  EXPECT_EQ(value_of("task_binding", {{"task_id", 2}}, "valid"), 1);
  EXPECT_EQ(value_of("task_binding", {{"task_id", 2}}, "port_bound"), 0);
  EXPECT_EQ(value_of("route", {{"in_port", 0}}, "out_port"), 1);
  EXPECT_EQ(value_of("route", {{"in_port", 1}}, "out_port"), 0);
  EXPECT_EQ(value_of("settings", {{"index", 0}}, "unknown_tid_forward"), 1);
}

TEST(EbpfMaps, MapsJsonReadsBackAsRendered) {
  const auto config = load_tasks(source_path("examples/tasks-robot.json"));
  const auto text = ebpf::render_maps_json(config, 225);
  const auto parsed = ebpf::parse_maps_file(text, "maps.json");
  const auto layouts = ebpf::map_layouts(config, 225);
  ASSERT_EQ(parsed.layouts.size(), layouts.size());
  for (std::size_t i = 0; i < layouts.size(); ++i) {
    EXPECT_EQ(parsed.layouts[i].name, layouts[i].name);
    EXPECT_EQ(parsed.layouts[i].value_size, layouts[i].value_size);
    EXPECT_EQ(parsed.layouts[i].value.size(), layouts[i].value.size());
  }
  // The configuration's entries and one per pose-table entry (106 for the 5x3 table).
  EXPECT_EQ(parsed.entries.size(), ebpf::config_map_entries(config).size() + 106);
  EXPECT_EQ(parsed.fsr_cells, 15u);

  std::string bad = text;
  bad.replace(bad.find("\"out_port\":0"), 12, "\"out_port\":-1");
  try {
    ebpf::parse_maps_file(bad, "maps.json");
    FAIL() << "a negative port was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'out_port' = -1 does not fit unsigned 32-bit"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace edgep4::testing
