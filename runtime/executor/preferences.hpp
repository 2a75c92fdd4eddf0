// The preference-feedback channel: feedback events update a Bayesian network on-line
// (bn::feedback) and the updated tables are saved atomically (bn::save_model) so the next run
// starts from them.
#pragma once

#include <map>
#include <string>

#include "runtime/bn/network.hpp"
#include "runtime/executor/event.hpp"

namespace coplan::exec {

struct PreferenceUpdate {
  std::string error;  // "" on success
  int row = -1;       // the CPT row that was updated
  bool saved = false;
};

class PreferenceLearner {
 public:
  // `path` may be empty (learn in memory only). Network names are matched case-insensitively.
  void add(bn::Network net, std::string path);
  void set_weight(double weight) { weight_ = weight; }
  PreferenceUpdate apply(const WorldEvent& feedback);
  const bn::Network* find(const std::string& name) const;

 private:
  struct Model {
    bn::Network net;
    std::string path;
  };
  std::map<std::string, Model> models_;  // by lower-case name
  double weight_ = 1.0;
};

}  // namespace coplan::exec
