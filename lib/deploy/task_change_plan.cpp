#include "task_change_plan.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <map>
#include <set>

namespace edgep4 {


std::string RteChange::describe() const {
  const char* verb = kind == Kind::add ? "add" : kind == Kind::edit ? "edit" : "delete";
  return fmt::format("{} {} rule '{}'", verb, table, rule.name);
}

RteChange RteChange::inverse() const {
  RteChange c = *this;
  if (kind == Kind::add) c.kind = Kind::remove;
  else if (kind == Kind::remove) c.kind = Kind::add;
  else {
    c.rule = *before;
    c.before = rule;
  }
  return c;
}

std::vector<std::string> RteChange::rtecli_args() const {
  // rtecli checks -t, -r, -m and -a before it looks at the verb, so a delete names the rule's
  // match and action too (SDK 6 rtecli: "match is required").
  const char* verb = kind == Kind::add ? "add" : kind == Kind::edit ? "edit" : "delete";
  std::vector<std::string> a = {"tables", verb, "-t", table, "-r", rule.name};
  a.insert(a.end(), {"-m", rule.match.dump(), "-a", rule.action.dump()});
  if (rule.priority) a.insert(a.end(), {"-p", std::to_string(*rule.priority)});
  return a;
}

RtePlan plan_rte_changes(const RteConfig& deployed, const RteConfig& wanted) {
  RtePlan plan;
  std::vector<RteChange> removes, edits, adds;
  for (const auto& want : wanted.tables) {
    const RteTable* have = deployed.table(want.name);
    if (!have) {
      plan.unexpressible.push_back(fmt::format("table {} is not in the deployed configuration", want.name));
      continue;
    }
    std::map<std::string, const RteRule*> old_rules;
    for (const auto& r : have->rules) old_rules[r.name] = &r;
    std::set<std::string> kept;
    for (const auto& r : want.rules) {
      auto it = old_rules.find(r.name);
      if (it == old_rules.end()) adds.push_back({RteChange::Kind::add, want.name, r, std::nullopt});
      else {
        kept.insert(r.name);
        if (canonical_rule(r) != canonical_rule(*it->second))
          edits.push_back({RteChange::Kind::edit, want.name, r, *it->second});
      }
    }
    for (const auto& r : have->rules)
      if (!kept.count(r.name)) removes.push_back({RteChange::Kind::remove, want.name, r, std::nullopt});
    const bool had_default = have->default_rule.has_value(), wants_default = want.default_rule.has_value();
    if (had_default != wants_default ||
        (wants_default && canonical_rule(*want.default_rule) != canonical_rule(*have->default_rule)))
      plan.unexpressible.push_back(fmt::format("the default rule of {} changes", want.name));
  }
  for (const auto& have : deployed.tables)
    if (!wanted.table(have.name))
      plan.unexpressible.push_back(fmt::format("table {} is no longer configured", have.name));
  for (auto* group : {&removes, &edits, &adds}) plan.changes.insert(plan.changes.end(), group->begin(), group->end());
  return plan;
}

std::string cli_entry_key(const CliTableEntry& e) {
  std::vector<std::string> k;
  for (const auto& m : e.match) k.push_back(canonical_cli_value(m));
  return e.table + " " + fmt::format("{}", fmt::join(k, " ")) + (e.priority ? fmt::format(" prio {}", *e.priority) : "");
}

std::string cli_dumped_key(const std::string& table, const DumpedEntry& e) {
  std::vector<std::string> k;
  bool prioritised = false;
  for (const auto& m : e.match) {
    k.push_back(canonical_dumped_value(m));
    prioritised |= m.find("&&&") != std::string::npos || m.find("->") != std::string::npos;
  }
  return table + " " + fmt::format("{}", fmt::join(k, " ")) + (prioritised && e.priority ? fmt::format(" prio {}", *e.priority) : "");
}

std::string CliChange::describe() const {
  switch (kind) {
    case Kind::add: return fmt::format("add {} entry [{}]", table, fmt::join(entry.match, " "));
    case Kind::modify: return fmt::format("modify {} entry [{}]", table, fmt::join(entry.match, " "));
    case Kind::remove: return fmt::format("delete {} entry [{}]", table, fmt::join(entry.match, " "));
    case Kind::set_default: return fmt::format("set the default action of {}", table);
    case Kind::mirror_add: return fmt::format("set mirroring session {}", mirror.session);
    case Kind::mirror_delete: return fmt::format("delete mirroring session {}", mirror.session);
  }
  return "";
}

CliPlan plan_cli_changes(const CliProgram& deployed, const CliProgram& wanted) {
  CliPlan plan;
  std::map<std::string, const CliTableEntry*> old_entries;
  for (const auto& e : deployed.entries) old_entries[cli_entry_key(e)] = &e;
  std::set<std::string> kept;
  std::vector<CliChange> removes, modifies, adds, rest;
  auto same_action = [](const std::string& a, const std::vector<std::string>& ap, const std::string& b,
                        const std::vector<std::string>& bp) {
    if (!same_action_name(a, b) || ap.size() != bp.size()) return false;
    for (std::size_t i = 0; i < ap.size(); ++i)
      if (canonical_cli_value(ap[i]) != canonical_cli_value(bp[i])) return false;
    return true;
  };
  for (const auto& e : wanted.entries) {
    const auto key = cli_entry_key(e);
    auto it = old_entries.find(key);
    CliChange c;
    c.table = e.table;
    c.entry = e;
    if (it == old_entries.end()) {
      c.kind = CliChange::Kind::add;
      adds.push_back(c);
    } else {
      kept.insert(key);
      if (!same_action(e.action, e.params, it->second->action, it->second->params)) {
        c.kind = CliChange::Kind::modify;
        c.before = *it->second;
        modifies.push_back(c);
      }
    }
  }
  for (const auto& e : deployed.entries)
    if (!kept.count(cli_entry_key(e))) {
      CliChange c;
      c.kind = CliChange::Kind::remove;
      c.table = e.table;
      c.entry = e;
      removes.push_back(c);
    }
  std::map<std::string, CliDefaultAction> old_defaults, new_defaults;
  for (const auto& d : deployed.defaults) old_defaults[d.table] = d;
  for (const auto& d : wanted.defaults) new_defaults[d.table] = d;
  for (const auto& [table, d] : new_defaults) {
    auto it = old_defaults.find(table);
    if (it != old_defaults.end() && same_action(d.action, d.params, it->second.action, it->second.params)) continue;
    CliChange c;
    c.kind = CliChange::Kind::set_default;
    c.table = table;
    c.default_action = d;
    if (it != old_defaults.end()) c.default_before = it->second;
    rest.push_back(c);
  }
  std::map<unsigned long, CliMirror> old_mirrors, new_mirrors;
  for (const auto& m : deployed.mirrors) old_mirrors[m.session] = m;
  for (const auto& m : wanted.mirrors) new_mirrors[m.session] = m;
  for (const auto& [s, m] : new_mirrors) {
    auto it = old_mirrors.find(s);
    if (it != old_mirrors.end() && it->second.port == m.port) continue;
    CliChange c;
    c.kind = CliChange::Kind::mirror_add;
    c.mirror = m;
    if (it != old_mirrors.end()) c.mirror_before = it->second;
    rest.push_back(c);
  }
  for (const auto& [s, m] : old_mirrors)
    if (!new_mirrors.count(s)) {
      CliChange c;
      c.kind = CliChange::Kind::mirror_delete;
      c.mirror = m;
      rest.push_back(c);
    }
  for (auto* group : {&removes, &modifies, &adds, &rest}) plan.changes.insert(plan.changes.end(), group->begin(), group->end());
  return plan;
}

std::string cli_line(const CliChange& c, const std::optional<unsigned long>& handle) {
  const std::string h = handle ? std::to_string(*handle) : "?";
  switch (c.kind) {
    case CliChange::Kind::add: {
      std::string line = fmt::format("table_add {} {} {} =>", c.table, c.entry.action, fmt::join(c.entry.match, " "));
      for (const auto& p : c.entry.params) line += " " + p;
      if (c.entry.priority) line += fmt::format(" {}", *c.entry.priority);
      return line;
    }
    case CliChange::Kind::modify: {
      std::string line = fmt::format("table_modify {} {} {}", c.table, c.entry.action, h);
      for (const auto& p : c.entry.params) line += " " + p;
      return line;
    }
    case CliChange::Kind::remove: return fmt::format("table_delete {} {}", c.table, h);
    case CliChange::Kind::set_default: {
      std::string line = fmt::format("table_set_default {} {}", c.table, c.default_action.action);
      for (const auto& p : c.default_action.params) line += " " + p;
      return line;
    }
    case CliChange::Kind::mirror_add:
      return fmt::format("mirroring_add {} {}", c.mirror.session, c.mirror.port);
    case CliChange::Kind::mirror_delete: return fmt::format("mirroring_delete {}", c.mirror.session);
  }
  return "";
}

CliChange inverse(const CliChange& c) {
  CliChange i = c;
  switch (c.kind) {
    case CliChange::Kind::add: i.kind = CliChange::Kind::remove; break;
    case CliChange::Kind::remove: i.kind = CliChange::Kind::add; break;
    case CliChange::Kind::modify:
      i.entry = *c.before;
      i.before = c.entry;
      break;
    case CliChange::Kind::set_default:
      if (c.default_before) {
        i.default_action = *c.default_before;
        i.default_before = c.default_action;
      }
      break;
    case CliChange::Kind::mirror_add:
      if (c.mirror_before) {
        i.mirror = *c.mirror_before;
        i.mirror_before = c.mirror;
      } else {
        i.kind = CliChange::Kind::mirror_delete;
      }
      break;
    case CliChange::Kind::mirror_delete: i.kind = CliChange::Kind::mirror_add; break;
  }
  return i;
}

}  // namespace edgep4
