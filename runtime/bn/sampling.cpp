#include "runtime/bn/sampling.hpp"

#include <algorithm>

namespace coplan::bn {

namespace {

// A name learn_from_csv reads back as itself: not empty, no comma or line break, no spaces or
// tabs at either end (fields are trimmed).
bool csv_safe(std::string_view s) {
  if (s.empty() || s.find_first_of(",\n\r") != std::string_view::npos) return false;
  auto blank = [](char c) { return c == ' ' || c == '\t'; };
  return !blank(s.front()) && !blank(s.back());
}

}  // namespace

Sampler::Sampler(const Network& net, std::uint64_t seed) : net_(net), engine_(net), state_(seed) {}

Result<std::unique_ptr<Sampler>> Sampler::create(const Network& net, const Evidence& given,
                                                 std::uint64_t seed) {
  if (!net.validated()) return make_error("the network has not been validated");
  if (auto s = check_evidence(net, given); !s) return s.error();
  std::unique_ptr<Sampler> sampler(new Sampler(net, seed));
  if (!given.empty()) {
    auto p = sampler->engine_.evidence_probability(given);
    if (!p) return p.error();
    if (*p <= 0) {
      return make_error(
          "the given evidence has probability zero in the network; no sample can agree with it");
    }
  }
  const std::size_t n = static_cast<std::size_t>(net.size());
  sampler->given_.assign(n, -1);
  for (const Observation& o : given) sampler->given_[static_cast<std::size_t>(o.node)] = o.value;
  // A node has evidence below it when one of its children is given or has evidence below it:
  // walk the topological order backwards.
  sampler->evidence_below_.assign(n, false);
  const auto& order = net.topological_order();
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const NodeId child = *it;
    const bool marks = sampler->given_[static_cast<std::size_t>(child)] >= 0 ||
                       sampler->evidence_below_[static_cast<std::size_t>(child)];
    if (!marks) continue;
    for (NodeId p : net.node(child).parents)
      sampler->evidence_below_[static_cast<std::size_t>(p)] = true;
  }
  return sampler;
}

double Sampler::uniform() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

int draw_index(std::span<const double> distribution, double u) {
  double sum = 0;
  int last_positive = -1;
  for (std::size_t v = 0; v < distribution.size(); ++v) {
    if (distribution[v] <= 0) continue;
    last_positive = static_cast<int>(v);
    sum += distribution[v];
    if (u < sum) return last_positive;
  }
  return last_positive;  // u beyond a sum rounded below 1
}

Status Sampler::draw(std::vector<int>& values) {
  values.assign(static_cast<std::size_t>(net_.size()), -1);
  known_.clear();
  for (NodeId n = 0; n < net_.size(); ++n) {
    if (given_[static_cast<std::size_t>(n)] >= 0)
      known_.push_back({n, given_[static_cast<std::size_t>(n)]});
  }
  for (NodeId n : net_.topological_order()) {
    const std::size_t i = static_cast<std::size_t>(n);
    if (given_[i] >= 0) {
      values[i] = given_[i];
      continue;
    }
    const int card = net_.cardinality(n);
    int v = -1;
    if (!evidence_below_[i]) {
      const double* row = net_.cpt(n) + static_cast<std::ptrdiff_t>(net_.row_of(n, values)) * card;
      v = draw_index(std::span<const double>(row, static_cast<std::size_t>(card)), uniform());
    } else {
      posterior_.resize(static_cast<std::size_t>(card));
      auto p = engine_.posterior(n, known_, posterior_);
      if (!p) return p.error();
      v = draw_index(posterior_, uniform());
    }
    if (v < 0) {
      return make_error("node '" + net_.node(n).name +
                            "' has no value of positive probability for the values drawn before it",
                        net_.node(n).name);
    }
    values[i] = v;
    known_.push_back({n, v});
  }
  return ok_status();
}

Result<std::string> sample_csv(const Network& net, long count, std::uint64_t seed,
                               const Evidence& given) {
  if (count < 0 || count > kMaxSamples) {
    return make_error("the number of samples must be from 0 to " + std::to_string(kMaxSamples) +
                      ", not " + std::to_string(count));
  }
  for (NodeId n = 0; n < net.size(); ++n) {
    const Node& node = net.node(n);
    if (!csv_safe(node.name)) {
      return make_error("node name '" + node.name +
                            "' cannot be a CSV column (empty, a comma, a line break, or spaces at "
                            "either end); rename the node",
                        node.name);
    }
    for (const std::string& v : node.values) {
      if (!csv_safe(v)) {
        return make_error("value '" + v + "' of node '" + node.name +
                              "' cannot be a CSV field (empty, a comma, a line break, or spaces "
                              "at either end); rename the value",
                          node.name);
      }
    }
  }
  auto sampler = Sampler::create(net, given, seed);
  if (!sampler) return sampler.error();
  std::string out;
  for (NodeId n = 0; n < net.size(); ++n) out += (n ? "," : "") + net.node(n).name;
  out += '\n';
  std::vector<int> values;
  for (long k = 0; k < count; ++k) {
    if (auto s = (*sampler)->draw(values); !s) return s.error();
    for (NodeId n = 0; n < net.size(); ++n) {
      if (n) out += ',';
      out += net.node(n).values[static_cast<std::size_t>(values[static_cast<std::size_t>(n)])];
    }
    out += '\n';
  }
  return out;
}

}  // namespace coplan::bn
