#include "bmv2_cli.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>

#include "error.h"

namespace edgep4 {

namespace {

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}


bool parse_unsigned(const std::string& s, unsigned long& out) {
  if (s.empty()) return false;
  try {
    std::size_t used = 0;
    out = std::stoul(s, &used, 0);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

std::string strip_hex(std::string h) {
  for (char& c : h) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto first = h.find_first_not_of('0');
  return first == std::string::npos ? "0" : h.substr(first);
}

bool is_hex(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
}

std::string canonical_scalar(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(s.begin());
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X') && is_hex(s.substr(2))) return strip_hex(s.substr(2));
  if (!s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    try {
      return fmt::format("{:x}", std::stoull(s));
    } catch (const std::exception&) {
      return s;
    }
  }
  // a.b.c.d
  if (std::count(s.begin(), s.end(), '.') == 3) {
    std::string hex;
    std::istringstream in(s);
    for (std::string part; std::getline(in, part, '.');) {
      unsigned long b = 0;
      if (!parse_unsigned(part, b) || b > 255) return s;
      hex += fmt::format("{:02x}", b);
    }
    return strip_hex(hex);
  }
  // aa:bb:cc:dd:ee:ff
  if (std::count(s.begin(), s.end(), ':') == 5) {
    std::string hex;
    std::istringstream in(s);
    for (std::string part; std::getline(in, part, ':');) {
      if (part.empty() || part.size() > 2 || !is_hex(part)) return s;
      hex += part.size() == 1 ? "0" + part : part;
    }
    return strip_hex(hex);
  }
  return s;  // negative or symbolic: kept as written, so it never silently equals a number
}

}  // namespace

std::vector<std::string> CliProgram::tables() const {
  std::set<std::string> t;
  for (const auto& e : entries) t.insert(e.table);
  for (const auto& d : defaults) t.insert(d.table);
  return {t.begin(), t.end()};
}

std::string CliProgram::stdin_text() const {
  std::string s;
  for (const auto& c : commands) s += c.text + "\n";
  return s;
}

CliProgram parse_cli_program(const std::string& text, const std::string& origin) {
  CliProgram p;
  std::istringstream in(text);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    const auto w = words_of(line);
    if (w.empty() || w[0][0] == '#') continue;
    auto fail = [&](const std::string& why) {
      throw InputError(fmt::format("{}:{}: {}: {}", origin, n, w[0], why));
    };
    const std::string& cmd = w[0];
    if (cmd == "table_add") {
      const auto arrow = std::find(w.begin(), w.end(), "=>");
      if (w.size() < 4 || arrow == w.end() || arrow - w.begin() < 4)
        fail("expected 'table_add TABLE ACTION MATCH... => PARAM... [PRIORITY]'");
      CliTableEntry e;
      e.table = w[1];
      e.action = w[2];
      e.match.assign(w.begin() + 3, arrow);
      e.params.assign(arrow + 1, w.end());
      e.line = n;
      const bool needs_priority = std::any_of(e.match.begin(), e.match.end(), [](const std::string& m) {
        return m.find("&&&") != std::string::npos || m.find("->") != std::string::npos;
      });
      if (needs_priority) {
        unsigned long prio = 0;
        if (e.params.empty() || !parse_unsigned(e.params.back(), prio))
          fail("a ternary or range key needs a priority as the last word");
        e.priority = static_cast<long long>(prio);
        e.params.pop_back();
      }
      p.entries.push_back(std::move(e));
    } else if (cmd == "table_set_default") {
      if (w.size() < 3) fail("expected 'table_set_default TABLE ACTION [PARAM...]'");
      p.defaults.push_back({w[1], w[2], {w.begin() + 3, w.end()}, n});
    } else if (cmd == "mirroring_add") {
      CliMirror m;
      m.line = n;
      if (w.size() != 3 || !parse_unsigned(w[1], m.session) || !parse_unsigned(w[2], m.port))
        fail("expected 'mirroring_add SESSION PORT'");
      p.mirrors.push_back(m);
    } else if (cmd == "register_write") {
      CliRegisterWrite r;
      r.line = n;
      if (w.size() != 4 || !parse_unsigned(w[2], r.index)) fail("expected 'register_write NAME INDEX VALUE'");
      r.name = w[1];
      r.value = w[3];
      p.registers.push_back(std::move(r));
    }
    p.commands.push_back({fmt::format("{}", fmt::join(w, " ")), n});
  }
  return p;
}

std::vector<std::string> split_cli_output(const std::string& out, std::size_t commands) {
  static const std::string prompt = "RuntimeCmd: ";
  std::vector<std::string> parts;
  std::size_t pos = out.find(prompt);
  while (pos != std::string::npos) {
    const std::size_t start = pos + prompt.size();
    const std::size_t next = out.find(prompt, start);
    parts.push_back(out.substr(start, next == std::string::npos ? std::string::npos : next - start));
    pos = next;
  }
  parts.resize(std::max(parts.size(), commands));
  parts.resize(commands);
  return parts;
}

std::optional<std::string> cli_error(const std::string& command_output) {
  std::istringstream in(command_output);
  for (std::string line; std::getline(in, line);) {
    for (const char* marker : {"Error", "Invalid", "*** Unknown syntax", "Could not connect", "Traceback"})
      if (line.rfind(marker, 0) == 0) return line;
  }
  return std::nullopt;
}

DumpedTable parse_table_dump(const std::string& output, const std::string& what) {
  DumpedTable t;
  std::istringstream in(output);
  DumpedEntry* current = nullptr;
  bool in_default = false, seen_header = false;
  auto parse_action = [&](const std::string& line) {
    DumpedAction a;
    const std::string rest = line.substr(std::string("Action entry: ").size());
    const auto dash = rest.find(" - ");
    a.action = rest.substr(0, dash == std::string::npos ? rest.find_last_not_of(" -") + 1 : dash);
    if (dash != std::string::npos) {
      std::istringstream ps(rest.substr(dash + 3));
      for (std::string p; std::getline(ps, p, ',');) {
        const auto w = words_of(p);
        if (!w.empty()) a.params.push_back(w[0]);
      }
    }
    return a;
  };
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("TABLE ENTRIES", 0) == 0) seen_header = true;
    else if (line.rfind("Dumping entry ", 0) == 0) {
      t.entries.emplace_back();
      current = &t.entries.back();
      unsigned long h = 0;
      if (!parse_unsigned(line.substr(14), h)) throw RuntimeError(fmt::format("{}: cannot read '{}'", what, line));
      current->handle = h;
    } else if (line.rfind("* ", 0) == 0 && current) {
      // "* name : TYPE     value"
      const auto colon = line.find(':');
      if (colon == std::string::npos) throw RuntimeError(fmt::format("{}: cannot read '{}'", what, line));
      auto w = words_of(line.substr(colon + 1));
      if (w.size() < 2) throw RuntimeError(fmt::format("{}: cannot read '{}'", what, line));
      current->match.push_back(fmt::format("{}", fmt::join(w.begin() + 1, w.end(), " ")));
    } else if (line.rfind("Priority: ", 0) == 0 && current) {
      current->priority = std::stoll(line.substr(10));
    } else if (line.rfind("Dumping default entry", 0) == 0) {
      in_default = true;
      current = nullptr;
    } else if (line.rfind("Action entry: ", 0) == 0) {
      if (in_default) t.default_action = parse_action(line);
      else if (current) current->action = parse_action(line);
    }
  }
  if (!seen_header) {
    const std::string shown = output.size() > 200 ? output.substr(0, 200) + "..." : output;
    throw RuntimeError(fmt::format("{}: unexpected output (no TABLE ENTRIES): {}", what, shown));
  }
  return t;
}

std::optional<unsigned long> parse_mirroring_port(const std::string& output) {
  const auto at = output.find("port=");
  if (at == std::string::npos) return std::nullopt;
  unsigned long port = 0;
  std::size_t end = at + 5;
  while (end < output.size() && std::isdigit(static_cast<unsigned char>(output[end]))) ++end;
  if (!parse_unsigned(output.substr(at + 5, end - at - 5), port)) return std::nullopt;
  return port;
}

std::optional<std::string> parse_register_read(const std::string& output) {
  const auto eq = output.find("]=");
  if (eq == std::string::npos) return std::nullopt;
  const auto w = words_of(output.substr(eq + 2));
  if (w.empty()) return std::nullopt;
  return canonical_cli_value(w[0]);
}

std::string canonical_cli_value(const std::string& written) {
  for (const char* sep : {"&&&", "->"}) {
    const auto at = written.find(sep);
    if (at != std::string::npos)
      return canonical_cli_value(written.substr(0, at)) + sep + canonical_cli_value(written.substr(at + std::strlen(sep)));
  }
  if (const auto slash = written.find('/'); slash != std::string::npos) {
    unsigned long len = 0;
    parse_unsigned(written.substr(slash + 1), len);
    return canonical_scalar(written.substr(0, slash)) + "/" + std::to_string(len);
  }
  return canonical_scalar(written);
}

std::string canonical_dumped_value(const std::string& printed) {
  for (const char* sep : {"&&&", "->"}) {
    const auto at = printed.find(sep);
    if (at != std::string::npos)
      return canonical_dumped_value(printed.substr(0, at)) + sep + canonical_dumped_value(printed.substr(at + std::strlen(sep)));
  }
  std::string s;
  for (char c : printed)
    if (!std::isspace(static_cast<unsigned char>(c))) s += c;
  if (const auto slash = s.find('/'); slash != std::string::npos) return strip_hex(s.substr(0, slash)) + s.substr(slash);
  return strip_hex(s);
}

bool same_action_name(const std::string& a, const std::string& b) {
  if (a == b) return true;
  auto suffix = [](const std::string& full, const std::string& tail) {
    return full.size() > tail.size() && full.compare(full.size() - tail.size(), tail.size(), tail) == 0 &&
           full[full.size() - tail.size() - 1] == '.';
  };
  return suffix(a, b) || suffix(b, a);
}

std::vector<std::string> diff_cli_table(const std::string& table, const CliProgram& program, const DumpedTable& dumped) {
  std::vector<std::string> diffs;
  auto key_of_written = [](const CliTableEntry& e) {
    std::vector<std::string> k;
    for (const auto& m : e.match) k.push_back(canonical_cli_value(m));
    return fmt::format("{}", fmt::join(k, " ")) + (e.priority ? fmt::format(" prio {}", *e.priority) : "");
  };
  auto key_of_dumped = [](const DumpedEntry& e) {
    std::vector<std::string> k;
    for (const auto& m : e.match) k.push_back(canonical_dumped_value(m));
    return fmt::format("{}", fmt::join(k, " ")) + (e.priority && *e.priority >= 0 && k.size() && (k[0].find("&&&") != std::string::npos ||
                                                                         k[0].find("->") != std::string::npos)
                               ? fmt::format(" prio {}", *e.priority)
                               : "");
  };
  auto params_differ = [](const std::vector<std::string>& written, const std::vector<std::string>& printed) {
    if (written.size() != printed.size()) return true;
    for (std::size_t i = 0; i < written.size(); ++i)
      if (canonical_cli_value(written[i]) != canonical_dumped_value(printed[i])) return true;
    return false;
  };
  std::map<std::string, const DumpedEntry*> got;
  for (const auto& e : dumped.entries) got[key_of_dumped(e)] = &e;
  std::set<std::string> wanted;
  for (const auto& e : program.entries) {
    if (e.table != table) continue;
    const std::string key = key_of_written(e);
    wanted.insert(key);
    auto it = got.find(key);
    const std::string where = fmt::format("table {} entry [{}] (line {})", table, fmt::join(e.match, " "), e.line);
    if (it == got.end()) {
      diffs.push_back(where + ": missing");
      continue;
    }
    const auto& a = it->second->action;
    if (!same_action_name(e.action, a.action))
      diffs.push_back(fmt::format("{}: action {} expected, {} read back", where, e.action, a.action));
    else if (params_differ(e.params, a.params))
      diffs.push_back(fmt::format("{}: parameters [{}] expected, [{}] read back", where, fmt::join(e.params, ", "),
                                  fmt::join(a.params, ", ")));
  }
  for (const auto& e : dumped.entries)
    if (!wanted.count(key_of_dumped(e)))
      diffs.push_back(fmt::format("table {}: unexpected entry 0x{:x} [{}] read back", table, e.handle, fmt::join(e.match, " ")));
  const CliDefaultAction* want_default = nullptr;
  for (const auto& d : program.defaults)
    if (d.table == table) want_default = &d;
  if (want_default) {
    const std::string where = fmt::format("table {} default action (line {})", table, want_default->line);
    if (!dumped.default_action) diffs.push_back(where + ": none read back");
    else if (!same_action_name(want_default->action, dumped.default_action->action))
      diffs.push_back(fmt::format("{}: {} expected, {} read back", where, want_default->action, dumped.default_action->action));
    else if (params_differ(want_default->params, dumped.default_action->params))
      diffs.push_back(fmt::format("{}: parameters [{}] expected, [{}] read back", where, fmt::join(want_default->params, ", "),
                                  fmt::join(dumped.default_action->params, ", ")));
  }
  return diffs;
}

}  // namespace edgep4
