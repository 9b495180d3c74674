// Issue 13's cases, each run through the binary in a scratch directory: the documented exit
// code, a message naming the file or option and the value, and every file that was there
// before byte-identical afterwards (type, content, link target), with no temporaries left.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "test_support.h"

namespace edgep4::testing {
namespace {
namespace fs = std::filesystem;

// What a directory holds, without following links: path -> "type:content-or-target".
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> entries;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path rel = fs::relative(it->path(), root);
    const auto status = it->symlink_status();
    std::string value;
    if (fs::is_symlink(status)) value = "link:" + fs::read_symlink(it->path()).string();
    else if (fs::is_directory(status)) value = "dir";
    else if (fs::is_regular_file(status)) value = "file:" + slurp(it->path());
    else if (fs::is_fifo(status)) value = "fifo";
    else value = "other";
    entries[rel.string()] = value;
  }
  return entries;
}

std::vector<std::string> temporaries(const fs::path& root) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.path().filename().string().find(".edgep4-tmp-") != std::string::npos) found.push_back(e.path().string());
  return found;
}

struct BadInput {
  std::string name;
  std::string setup;    // shell, run in the scratch directory before the snapshot
  std::string command;  // shell, run in the scratch directory; "edgep4" is the binary under test
  int exit_code;
  std::vector<std::string> message;  // each must appear in stderr
};

std::ostream& operator<<(std::ostream& os, const BadInput& c) { return os << c.name; }

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

// `command` in `dir`, where "edgep4" runs the binary under test ("$EDGEP4" where the
// process itself must be signalled, not a shell function around it).
std::string in_dir(const fs::path& dir, const std::string& command) {
  return "cd " + shell_quote(dir.string()) + " && EDGEP4=" + shell_quote(EDGEP4_BINARY) +
         " && edgep4() { \"$EDGEP4\" \"$@\"; } && { " + command + "\n}";
}

// Starts `command` (using "$EDGEP4") in the background, waits until it has staged a
// temporary, sends `signal`, and prints "status N". Killed after 10 s whatever happens.
// A script's background jobs start with SIGINT ignored; `env --default-signal` undoes that,
// as an interactive shell's job control would.
std::string interrupt_when_staged(const std::string& command, const std::string& signal) {
  return "env --default-signal=INT,TERM " + command + " </dev/null >/dev/null 2>&1 & pid=$!; "
         "for i in $(seq 400); do ls -aR | grep -q edgep4-tmp && break; sleep 0.025; done; sleep 0.2; "
         "kill -" + signal + " $pid; "
         "for i in $(seq 400); do kill -0 $pid 2>/dev/null || break; sleep 0.025; done; kill -KILL $pid 2>/dev/null; "
         "wait $pid; echo \"status $?\"";
}

TEST_P(BadInputTest, RefusedWithMessageAndNothingChanged) {
  const BadInput& c = GetParam();
  ScratchDir dir;
  // Every case starts from a copy of the examples and one small capture.
  const auto base = run_shell(in_dir(dir.path(), "cp -r " + shell_quote(source_path("examples").string()) +
                                                     " ex && edgep4 synth operator --task hold --seconds 0.2 -o in.pcap"));
  ASSERT_EQ(base.exit_code, 0) << base.err;
  if (!c.setup.empty()) {
    const auto setup = run_shell(in_dir(dir.path(), c.setup));
    ASSERT_EQ(setup.exit_code, 0) << setup.err;
  }
  const auto before = snapshot(dir.path());
  const auto r = run_shell(in_dir(dir.path(), c.command));
  EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
  for (const auto& m : c.message) EXPECT_NE(r.err.find(m), std::string::npos) << "missing '" << m << "' in:\n" << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir.path()), before) << "files changed";
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

std::string deep_json(int levels) { return std::string(levels, '[') + std::string(levels, ']'); }

const BadInput kCases[] = {
    // Outputs: nothing EdgeP4 did not create is deleted or replaced.
    {"render_into_dir_holding_its_input", "", "edgep4 render --tasks ex/tasks-robot.json --target bmv2 -o ex", 2,
     {"option --out = ex", "ex/tasks-robot.json", "lies inside it"}},
    {"simulate_into_dir_holding_its_input", "mkdir s && cp in.pcap s/in.pcap",
     "edgep4 simulate --tasks ex/tasks-operator.json --in s/in.pcap -o s", 2, {"option --out = s", "s/in.pcap"}},
    {"simulate_over_its_own_earlier_output_it_reads",
     "edgep4 simulate --tasks ex/tasks-operator.json --in in.pcap -o s >/dev/null",
     "edgep4 simulate --tasks ex/tasks-operator.json --in s/port-1.pcap -o s", 2, {"lies inside it"}},
    {"render_over_earlier_output_with_a_user_file",
     "edgep4 render --tasks ex/tasks-robot.json --target bmv2 -o r >/dev/null && echo notes > r/notes.txt",
     "edgep4 render --tasks ex/tasks-robot.json --target bmv2 -o r", 2, {"also holds notes.txt"}},
    {"render_over_another_commands_output",
     "edgep4 simulate --tasks ex/tasks-operator.json --in in.pcap -o s >/dev/null",
     "edgep4 render --tasks ex/tasks-robot.json --target bmv2 -o s", 2, {"'edgep4 simulate' output"}},
    {"output_is_a_directory", "mkdir d", "edgep4 gen-table --geometry ex/fsr-5x3.json -o d", 2,
     {"option -o = d", "is a directory"}},
    {"output_through_dangling_link", "ln -s missing/target.json dangling",
     "edgep4 gen-table --geometry ex/fsr-5x3.json -o dangling", 2, {"dangling", "does not exist"}},
    {"output_to_full_device", "", "edgep4 gen-table --geometry ex/fsr-5x3.json -o /dev/full", 1,
     {"option -o = /dev/full", "No space left on device"}},
    {"synth_on_a_full_disk", "", "ulimit -f 64; trap '' XFSZ; edgep4 synth operator --task spiral -o big.pcap", 1,
     {"option -o = big.pcap", "write failed"}},
    {"analyze_unwritable_json_leaves_csv", "echo keep > out.csv",
     "edgep4 analyze in.pcap --csv out.csv --json missing-dir/report.json --quiet", 1,
     {"option --json = missing-dir/report.json"}},
    {"gen_table_output_is_its_input", "cp ex/fsr-5x3.json g.json", "edgep4 gen-table --geometry g.json -o g.json", 2,
     {"option -o = g.json", "the input --geometry"}},
    {"analyze_csv_is_its_capture", "", "edgep4 analyze in.pcap --csv in.pcap --quiet", 2,
     {"option --csv = in.pcap", "the input CAPTURE"}},
    {"analyze_csv_is_its_capture_by_another_name", "ln in.pcap hard.pcap", "edgep4 analyze in.pcap --csv ./hard.pcap", 2,
     {"option --csv = ./hard.pcap"}},
    {"synth_two_outputs_one_path", "", "edgep4 synth operator --task hold -o a --csv a", 2, {"option --csv = a"}},
    {"calibrate_json_is_the_geometry", "cp ex/fsr-5x3.json g.json",
     "edgep4 calibrate scale --workspace 215 --update g.json --json g.json", 2, {"option --json = g.json"}},
    {"synth_grip_output_is_its_geometry", "cp ex/fsr-5x3.json gg.json", "edgep4 synth grip --geometry gg.json -o gg.json",
     2, {"option -o = gg.json", "the input --geometry"}},
    {"two_outputs_on_stdout", "", "edgep4 synth operator --task hold -o - --csv -", 2,
     {"option --csv = -: standard output is already taken by -o"}},
    {"render_into_the_current_directory", "mkdir here", "cd here && edgep4 render --tasks ../ex/tasks-robot.json --target bmv2 -o .", 2,
     {"is the current directory"}},
    {"render_over_an_edited_earlier_output",
     "edgep4 render --tasks ex/tasks-robot.json --target bmv2 -o r >/dev/null && echo '// mine' >> r/main.p4",
     "edgep4 render --tasks ex/tasks-robot.json --target bmv2 -o r", 2, {"main.p4 changed since EdgeP4 wrote it"}},
    {"analyze_outputs_replaced_together_or_not_at_all", "echo OLDJSON > r.json && echo OLDCSV > k.csv",
     "edgep4 analyze in.pcap --quiet --json r.json --csv k.csv --html /dev/full", 1, {"option --html = /dev/full"}},
    {"analyze_report_to_a_full_stdout", "", "edgep4 analyze in.pcap --quiet > /dev/full", 1,
     {"cannot write to standard output"}},
    {"simulate_bench_seconds_nan", "", "edgep4 simulate --tasks ex/tasks-operator.json --in in.pcap --bench --bench-seconds nan", 2,
     {"--bench-seconds", "nan"}},
    {"synth_negative_seed", "", "edgep4 synth grip --seed -1 -o t.pcap", 2, {"--seed", "'-1' is not a whole number"}},
    {"json_with_nul_byte", "cp ex/fsr-5x3.json nul.json && printf '\\000junk' >> nul.json",
     "edgep4 gen-table --geometry nul.json", 2, {"nul.json:", "NUL byte"}},
    {"command_group_without_command", "", "edgep4 synth", 2, {"a command is required: operator, grip"}},
    {"rte_port_with_sign", "edgep4 render --tasks ex/tasks-robot.json --target agilio -o r >/dev/null",
     "edgep4 deploy --target agilio --dir r --rte 10.0.0.12:+5 --dry-run", 2, {"port is not a number"}},
    {"rte_numeric_host_not_an_address", "edgep4 render --tasks ex/tasks-robot.json --target agilio -o r >/dev/null",
     "edgep4 deploy --target agilio --dir r --rte 999.999.999.999:1 --dry-run", 2, {"not a host name or IP address"}},
    // Inputs: every numeric option range-checked, NaN and infinities refused.
    {"synth_zero_seconds", "", "edgep4 synth operator --task hold --seconds 0 -o t.pcap", 2, {"--seconds", "0 is out of range"}},
    {"synth_negative_seconds", "", "edgep4 synth operator --task hold --seconds -1 -o t.pcap", 2, {"--seconds", "-1"}},
    {"synth_nan_seconds", "", "edgep4 synth operator --task hold --seconds nan -o t.pcap", 2,
     {"--seconds", "nan is not a finite number"}},
    {"synth_zero_rate", "", "edgep4 synth operator --task hold --rate 0 -o t.pcap", 2, {"--rate"}},
    {"synth_negative_rate", "", "edgep4 synth grip --rate -5 -o t.pcap", 2, {"--rate", "-5"}},
    {"synth_negative_jitter", "", "edgep4 synth operator --task hold --jitter-us -3 -o t.pcap", 2, {"--jitter-us", "-3"}},
    {"synth_zero_update_rate", "", "edgep4 synth operator --task hold --update-hz 0 -o t.pcap", 2, {"--update-hz"}},
    {"synth_negative_open_time", "", "edgep4 synth grip --open-seconds -1 -o t.pcap", 2, {"--open-seconds", "-1"}},
    {"synth_infinite_rate", "", "edgep4 synth grip --rate inf -o t.pcap", 2, {"--rate", "not a finite number"}},
    {"calibrate_negative_workspace", "", "edgep4 calibrate scale --workspace -5", 2, {"--workspace", "-5 is out of range"}},
    {"calibrate_candidate_not_a_number", "",
     "edgep4 calibrate tremor --hold in.pcap --candidates 0.1,abc", 2,
     {"--candidates", "'abc' is not a number"}},
    // JSON: one strict reader for every file.
    {"json_nested_too_deep", "printf '%s' '" + deep_json(60000) + "' > deep.json",
     "edgep4 gen-table --geometry deep.json", 2, {"deep.json", "nested deeper than 64 levels"}},
    {"json_number_overflow", "sed 's/\"rows\": *[0-9]*/\"rows\": 1e999/' ex/fsr-5x3.json > big.json",
     "edgep4 gen-table --geometry big.json", 2, {"big.json: field 'rows' = 1e999", "out of range"}},
    {"json_duplicate_key",
     "python3 -c \"import sys; t=open('ex/tasks-operator.json').read(); i=t.rindex('}'); "
     "open('ex/dup.json','w').write(t[:i].rstrip() + ', \\\"bindings\\\": []}')\"",
     "edgep4 render --tasks ex/dup.json --target bmv2 -o r", 2, {"ex/dup.json: field 'bindings': duplicate key"}},
    {"tasks_file_read_before_switch_state", "echo garbage > garbage.json",
     "edgep4 task --target bmv2 --tasks garbage.json --state-dir st", 2, {"garbage.json:1:1: invalid JSON"}},
    // Addresses handed to other tools.
    {"rte_host_like_an_option", "edgep4 render --tasks ex/tasks-robot.json --target agilio -o r >/dev/null",
     "edgep4 deploy --target agilio --dir r --rte '-x:1' --dry-run", 2, {"--rte = '-x:1'", "not a host name"}},
    {"rte_host_with_shell_syntax", "edgep4 render --tasks ex/tasks-robot.json --target agilio -o r >/dev/null",
     "edgep4 deploy --target agilio --dir r --rte 'host;rm -rf /:1' --dry-run", 2, {"not a host name"}},
    {"rte_without_port", "edgep4 render --tasks ex/tasks-robot.json --target agilio -o r >/dev/null",
     "edgep4 deploy --target agilio --dir r --rte 10.0.0.12 --dry-run", 2, {"no port (the default is 20206)"}},
    // Captures.
    {"capture_record_longer_than_snaplen",
     "python3 -c \"import struct; open('long.pcap','wb').write(struct.pack('<IHHiIII',0xa1b23c4d,2,4,0,0,64,1)"
     "+struct.pack('<IIII',1,0,100,100)+bytes(100))\"",
     "edgep4 analyze long.pcap --quiet", 2, {"long.pcap: frame 1: record of 100 bytes", "snaplen 64"}},
    // The command line itself.
    {"unknown_command", "", "edgep4 frobnicate", 2, {"unknown command 'frobnicate'", "commands: gen-table"}},
    {"misspelt_command", "", "edgep4 simulat --tasks x", 2, {"did you mean 'simulate'"}},
    {"unknown_option_before_missing_required", "", "edgep4 gen-table --frob", 2, {"unknown option '--frob'"}},
    {"misspelt_option", "", "edgep4 gen-table --geometr ex/fsr-5x3.json", 2, {"did you mean '--geometry'"}},
    {"unknown_target_choice", "", "edgep4 render --tasks ex/tasks-robot.json --target tofino -o r", 2,
     {"--target", "tofino"}},
    // Issue 14: a pose table the target cannot hold is refused before anything is written
    // (and before deploy), not left to fail when the switch loads it; an earlier output stays.
    {"render_pose_table_over_the_target_capacity",
     "edgep4 render --tasks ex/tasks-robot.json --target agilio -o r >/dev/null",
     "edgep4 render --tasks ex/tasks-robot.json --target agilio --pose-table-capacity 100 -o r", 2,
     {"ex/tasks-robot.json: field 'bindings[0].table' = ex/fsr-5x3.table.json: binding 'grip': ",
      "pose_correction_table needs 106 entries", "more than the 100 the agilio target holds (--pose-table-capacity 100)"}},
    {"render_pose_table_capacity_not_a_number", "",
     "edgep4 render --tasks ex/tasks-robot.json --target bmv2 --pose-table-capacity lots -o r", 2,
     {"--pose-table-capacity", "lots"}},
};

INSTANTIATE_TEST_SUITE_P(Issue13, BadInputTest, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return info.param.name; });

// Outputs through links, FIFOs and devices are written to, never replaced.
TEST(OutputTargets, SymlinkIsWrittenThroughAndStaysALink) {
  ScratchDir dir;
  fs::copy_file(source_path("examples/fsr-5x3.json"), dir / "real.json");
  fs::create_symlink("real.json", dir / "link.json");
  const auto r = run_shell(in_dir(dir.path(), "edgep4 calibrate scale --workspace 3000 --resolution-um 100 --update link.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_NE(slurp(dir / "real.json"), slurp(source_path("examples/fsr-5x3.json")));
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

TEST(OutputTargets, FifoIsWrittenThroughAndStaysAFifo) {
  ScratchDir dir;
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  const auto r = run_shell(in_dir(dir.path(), "cat pipe > got & edgep4 gen-table --geometry " +
                                                  shell_quote(source_path("examples/fsr-5x3.json").string()) +
                                                  " -o pipe 2>/dev/null; rc=$?; wait; exit $rc"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::lstat((dir / "pipe").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_NE(slurp(dir / "got").find("\"entries\""), std::string::npos);
}

TEST(OutputTargets, CharacterDeviceIsWrittenThroughNotReplaced) {
  if (::geteuid() != 0) GTEST_SKIP() << "making a device node needs root";
  ScratchDir dir;
  ASSERT_EQ(::mknod((dir / "null").c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
  const auto r = run_edgep4({"gen-table", "--geometry", source_path("examples/fsr-5x3.json").string(), "-o",
                             (dir / "null").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::lstat((dir / "null").c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST(OutputTargets, StderrRedirectionIsAppendedToNotOverwritten) {
  ScratchDir dir;
  write_text(dir / "log.txt", "earlier log line\n");
  const auto r = run_shell(in_dir(dir.path(), "edgep4 gen-table --geometry " +
                                                  shell_quote(source_path("examples/fsr-5x3.json").string()) +
                                                  " -o /dev/stderr 2>>log.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "log.txt").rfind("earlier log line\n", 0), 0u);
}

TEST(OutputTargets, FileNamesThatAreNotUtf8StillGetAJsonReport) {
  ScratchDir dir;
  const auto r = run_shell(in_dir(dir.path(), "edgep4 synth operator --task hold --seconds 0.2 -o \"$(printf 'bad\\377').pcap\" && "
                                              "edgep4 analyze --quiet --json r.json \"$(printf 'bad\\377').pcap\""));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(dir / "r.json").find("bad\xEF\xBF\xBD.pcap"), std::string::npos) << "U+FFFD for the bad byte";
}

TEST(OutputTargets, ReplacedFileKeepsItsPermissions) {
  ScratchDir dir;
  write_text(dir / "table.json", "old");
  fs::permissions(dir / "table.json", fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const auto r = run_edgep4({"gen-table", "--geometry", source_path("examples/fsr-5x3.json").string(), "-o",
                             (dir / "table.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(fs::status(dir / "table.json").permissions(),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_NE(slurp(dir / "table.json"), "old");
}

TEST(OutputDirectories, EarlierOutputIsReplacedAsAWhole) {
  ScratchDir dir;
  const auto tasks = source_path("examples/tasks-robot.json").string();
  ASSERT_EQ(run_edgep4({"render", "--tasks", tasks, "--target", "agilio", "-o", (dir / "r").string()}).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir / "r" / "plugin.c"));
  const auto again = run_edgep4({"render", "--tasks", tasks, "--target", "bmv2", "-o", (dir / "r").string()});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_FALSE(fs::exists(dir / "r" / "plugin.c")) << "files of the earlier output are removed";
  EXPECT_TRUE(fs::exists(dir / "r" / "commands.txt"));
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

TEST(OutputDirectories, EmptyDirectoryIsUsed) {
  ScratchDir dir;
  fs::create_directory(dir / "empty");
  const auto r = run_edgep4({"render", "--tasks", source_path("examples/tasks-robot.json").string(), "--target", "bmv2",
                             "-o", (dir / "empty").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "empty" / "main.p4"));
}

// An interrupt leaves neither the output nor a temporary behind.
TEST(Interrupts, SigintDuringSynthLeavesNoTemporaries) {
  ScratchDir dir;
  const auto r = run_shell(in_dir(
      dir.path(), interrupt_when_staged("\"$EDGEP4\" synth operator --task spiral --seconds 86400 -o big.pcap", "INT")));
  EXPECT_NE(r.out.find("status 130"), std::string::npos) << r.out << r.err;
  EXPECT_FALSE(fs::exists(dir / "big.pcap"));
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

TEST(Interrupts, SigtermDuringSimulateLeavesNoTemporaries) {
  ScratchDir dir;
  // The input is a FIFO fed by `tail -f`, which stalls after the capture, so simulate is still
  // running (its output directory staged) when the signal comes, however fast the machine.
  // tail ends with simulate (--pid); every background job has its own stdio, so nothing
  // outlives the test holding the test's output open.
  const auto r = run_shell(in_dir(
      dir.path(),
      "edgep4 synth operator --task hold --seconds 2 -o in.pcap 2>/dev/null && mkfifo feed && "
      "{ env --default-signal=INT,TERM \"$EDGEP4\" simulate --tasks " +
          shell_quote(source_path("examples/tasks-operator.json").string()) +
          " --in feed -o s </dev/null >/dev/null 2>&1 & pid=$!; "
          "tail -c +1 -f --pid=$pid in.pcap >feed 2>/dev/null </dev/null & writer=$!; "
          "for i in $(seq 400); do ls -aR | grep -q edgep4-tmp && break; sleep 0.025; done; sleep 0.2; "
          "kill -TERM $pid; "
          "for i in $(seq 400); do kill -0 $pid 2>/dev/null || break; sleep 0.025; done; kill -KILL $pid 2>/dev/null; "
          "wait $pid; echo \"status $?\"; kill $writer 2>/dev/null; wait $writer 2>/dev/null; true; }"));
  EXPECT_NE(r.out.find("status 143"), std::string::npos) << r.out << r.err;
  EXPECT_FALSE(fs::exists(dir / "s"));
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

TEST(Help, MarksRequiredShowsChoicesAndEndsWithAnExample) {
  const auto r = run_edgep4({"render", "--help"});
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("{agilio,bmv2,ebpf}"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Example:\n  edgep4 render "), std::string::npos) << r.out;
  const auto s = run_edgep4({"synth", "operator", "--help"});
  EXPECT_NE(s.out.find("REQUIRED"), std::string::npos) << s.out;
}

}  // namespace
}  // namespace edgep4::testing
