#pragma once
// What the build (nfp4build's pif/pif_design.json) says about names the RTE decides at build
// time. The SDK spells a user-metadata match key in its own way — "scalars.metadata@f",
// "scalars.metadata_t@f" (jniyfish/smartNIC-upf output/pif_design.json), "ingress::scalars.
// metadata@f" (COMSYS/coordinate-transformation thrift/fillTrigTables.py) — so render writes
// the logical key p4names::rte_metadata_field(f) and deploy maps it to the field the build
// lists under vendor.tables_info.<table>.matches[].field before anything is loaded.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rte_config.h"

namespace edgep4 {

// Per table: our logical key -> the build's field. Only keys that need a lookup (user
// metadata) are in it; every other key is loaded as written.
using RteKeyMap = std::map<std::string, std::map<std::string, std::string>>;

nlohmann::json rte_key_map_to_json(const RteKeyMap& map);
RteKeyMap rte_key_map_from_json(const nlohmann::json& j, const std::string& origin);

// Adds to `map` every metadata match key of `config`'s rules that `map` does not hold yet,
// looked up in `design` (a parsed pif_design.json): the one match field of the table that
// ends in "@<field>", or else in ".<field>" (a nested struct). RuntimeError naming the
// table, our key and the fields the build lists when there is none or more than one.
void map_rte_metadata_keys(const RteConfig& config, const nlohmann::json& design, const std::string& design_origin,
                           RteKeyMap& map);

// The registers the build declares (vendor.register_info), by name.
std::vector<std::string> rte_design_registers(const nlohmann::json& design);

// `config` / a user_config.json with every mapped match key respelt (order and every other
// field kept).
RteConfig respell_rte_keys(const RteConfig& config, const RteKeyMap& map);
nlohmann::ordered_json respell_rte_keys(nlohmann::ordered_json user_config, const RteKeyMap& map);
void respell_rte_keys_in_file(const std::filesystem::path& user_config, const RteKeyMap& map);

// The clones nfp4build generated (its PIF directory's pif_actions.c). SDK 6.0.1's code
// generator writes each clone's spec from an action parameter (`_pif_act_data->x`) or a
// constant, and anything else as a bare name that is no clone destination (issue 28: a
// metadata field); docs/agilio-sdk.md row 1.
struct GeneratedClone {
  std::size_t line = 0;  // of the assignment in pif_actions.c
  std::string spec;      // its right-hand side, as generated
  bool from_action_data_or_constant = false;
};
std::vector<GeneratedClone> generated_clones(const std::string& pif_actions_c);

// "scalars.metadata@se -> ingress::scalars.metadata@se (ingress::pose_correction_table), ..."
// for the keys whose spelling changes; empty when the build spells every key as we do.
std::string describe_respelt_keys(const RteKeyMap& map);

}  // namespace edgep4
