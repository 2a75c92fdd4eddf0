#include "runtime/executor/preferences.hpp"

#include <algorithm>
#include <cctype>

#include "runtime/bn/learning.hpp"
#include "runtime/bn/model_file.hpp"

namespace coplan::exec {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

void PreferenceLearner::add(bn::Network net, std::string path) {
  std::string key = lower(net.name());
  models_.insert_or_assign(key, Model{std::move(net), std::move(path)});
}

const bn::Network* PreferenceLearner::find(const std::string& name) const {
  auto it = models_.find(lower(name));
  return it == models_.end() ? nullptr : &it->second.net;
}

PreferenceUpdate PreferenceLearner::apply(const WorldEvent& fb) {
  return learn(fb.network, fb.node, fb.given, fb.value, weight_);
}

PreferenceUpdate PreferenceLearner::learn(
    const std::string& network, const std::string& node_name,
    const std::vector<std::pair<std::string, std::string>>& given, const std::string& value,
    double weight) {
  PreferenceUpdate out;
  auto it = models_.find(lower(network));
  if (it == models_.end()) {
    // Say which networks the run does know, so that a plan file's run without its models in
    // --models DIR (docs/runtime.md, "Preference models") is understood.
    std::string known;
    for (const auto& [key, model] : models_)
      known += (known.empty() ? "" : ", ") + model.net.name();
    out.error = "no model named '" + network + "' in this run (" +
                (known.empty() ? std::string("it has none") : "it has " + known) + ")";
    return out;
  }
  bn::Network& net = it->second.net;
  auto node = net.node_id(node_name);
  if (!node) return {node.error().describe(), -1, false};
  auto evidence = bn::make_evidence(net, given);
  if (!evidence) return {evidence.error().describe(), -1, false};
  auto preferred = net.value_index(*node, value);
  if (!preferred) return {preferred.error().describe(), -1, false};
  std::vector<int> assignment(static_cast<std::size_t>(net.size()), 0);
  for (const bn::Observation& o : *evidence) assignment[static_cast<std::size_t>(o.node)] = o.value;
  auto status = bn::feedback(net, *node, *evidence, *preferred, weight);
  if (!status) return {status.error().describe(), -1, false};
  out.row = net.row_of(*node, assignment);
  if (!it->second.path.empty()) {
    auto saved = bn::save_model(net, it->second.path);
    if (!saved) out.error = saved.error().describe();
    out.saved = saved.ok();
  }
  return out;
}

}  // namespace coplan::exec
