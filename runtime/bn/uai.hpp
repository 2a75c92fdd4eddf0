// UAI: the model format of the probabilistic-inference competitions (UAI 2008–2014), `.uai`
// files with `.evid` evidence.
//
// A model file is whitespace-separated numbers: the word BAYES, the number of variables, their
// cardinalities, the number of functions, each function's scope (its size, then variable
// indices; for BAYES the child is the last, its parents before it in table order), then each
// function's table (its number of entries, then the entries, the scope's last variable fastest).
// That is exactly the CPT layout of Network, so a table is copied as it is. Variables have no
// names in the format: they are read as X0, X1, … with values 0, 1, …. MARKOV files (undirected
// factors) are refused: they are not Bayesian networks.
//
// An evidence file is the number of observed variables followed by (variable, value) pairs
// (UAI 2014); the older form with a leading number of samples is accepted when it holds one.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

// A validated network; errors carry file:line:col. Warnings are "file:line:col: text" strings for
// rows that sum to 1 only within 1e-5 (kept as written), as for BIF.
Result<Network> read_uai(std::string_view text, std::string_view file_name,
                         std::vector<std::string>* warnings = nullptr);
Result<Network> read_uai_file(const std::string& path,
                              std::vector<std::string>* warnings = nullptr);

// The network as a BAYES model: variables in NodeId order, function i is the CPT of node i,
// numbers as the shortest text that reads back as the same double (count tables normalised).
std::string write_uai(const Network& net);

// Evidence of an `.evid` text for `net`, checked (indices, values, a variable observed twice).
Result<Evidence> read_uai_evidence(const Network& net, std::string_view text,
                                   std::string_view file_name);
Result<Evidence> read_uai_evidence_file(const Network& net, const std::string& path);
std::string write_uai_evidence(const Evidence& evidence);

}  // namespace coplan::bn
