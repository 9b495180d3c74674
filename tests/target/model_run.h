#pragma once
// The reference side of every conformance test: `edgep4 simulate` on the inputs, its
// frames per egress port, its reasons and its per-frame decisions.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <sstream>
#include "pcap_io.h"
#include "target_workspace.h"
#include "test_support.h"
#include "traffic.h"

namespace edgep4::testing {
namespace fs = std::filesystem;

inline std::vector<Frame> read_capture(const fs::path& file) {
  std::vector<Frame> frames;
  PcapReader reader(file);
  CapturedFrame cf;
  while (reader.next(cf)) frames.emplace_back(cf.bytes.begin(), cf.bytes.end());
  return frames;
}

struct ModelRun {
  std::vector<std::string> frame_reasons;  // decisions.csv's reason, in merged input order
  std::map<unsigned, std::vector<Frame>> out;  // egress port -> frames
  std::map<std::string, long long> reasons;    // the model's decisions, to check coverage
  std::size_t frames_out = 0;
};

inline ModelRun simulate(const TargetWorkspace& ws, const std::map<unsigned, fs::path>& inputs, const std::string& out_dir) {
  ModelRun m;
  std::vector<std::string> args = {"simulate", "--tasks", ws.tasks().string(), "--out", (ws / out_dir).string()};
  for (const auto& [port, file] : inputs) args.insert(args.end(), {"--in", file.string() + ":" + std::to_string(port)});
  const auto sim = run_edgep4(args);
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  if (sim.exit_code != 0) return m;
  const auto summary = nlohmann::json::parse(slurp(ws / out_dir / "summary.json"));
  for (const auto& [reason, n] : summary["reasons"].items()) m.reasons[reason] = n.get<long long>();
  {
    // decisions.csv: frame,sid,tid,task,verdict,reason,...
    std::istringstream rows(slurp(ws / out_dir / "decisions.csv"));
    std::string line;
    std::getline(rows, line);
    while (std::getline(rows, line)) {
      std::size_t at = 0;
      for (int comma = 0; comma < 5; ++comma) at = line.find(',', at) + 1;
      m.frame_reasons.push_back(line.substr(at, line.find(',', at) - at));
    }
  }
  for (const auto& e : fs::directory_iterator(ws / out_dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("port-", 0) != 0) continue;
    const unsigned port = static_cast<unsigned>(std::stoul(name.substr(5)));
    m.out[port] = read_capture(e.path());
    m.frames_out += m.out[port].size();
  }
  return m;
}

inline void expect_reasons(const ModelRun& c, const std::vector<std::string>& reasons) {
  for (const auto& r : reasons)
    EXPECT_GT(c.reasons.count(r) ? c.reasons.at(r) : 0, 0) << "no frame of this run exercised '" << r << "'";
}


}  // namespace edgep4::testing
