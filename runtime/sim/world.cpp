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

}  // namespace coplan::sim
