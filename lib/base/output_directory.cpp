#include "output_directory.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>

#include "error.h"
#include "json_input.h"
#include "sha256.h"
#include "output_file.h"
#include "output_target.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {

constexpr const char* kManifestSchema = "edgep4.output/1";

std::vector<std::string> entries_of(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    names.push_back(it->path().filename().string());
  if (ec) throw RuntimeError(fmt::format("{}: cannot list: {}", dir.string(), ec.message()));
  std::sort(names.begin(), names.end());
  return names;
}

std::string first_few(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < 3; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 3) s += fmt::format(" and {} more", names.size() - 3);
  return s;
}

// Hex SHA-256 of a file's bytes: the manifest records it so a file a user edited after EdgeP4
// wrote it (a customised template, a hand-fixed main.p4) is not deleted as "EdgeP4's".
std::string file_digest(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw RuntimeError(fmt::format("{}: cannot read", file.string()));
  Sha256 hash;
  std::array<char, 1 << 16> chunk{};
  while (in.read(chunk.data(), chunk.size()) || in.gcount() > 0)
    hash.update(std::string_view(chunk.data(), static_cast<std::size_t>(in.gcount())));
  return hash.finish_hex();
}

bool valid_file_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos;
}

// Exchanges two paths atomically where the kernel and filesystem can (Linux 3.15+, most
// local filesystems); elsewhere it reports false and the caller falls back to two renames.
bool exchange_paths(const fs::path& a, const fs::path& b) {
#ifdef RENAME_EXCHANGE
  if (::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0) return true;
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
    throw RuntimeError(fmt::format("cannot swap in the new output: {}", std::strerror(errno)));
#endif
  return false;
}

}  // namespace

std::optional<std::vector<std::string>> earlier_output_files(const fs::path& dir, const std::string& command,
                                                             std::string* why) {
  const std::vector<std::string> present = entries_of(dir);
  if (present.empty()) return std::vector<std::string>{};
  auto refuse = [&](std::string reason) -> std::optional<std::vector<std::string>> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  if (std::find(present.begin(), present.end(), OutputDirectory::kManifest) == present.end())
    return refuse(fmt::format("it is not empty and not an earlier EdgeP4 output (it holds {})", first_few(present)));
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(read_text_file(dir / OutputDirectory::kManifest));
  } catch (const std::exception&) {
    return refuse(fmt::format("its {} is not EdgeP4's", OutputDirectory::kManifest));
  }
  if (!manifest.is_object() || manifest.value("schema", "") != kManifestSchema || !manifest.contains("files") ||
      !manifest["files"].is_array() || !manifest.contains("command") || !manifest["command"].is_string())
    return refuse(fmt::format("its {} is not EdgeP4's", OutputDirectory::kManifest));
  if (manifest["command"] != command)
    return refuse(fmt::format("it holds an earlier 'edgep4 {}' output, not 'edgep4 {}'",
                              manifest["command"].get<std::string>(), command));
  std::vector<std::string> listed;
  std::vector<std::string> edited;
  for (const auto& f : manifest["files"]) {
    if (!f.is_object() || !f.contains("name") || !f["name"].is_string() || !valid_file_name(f["name"]) ||
        !f.contains("sha256") || !f["sha256"].is_string())
      return refuse(fmt::format("its {} is not EdgeP4's", OutputDirectory::kManifest));
    const std::string name = f["name"];
    listed.push_back(name);
    std::error_code ec;
    if (fs::is_regular_file(fs::symlink_status(dir / name, ec)) && file_digest(dir / name) != f["sha256"])
      edited.push_back(name);
  }
  if (!edited.empty())
    return refuse(fmt::format("it is an earlier 'edgep4 {}' output, but {} changed since EdgeP4 wrote it", command,
                              first_few(edited)));
  std::vector<std::string> foreign;
  for (const auto& name : present)
    if (name != OutputDirectory::kManifest && std::find(listed.begin(), listed.end(), name) == listed.end())
      foreign.push_back(name);
  if (!foreign.empty())
    return refuse(fmt::format("it is an earlier 'edgep4 {}' output, but also holds {}, which EdgeP4 did not write",
                              command, first_few(foreign)));
  std::vector<std::string> existing;
  for (const auto& name : listed)
    if (std::find(present.begin(), present.end(), name) != present.end()) existing.push_back(name);
  existing.push_back(OutputDirectory::kManifest);
  return existing;
}

OutputDirectory::OutputDirectory(const fs::path& path, std::string command, std::string option)
    : requested_(path), command_(std::move(command)), option_(std::move(option)) {
  const std::string origin = output_origin(path, option_);
  if (path.empty() || path == "-") throw InputError(fmt::format("{}expected a directory", origin));
  // "out/", "./out" and a link to a directory all name one place; the staging directory
  // goes beside that place, never inside it.
  std::error_code ec;
  final_ = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec || final_.filename().empty()) final_ = fs::absolute(path).lexically_normal();
  if (!final_.has_filename()) final_ = final_.parent_path();
  const fs::path cwd = fs::current_path(ec);
  if (!ec && (cwd == final_ || fs::relative(cwd, final_, ec).native().rfind("..", 0) != 0))
    throw InputError(fmt::format("{}is the current directory or one of its parents: an output directory is "
                                 "replaced as a whole; give a directory below it",
                                 origin));
  struct stat link {};
  if (::lstat(path.c_str(), &link) == 0) {
    struct stat st = link;
    if (S_ISLNK(link.st_mode) && ::stat(path.c_str(), &st) != 0)
      throw InputError(fmt::format("{}is a symbolic link to {}, which does not exist", origin,
                                   fs::read_symlink(path).string()));
    if (!S_ISDIR(st.st_mode)) throw InputError(fmt::format("{}exists and is not a directory", origin));
    struct stat parent {};
    if (::stat(final_.parent_path().c_str(), &parent) == 0 && parent.st_dev != st.st_dev)
      throw InputError(fmt::format("{}is a mount point: EdgeP4 swaps an output directory as a whole, which a mount "
                                   "point cannot be; give a directory inside it",
                                   origin));
    std::string why;
    const auto previous = earlier_output_files(final_, command_, &why);
    if (!previous)
      throw InputError(fmt::format("{}{}; EdgeP4 replaces only an empty directory or its own earlier output: "
                                   "give a new directory",
                                   origin, why));
    previous_files_ = *previous;
    replaces_existing_ = true;
  } else if (errno != ENOENT) {
    throw RuntimeError(fmt::format("{}cannot inspect: {}", origin, std::strerror(errno)));
  }
  staged_ = staging_name(final_);
  staged_cleanup_.emplace(staged_, InterruptCleanup::Kind::directory);
  if (::mkdir(staged_.c_str(), 0777) != 0)
    throw RuntimeError(fmt::format("{}cannot create a directory in {}: {}", origin,
                                   final_.parent_path().empty() ? "." : final_.parent_path().string(),
                                   std::strerror(errno)));
}

OutputDirectory::~OutputDirectory() {
  if (committed_) return;
  file_cleanups_.clear();
  std::error_code ec;
  // Only what this object staged: the directory was created empty by the constructor.
  fs::remove_all(staged_, ec);
}

std::unique_ptr<OutputFile> OutputDirectory::create(const std::string& name) {
  if (!valid_file_name(name) || name == kManifest) throw std::logic_error("OutputDirectory: bad file name " + name);
  if (!files_.insert(name).second) throw std::logic_error("OutputDirectory: file created twice: " + name);
  file_cleanups_.push_back(std::make_unique<InterruptCleanup>(staged_ / name, InterruptCleanup::Kind::file));
  auto file = std::make_unique<OutputFile>(staged_ / name, "", requested_ / name);
  file->on_commit_digest([this, name](std::string hex) { digests_[name] = std::move(hex); });
  return file;
}

void OutputDirectory::write_file(const std::string& name, std::string_view content) {
  auto file = create(name);
  file->write(content);
  file->commit();
}

void OutputDirectory::commit() {
  if (committed_) return;
  nlohmann::ordered_json manifest;
  manifest["schema"] = kManifestSchema;
  manifest["command"] = command_;
  // What is there, not what was asked for: a file whose writer was dropped uncommitted is
  // not listed, and nothing in the directory escapes the list.
  nlohmann::ordered_json files = nlohmann::ordered_json::array();
  for (const auto& name : entries_of(staged_)) {
    const auto hashed = digests_.find(name);  // hashed while written; anything else is read back
    files.push_back({{"name", name}, {"sha256", hashed != digests_.end() ? hashed->second : file_digest(staged_ / name)}});
  }
  manifest["files"] = files;
  file_cleanups_.push_back(std::make_unique<InterruptCleanup>(staged_ / kManifest, InterruptCleanup::Kind::file));
  write_output_file(staged_ / kManifest, json_text(manifest));
  sync_directory(staged_);

  const std::string origin = output_origin(requested_, option_);
  if (!replaces_existing_) {
    if (::rename(staged_.c_str(), final_.c_str()) != 0)
      throw RuntimeError(fmt::format("{}cannot move the output into place: {}", origin, std::strerror(errno)));
    committed_ = true;
  } else {
    // Checked again: the directory may have changed while the command ran.
    std::string why;
    const auto previous = earlier_output_files(final_, command_, &why);
    if (!previous) throw InputError(fmt::format("{}changed while EdgeP4 ran: {}; nothing was replaced", origin, why));
    previous_files_ = *previous;
    fs::path old = staged_;
    bool exchanged = false;
    try {
      exchanged = exchange_paths(staged_, final_);
    } catch (const RuntimeError& e) {
      throw RuntimeError(origin + e.what());
    }
    if (!exchanged) {
      old = staging_name(final_);
      if (::rename(final_.c_str(), old.c_str()) != 0)
        throw RuntimeError(fmt::format("{}cannot move the earlier output aside: {}", origin, std::strerror(errno)));
      if (::rename(staged_.c_str(), final_.c_str()) != 0) {
        const int error = errno;
        ::rename(old.c_str(), final_.c_str());
        throw RuntimeError(fmt::format("{}cannot move the output into place: {}", origin, std::strerror(error)));
      }
    }
    committed_ = true;
    // The earlier output now sits at `old`: remove exactly the files its manifest listed,
    // then the directory, which is empty unless someone wrote into it meanwhile.
    for (const auto& name : previous_files_) ::unlink((old / name).c_str());
    ::rmdir(old.c_str());
  }
  file_cleanups_.clear();
  staged_cleanup_.reset();
  sync_directory(final_.parent_path().empty() ? fs::path(".") : final_.parent_path());
}

}  // namespace edgep4
