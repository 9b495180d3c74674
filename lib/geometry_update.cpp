#include "geometry_update.h"

#include <fmt/format.h>

#include "atomic_output.h"
#include "error.h"
#include "json_input.h"

namespace edgep4 {

Geometry update_geometry_file(const std::filesystem::path& file,
                              const std::function<void(nlohmann::ordered_json&, const Geometry&)>& edit) {
  // Loading first reports a broken file as such, before anything is calibrated into it.
  const Geometry before = load_geometry(file);
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(read_text_file(file));
  edit(doc, before);
  const std::string text = doc.dump(2) + "\n";
  Geometry after;
  try {
    after = parse_geometry(nlohmann::json::parse(text), file.string());
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: the updated geometry would not load, file left unchanged: {}", file.string(),
                                 e.what()));
  }
  write_file_atomically(file, text);
  return after;
}

}  // namespace edgep4
