#include "runtime/sim/world.hpp"

namespace coplan::sim {

PartState* World::part(const std::string& id) {
  auto it = parts.find(id);
  return it == parts.end() ? nullptr : &it->second;
}

PartState* World::held_by(const std::string& agent) {
  for (auto& [id, p] : parts) {
    if ((p.holder == Holder::arm || p.holder == Holder::human) && p.by == agent) return &p;
  }
  return nullptr;
}

void World::put_on_slot(PartState& p, const std::string& place) {
  p.holder = Holder::slot;
  p.place = place;
  p.by.clear();
  p.held = false;
}

bool World::discard(PartState& p, const PartSpec& spec) {
  PartState thrown = p;
  thrown.holder = Holder::discarded;
  thrown.place.clear();
  thrown.by.clear();
  thrown.held = false;
  thrown.lost_from.clear();
  bin.push_back(std::move(thrown));
  p.broken = false;
  p.held = false;
  p.by.clear();
  p.lost_from.clear();
  p.grasp_arm.clear();
  p.grasp_op = -1;
  if (p.piece >= static_cast<int>(spec.spares.size())) {
    p.holder = Holder::discarded;
    p.place.clear();
    return false;
  }
  ++p.piece;
  p.marker = spec.marker_of(p.piece);
  put_on_slot(p, p.origin);
  return true;
}

bool World::holds(const PartState& p, const std::string& agent) {
  return p.holder == Holder::arm && p.by == agent;
}

bool World::believes_holding(const PartState& p, const std::string& agent) {
  return holds(p, agent) || p.lost_from == agent;
}

}  // namespace coplan::sim
