#include "geometry_update.h"

#include <fmt/format.h>

#include <optional>

#include "output_file.h"
#include "error.h"
#include "json_input.h"

namespace edgep4 {

namespace {

constexpr auto npos = std::string_view::npos;

// A minimal scanner over text that nlohmann has already accepted as valid JSON.
struct Scanner {
  std::string_view t;

  std::size_t ws(std::size_t p) const {
    while (p < t.size() && (t[p] == ' ' || t[p] == '\t' || t[p] == '\n' || t[p] == '\r')) ++p;
    return p;
  }
  std::size_t string_end(std::size_t p) const {  // p at the opening quote; returns past the closing one
    for (++p; p < t.size(); ++p) {
      if (t[p] == '\\') ++p;
      else if (t[p] == '"') return p + 1;
    }
    return t.size();
  }
  std::size_t value_end(std::size_t p) const {
    if (t[p] == '"') return string_end(p);
    if (t[p] == '{' || t[p] == '[') {
      int depth = 0;
      while (p < t.size()) {
        if (t[p] == '"') {
          p = string_end(p);
          continue;
        }
        if (t[p] == '{' || t[p] == '[') ++depth;
        if (t[p] == '}' || t[p] == ']') {
          if (--depth == 0) return p + 1;
        }
        ++p;
      }
      return p;
    }
    while (p < t.size() && std::string_view(",}] \t\r\n").find(t[p]) == npos) ++p;
    return p;
  }
};

struct Member {
  std::size_t key_begin, value_begin, value_end;
};

struct ObjectScan {
  std::optional<Member> found;
  int matches = 0;
  std::optional<Member> last;
  std::size_t close = 0;  // position of the closing brace
  bool escaped_keys = false;
};

ObjectScan scan_object(const Scanner& s, std::size_t open, std::string_view key) {
  ObjectScan out;
  std::size_t p = s.ws(open + 1);
  while (p < s.t.size() && s.t[p] != '}') {
    const std::size_t key_begin = p;
    const std::size_t key_end = s.string_end(p);
    const std::string_view raw = s.t.substr(key_begin + 1, key_end - key_begin - 2);
    if (raw.find('\\') != npos) out.escaped_keys = true;
    p = s.ws(s.ws(key_end) + 1);  // past ':'
    Member m{key_begin, p, s.value_end(p)};
    if (raw == key) {
      out.found = m;
      ++out.matches;
    }
    out.last = m;
    p = s.ws(m.value_end);
    if (s.t[p] == ',') p = s.ws(p + 1);
  }
  out.close = p;
  return out;
}

// The text of `value` nested under path[from..] (for members whose objects are missing).
std::string nested_text(const std::vector<std::string>& path, std::size_t from, const nlohmann::json& value) {
  nlohmann::json v = value;
  for (std::size_t i = path.size(); i-- > from + 1;) v = nlohmann::json{{path[i], v}};
  return nlohmann::json(path[from]).dump() + ": " + v.dump();
}

// Applies one edit in place; false when the text cannot be edited safely.
bool edit_in_place(std::string& text, const JsonEdit& edit) {
  Scanner s{text};
  std::size_t open = s.ws(0);
  if (open >= text.size() || text[open] != '{') return false;
  for (std::size_t i = 0; i < edit.path.size(); ++i) {
    const ObjectScan scan = scan_object(s, open, edit.path[i]);
    if (scan.escaped_keys || scan.matches > 1) return false;
    const bool last = i + 1 == edit.path.size();
    if (scan.found) {
      if (last) {
        text.replace(scan.found->value_begin, scan.found->value_end - scan.found->value_begin, edit.value.dump());
        return true;
      }
      open = scan.found->value_begin;
      if (text[open] != '{') return false;
      continue;
    }
    const std::string member = nested_text(edit.path, i, edit.value);
    if (!scan.last) {
      text.insert(scan.close, member);
      return true;
    }
    // Put the new member on its own line with the previous member's indentation when the
    // object is laid out one member per line, else after it on the same line.
    const std::size_t line_start = text.rfind('\n', scan.last->key_begin);
    const std::string_view indent = line_start == npos ? std::string_view{}
                                                       : std::string_view(text).substr(line_start + 1, scan.last->key_begin - line_start - 1);
    const bool own_line = line_start != npos && indent.find_first_not_of(" \t") == npos;
    text.insert(scan.last->value_end, own_line ? ",\n" + std::string(indent) + member : ", " + member);
    return true;
  }
  return false;
}

nlohmann::json apply_edits(nlohmann::json doc, const std::vector<JsonEdit>& edits) {
  for (const auto& e : edits) {
    nlohmann::json* node = &doc;
    for (const auto& key : e.path) node = &(*node)[key];
    *node = e.value;
  }
  return doc;
}

}  // namespace

std::string edit_json_text(std::string_view original, const std::vector<JsonEdit>& edits) {
  const nlohmann::json expected = apply_edits(nlohmann::json::parse(original), edits);
  std::string text(original);
  bool ok = true;
  for (const auto& e : edits) ok = ok && !e.path.empty() && edit_in_place(text, e);
  if (ok) {
    try {
      if (nlohmann::json::parse(text) == expected) return text;
    } catch (const nlohmann::json::exception&) {
    }
  }
  // Fallback: same content, new layout (keys keep their order).
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(original);
  for (const auto& e : edits) {
    nlohmann::ordered_json* node = &doc;
    for (const auto& key : e.path) node = &(*node)[key];
    *node = e.value;
  }
  return doc.dump(2) + "\n";
}

Geometry update_geometry_file(const std::filesystem::path& file, const std::vector<JsonEdit>& edits) {
  // Loading first reports a broken file as such, before anything is calibrated into it.
  load_geometry(file);
  const std::string text = edit_json_text(read_text_file(file), edits);
  Geometry after;
  try {
    after = parse_geometry(nlohmann::json::parse(text), file.string());
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: the updated geometry would not load, file left unchanged: {}", file.string(),
                                 e.what()));
  }
  write_output_file(file, text, "--update");
  return after;
}

}  // namespace edgep4
