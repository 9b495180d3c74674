#include "path_roles.h"

#include <fmt/format.h>
#include <sys/stat.h>

#include "error.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {

fs::path normalised(const fs::path& p) {
  std::error_code ec;
  fs::path n = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p).lexically_normal() : n;
}

bool inside(const fs::path& path, const fs::path& dir) {
  const fs::path p = normalised(path);
  const fs::path d = normalised(dir);
  auto pi = p.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++pi) {
    if (di->empty()) continue;  // trailing separator
    if (pi == p.end() || *pi != *di) return false;
  }
  return pi != p.end();
}

}  // namespace

bool same_file(const fs::path& a, const fs::path& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0)
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  return normalised(a) == normalised(b);
}

PathRoles& PathRoles::add(const fs::path& path, std::string option, Role::Kind kind) {
  if (path.empty()) return *this;
  if (path == "-" || path == "/dev/stdout") {
    // Standard output holds one output; as an input "-" is standard input, no clash.
    if (kind == Role::file) {
      if (!stdout_option_.empty())
        throw InputError(fmt::format("option {} = {}: standard output is already taken by {}", option,
                                     path.string(), stdout_option_));
      stdout_option_ = option;
    }
    return *this;
  }
  roles_.push_back({path, std::move(option), kind});
  return *this;
}

PathRoles& PathRoles::input(const fs::path& path, std::string option) { return add(path, std::move(option), Role::input); }
PathRoles& PathRoles::output_file(const fs::path& path, std::string option) {
  return add(path, std::move(option), Role::file);
}
PathRoles& PathRoles::output_directory(const fs::path& path, std::string option) {
  return add(path, std::move(option), Role::directory);
}

void PathRoles::check() const {
  for (std::size_t i = 0; i < roles_.size(); ++i) {
    const Role& out = roles_[i];
    if (out.kind == Role::input) continue;
    for (std::size_t j = 0; j < roles_.size(); ++j) {
      if (i == j) continue;
      const Role& other = roles_[j];
      const bool clash_same = (other.kind == Role::input || j < i) && same_file(out.path, other.path);
      if (clash_same)
        throw InputError(fmt::format("option {} = {}: is also {} {}; EdgeP4 never writes over what it reads or "
                                     "writes twice: give another path",
                                     out.option, out.path.string(),
                                     other.kind == Role::input ? "the input" : "the output", other.option));
      if (out.kind == Role::directory && inside(other.path, out.path))
        throw InputError(fmt::format("option {} = {}: {} {} = {} lies inside it, and the directory is replaced as "
                                     "a whole: give another directory",
                                     out.option, out.path.string(), other.kind == Role::input ? "the input" : "the output",
                                     other.option, other.path.string()));
    }
  }
}

}  // namespace edgep4
