#pragma once
// `task --target ebpf`: the map writes and deletes that turn what the pinned maps hold into
// what a new maps.json says, applied with an undo record, verified by reading back.
// Tremor state is not touched: a binding keeps its last forwarded position across a
// threshold change, as it does on the P4 targets, whose registers `task` leaves alone.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ebpf_object.h"

namespace edgep4::ebpf {

struct MapChange {
  enum class Kind { write, erase };
  Kind kind = Kind::write;
  std::string map;
  std::vector<std::uint8_t> key;
  std::vector<std::uint8_t> value;                  // write: the new value
  std::optional<std::vector<std::uint8_t>> before;  // the value now (nullopt: no entry)
  std::string description;                          // "route in_port=0: out_port 1 -> 2"
  std::string describe() const { return description; }
};

// Array maps have no absent entries: an all-zero value (valid = 0) is "none", and removing
// an entry writes zeros.
std::vector<MapChange> plan_map_changes(const MapSet& maps, const std::vector<MapLayout>& layouts,
                                        const std::vector<MapEntry>& wanted);

// Applies `changes` in order; on the first failure undoes what was applied (newest first)
// and throws RuntimeError saying what failed and what the undo did.
void apply_map_changes(MapSet& maps, const std::vector<MapLayout>& layouts, const std::vector<MapChange>& changes);

// What differs between the maps and `wanted` (also entries that should be gone).
std::vector<std::string> verify_map_state(const MapSet& maps, const std::vector<MapLayout>& layouts,
                                          const std::vector<MapEntry>& wanted);

// Undoes `changes` (applied in full), newest first; the problems met (empty: undone).
std::vector<std::string> undo_map_changes(MapSet& maps, const std::vector<MapLayout>& layouts,
                                          const std::vector<MapChange>& changes);

}  // namespace edgep4::ebpf
