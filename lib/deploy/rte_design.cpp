#include "rte_design.h"

#include <fmt/format.h>

#include <cctype>
#include <fstream>
#include <regex>
#include <sstream>

#include "error.h"
#include "json_input.h"
#include "json_rows.h"
#include "output_file.h"
#include "p4_names.h"

namespace edgep4 {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

const nlohmann::json* design_tables(const nlohmann::json& design) {
  if (!design.is_object() || !design.contains("vendor") || !design["vendor"].is_object()) return nullptr;
  const auto& v = design["vendor"];
  if (!v.contains("tables_info") || !v["tables_info"].is_object()) return nullptr;
  return &v["tables_info"];
}

std::vector<std::string> match_fields(const nlohmann::json& table) {
  std::vector<std::string> fields;
  if (!table.is_object() || !table.contains("matches") || !table["matches"].is_array()) return fields;
  for (const auto& m : table["matches"])
    if (m.is_object() && m.contains("field") && m["field"].is_string()) fields.push_back(m["field"].get<std::string>());
  return fields;
}

std::string quoted_list(const std::vector<std::string>& v) {
  if (v.empty()) return "none";
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "'" : ", '") + s + "'";
  return out;
}

}  // namespace

nlohmann::json rte_key_map_to_json(const RteKeyMap& map) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [table, keys] : map) j[table] = keys;
  return j;
}

RteKeyMap rte_key_map_from_json(const nlohmann::json& j, const std::string& origin) {
  RteKeyMap map;
  if (j.is_null()) return map;
  if (!j.is_object()) throw InputError(fmt::format("{}: 'rte_keys' is not an object", origin));
  for (auto t = j.begin(); t != j.end(); ++t) {
    if (!t.value().is_object()) throw InputError(fmt::format("{}: 'rte_keys.{}' is not an object", origin, t.key()));
    for (auto k = t.value().begin(); k != t.value().end(); ++k) {
      if (!k.value().is_string())
        throw InputError(fmt::format("{}: 'rte_keys.{}.{}' is not a string", origin, t.key(), k.key()));
      map[t.key()][k.key()] = k.value().get<std::string>();
    }
  }
  return map;
}

void map_rte_metadata_keys(const RteConfig& config, const nlohmann::json& design, const std::string& design_origin,
                           RteKeyMap& map) {
  const nlohmann::json* tables = nullptr;
  auto need_tables = [&] {
    if (!tables) tables = design_tables(design);
    if (!tables)
      throw RuntimeError(fmt::format("{}: no vendor.tables_info, so the build's spelling of the metadata match keys "
                                     "is unknown (is this an nfp4build pif_design.json?)",
                                     design_origin));
    return tables;
  };
  for (const auto& table : config.tables) {
    std::vector<const RteRule*> rules;
    for (const auto& r : table.rules) rules.push_back(&r);
    if (table.default_rule) rules.push_back(&*table.default_rule);
    for (const RteRule* rule : rules) {
      if (!rule->match.is_object()) continue;
      for (auto it = rule->match.begin(); it != rule->match.end(); ++it) {
        const std::string& key = it.key();
        const auto field = p4names::rte_metadata_field_name(key);
        if (!field || map[table.name].count(key)) continue;
        const auto* t = need_tables();
        if (!t->contains(table.name)) {
          std::vector<std::string> names;
          for (auto n = t->begin(); n != t->end(); ++n) names.push_back(n.key());
          throw RuntimeError(fmt::format("{}: table {} (our key '{}') is not in the build's vendor.tables_info; it "
                                         "has {}",
                                         design_origin, table.name, key, quoted_list(names)));
        }
        const auto fields = match_fields((*t)[table.name]);
        std::vector<std::string> hits;
        for (const auto& f : fields)
          if (ends_with(f, "@" + *field)) hits.push_back(f);
        if (hits.empty())
          for (const auto& f : fields)
            if (ends_with(f, "." + *field) && f.find('@') == std::string::npos && f.rfind("standard_metadata.", 0) != 0)
              hits.push_back(f);
        if (hits.size() != 1)
          throw RuntimeError(fmt::format(
              "{}: table {}: {} for our key '{}' (looked for a field ending in '@{}' or '.{}'); the build's match "
              "fields are {}",
              design_origin, table.name, hits.empty() ? "no match field" : "more than one match field", key, *field,
              *field, quoted_list(fields)));
        map[table.name][key] = hits.front();
      }
    }
  }
  // Tables whose keys are all spelt as we spell them need no entry.
  for (auto it = map.begin(); it != map.end();) it = it->second.empty() ? map.erase(it) : std::next(it);
}

std::vector<std::string> rte_design_registers(const nlohmann::json& design) {
  std::vector<std::string> names;
  if (!design.is_object() || !design.contains("vendor") || !design["vendor"].is_object()) return names;
  const auto& v = design["vendor"];
  if (!v.contains("register_info") || !v["register_info"].is_object()) return names;
  for (auto it = v["register_info"].begin(); it != v["register_info"].end(); ++it) names.push_back(it.key());
  return names;
}

RteConfig respell_rte_keys(const RteConfig& config, const RteKeyMap& map) {
  RteConfig out = config;
  for (auto& table : out.tables) {
    auto t = map.find(table.name);
    if (t == map.end()) continue;
    auto respell = [&](RteRule& r) {
      nlohmann::json match = nlohmann::json::object();
      for (auto it = r.match.begin(); it != r.match.end(); ++it) {
        auto k = t->second.find(it.key());
        match[k == t->second.end() ? it.key() : k->second] = it.value();
      }
      r.match = match;
    };
    for (auto& r : table.rules) respell(r);
    if (table.default_rule) respell(*table.default_rule);
  }
  return out;
}

nlohmann::ordered_json respell_rte_keys(nlohmann::ordered_json user_config, const RteKeyMap& map) {
  if (!user_config.is_object() || !user_config.contains("tables")) return user_config;
  for (auto t = user_config["tables"].begin(); t != user_config["tables"].end(); ++t) {
    auto m = map.find(t.key());
    if (m == map.end() || !t.value().is_object()) continue;
    auto respell = [&](nlohmann::ordered_json& rule) {
      if (!rule.is_object() || !rule.contains("match") || !rule["match"].is_object()) return;
      nlohmann::ordered_json match = nlohmann::ordered_json::object();
      for (auto it = rule["match"].begin(); it != rule["match"].end(); ++it) {
        auto k = m->second.find(it.key());
        match[k == m->second.end() ? it.key() : k->second] = it.value();
      }
      rule["match"] = match;
    };
    if (t.value().contains("rules") && t.value()["rules"].is_array())
      for (auto& r : t.value()["rules"]) respell(r);
    if (t.value().contains("default_rule")) respell(t.value()["default_rule"]);
  }
  return user_config;
}

void respell_rte_keys_in_file(const std::filesystem::path& user_config, const RteKeyMap& map) {
  if (describe_respelt_keys(map).empty()) return;  // the build spells every key as we do: the file stays as rendered
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(read_text_file(user_config));
  } catch (const nlohmann::json::exception& e) {
    throw RuntimeError(fmt::format("{}: not JSON: {}", user_config.string(), e.what()));
  }
  // Written as render writes it (one rule per line), only the keys respelt.
  write_output_file(user_config, dump_json_rows(respell_rte_keys(std::move(j), map)) + "\n");
}

std::string describe_respelt_keys(const RteKeyMap& map) {
  std::vector<std::string> parts;
  for (const auto& [table, keys] : map)
    for (const auto& [ours, theirs] : keys)
      if (ours != theirs) parts.push_back(fmt::format("{} -> {} ({})", ours, theirs, table));
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

std::vector<GeneratedClone> generated_clones(const std::string& pif_actions_c) {
  // "_pif_clone_spec = 0x1f4;" (SDK 6.1-style output) or "clone_spec = _pif_act_data->spec;"
  // inside a clone primitive's body; one assignment per clone.
  static const std::regex assignment(R"(^\s*(?:unsigned int\s+)?(?:_pif_)?clone_spec\s*=\s*([^;]+);)");
  static const std::regex action_data(R"(^_(?:pif_act_data|actdata)->\w+$)");
  static const std::regex constant(R"(^(?:0[xX][0-9a-fA-F]+|[0-9]+)[uUlL]*$)");
  std::vector<GeneratedClone> out;
  std::istringstream in(pif_actions_c);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    std::smatch m;
    if (!std::regex_search(line, m, assignment)) continue;
    std::string spec = m[1].str();
    while (!spec.empty() && std::isspace(static_cast<unsigned char>(spec.back()))) spec.pop_back();
    GeneratedClone c{n, spec, std::regex_match(spec, action_data) || std::regex_match(spec, constant)};
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace edgep4
