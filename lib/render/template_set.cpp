#include "template_set.h"

#include <fmt/format.h>

#include <functional>
#include <regex>
#include <set>

#include "embedded_files.h"
#include "error.h"
#include "output_directory.h"
#include "json_input.h"

namespace edgep4 {
namespace fs = std::filesystem;
namespace mstch = kainjow::mustache;

namespace {

constexpr std::string_view kTemplateSuffix = ".mustache";
// A generous bound on partial expansions per render: ours use a few dozen; a user's
// template that recurses through partials must end in an error, not a stack overflow.
constexpr unsigned kMaxPartialExpansions = 1000;

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// Template name of a file: "x.p4.mustache" -> "x.p4" (a template), "y.p4" -> "y.p4" (a static piece).
std::string name_of_file(std::string_view file_name) {
  if (ends_with(file_name, kTemplateSuffix)) return std::string(file_name.substr(0, file_name.size() - kTemplateSuffix.size()));
  return std::string(file_name);
}

// Resolves variables and partials like kainjow's own context, but remembers what it could
// not find, so the caller can turn a silent empty expansion into an error.
class StrictContext : public mstch::context<std::string> {
 public:
  StrictContext(const mstch::data* data, const std::map<std::string, mstch::data, std::less<>>& partials)
      : mstch::context<std::string>(data), partials_(partials) {}

  const mstch::data* get(const std::string& name) const override {
    const mstch::data* found = mstch::context<std::string>::get(name);
    if (!found) missing_variables_.insert(name);
    return found;
  }

  const mstch::data* get_partial(const std::string& name) const override {
    if (++expansions_ > kMaxPartialExpansions) {
      too_deep_ = true;
      return nullptr;
    }
    auto it = partials_.find(name);
    if (it == partials_.end()) {
      missing_partials_.insert(name);
      return nullptr;
    }
    return &it->second;
  }

  mutable std::set<std::string> missing_variables_;
  mutable std::set<std::string> missing_partials_;
  mutable unsigned expansions_ = 0;
  mutable bool too_deep_ = false;

 private:
  const std::map<std::string, mstch::data, std::less<>>& partials_;
};

std::string join(const std::set<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
  return out;
}

// The mustache spec's standalone rule, which kainjow applies only to sections it renders:
// a line holding nothing but one section, inverted-section, end, partial or comment tag
// (and blanks) leaves no trace, so a skipped {{#agilio}}...{{/agilio}} block does not
// leave an empty line in the generated code.
std::string strip_standalone_tags(const std::string& text) {
  static const std::regex standalone(R"(^[ \t]*(\{\{[#^/>!][^{}]*\}\})[ \t]*$)");
  std::string out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    const bool has_newline = end != std::string::npos;
    if (!has_newline) end = text.size();
    std::string line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::smatch m;
    if (std::regex_match(line, m, standalone)) {
      out += m[1].str();
    } else {
      out.append(text, pos, end - pos);
      if (has_newline) out += '\n';
    }
    pos = has_newline ? end + 1 : end;
  }
  return out;
}

// Partial tags in the default delimiters; used only for the cycle check before rendering.
std::vector<std::string> partial_references(const std::string& text) {
  static const std::regex tag(R"(\{\{\s*>\s*([^\s}]+)\s*\}\})");
  std::vector<std::string> refs;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), tag); it != std::sregex_iterator(); ++it)
    refs.push_back((*it)[1].str());
  return refs;
}

}  // namespace

TemplateData to_template_data(const nlohmann::json& j) {
  using Kind = nlohmann::json::value_t;
  switch (j.type()) {
    case Kind::object: {
      TemplateData out{TemplateData::type::object};
      for (const auto& [key, value] : j.items()) out.set(key, to_template_data(value));
      return out;
    }
    case Kind::array: {
      TemplateData out{TemplateData::type::list};
      for (const auto& value : j) out.push_back(to_template_data(value));
      return out;
    }
    case Kind::string: return TemplateData{j.get<std::string>()};
    case Kind::boolean: return TemplateData{j.get<bool>()};
    case Kind::number_integer: return TemplateData{std::to_string(j.get<std::int64_t>())};
    case Kind::number_unsigned: return TemplateData{std::to_string(j.get<std::uint64_t>())};
    default: throw RuntimeError(fmt::format("template data: unsupported JSON value {}", j.dump()));
  }
}

TemplateSet TemplateSet::embedded() {
  TemplateSet set;
  for (const EmbeddedFile& f : embedded_files()) {
    const fs::path path(f.name);
    const std::string file_name = path.filename().string();
    const std::string name = name_of_file(file_name);
    if (set.sources_.count(name))
      throw RuntimeError(fmt::format("embedded templates: two files define '{}'", name));
    set.sources_.emplace(name, TemplateSource{std::string(f.text()), file_name, "embedded:" + std::string(f.name), false});
  }
  return set;
}

void TemplateSet::override_from(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("{}: --templates: not a directory", dir.string()));
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) files.push_back(entry.path());
  if (ec) throw InputError(fmt::format("{}: --templates: cannot list directory: {}", dir.string(), ec.message()));
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    const std::string file_name = file.filename().string();
    if (file_name == OutputDirectory::kManifest) continue;  // written by --export-templates
    auto it = sources_.find(name_of_file(file_name));
    if (it == sources_.end() || it->second.file_name != file_name) {
      std::string known;
      for (const auto& [name, src] : sources_) known += (known.empty() ? "" : ", ") + src.file_name;
      throw InputError(fmt::format("{}: not a template edgep4 knows (known: {})", file.string(), known));
    }
    it->second.text = read_text_file(file);
    it->second.origin = file.string();
    it->second.user_supplied = true;
  }
}

bool TemplateSet::contains(std::string_view name) const { return sources_.find(name) != sources_.end(); }

const TemplateSource& TemplateSet::source(std::string_view name) const {
  auto it = sources_.find(name);
  if (it == sources_.end()) throw RuntimeError(fmt::format("no template named '{}'", name));
  return it->second;
}

std::vector<std::string> TemplateSet::names() const {
  std::vector<std::string> out;
  for (const auto& [name, src] : sources_) out.push_back(name);
  return out;
}

void TemplateSet::validate() const {
  for (const auto& [name, src] : sources_) {
    mstch::mustache tmpl{strip_standalone_tags(src.text)};
    if (!tmpl.is_valid()) {
      const std::string msg = fmt::format("{}: template does not parse: {}", src.origin, tmpl.error_message());
      if (src.user_supplied) throw InputError(msg);
      throw RuntimeError(msg);
    }
  }
  // Depth-first search over partial references: a cycle would recurse forever.
  std::map<std::string, int, std::less<>> state;  // 0 unvisited, 1 on the stack, 2 done
  std::function<void(const std::string&, std::vector<std::string>&)> visit = [&](const std::string& name,
                                                                                 std::vector<std::string>& stack) {
    state[name] = 1;
    stack.push_back(name);
    auto it = sources_.find(name);
    if (it != sources_.end()) {
      for (const auto& ref : partial_references(it->second.text)) {
        if (state[ref] == 1) {
          std::string chain;
          for (const auto& s : stack) chain += s + " -> ";
          const std::string msg = fmt::format("{}: partials form a cycle: {}{}", it->second.origin, chain, ref);
          if (it->second.user_supplied) throw InputError(msg);
          throw RuntimeError(msg);
        }
        if (state[ref] == 0) visit(ref, stack);
      }
    }
    stack.pop_back();
    state[name] = 2;
  };
  for (const auto& [name, src] : sources_) {
    std::vector<std::string> stack;
    if (state[name] == 0) visit(name, stack);
  }
}

std::string TemplateSet::render(std::string_view name, const TemplateData& data) const {
  const TemplateSource& src = source(name);
  bool any_user = false;
  std::map<std::string, mstch::data, std::less<>> partials;
  for (const auto& [n, s] : sources_) {
    partials.emplace(n, mstch::data(strip_standalone_tags(s.text)));
    any_user = any_user || s.user_supplied;
  }
  auto fail = [&](const std::string& why) -> std::string {
    const std::string msg = fmt::format("{}: {}", src.origin, why);
    if (any_user) throw InputError(msg);
    throw RuntimeError(msg);
  };

  mstch::mustache tmpl{strip_standalone_tags(src.text)};
  if (!tmpl.is_valid()) return fail("template does not parse: " + tmpl.error_message());
  tmpl.set_custom_escape([](const std::string& s) { return s; });
  StrictContext context(&data, partials);
  std::string out = tmpl.render(context);
  // Rendering can invalidate a template too (a partial that does not parse, a lambda error).
  if (!tmpl.is_valid()) return fail("template failed to render: " + tmpl.error_message());
  if (context.too_deep_) return fail(fmt::format("more than {} partial expansions (recursive partials?)", kMaxPartialExpansions));
  if (!context.missing_partials_.empty()) return fail("unknown partial " + join(context.missing_partials_));
  if (!context.missing_variables_.empty()) return fail("unknown variable " + join(context.missing_variables_));
  return out;
}

}  // namespace edgep4
