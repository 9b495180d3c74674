#include "p4runtime_entities.h"

#include <fmt/format.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <set>

#include "error.h"
#include "json_input.h"

namespace edgep4::p4rt {

p4::config::v1::P4Info load_p4info_text(const std::filesystem::path& file) {
  const std::string text = read_text_file(file);
  p4::config::v1::P4Info info;
  if (!google::protobuf::TextFormat::ParseFromString(text, &info))
    throw InputError(fmt::format("{}: not a P4Info in protobuf text format (p4c --p4runtime-files NAME.txt writes one)",
                                 file.string()));
  return info;
}

P4InfoIndex::P4InfoIndex(p4::config::v1::P4Info info, std::string origin) : info_(std::move(info)), origin_(std::move(origin)) {
  for (const auto& t : info_.tables()) {
    Table table{t.preamble().id(), t.preamble().name(), {}};
    for (const auto& m : t.match_fields())
      table.match.push_back({m.id(), m.name(), m.bitwidth(), static_cast<int>(m.match_type())});
    table_by_name_[table.name] = tables_.size();
    table_by_id_[table.id] = tables_.size();
    tables_.push_back(std::move(table));
  }
  for (const auto& r : info_.registers())
    registers_.push_back({r.preamble().id(), r.preamble().name(),
                          r.type_spec().has_bitstring() && r.type_spec().bitstring().has_bit()
                              ? r.type_spec().bitstring().bit().bitwidth()
                              : 0,
                          r.size()});
  for (const auto& a : info_.actions()) {
    Action action{a.preamble().id(), a.preamble().name(), {}};
    for (const auto& p : a.params()) action.params.push_back({p.id(), p.name(), p.bitwidth(), 0});
    action_by_name_[action.name] = actions_.size();
    action_by_id_[action.id] = actions_.size();
    actions_.push_back(std::move(action));
  }
}

const P4InfoIndex::Table& P4InfoIndex::table(const std::string& name) const {
  const auto it = table_by_name_.find(name);
  if (it == table_by_name_.end()) throw InputError(fmt::format("{}: no table '{}' in the P4Info", origin_, name));
  return tables_[it->second];
}
const P4InfoIndex::Action& P4InfoIndex::action(const std::string& name) const {
  const auto it = action_by_name_.find(name);
  if (it == action_by_name_.end()) throw InputError(fmt::format("{}: no action '{}' in the P4Info", origin_, name));
  return actions_[it->second];
}
const P4InfoIndex::Register& P4InfoIndex::register_array(const std::string& name) const {
  for (const auto& r : registers_)
    if (r.name == name) return r;
  throw InputError(fmt::format("{}: no register '{}' in the P4Info", origin_, name));
}

p4::v1::Entity register_cell(const P4InfoIndex::Register& reg, std::int64_t index, std::optional<std::uint64_t> value) {
  if (index < 0 || index >= reg.size)
    throw InputError(fmt::format("register {}[{}]: the array has {} cells", reg.name, index, reg.size));
  p4::v1::Entity e;
  auto* cell = e.mutable_register_entry();
  cell->set_register_id(reg.id);
  cell->mutable_index()->set_index(index);
  if (value) cell->mutable_data()->set_bitstring(encode_value(*value, reg.bitwidth, fmt::format("register {}[{}]", reg.name, index)));
  return e;
}

std::uint64_t register_cell_value(const p4::v1::Entity& entity) {
  if (!entity.has_register_entry() || !entity.register_entry().data().has_bitstring())
    throw RuntimeError("the switch answered a register read with something else: " + entity.ShortDebugString());
  return decode_value(entity.register_entry().data().bitstring());
}

const P4InfoIndex::Table& P4InfoIndex::table(std::uint32_t id) const {
  const auto it = table_by_id_.find(id);
  if (it == table_by_id_.end()) throw RuntimeError(fmt::format("{}: no table with id {} in the P4Info", origin_, id));
  return tables_[it->second];
}
const P4InfoIndex::Action& P4InfoIndex::action(std::uint32_t id) const {
  const auto it = action_by_id_.find(id);
  if (it == action_by_id_.end()) throw RuntimeError(fmt::format("{}: no action with id {} in the P4Info", origin_, id));
  return actions_[it->second];
}

std::string encode_value(std::uint64_t value, int bitwidth, const std::string& what) {
  if (bitwidth <= 0 || bitwidth > 64) throw InputError(fmt::format("{}: bit width {} is not supported", what, bitwidth));
  if (bitwidth < 64 && (value >> bitwidth) != 0)
    throw InputError(fmt::format("{} = {}: does not fit in {} bits", what, value, bitwidth));
  const int bytes = (bitwidth + 7) / 8;
  std::string out(static_cast<std::size_t>(bytes), '\0');
  for (int i = bytes - 1; i >= 0; --i, value >>= 8) out[static_cast<std::size_t>(i)] = static_cast<char>(value & 0xff);
  return out;
}

std::uint64_t decode_value(const std::string& bytes) {
  std::uint64_t v = 0;
  for (const char c : bytes) v = (v << 8) | static_cast<unsigned char>(c);
  return v;
}

namespace {

std::uint64_t json_uint(const nlohmann::json& v, const std::string& what) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0))
    throw InputError(fmt::format("{} = {}: expected a non-negative integer", what, v.dump()));
  return v.get<std::uint64_t>();
}

p4::v1::Update table_update(const nlohmann::json& e, const P4InfoIndex& index, const std::string& where,
                            bool& is_default) {
  const auto& table = index.table(e.at("table").get<std::string>());
  const auto& action = index.action(e.at("action_name").get<std::string>());
  is_default = e.value("default_action", false);
  p4::v1::Update u;
  u.set_type(is_default ? p4::v1::Update::MODIFY : p4::v1::Update::INSERT);
  auto* entry = u.mutable_entity()->mutable_table_entry();
  entry->set_table_id(table.id);
  if (is_default) {
    entry->set_is_default_action(true);
  } else {
    const auto& match = e.contains("match") ? e.at("match") : nlohmann::json::object();
    for (const auto& f : table.match) {
      if (!match.contains(f.name))
        throw InputError(fmt::format("{}: match field '{}' of table {} is missing", where, f.name, table.name));
      if (f.match_type != p4::config::v1::MatchField::EXACT)
        throw InputError(fmt::format("{}: match field '{}' of table {} is not exact: not supported", where, f.name,
                                     table.name));
      auto* fm = entry->add_match();
      fm->set_field_id(f.id);
      const std::string what = fmt::format("{}: {}.{}", where, table.name, f.name);
      fm->mutable_exact()->set_value(encode_value(json_uint(match.at(f.name), what), f.bitwidth, what));
    }
    for (auto it = match.begin(); it != match.end(); ++it) {
      const std::string& name = it.key();
      const bool known = std::any_of(table.match.begin(), table.match.end(), [&](const auto& f) { return f.name == name; });
      if (!known) throw InputError(fmt::format("{}: table {} has no match field '{}'", where, table.name, name));
    }
    if (e.contains("priority")) entry->set_priority(static_cast<std::int32_t>(json_uint(e.at("priority"), where + ": priority")));
  }
  auto* a = entry->mutable_action()->mutable_action();
  a->set_action_id(action.id);
  const auto& params = e.contains("action_params") ? e.at("action_params") : nlohmann::json::object();
  for (const auto& p : action.params) {
    if (!params.contains(p.name))
      throw InputError(fmt::format("{}: parameter '{}' of action {} is missing", where, p.name, action.name));
    auto* ap = a->add_params();
    ap->set_param_id(p.id);
    const std::string what = fmt::format("{}: {}({})", where, action.name, p.name);
    ap->set_value(encode_value(json_uint(params.at(p.name), what), p.bitwidth, what));
  }
  if (params.size() != action.params.size())
    throw InputError(fmt::format("{}: action {} takes {} parameters, the entry gives {}", where, action.name,
                                 action.params.size(), params.size()));
  return u;
}

}  // namespace

RuntimeEntities entities_from_runtime_json(const nlohmann::json& runtime, const P4InfoIndex& index,
                                           const std::string& origin) {
  RuntimeEntities out;
  std::vector<p4::v1::Update> defaults, entries;
  try {
    if (runtime.contains("clone_session_entries")) {
      std::size_t i = 0;
      for (const auto& c : runtime.at("clone_session_entries")) {
        const std::string where = fmt::format("{}: clone_session_entries[{}]", origin, i++);
        p4::v1::Update u;
        u.set_type(p4::v1::Update::INSERT);
        auto* s = u.mutable_entity()->mutable_packet_replication_engine_entry()->mutable_clone_session_entry();
        s->set_session_id(static_cast<std::uint32_t>(json_uint(c.at("clone_session_id"), where + ".clone_session_id")));
        for (const auto& r : c.at("replicas")) {
          auto* replica = s->add_replicas();
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
          // The 32-bit port: what every P4Runtime 1.3 server (BMv2's PI among them) reads.
          replica->set_egress_port(static_cast<std::uint32_t>(json_uint(r.at("egress_port"), where + ".egress_port")));
#pragma GCC diagnostic pop
          replica->set_instance(static_cast<std::uint32_t>(json_uint(r.value("instance", nlohmann::json(0)), where + ".instance")));
        }
        out.updates.push_back(std::move(u));
        ++out.clone_sessions;
      }
    }
    std::size_t i = 0;
    for (const auto& e : runtime.at("table_entries")) {
      const std::string where = fmt::format("{}: table_entries[{}]", origin, i++);
      bool is_default = false;
      p4::v1::Update u = table_update(e, index, where, is_default);
      (is_default ? defaults : entries).push_back(std::move(u));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: {}", origin, e.what()));
  }
  out.default_actions = defaults.size();
  out.table_entries = entries.size();
  for (auto& u : defaults) out.updates.push_back(std::move(u));
  for (auto& u : entries) out.updates.push_back(std::move(u));
  return out;
}

std::string describe_entity(const p4::v1::Entity& entity, const P4InfoIndex& index) {
  if (entity.has_packet_replication_engine_entry()) {
    const auto& s = entity.packet_replication_engine_entry().clone_session_entry();
    std::vector<std::string> replicas;
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
    for (const auto& r : s.replicas())
      replicas.push_back(fmt::format("{}.{}", r.has_port() ? decode_value(r.port()) : r.egress_port(), r.instance()));
#pragma GCC diagnostic pop
    std::sort(replicas.begin(), replicas.end());
    return fmt::format("clone_session {} -> {}", s.session_id(), fmt::join(replicas, ","));
  }
  const auto& e = entity.table_entry();
  const auto& table = index.table(e.table_id());
  std::string s = table.name;
  if (e.is_default_action()) {
    s += " (default)";
  } else {
    std::vector<std::string> matches;
    for (const auto& m : e.match()) {
      std::string name = fmt::format("#{}", m.field_id());
      for (const auto& f : table.match)
        if (f.id == m.field_id()) name = f.name;
      matches.push_back(fmt::format("{}={}", name, decode_value(m.exact().value())));
    }
    std::sort(matches.begin(), matches.end());
    s += fmt::format(" [{}]", fmt::join(matches, ","));
    if (e.priority()) s += fmt::format(" priority {}", e.priority());
  }
  const auto& a = e.action().action();
  const auto& action = index.action(a.action_id());
  std::vector<std::string> params;
  for (const auto& p : a.params()) {
    std::string name = fmt::format("#{}", p.param_id());
    for (const auto& f : action.params)
      if (f.id == p.param_id()) name = f.name;
    params.push_back(fmt::format("{}={}", name, decode_value(p.value())));
  }
  std::sort(params.begin(), params.end());
  return fmt::format("{} -> {}({})", s, action.name, fmt::join(params, ","));
}

std::vector<p4::v1::Entity> read_filters_for(const RuntimeEntities& entities) {
  std::set<std::uint32_t> tables, defaults, sessions;
  for (const auto& u : entities.updates) {
    if (!u.entity().has_table_entry())
      sessions.insert(u.entity().packet_replication_engine_entry().clone_session_entry().session_id());
    else if (u.entity().table_entry().is_default_action()) defaults.insert(u.entity().table_entry().table_id());
    else tables.insert(u.entity().table_entry().table_id());
  }
  std::vector<p4::v1::Entity> filters;
  for (const std::uint32_t t : tables) {
    p4::v1::Entity entries;
    entries.mutable_table_entry()->set_table_id(t);
    filters.push_back(entries);
  }
  for (const std::uint32_t t : defaults) {
    p4::v1::Entity default_action;
    default_action.mutable_table_entry()->set_table_id(t);
    default_action.mutable_table_entry()->set_is_default_action(true);
    filters.push_back(default_action);
  }
  if (!sessions.empty()) {
    // Every clone session at once (session id 0 is the wildcard): a read by id fails the whole
    // Read when that session does not exist (yet, or any more), and this way a session nobody
    // expected shows up too.
    p4::v1::Entity all_sessions;
    all_sessions.mutable_packet_replication_engine_entry()->mutable_clone_session_entry()->set_session_id(0);
    filters.push_back(all_sessions);
  }
  return filters;
}

}  // namespace edgep4::p4rt
