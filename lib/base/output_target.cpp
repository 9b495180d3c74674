#include "output_target.h"

#include <fmt/format.h>
#include <sys/stat.h>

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

bool is_descriptor_path(const fs::path& p) {
  const std::string s = fs::absolute(p).lexically_normal().string();
  return s == "/dev/stdout" || s == "/dev/stderr" || s.rfind("/dev/fd/", 0) == 0 || s.rfind("/proc/self/fd/", 0) == 0;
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
  if (path == "-" || fs::absolute(path).lexically_normal() == "/dev/stdout") {
    t.mode = OutputMode::standard_output;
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
  if (S_ISLNK(link.st_mode) && ::stat(path.c_str(), &st) != 0)
    throw InputError(fmt::format("{}is a symbolic link to {}, which does not exist: EdgeP4 does not create "
                                 "files through dangling links",
                                 origin, fs::read_symlink(path).string()));
  // /dev/stdout, /dev/fd/N and /proc/self/fd/N name an open descriptor: writing to it is
  // the point, even when it leads to a regular file (a shell redirection), and open()
  // follows such links where canonical() cannot (pipe:[1234] is no path).
  if (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode) || is_descriptor_path(path)) {
    t.mode = OutputMode::write_through;
    return t;
  }
  if (S_ISREG(st.st_mode)) {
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
