// Writes the generated Wireshark dissector (the one `render` ships) for the tshark side of
// the analyze benchmark. Usage: write_dissector_bench OUT.lua [FSR_CELLS] [UDP_PORT]
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "render_wire_data.h"
#include "template_set.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT.lua [FSR_CELLS] [UDP_PORT]\n", argv[0]);
    return 2;
  }
  const unsigned cells = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 15;
  const auto port = static_cast<std::uint16_t>(argc > 3 ? std::atoi(argv[3]) : 18007);
  nlohmann::json data = edgep4::wire_template_data(cells, port);
  data["edgep4_version"] = EDGEP4_VERSION;
  std::ofstream(argv[1]) << edgep4::TemplateSet::embedded().render("edgep4.lua", edgep4::to_template_data(data));
  return 0;
}
