#pragma once
// Writing calibrated values back into a geometry file. Only the named keys change: every
// other key, its value and the key order are kept, so hand-written files stay readable.
// The result is validated with the geometry loader before it atomically replaces the
// file; on any error the file is left exactly as it was.
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "geometry.h"

namespace edgep4 {

// `edit` receives the file's JSON (key order kept) and the geometry as currently loaded,
// changes what it calibrates, and may throw InputError (for example a cell-count
// mismatch). Returns the geometry as loaded from the new content.
Geometry update_geometry_file(const std::filesystem::path& file,
                              const std::function<void(nlohmann::ordered_json&, const Geometry&)>& edit);

}  // namespace edgep4
