#include "usage_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>

namespace edgep4::cli {
namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::vector<const CLI::App*> subcommands_of(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); });
}

std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app.get_options()) {
    for (const auto& l : o->get_lnames()) names.push_back("--" + l);
    for (const auto& s : o->get_snames()) names.push_back("-" + s);
  }
  return names;
}

bool looks_like_number(const std::string& token) {
  char* end = nullptr;
  std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size();
}

std::string command_path(const CLI::App& app) {
  std::string path;
  for (const CLI::App* a = &app; a; a = a->get_parent()) path = a->get_name() + (path.empty() ? "" : " " + path);
  return path;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const auto n = nearest(word, candidates);
  return n ? fmt::format(" (did you mean '{}'?)", *n) : "";
}

}  // namespace

std::optional<std::string> nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  std::size_t best_distance = 0;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (!best || d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  // A typo changes a few characters; beyond a third of the word it is a different word.
  if (!best || best_distance > std::max<std::size_t>(2, word.size() / 3)) return std::nullopt;
  return best;
}

std::optional<std::string> unknown_word(const CLI::App& app, const std::vector<std::string>& args) {
  const CLI::App* command = &app;
  bool asks_for_help = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& token = args[i];
    if (token == "--") return std::nullopt;  // the rest is positional
    if (token == "-h" || token == "--help" || token == "--version") asks_for_help = true;
    const bool option_like = token.size() > 1 && token[0] == '-' && !looks_like_number(token);
    if (option_like) {
      const bool long_form = token.rfind("--", 0) == 0;
      const std::string name = long_form ? token.substr(0, token.find('=')) : token.substr(0, 2);
      const CLI::Option* option = command->get_option_no_throw(name);
      if (!option && command->get_help_ptr() && (name == "-h" || name == "--help")) continue;
      if (!option)
        return fmt::format("{}: unknown option '{}'{}; see {} --help", command_path(*command), name,
                           did_you_mean(name, option_names(*command)), command_path(*command));
      const bool value_attached = long_form ? token.find('=') != std::string::npos : token.size() > 2;
      if (option->get_type_size_min() > 0 && !value_attached && i + 1 < args.size()) {
        ++i;  // the value, even if it starts with '-' ("--offset -3")
        if (option->get_items_expected_max() > 1)
          while (i + 1 < args.size() && args[i + 1][0] != '-') ++i;
      }
      continue;
    }
    const auto subs = subcommands_of(*command);
    if (subs.empty()) continue;  // a positional argument
    const CLI::App* next = nullptr;
    std::vector<std::string> names;
    for (const CLI::App* s : subs) {
      names.push_back(s->get_name());
      if (s->check_name(token)) next = s;
    }
    if (next) {
      command = next;
      continue;
    }
    if (command->get_require_subcommand_min() > 0 || command->get_parent() == nullptr) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      return fmt::format("{}: unknown command '{}'{}; commands: {}", command_path(*command), token,
                         did_you_mean(token, names), list);
    }
  }
  // "edgep4 synth" alone: CLI11 would say "A subcommand is required" and not which.
  if (!asks_for_help && command->get_require_subcommand_min() > 0) {
    std::string list;
    for (const CLI::App* s : subcommands_of(*command)) list += (list.empty() ? "" : ", ") + s->get_name();
    return fmt::format("{}: a command is required: {} (see {} --help)", command_path(*command), list,
                       command_path(*command));
  }
  return std::nullopt;
}

}  // namespace edgep4::cli
