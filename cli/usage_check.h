#pragma once
// Names the word a user got wrong before CLI11 parses. CLI11 alone answers "edgep4
// frobnicate" with "A subcommand is required" and "gen-table --frob" with the missing
// --geometry (it checks required options first); both hide the real mistake.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace edgep4::cli {

// "unknown command 'frobnicate' (did you mean 'simulate'?); commands: gen-table, ..." or
// nullopt when every command word and option name in `args` (argv without argv[0]) exists.
std::optional<std::string> unknown_word(const CLI::App& app, const std::vector<std::string>& args);

// The candidate closest to `word` by edit distance, if close enough to be a likely typo.
std::optional<std::string> nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace edgep4::cli
