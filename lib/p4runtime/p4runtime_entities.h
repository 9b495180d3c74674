#pragma once
// The control plane of a rendered BMv2 program as P4Runtime entities. runtime.json (render
// writes it from the same rules as commands.txt) names tables, actions, match fields and
// parameters by their P4 names; the P4Info p4c writes beside main.json gives their ids and
// bit widths. Values are sent as big-endian byte strings of the field's full width and
// compared as numbers, so a server that answers in the canonical (shortest) form reads back
// equal.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "p4/config/v1/p4info.pb.h"
#include "p4/v1/p4runtime.pb.h"

namespace edgep4::p4rt {

p4::config::v1::P4Info load_p4info_text(const std::filesystem::path& file);  // p4c --p4runtime-files X.txt

class P4InfoIndex {
 public:
  struct Field {
    std::uint32_t id = 0;
    std::string name;
    int bitwidth = 0;
    int match_type = 0;  // p4::config::v1::MatchField::MatchType (match fields only)
  };
  struct Table {
    std::uint32_t id = 0;
    std::string name;
    std::vector<Field> match;
  };
  struct Action {
    std::uint32_t id = 0;
    std::string name;
    std::vector<Field> params;
  };

  struct Register {
    std::uint32_t id = 0;
    std::string name;
    int bitwidth = 0;
    std::int64_t size = 0;
  };

  P4InfoIndex(p4::config::v1::P4Info info, std::string origin);
  const Register& register_array(const std::string& name) const;  // InputError naming the origin when unknown
  const Table& table(const std::string& name) const;  // InputError naming the origin when unknown
  const Action& action(const std::string& name) const;
  const Table& table(std::uint32_t id) const;
  const Action& action(std::uint32_t id) const;
  const p4::config::v1::P4Info& info() const { return info_; }

 private:
  p4::config::v1::P4Info info_;
  std::string origin_;
  std::vector<Table> tables_;
  std::vector<Action> actions_;
  std::vector<Register> registers_;
  std::map<std::string, std::size_t> table_by_name_, action_by_name_;
  std::map<std::uint32_t, std::size_t> table_by_id_, action_by_id_;
};

// Big-endian bytes of `value` in ceil(bitwidth / 8) bytes; InputError when it does not fit.
std::string encode_value(std::uint64_t value, int bitwidth, const std::string& what);
std::uint64_t decode_value(const std::string& bytes);

// One cell of a register array: to read (no value) or to write with MODIFY. InputError when
// the index is outside the array or the value does not fit its width.
p4::v1::Entity register_cell(const P4InfoIndex::Register& reg, std::int64_t index,
                             std::optional<std::uint64_t> value = std::nullopt);
// The value a register read returned (its P4Data bitstring); RuntimeError for another kind.
std::uint64_t register_cell_value(const p4::v1::Entity& entity);

struct RuntimeEntities {
  std::vector<p4::v1::Update> updates;  // clone sessions, default actions, then entries: file order within each
  std::size_t table_entries = 0, default_actions = 0, clone_sessions = 0;
};
// runtime.json ("table_entries", "clone_session_entries"); InputError naming `origin`, the
// entry's index and the name or value the P4Info does not know.
RuntimeEntities entities_from_runtime_json(const nlohmann::json& runtime, const P4InfoIndex& index,
                                           const std::string& origin);

// One line per entity, independent of the byte form and of field order:
// "ingress.route [standard_metadata.ingress_port=0] -> ingress.route_to(port=1)",
// "ingress.route (default) -> ingress.no_route()", "clone_session 100 -> 1.1".
std::string describe_entity(const p4::v1::Entity& entity, const P4InfoIndex& index);

// The read filters that return everything `entities` writes: the entries of every table it
// writes entries to, the default action of every table whose default it sets (the others keep
// the program's), and all clone sessions when it writes any.
std::vector<p4::v1::Entity> read_filters_for(const RuntimeEntities& entities);

}  // namespace edgep4::p4rt
