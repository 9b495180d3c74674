#pragma once
// An output directory (render --out, simulate --out) is EdgeP4's alone. It may be named
// only if it is absent, empty, or an earlier output of the same command, recognised by the
// manifest this class writes into it (.edgep4-output.json: the command and every file it
// wrote). Anything else is refused before work starts, because replacing it would delete
// files EdgeP4 did not create. The new contents are built in a hidden sibling directory and
// swapped in with one renameat2(RENAME_EXCHANGE), so readers see the old directory or the
// new one, never a mixture; only then are the old files, exactly those its manifest lists,
// removed.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "interrupt_cleanup.h"

namespace edgep4 {

class OutputFile;

class OutputDirectory {
 public:
  static constexpr const char* kManifest = ".edgep4-output.json";

  // `command` ("render") is written to and checked against the manifest; `option`
  // ("--out") names the flag in messages. InputError when the path may not be used.
  OutputDirectory(const std::filesystem::path& path, std::string command, std::string option);
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;
  ~OutputDirectory();  // without commit(): the staged directory is removed, the old one untouched

  // A new file `name` (no directories) in the staged directory, to be committed by the caller
  // before commit() here.
  std::unique_ptr<OutputFile> create(const std::string& name);
  void write_file(const std::string& name, std::string_view content);
  void commit();

  const std::filesystem::path& path() const { return requested_; }

 private:
  std::filesystem::path requested_;
  std::filesystem::path final_;   // symlink resolved
  std::filesystem::path staged_;
  std::string command_;
  std::string option_;
  bool replaces_existing_ = false;
  std::vector<std::string> previous_files_;  // of the directory being replaced
  std::set<std::string> files_;
  std::map<std::string, std::string> digests_;  // SHA-256 of each file created here, from its writer
  std::optional<InterruptCleanup> staged_cleanup_;
  std::vector<std::unique_ptr<InterruptCleanup>> file_cleanups_;
  bool committed_ = false;
};

// The files an earlier output of `command` at `dir` holds, from its manifest; nullopt when
// `dir` is not one (no manifest, another command, or files the manifest does not list).
// `why` receives the reason.
std::optional<std::vector<std::string>> earlier_output_files(const std::filesystem::path& dir,
                                                             const std::string& command, std::string* why);

}  // namespace edgep4
