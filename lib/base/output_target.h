#pragma once
// What an output path really is, decided once before anything is written, so every command
// treats a user's paths the same way:
//   "-", /dev/stdout          standard output;
//   /dev/stderr, /dev/fd/N,   that descriptor itself (a copy of it), as a shell would: opening
//   /proc/self/fd/N           the path again would start a second write at offset 0 of a
//                             redirected file (2>>log would be overwritten, not appended);
//   missing or regular file   a staged sibling renamed over it (whole or not at all), keeping
//                             an existing file's permissions;
//   symlink                   the same, at the file it points to: the link stays a link;
//   FIFO or character device  written through, never replaced (/dev/null, /dev/full, a pipe);
//   anything else             refused (directory, block device, socket, dangling link).
#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>

namespace edgep4 {

enum class OutputMode { standard_output, replace_file, write_through };

struct OutputTarget {
  std::filesystem::path requested;  // as the user wrote it, for messages
  std::filesystem::path resolved;   // where the bytes go (symlinks followed)
  OutputMode mode = OutputMode::replace_file;
  std::optional<mode_t> keep_permissions;  // of the regular file being replaced
  std::optional<int> descriptor;           // write_through to this open descriptor (dup'ed)
};

// `option` names the flag in messages ("-o", "--json"). InputError for a path EdgeP4 will
// not write; RuntimeError when the path cannot be inspected.
OutputTarget resolve_output_target(const std::filesystem::path& path, const std::string& option);

// "option -o = PATH: " — the prefix every output message starts with.
std::string output_origin(const std::filesystem::path& path, const std::string& option);

}  // namespace edgep4
