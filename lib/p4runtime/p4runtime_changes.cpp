#include "p4runtime_changes.h"

#include <fmt/format.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <map>
#include <set>

namespace edgep4::p4rt {

std::string entity_key(const p4::v1::Entity& entity) {
  if (entity.has_packet_replication_engine_entry())
    return fmt::format("c:{}", entity.packet_replication_engine_entry().clone_session_entry().session_id());
  const auto& e = entity.table_entry();
  if (e.is_default_action()) return fmt::format("d:{}", e.table_id());
  std::vector<std::string> match;
  for (const auto& m : e.match()) {
    if (m.has_exact()) match.push_back(fmt::format("{}={}", m.field_id(), decode_value(m.exact().value())));
    else match.push_back(fmt::format("{}~{}", m.field_id(), m.ShortDebugString()));  // not rendered today; kept distinct
  }
  std::sort(match.begin(), match.end());
  return fmt::format("t:{}/{}/p{}", e.table_id(), fmt::join(match, ","), e.priority());
}

namespace {

bool is_default(const p4::v1::Entity& e) { return e.has_table_entry() && e.table_entry().is_default_action(); }

std::string describe(const p4::v1::Entity& e, const P4InfoIndex& index) {
  // A default entry without an action is a reset to the program's default.
  if (is_default(e) && !e.table_entry().has_action())
    return fmt::format("{} (default) -> the program's default", index.table(e.table_entry().table_id()).name);
  return describe_entity(e, index);
}

p4::v1::Update update_of(p4::v1::Update::Type type, const p4::v1::Entity& entity) {
  p4::v1::Update u;
  u.set_type(type);
  *u.mutable_entity() = entity;
  return u;
}

// Key -> entity, in first-seen order.
std::vector<std::pair<std::string, const p4::v1::Entity*>> keyed(const std::vector<p4::v1::Entity>& entities) {
  std::vector<std::pair<std::string, const p4::v1::Entity*>> out;
  for (const auto& e : entities) out.emplace_back(entity_key(e), &e);
  return out;
}

}  // namespace

std::vector<std::string> ChangePlan::descriptions() const {
  std::vector<std::string> out;
  for (const auto* batch : {&deletes, &modifies, &inserts})
    for (const auto& c : *batch) out.push_back(c.description);
  return out;
}

ChangePlan plan_changes(const std::vector<p4::v1::Entity>& from, const std::vector<p4::v1::Entity>& to,
                        const P4InfoIndex& index) {
  std::map<std::string, const p4::v1::Entity*> have, want;
  for (const auto& [k, e] : keyed(from)) have.emplace(k, e);
  for (const auto& [k, e] : keyed(to)) want.emplace(k, e);
  ChangePlan plan;
  for (const auto& [k, e] : keyed(from))
    if (!want.count(k) && !is_default(*e))
      plan.deletes.push_back({update_of(p4::v1::Update::DELETE, *e), "delete " + describe(*e, index)});
  std::set<std::string> seen;
  for (const auto& [k, e] : keyed(to)) {
    if (!seen.insert(k).second) continue;
    const auto it = have.find(k);
    if (it == have.end()) {
      // A table's default always exists: it is modified, never inserted.
      if (is_default(*e)) plan.modifies.push_back({update_of(p4::v1::Update::MODIFY, *e), "modify " + describe(*e, index)});
      else plan.inserts.push_back({update_of(p4::v1::Update::INSERT, *e), "insert " + describe(*e, index)});
    } else if (describe(*it->second, index) != describe(*e, index)) {
      // "modify KEY -> NEW (was OLD)": the key is the same on both sides.
      const std::string was = describe(*it->second, index);
      const auto arrow = was.find(" -> ");
      plan.modifies.push_back({update_of(p4::v1::Update::MODIFY, *e),
                               fmt::format("modify {} (was {})", describe(*e, index),
                                           arrow == std::string::npos ? was : was.substr(arrow + 4))});
    }
  }
  return plan;
}

std::vector<p4::v1::Entity> entities_of(const RuntimeEntities& runtime) {
  std::vector<p4::v1::Entity> out;
  for (const auto& u : runtime.updates) out.push_back(u.entity());
  return out;
}

std::vector<p4::v1::Entity> filters_for(const std::vector<p4::v1::Entity>& a, const std::vector<p4::v1::Entity>& b) {
  RuntimeEntities both;
  for (const auto* side : {&a, &b})
    for (const auto& e : *side) both.updates.push_back(update_of(p4::v1::Update::INSERT, e));
  return read_filters_for(both);
}

std::vector<std::string> differences(const std::vector<p4::v1::Entity>& expected, const std::vector<p4::v1::Entity>& read,
                                     const P4InfoIndex& index) {
  std::map<std::string, std::string> want, got;
  for (const auto& [k, e] : keyed(expected)) want.emplace(k, describe(*e, index));
  for (const auto& [k, e] : keyed(read))
    if (!is_default(*e) || want.count(k)) got.emplace(k, describe(*e, index));
  std::vector<std::string> out;
  for (const auto& [k, d] : want) {
    const auto it = got.find(k);
    if (it == got.end()) out.push_back("missing: " + d);
    else if (it->second != d) out.push_back(fmt::format("differs: {} expected, {} read back", d, it->second));
  }
  for (const auto& [k, d] : got)
    if (!want.count(k)) out.push_back("unexpected: " + d);
  return out;
}

std::string atomicity_name(p4::v1::WriteRequest::Atomicity mode) { return p4::v1::WriteRequest::Atomicity_Name(mode); }

namespace {
// "This mode is not offered": UNIMPLEMENTED (P4Runtime 1.3, 12.2), or INVALID_ARGUMENT naming
// the atomicity (what some servers answer instead), for the request as a whole, not for an update.
bool mode_refused(const P4RuntimeError& e) {
  if (!e.failed_updates().empty()) return false;
  if (e.code() == static_cast<int>(grpc::StatusCode::UNIMPLEMENTED)) return true;
  std::string what = e.what();
  std::transform(what.begin(), what.end(), what.begin(), [](unsigned char c) { return std::tolower(c); });
  return e.code() == static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT) && what.find("atomic") != std::string::npos;
}
}  // namespace

void BatchWriter::write(const std::vector<p4::v1::Update>& batch) {
  for (;;) {
    try {
      client_.write(batch, mode_);
      return;
    } catch (const P4RuntimeError& e) {
      if (!atomic() || !mode_refused(e)) throw;
      mode_ = mode_ == p4::v1::WriteRequest::DATAPLANE_ATOMIC ? p4::v1::WriteRequest::ROLLBACK_ON_ERROR
                                                              : p4::v1::WriteRequest::CONTINUE_ON_ERROR;
    }
  }
}

void BatchWriter::apply(const ChangePlan& plan) {
  // Where the switch offers atomic batches the whole plan is one (no moment without the old
  // entry and without the new one); a target that refuses the mode changed nothing.
  std::vector<p4::v1::Update> all;
  for (const auto* batch : {&plan.deletes, &plan.modifies, &plan.inserts})
    for (const auto& c : *batch) all.push_back(c.update);
  while (atomic() && !all.empty()) {
    try {
      client_.write(all, mode_);
      return;
    } catch (const P4RuntimeError& e) {
      if (!mode_refused(e)) throw;
      mode_ = mode_ == p4::v1::WriteRequest::DATAPLANE_ATOMIC ? p4::v1::WriteRequest::ROLLBACK_ON_ERROR
                                                              : p4::v1::WriteRequest::CONTINUE_ON_ERROR;
    }
  }
  // CONTINUE_ON_ERROR applies a batch's updates in any order: the deletes go first, in a batch
  // of their own, so a table filled to its size (a pose table replaced by another) has room
  // for the inserts, which come last.
  for (const auto* batch : {&plan.deletes, &plan.modifies, &plan.inserts}) {
    std::vector<p4::v1::Update> updates;
    for (const auto& c : *batch) updates.push_back(c.update);
    write(updates);
  }
}

std::vector<std::string> restore(Client& client, const std::vector<p4::v1::Entity>& filters,
                                 const std::vector<p4::v1::Entity>& wanted, const P4InfoIndex& index) {
  const auto plan = plan_changes(client.read(filters), wanted, index);
  std::string failed;
  try {
    BatchWriter(client).apply(plan);
  } catch (const P4RuntimeError& e) {
    failed = e.what();  // the read below says what is left
  }
  auto left = differences(wanted, client.read(filters), index);
  if (!left.empty() && !failed.empty()) left.insert(left.begin(), "the restoring write failed: " + failed);
  return left;
}

}  // namespace edgep4::p4rt
