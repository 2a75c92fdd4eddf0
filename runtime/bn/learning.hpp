// Learning CPTs from data: batch estimation from CSV and on-line updates of count tables.
//
// CSV: the first line names the columns (node names, in any order; columns need not cover every
// node). A node is learned when it and all its parents have a column. Fields are trimmed of spaces
// and may not be quoted. Empty lines are ignored. A bad row (wrong number of fields, unknown value)
// is reported with its line number and either skipped (skip_bad) or makes the whole call fail,
// leaving the network unchanged; it is never counted.
//
// Estimation: counts[row][value] = (prior ? counts already in the network : 0) + data counts. A
// node given as probabilities has no prior counts. Learned nodes hold counts afterwards, so they
// can keep learning on-line; inference uses the normalised counts (a row of zeros is uniform).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

struct LearnOptions {
  bool use_prior =
      false;  // Dirichlet prior = the network's current counts (else maximum likelihood)
  bool skip_bad = false;  // skip bad rows (reported) instead of rejecting the data
};

struct BadRow {
  int line = 0;
  int column = 0;
  std::string message;
};

struct LearnReport {
  long rows_used = 0;
  long rows_skipped = 0;
  std::vector<BadRow> bad_rows;  // the first 100 bad rows
  std::vector<NodeId> learned;   // nodes whose tables were estimated
  double log_likelihood = 0;     // of the used rows under the learned tables (natural log)
};

Result<LearnReport> learn_from_csv(Network& net, std::string_view csv, const LearnOptions& options,
                                   std::string_view file_name = "data.csv");
Result<LearnReport> learn_from_csv_file(Network& net, const std::string& path,
                                        const LearnOptions& options);

// Adds one observation: for every node whose value and parents' values are all observed, its row's
// counts decay by `forgetting` (1 = none) and the observed value gains 1. Those nodes must hold
// counts (see Network::to_counts). Fails, changing nothing, when no node is fully observed.
Status observe(Network& net, const Evidence& observation, double forgetting = 1.0);

// User feedback: "given this evidence, the user preferred value `preferred` of `node`". The
// evidence must fix all of the node's parents (other entries are ignored); the row selected by
// them decays by `forgetting`, then the preferred value gains `weight`.
Status feedback(Network& net, NodeId node, const Evidence& given, int preferred,
                double weight = 1.0, double forgetting = 1.0);

}  // namespace coplan::bn
