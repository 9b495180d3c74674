#include "ebpf_task_plan.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "error.h"

namespace edgep4::ebpf {

namespace {

using Bytes = std::vector<std::uint8_t>;

// Keys in the order the plan lists them. The keys of one map have its one key size, so this
// is byte order; written out because std::less on byte vectors trips a GCC 12 false positive
// (-Wstringop-overread in the memcmp it inlines) when the stage is compiled as one unit.
struct KeyOrder {
  bool operator()(const Bytes& a, const Bytes& b) const {
    if (a.size() != b.size()) return a.size() < b.size();
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i] != b[i]) return a[i] < b[i];
    return false;
  }
};
using Entries = std::map<Bytes, Bytes, KeyOrder>;

bool all_zero(const Bytes& b) {
  return std::all_of(b.begin(), b.end(), [](std::uint8_t v) { return v == 0; });
}

std::string fields_text(const std::vector<MapField>& layout, const Bytes& bytes) {
  std::string s;
  for (const auto& f : decode_fields(layout, bytes)) s += fmt::format("{}{}={}", s.empty() ? "" : " ", f.field, f.value);
  return s;
}

// Only what `task` owns: the maps maps.json fills, without the tremor state.
bool task_owns(const MapLayout& l) { return l.filled_by == MapFiller::maps_json && l.name != kTremorMap; }

// The map's entries now: key bytes -> value bytes (arrays: the non-zero ones).
Entries current_entries(const MapSet& maps, const MapLayout& l) {
  Entries out;
  if (l.kind == MapKind::hash) {
    for (const auto& k : maps.keys(l))
      if (auto v = maps.lookup(l, k)) out[k] = *v;
    return out;
  }
  for (std::uint32_t i = 0; i < l.max_entries; ++i) {
    Bytes key(l.key_size, 0);
    for (unsigned b = 0; b < std::min(4u, l.key_size); ++b) key[b] = static_cast<std::uint8_t>(i >> (8 * b));
    if (auto v = maps.lookup(l, key); v && !all_zero(*v)) out[key] = *v;
  }
  return out;
}

Entries wanted_entries(const MapLayout& l, const std::vector<MapEntry>& wanted) {
  Entries out;
  for (const auto& e : wanted) {
    if (e.map != l.name) continue;
    auto value = encode_fields(l.value, e.value, "map " + e.map + " value");
    if (l.kind != MapKind::hash && all_zero(value)) continue;  // as an array holds "none"
    out[encode_fields(l.key, e.key, "map " + e.map + " key")] = std::move(value);
  }
  return out;
}

void restore(MapSet& maps, const MapLayout& l, const MapChange& c) {
  if (c.before) maps.update(l, c.key, *c.before);
  else if (l.kind == MapKind::hash) maps.erase(l, c.key);
  else maps.update(l, c.key, Bytes(l.value_size, 0));
}

}  // namespace

std::vector<MapChange> plan_map_changes(const MapSet& maps, const std::vector<MapLayout>& layouts,
                                        const std::vector<MapEntry>& wanted) {
  std::vector<MapChange> writes, erases;
  for (const auto& l : layouts) {
    if (!task_owns(l)) continue;
    const auto now = current_entries(maps, l);
    const auto want = wanted_entries(l, wanted);
    for (const auto& [key, value] : want) {
      const auto it = now.find(key);
      if (it != now.end() && it->second == value) continue;
      MapChange c{MapChange::Kind::write, l.name, key, value, std::nullopt, ""};
      if (it != now.end()) c.before = it->second;
      c.description = it == now.end()
                          ? fmt::format("{} {}: add {}", l.name, fields_text(l.key, key), fields_text(l.value, value))
                          : fmt::format("{} {}: {} -> {}", l.name, fields_text(l.key, key), fields_text(l.value, it->second),
                                        fields_text(l.value, value));
      writes.push_back(std::move(c));
    }
    for (const auto& [key, value] : now) {
      if (want.count(key)) continue;
      MapChange c{l.kind == MapKind::hash ? MapChange::Kind::erase : MapChange::Kind::write, l.name, key,
                  Bytes(l.value_size, 0), value, ""};
      c.description = fmt::format("{} {}: remove {}", l.name, fields_text(l.key, key), fields_text(l.value, value));
      erases.push_back(std::move(c));
    }
  }
  // New entries first, removals last: a pose table or route a new binding needs is in place
  // before the binding, and what an old binding used goes only after it is gone.
  std::stable_sort(writes.begin(), writes.end(), [](const MapChange& a, const MapChange& b) {
    return (a.map == kTaskMap || a.map == kTaskPortMap) < (b.map == kTaskMap || b.map == kTaskPortMap);
  });
  std::stable_sort(erases.begin(), erases.end(), [](const MapChange& a, const MapChange& b) {
    return (a.map == kTaskMap || a.map == kTaskPortMap) > (b.map == kTaskMap || b.map == kTaskPortMap);
  });
  writes.insert(writes.end(), erases.begin(), erases.end());
  return writes;
}

std::vector<std::string> undo_map_changes(MapSet& maps, const std::vector<MapLayout>& layouts,
                                          const std::vector<MapChange>& changes) {
  std::vector<std::string> problems;
  for (auto it = changes.rbegin(); it != changes.rend(); ++it) {
    try {
      restore(maps, find_layout(layouts, it->map), *it);
    } catch (const std::exception& e) {
      problems.push_back(fmt::format("undo of '{}': {}", it->description, e.what()));
    }
  }
  return problems;
}

void apply_map_changes(MapSet& maps, const std::vector<MapLayout>& layouts, const std::vector<MapChange>& changes) {
  for (std::size_t i = 0; i < changes.size(); ++i) {
    const MapChange& c = changes[i];
    const MapLayout& l = find_layout(layouts, c.map);
    try {
      if (c.kind == MapChange::Kind::erase) maps.erase(l, c.key);
      else maps.update(l, c.key, c.value);
    } catch (const std::exception& e) {
      const std::vector<MapChange> applied(changes.begin(), changes.begin() + static_cast<std::ptrdiff_t>(i));
      const auto problems = undo_map_changes(maps, layouts, applied);
      throw RuntimeError(fmt::format(
          "step 'apply' failed at '{}': {}\n{}", c.description, e.what(),
          problems.empty() ? fmt::format("rolled back: {} change{} undone", applied.size(), applied.size() == 1 ? "" : "s")
                           : fmt::format("ROLLBACK INCOMPLETE:\n  {}", fmt::join(problems, "\n  "))));
    }
  }
}

std::vector<std::string> verify_map_state(const MapSet& maps, const std::vector<MapLayout>& layouts,
                                          const std::vector<MapEntry>& wanted) {
  std::vector<std::string> diffs;
  for (const auto& l : layouts) {
    if (!task_owns(l)) continue;
    const auto now = current_entries(maps, l);
    const auto want = wanted_entries(l, wanted);
    for (const auto& [key, value] : want) {
      const auto it = now.find(key);
      if (it == now.end()) diffs.push_back(fmt::format("{} {}: missing", l.name, fields_text(l.key, key)));
      else if (it->second != value)
        diffs.push_back(fmt::format("{} {}: expected {}, found {}", l.name, fields_text(l.key, key),
                                    fields_text(l.value, value), fields_text(l.value, it->second)));
    }
    for (const auto& [key, value] : now)
      if (!want.count(key)) diffs.push_back(fmt::format("{} {}: should be gone, holds {}", l.name, fields_text(l.key, key), fields_text(l.value, value)));
  }
  return diffs;
}

}  // namespace edgep4::ebpf
