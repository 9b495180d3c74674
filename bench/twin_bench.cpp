// Speed of the closed-loop twin: simulated seconds per wall-clock second for the example
// topologies, without captures (run_twin with no output directory). Built, never run by tests.
//   build/bench/twin_bench [topology ...]   (default: examples/topology-lab.json and -wan.json)
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "topology.h"
#include "twin_run.h"

using namespace edgep4;

int main(int argc, char** argv) {
  std::vector<std::string> files(argv + 1, argv + argc);
  if (files.empty())
    files = {std::string(EDGEP4_SOURCE_DIR) + "/examples/topology-lab.json",
             std::string(EDGEP4_SOURCE_DIR) + "/examples/topology-wan.json"};
  for (const std::string& file : files) {
    const Topology t = load_topology(file);
    std::uint64_t frames = 0;
    double simulated = 0, elapsed = 0;
    const auto start = std::chrono::steady_clock::now();
    do {
      const TwinResult r = run_twin(t, nullptr);
      for (const TwinRun& run : r.runs) {
        simulated += t.seconds;
        for (const LinkReport& l : run.links) frames += l.directions[0].frames + l.directions[1].frames;
      }
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    } while (elapsed < 2);
    std::printf("%-40s %8.1f simulated s per wall s  %10.0f link frames/s\n",
                file.substr(file.find_last_of('/') + 1).c_str(), simulated / elapsed,
                static_cast<double>(frames) / elapsed);
  }
  return 0;
}
