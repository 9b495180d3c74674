#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "error.h"
#include "output_directory.h"
#include "output_file.h"
#include "path_roles.h"
#include "test_support.h"

namespace edgep4 {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::slurp;
using testing::write_text;

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(OutputFile, AppearsOnlyOnCommit) {
  ScratchDir dir;
  {
    OutputFile f(dir / "out.txt", "-o");
    f.write("hello");
    EXPECT_FALSE(fs::exists(dir / "out.txt"));
    EXPECT_EQ(entries(dir.path()), 1u) << "one staged file";
    f.commit();
  }
  EXPECT_EQ(slurp(dir / "out.txt"), "hello");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(OutputFile, DroppedWithoutCommitLeavesTheOldFile) {
  ScratchDir dir;
  write_text(dir / "out.txt", "old");
  {
    OutputFile f(dir / "out.txt");
    f.write(std::string(200000, 'x'));  // past the buffer: bytes reached the staged file
  }
  EXPECT_EQ(slurp(dir / "out.txt"), "old");
  EXPECT_EQ(entries(dir.path()), 1u);
}

// Dropped while its writer thread still has buffers queued (an exception mid-run): the
// thread is stopped before the descriptor closes, and the staged file is gone.
TEST(OutputFile, DroppedWhileWrittenBehindLeavesNothing) {
  ScratchDir dir;
  {
    OutputFile f(dir / "big.csv");
    for (int i = 0; i < 100; ++i) f.write(std::string(300000, 'x'));
  }
  EXPECT_EQ(entries(dir.path()), 0u);
}

TEST(OutputFile, WritesThroughASymlinkToItsTarget) {
  ScratchDir dir;
  write_text(dir / "real.txt", "old");
  fs::create_symlink("real.txt", dir / "link.txt");
  write_output_file(dir / "link.txt", "new");
  EXPECT_TRUE(fs::is_symlink(dir / "link.txt"));
  EXPECT_EQ(slurp(dir / "real.txt"), "new");
}

TEST(OutputFile, FullDeviceIsAWriteError) {
  try {
    write_output_file("/dev/full", "x", "--json");
    FAIL() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_EQ(std::string(e.what()), "option --json = /dev/full: write failed: No space left on device");
  }
}

TEST(OutputFile, FifoIsWrittenNotReplaced) {
  ScratchDir dir;
  ASSERT_EQ(::mkfifo((dir / "p").c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(dir / "p"); });
  write_output_file(dir / "p", "through");
  reader.join();
  EXPECT_EQ(got, "through");
  EXPECT_TRUE(fs::is_fifo(dir / "p"));
}

TEST(OutputFile, RefusesDirectoriesAndDanglingLinks) {
  ScratchDir dir;
  fs::create_directory(dir / "d");
  EXPECT_THROW(OutputFile(dir / "d", "-o"), InputError);
  fs::create_symlink("nowhere/x", dir / "dangling");
  EXPECT_THROW(OutputFile(dir / "dangling", "-o"), InputError);
  EXPECT_THROW(OutputFile(dir / "no-such-dir" / "x", "-o"), RuntimeError);
}

TEST(OutputDirectory, ManifestListsTheFilesAndTheCommand) {
  ScratchDir dir;
  OutputDirectory out(dir / "o", "render", "--out");
  out.write_file("b.txt", "b");
  out.write_file("a.txt", "a");
  EXPECT_EQ(out.create("dropped.txt")->path(), dir / "o" / "dropped.txt") << "messages name the final path";
  out.commit();
  // SHA-256("a") and SHA-256("b") (FIPS 180-4 test values computed with sha256sum); the
  // writer that was dropped uncommitted left no file and no entry.
  EXPECT_EQ(slurp(dir / "o" / OutputDirectory::kManifest),
            "{\n  \"schema\": \"edgep4.output/1\",\n  \"command\": \"render\",\n  \"files\": [\n    {\n"
            "      \"name\": \"a.txt\",\n"
            "      \"sha256\": \"ca978112ca1bbdcafac231b39a23dc4da786eff8147c4e72b9807785afee48bb\"\n    },\n    {\n"
            "      \"name\": \"b.txt\",\n"
            "      \"sha256\": \"3e23e8160039594a33894f6564e1b1348bbd7a0088d42c4acb73eeaed59c009d\"\n    }\n  ]\n}\n");
}

// Past a few megabytes a file is written, hashed and synced behind the caller (write_behind.h):
// what lands and what the manifest says of it must be what was written, in order.
TEST(OutputDirectory, ALargeFileWrittenBehindLandsWholeWithItsDigest) {
  ScratchDir dir;
  std::string expected;
  {
    OutputDirectory out(dir / "o", "simulate", "--out");
    auto file = out.create("big.csv");
    for (std::size_t i = 0; expected.size() < (40u << 20); ++i) {
      // Pieces of many sizes, some larger than the file's own buffer.
      const std::string piece(1 + (i * 7919) % 400000, static_cast<char>('a' + i % 26));
      file->write(piece);
      expected += piece;
    }
    out.write_file("empty.txt", "");
    file->commit();
    out.commit();
  }
  EXPECT_TRUE(slurp(dir / "o" / "big.csv") == expected) << "40 MiB differ";
  const auto sums = testing::run_shell("cd " + testing::shell_quote((dir / "o").string()) + " && sha256sum big.csv");
  ASSERT_EQ(sums.exit_code, 0);
  const std::string manifest = slurp(dir / "o" / OutputDirectory::kManifest);
  EXPECT_NE(manifest.find(sums.out.substr(0, 64)), std::string::npos) << manifest;
  // SHA-256 of no bytes (FIPS 180-4).
  EXPECT_NE(manifest.find("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"), std::string::npos);
}

TEST(OutputDirectory, ReplacesOnlyItsOwnEarlierOutput) {
  ScratchDir dir;
  {
    OutputDirectory out(dir / "o", "render", "--out");
    out.write_file("old.txt", "1");
    out.commit();
  }
  {
    OutputDirectory out(dir / "o", "render", "--out");
    out.write_file("new.txt", "2");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(dir / "o" / "old.txt"));
  EXPECT_EQ(slurp(dir / "o" / "new.txt"), "2");
  EXPECT_EQ(entries(dir.path()), 1u) << "no staged or retired directory left";

  write_text(dir / "o" / "mine.txt", "user");
  EXPECT_THROW(OutputDirectory(dir / "o", "render", "--out"), InputError);
  EXPECT_THROW(OutputDirectory(dir / "o", "simulate", "--out"), InputError);
  EXPECT_EQ(slurp(dir / "o" / "mine.txt"), "user");
}

TEST(OutputDirectory, AFileChangedSinceItWasWrittenIsNotDeleted) {
  ScratchDir dir;
  {
    OutputDirectory out(dir / "o", "render", "--out");
    out.write_file("main.p4", "generated");
    out.commit();
  }
  write_text(dir / "o" / "main.p4", "generated, then fixed by hand");
  EXPECT_THROW(OutputDirectory(dir / "o", "render", "--out"), InputError);
  EXPECT_EQ(slurp(dir / "o" / "main.p4"), "generated, then fixed by hand");
}

TEST(OutputDirectory, TrailingSlashAndCurrentDirectory) {
  ScratchDir dir;
  {
    OutputDirectory out(dir.path() / "o" / "", "render", "--out");
    out.write_file("x", "1");
    out.commit();
  }
  EXPECT_EQ(slurp(dir / "o" / "x"), "1");
  EXPECT_EQ(entries(dir.path()), 1u) << "staged beside the directory, not inside it";
  const fs::path cwd = fs::current_path();
  fs::current_path(dir / "o");
  EXPECT_THROW(OutputDirectory(".", "render", "--out"), InputError);
  EXPECT_THROW(OutputDirectory("..", "render", "--out"), InputError);
  fs::current_path(cwd);
}

TEST(OutputFile, DescriptorPathsWriteToTheDescriptorItself) {
  ScratchDir dir;
  write_text(dir / "log", "kept\n");
  const int fd = ::open((dir / "log").c_str(), O_WRONLY | O_APPEND);
  ASSERT_GE(fd, 0);
  write_output_file("/dev/fd/" + std::to_string(fd), "appended\n");
  ::close(fd);
  EXPECT_EQ(slurp(dir / "log"), "kept\nappended\n");
}

TEST(OutputFile, PreparedTogetherNothingIsReplacedWhenOneFails) {
  ScratchDir dir;
  write_text(dir / "a", "old a");
  OutputFile a(dir / "a", "--csv");
  OutputFile full("/dev/full", "--html");
  a.write("new a");
  full.write("x");
  EXPECT_THROW(commit_together({&a, &full}), RuntimeError);
  EXPECT_EQ(slurp(dir / "a"), "old a");
}

TEST(OutputDirectory, UncommittedLeavesTheOldDirectory) {
  ScratchDir dir;
  fs::create_directory(dir / "o");
  {
    OutputDirectory out(dir / "o", "render", "--out");
    out.write_file("x.txt", "x");
  }
  EXPECT_TRUE(fs::is_empty(dir / "o"));
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(PathRoles, SameFileByInodeAndInputsInsideOutputDirectories) {
  ScratchDir dir;
  write_text(dir / "in.json", "{}");
  fs::create_hard_link(dir / "in.json", dir / "alias.json");
  EXPECT_THROW(PathRoles().input(dir / "in.json", "--geometry").output_file(dir / "alias.json", "-o").check(),
               InputError);
  EXPECT_THROW(PathRoles().output_file(dir / "a", "-o").output_file(dir / "." / "a", "--csv").check(), InputError);
  EXPECT_THROW(PathRoles().input(dir / "s" / "x.pcap", "--in").output_directory(dir / "s", "--out").check(),
               InputError);
  EXPECT_NO_THROW(PathRoles().input(dir / "s2" / "x.pcap", "--in").output_directory(dir / "s", "--out").check());
  EXPECT_NO_THROW(PathRoles().input("-", "--in").output_file("-", "-o").check());
}

}  // namespace
}  // namespace edgep4
