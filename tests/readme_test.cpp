// The README is kept true by running it: every command of its ```sh blocks, as written and
// in order, in a scratch directory laid out like a checkout after scripts/setup
// (build/edgep4 and examples/ linked in). Each exits as documented, and every ```text block
// (the real output of the last command of the sh block before it, captured in a checkout
// at /home/you/edgep4, read as the scratch directory) appears line by line, in order, in what that command prints now.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "ebpf_switch.h"
#include "p4_tools.h"
#include "test_support.h"

namespace edgep4::testing {
namespace {

namespace fs = std::filesystem;

struct FencedBlock {
  std::string lang;
  std::vector<std::string> lines;
};

std::vector<FencedBlock> fenced_blocks(const std::string& text) {
  std::vector<FencedBlock> blocks;
  std::istringstream in(text);
  std::string line;
  FencedBlock* open = nullptr;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      if (open) {
        open = nullptr;
      } else {
        blocks.push_back({line.substr(3), {}});
        open = &blocks.back();
      }
    } else if (open) {
      open->lines.push_back(line);
    }
  }
  return blocks;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

struct CommandRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr interleaved, as a terminal shows them
};

CommandRun run_in(const fs::path& dir, const std::string& command) {
  const fs::path out = dir / ".readme-test-output";
  const std::string full = "cd " + shell_quote(dir.string()) + " && { " + command + " ; } >" +
                           shell_quote(out.string()) + " 2>&1 </dev/null";
  const int status = std::system(full.c_str());
  CommandRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  r.output = slurp(out);
  fs::remove(out);
  return r;
}

// Where the README's sample outputs show the checkout: a path of no one's machine.
constexpr const char* kShownCheckout = "/home/you/edgep4";

// Commands the README shows failing on purpose, with the exit code it documents.
int documented_exit_code(const std::string& command) {
  if (command.rfind("build/edgep4 task ", 0) == 0) return 2;  // "no deployment recorded": exit code 2
  return 0;
}

TEST(Readme, EveryCommandRunsAsWrittenAndItsSampleOutputIsReal) {
  ScratchDir scratch;
  const fs::path dir = fs::canonical(scratch.path());
  fs::create_directories(dir / "build");
  fs::create_symlink(fs::absolute(EDGEP4_BINARY), dir / "build" / "edgep4");
  fs::create_symlink(source_path("examples"), dir / "examples");

  const auto blocks = fenced_blocks(slurp(source_path("README.md")));
  // ```sh bmv2 blocks run a live simple_switch in a network namespace: they need the P4
  // tools and root. Where the tools are expected (p4_tools.h) their absence fails the test.
  bool bmv2_runs = true;
  std::string bmv2_why;
  for (const char* tool : {"simple_switch", "simple_switch_CLI", "p4c-bm2-ss"})
    if (const auto t = find_p4_tool(tool); !t.path) bmv2_runs = false, bmv2_why = t.problem;
  if (bmv2_runs && ::geteuid() != 0) bmv2_runs = false, bmv2_why = "not root";
  if (!bmv2_runs && p4_tools_expected()) ADD_FAILURE() << "README's BMv2 section cannot run: " << bmv2_why;
  // ```sh p4runtime blocks run simple_switch_grpc the same way, and need edgep4's P4Runtime client.
  bool p4runtime_runs = bmv2_runs;
  std::string p4runtime_why = bmv2_why;
  if (const auto t = find_p4_tool("simple_switch_grpc"); p4runtime_runs && !t.path)
    p4runtime_runs = false, p4runtime_why = t.problem;
#ifndef EDGEP4_HAVE_P4RUNTIME
  p4runtime_runs = false, p4runtime_why = "edgep4 was built without the P4Runtime client";
#endif
  if (!p4runtime_runs && p4_tools_expected()) ADD_FAILURE() << "README's P4Runtime section cannot run: " << p4runtime_why;
  // ```sh ebpf blocks load the eBPF program into this kernel: they need root and clang.
  const std::string ebpf_why = ebpf_unavailable_reason();
  std::string last_command;
  CommandRun last;
  int commands = 0, samples = 0;
  bool skipping = false;  // the text blocks after a skipped sh block
  for (const auto& block : blocks) {
    if (block.lang == "sh bmv2" && !bmv2_runs) {
      std::cout << "README BMv2 block skipped: " << bmv2_why << "\n";
      skipping = true;
      continue;
    }
    if (block.lang == "sh p4runtime" && !p4runtime_runs) {
      std::cout << "README P4Runtime block skipped: " << p4runtime_why << "\n";
      skipping = true;
      continue;
    }
    if (block.lang == "sh ebpf" && !ebpf_why.empty()) {
      std::cout << "README eBPF block skipped: " << ebpf_why << "\n";
      skipping = true;
      continue;
    }
    if (block.lang == "sh" || block.lang == "sh bmv2" || block.lang == "sh p4runtime" || block.lang == "sh ebpf") {
      skipping = false;
      for (const auto& command : block.lines) {
        if (command.empty() || command.rfind("scripts/", 0) == 0) continue;  // the set-up itself: CI runs it
        last_command = command;
        last = run_in(dir, command);
        ++commands;
        EXPECT_EQ(last.exit_code, documented_exit_code(command)) << command << "\n" << last.output;
      }
    } else if (block.lang == "text" && !skipping) {
      ASSERT_FALSE(last_command.empty()) << "a text block before any command";
      ++samples;
      std::vector<std::string> actual;
      std::istringstream lines(last.output);
      for (std::string l; std::getline(lines, l);) actual.push_back(l);
      auto at = actual.begin();
      for (const auto& raw : block.lines) {
        const std::string expected = replace_all(raw, kShownCheckout, dir.string());
        at = std::find(at, actual.end(), expected);  // whole lines, in order
        if (at == actual.end()) {
          ADD_FAILURE() << "README sample output of `" << last_command << "` is not what it prints now.\nmissing line: "
                        << expected << "\nactual output:\n" << last.output;
          break;
        }
        ++at;
      }
    }
  }
  EXPECT_GE(commands, 20);  // the README's walkthrough, not an accidentally empty parse
  EXPECT_GE(samples, 4);
}

}  // namespace
}  // namespace edgep4::testing
