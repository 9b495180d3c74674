// libFuzzer target: any byte string handed to the JSON loaders (the strict reader, then the
// geometry, tasks and analyze-config schemas) is accepted or refused with an InputError;
// nothing else may escape, crash or hang. The tasks schema resolves its pose table against
// a directory that holds none, so a file that gets that far is refused there.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "analyze_config.h"
#include "error.h"
#include "geometry.h"
#include "json_input.h"
#include "task_config.h"

using namespace edgep4;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const JsonDocument doc = JsonDocument::parse(text, "fuzz.json");
    try {
      (void)parse_geometry(doc.root());
    } catch (const InputError&) {
    }
    try {
      (void)parse_tasks(doc.root(), "/nonexistent-edgep4-fuzz");
    } catch (const InputError&) {
    }
  } catch (const InputError&) {
  }
  try {
    (void)parse_analyze_config(text, "fuzz.json");
  } catch (const InputError&) {
  }
  return 0;
}
