// libFuzzer target: the CSV reader behind calibrate's recordings accepts any byte string or
// refuses it with an InputError, and what it accepts has one value per header column.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "csv.h"
#include "error.h"

using namespace edgep4;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const CsvTable table = parse_csv(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.csv");
    for (const auto& row : table.rows())
      if (row.fields.size() != table.header().size()) std::abort();
    for (std::size_t c = 0; c < table.header().size(); ++c) {
      try {
        (void)table.numbers(c);
      } catch (const InputError&) {
      }
    }
  } catch (const InputError&) {
  }
  return 0;
}
