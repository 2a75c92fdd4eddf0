// Forward sampling from a discrete Bayesian network, exact under evidence.
//
// Nodes are drawn in topological order. A node with no evidence among its descendants is drawn
// from its CPT row (given its parents' drawn values it is independent of every other node drawn
// so far and of the evidence). A node with evidence below it is drawn from its posterior given
// the evidence and the values drawn so far (variable elimination; the engine caches one plan per
// node). Evidence nodes keep their given values. So every sample is an exact draw from
// P(nodes | evidence), whatever nodes the evidence names; no sample is rejected.
//
// Random numbers come from splitmix64 on the seed and are turned into [0, 1) with 53 bits, so a
// seed gives the same samples on every platform and compiler.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/network.hpp"

namespace coplan::bn {

// The largest number of samples `sample_csv` writes in one call (the CSV is built in memory).
inline constexpr long kMaxSamples = 10'000'000;

class Sampler {
 public:
  // The network must be validated and outlive the sampler. Fails when the evidence is invalid or
  // has probability zero.
  static Result<std::unique_ptr<Sampler>> create(const Network& net, const Evidence& given,
                                                 std::uint64_t seed);

  // One joint sample: values[node] for every node (resized to the network's size).
  Status draw(std::vector<int>& values);

  // The next uniform number in [0, 1) of the sampler's stream.
  double uniform();

 private:
  Sampler(const Network& net, std::uint64_t seed);

  const Network& net_;
  Engine engine_;
  std::uint64_t state_;
  std::vector<int> given_;            // per node: the given value, or -1
  std::vector<bool> evidence_below_;  // per node: some descendant has a given value
  Evidence known_;                    // scratch: the evidence plus the values drawn so far
  std::vector<double> posterior_;     // scratch
};

// Index of the value drawn with `u` in [0, 1) from `distribution` (non-negative, summing to
// about 1): the first index whose running sum exceeds u; rounding never picks an entry of
// probability zero.
int draw_index(std::span<const double> distribution, double u);

// `count` samples as CSV: a header of the node names in network order, then one line of value
// names per sample, the format learn_from_csv reads. Fails, writing nothing, for a count outside
// 0..kMaxSamples, for evidence of probability zero, and for a value name that cannot be a CSV field
// (empty, or with a comma, a line break or spaces at either end).
Result<std::string> sample_csv(const Network& net, long count, std::uint64_t seed,
                               const Evidence& given = {});

}  // namespace coplan::bn
