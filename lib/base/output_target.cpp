#include "output_target.h"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "error.h"

namespace edgep4 {
namespace fs = std::filesystem;

std::string output_origin(const fs::path& path, const std::string& option) {
  if (option.empty()) return path.string() + ": ";
  return fmt::format("option {} = {}: ", option, path.string());
}

namespace {

const char* refused_kind(mode_t m) {
  if (S_ISDIR(m)) return "is a directory";
  if (S_ISBLK(m)) return "is a block device";
  if (S_ISSOCK(m)) return "is a socket";
  return "is not a regular file, FIFO or character device";
}

// The descriptor /dev/stdout, /dev/stderr, /dev/fd/N or /proc/self/fd/N names, if any.
std::optional<int> named_descriptor(const fs::path& p) {
  const std::string s = fs::absolute(p).lexically_normal().string();
  if (s == "/dev/stdin") return 0;
  if (s == "/dev/stdout") return 1;
  if (s == "/dev/stderr") return 2;
  for (const std::string prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    if (s.rfind(prefix, 0) != 0) continue;
    const std::string n = s.substr(prefix.size());
    if (n.empty() || n.size() > 9 || n.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    return std::stoi(n);
  }
  return std::nullopt;
}

void check_parent_directory(const fs::path& file, const std::string& origin) {
  fs::path parent = file.parent_path();
  if (parent.empty()) parent = ".";
  struct stat st {};
  if (::stat(parent.c_str(), &st) != 0)
    throw RuntimeError(fmt::format("{}cannot write into {}: {}", origin, parent.string(), std::strerror(errno)));
  if (!S_ISDIR(st.st_mode)) throw RuntimeError(fmt::format("{}{} is not a directory", origin, parent.string()));
}

}  // namespace

OutputTarget resolve_output_target(const fs::path& path, const std::string& option) {
  OutputTarget t;
  t.requested = path;
  t.resolved = path;
  const std::string origin = output_origin(path, option);
  if (path == "-" || named_descriptor(path) == 1) {
    t.mode = OutputMode::standard_output;
    return t;
  }
  if (const auto fd = named_descriptor(path)) {
    t.mode = OutputMode::write_through;
    t.descriptor = *fd;
    return t;
  }
  if (path.empty()) throw InputError(fmt::format("option {}: empty path", option));
  struct stat link {};
  if (::lstat(path.c_str(), &link) != 0) {
    if (errno != ENOENT)
      throw RuntimeError(fmt::format("{}cannot inspect: {}", origin, std::strerror(errno)));
    check_parent_directory(path, origin);
    return t;
  }
  struct stat st = link;
  if (S_ISLNK(link.st_mode) && ::stat(path.c_str(), &st) != 0) {
    if (errno == ELOOP) throw InputError(fmt::format("{}is a loop of symbolic links", origin));
    throw InputError(fmt::format("{}is a symbolic link to {}, which does not exist: EdgeP4 does not create "
                                 "files through dangling links",
                                 origin, fs::read_symlink(path).string()));
  }
  if (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode)) {
    t.mode = OutputMode::write_through;
    return t;
  }
  if (S_ISREG(st.st_mode)) {
    // Replacing goes by the directory's permission, not the file's: a file the user made
    // read-only (or may not write) would be replaced all the same, so refuse it here.
    if (::access(path.c_str(), W_OK) != 0)
      throw RuntimeError(fmt::format("{}is not writable: {}", origin, std::strerror(errno)));
    if (S_ISLNK(link.st_mode)) {
      std::error_code ec;
      t.resolved = fs::canonical(path, ec);
      if (ec) throw RuntimeError(fmt::format("{}cannot resolve the link: {}", origin, ec.message()));
    }
    t.keep_permissions = st.st_mode & 07777;
    return t;
  }
  throw InputError(fmt::format("{}{}: EdgeP4 writes regular files, FIFOs and character devices", origin,
                               refused_kind(st.st_mode)));
}

}  // namespace edgep4
