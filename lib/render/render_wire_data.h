#pragma once
// Template data derived from lib/wire/wire_format.h: header declarations for P4, field access
// for MicroC, field definitions for the Wireshark dissector. Every width, offset and
// constant a template prints comes from here, so the generated code cannot drift from the
// one layout description.
#include <cstdint>

#include <nlohmann/json.hpp>

namespace edgep4 {

// {"coordinate": {...}, "telemetry": {...}, "fsr": [...], "wire": {constants}}; see
// docs/render.md for the keys templates may use.
nlohmann::json wire_template_data(unsigned fsr_cells, std::uint16_t udp_port);

// "0x00FF": how templates spell 16-bit constants and masks.
std::string hex16(unsigned v);

// A Lua double-quoted string literal body for `text` (quotes, backslashes and control
// characters escaped).
std::string lua_string_body(std::string_view text);

}  // namespace edgep4
