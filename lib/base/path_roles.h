#pragma once
// The paths one command reads and writes, checked against each other before any work:
// an output that is also an input (gen-table --geometry g.json -o g.json) would destroy
// the input, two outputs at one path would keep only the last, and an input inside an
// output directory would be deleted when the directory is replaced.
#include <filesystem>
#include <string>
#include <vector>

namespace edgep4 {

class PathRoles {
 public:
  // `option` names the flag in messages ("--geometry", "-o"). "-" and empty paths are skipped.
  PathRoles& input(const std::filesystem::path& path, std::string option);
  PathRoles& output_file(const std::filesystem::path& path, std::string option);
  PathRoles& output_directory(const std::filesystem::path& path, std::string option);

  // InputError naming both options and the path on the first clash.
  void check() const;

 private:
  struct Role {
    std::filesystem::path path;
    std::string option;
    enum Kind { input, file, directory } kind;
  };
  PathRoles& add(const std::filesystem::path& path, std::string option, Role::Kind kind);
  std::vector<Role> roles_;
  std::string stdout_option_;  // the output that writes to standard output, if any
};

// True when `a` and `b` name the same file: the same inode where both exist (so links and
// "./x" vs "x" are caught), the same normalised absolute path otherwise.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace edgep4
