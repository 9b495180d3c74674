#pragma once
// Turning what a switch holds into what a configuration wants, over P4Runtime: the plan (by
// entity identity: table + match + priority, a table's default action, a clone session), the
// writes in the strongest atomicity the target accepts, and the read-back that decides
// whether it worked. Rollback is the same machinery pointed the other way: read the switch,
// plan back to the recorded configuration, write, read again; so it is right whatever part of
// a failed write went in, which a blind inverse of "what we sent" cannot promise.
#include <string>
#include <vector>

#include "p4runtime_client.h"
#include "p4runtime_entities.h"

namespace edgep4::p4rt {

// Identity of an entity on the switch (what INSERT collides on): "t:<table id>/<field>=<value>,...
// /p<priority>", "d:<table id>" for a default action, "c:<session id>". Values are compared as
// numbers, so a canonical (shortest) byte string and a full-width one are the same key.
std::string entity_key(const p4::v1::Entity& entity);

struct EntityChange {
  p4::v1::Update update;
  std::string description;  // "modify ingress.tid_table [hdr.edgep4.tid=2] -> ...", for the plan's narration
};

// Sent as one batch where the switch offers an atomic mode, else as three in this order (see
// BatchWriter::apply).
struct ChangePlan {
  std::vector<EntityChange> deletes, modifies, inserts;
  std::size_t size() const { return deletes.size() + modifies.size() + inserts.size(); }
  std::vector<std::string> descriptions() const;
};

// The changes that turn `from` into `to`. A default action is managed only where `to` sets
// one: a table whose default `to` leaves alone keeps the program's (or whatever it has).
ChangePlan plan_changes(const std::vector<p4::v1::Entity>& from, const std::vector<p4::v1::Entity>& to,
                        const P4InfoIndex& index);

std::vector<p4::v1::Entity> entities_of(const RuntimeEntities& runtime);

// Read filters for every entity of `a` and `b` (see read_filters_for).
std::vector<p4::v1::Entity> filters_for(const std::vector<p4::v1::Entity>& a, const std::vector<p4::v1::Entity>& b = {});

// Differences between `expected` and what a read returned ("missing: ...", "unexpected: ...",
// "differs: ... expected, ... read back"); the read's default actions of tables `expected`
// sets no default for are not compared.
std::vector<std::string> differences(const std::vector<p4::v1::Entity>& expected, const std::vector<p4::v1::Entity>& read,
                                     const P4InfoIndex& index);

// Writes batches in the strongest mode the target accepts: DATAPLANE_ATOMIC, else
// ROLLBACK_ON_ERROR, else CONTINUE_ON_ERROR. A target that does not offer a mode answers
// UNIMPLEMENTED before it changes anything (P4Runtime 1.3, 12.2; some servers say
// INVALID_ARGUMENT naming the atomicity), so the next weaker mode is tried with the same batch
// and remembered for the next batches.
class BatchWriter {
 public:
  explicit BatchWriter(Client& client) : client_(client) {}
  void write(const std::vector<p4::v1::Update>& batch);  // P4RuntimeError as Client::write
  // The plan as one atomic batch, or (CONTINUE_ON_ERROR) as its three batches, stopping at the
  // first that fails.
  void apply(const ChangePlan& plan);
  p4::v1::WriteRequest::Atomicity mode() const { return mode_; }
  bool atomic() const { return mode_ != p4::v1::WriteRequest::CONTINUE_ON_ERROR; }

 private:
  Client& client_;
  p4::v1::WriteRequest::Atomicity mode_ = p4::v1::WriteRequest::DATAPLANE_ATOMIC;
};

std::string atomicity_name(p4::v1::WriteRequest::Atomicity mode);

// Puts the entities `filters` select back to `wanted`: read, plan, write, read again. Returns
// the differences left (empty: restored and verified).
std::vector<std::string> restore(Client& client, const std::vector<p4::v1::Entity>& filters,
                                 const std::vector<p4::v1::Entity>& wanted, const P4InfoIndex& index);

}  // namespace edgep4::p4rt
