// On-line learning of the affordance networks (docs/runtime.md, "Preference models"): what the
// person says or accepts is counted into the row of the network given its evidence
// (bn::feedback), and the updated tables are saved atomically (bn::save_model) so the next run
// starts from them. Three kinds of observation, each with its weight (pseudo-counts added):
//   - a disagreement (preference feedback: another outcome than the plan's), kPreferenceWeight;
//   - an answer at an ask point (a task's `choose` or an operator's variant), kAnswerWeight;
//   - a confirmation: a choice that ran to the end of a completed run with no disagreement and
//     no error press on its operators, kConfirmationWeight.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "runtime/bn/network.hpp"
#include "runtime/executor/event.hpp"

namespace coplan::exec {

struct PreferenceUpdate {
  std::string error;  // "" on success
  int row = -1;       // the CPT row that was updated
  bool saved = false;
};

inline constexpr double kPreferenceWeight = 1.0;
inline constexpr double kAnswerWeight = 1.0;
inline constexpr double kConfirmationWeight = 0.25;

class PreferenceLearner {
 public:
  // `path` may be empty (learn in memory only). Network names are matched case-insensitively.
  void add(bn::Network net, std::string path);
  void set_weight(double weight) { weight_ = weight; }
  // Preference feedback (a disagreement), with the weight of set_weight.
  PreferenceUpdate apply(const WorldEvent& feedback);
  // One observation: given `given`, the person chose `value` of network.node; `weight`
  // pseudo-counts are added to that row and the model is saved.
  PreferenceUpdate learn(const std::string& network, const std::string& node,
                         const std::vector<std::pair<std::string, std::string>>& given,
                         const std::string& value, double weight);
  double answer_weight() const { return answer_weight_; }
  double confirmation_weight() const { return confirmation_weight_; }
  void set_answer_weight(double w) { answer_weight_ = w; }
  void set_confirmation_weight(double w) { confirmation_weight_ = w; }
  const bn::Network* find(const std::string& name) const;

 private:
  struct Model {
    bn::Network net;
    std::string path;
  };
  std::map<std::string, Model> models_;  // by lower-case name
  double weight_ = kPreferenceWeight;
  double answer_weight_ = kAnswerWeight;
  double confirmation_weight_ = kConfirmationWeight;
};

}  // namespace coplan::exec
