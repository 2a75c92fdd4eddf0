// Table rules: conditional probability tables written as a few rules rather than row by row, so
// that they keep their meaning when a node gains values or parents. A synthetic person for
// training data is written this way (domains/stool/data/person.rules, docs/bn.md).
//
//   # comment
//   Human.Action given Effect = Got, ObjectPosition = workspace: Act 0.9
//   Robot.Action given ObjectId = CF, Effect = Got: GrabCenter 0.7, GrabLeft 0.08, GrabRight 0.08
//   Robot.Action: uniform
//
// A rule names a network and a node, optionally some of the node's parents with a value each,
// and then probabilities of some of the node's values. For each row of the node's table (one
// parent configuration) the first rule of the file whose `given` values the row has is used; the
// values the rule lists get their probabilities and the values it leaves out share the rest
// equally. `uniform` lists nothing. A node without rules keeps the table it has.
//
// Errors carry the file, line and column: an unknown network, node, parent or value (with the
// known names), a node named twice in one rule's given, a value listed twice, a probability that
// is not a number in [0, 1], probabilities summing to more than 1, or to less than 1 with no value
// left out, a row that no rule gives (a node with rules needs them for all of its rows), and a rule
// that no row uses (every row it matches is given by earlier rules).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

struct TableRule {
  std::string network, node;
  std::vector<std::pair<std::string, std::string>> given;
  std::vector<std::pair<std::string, double>> probabilities;
  int line = 0, column = 0;                       // where the rule starts
  std::vector<int> given_columns, value_columns;  // of each given and each listed value
};

// Parses the text; syntax errors carry file:line:col. Nothing is checked against a network.
Result<std::vector<TableRule>> parse_table_rules(std::string_view text,
                                                 std::string_view file = "rules");

// Replaces the table of every node of `net` that the rules of network `net.name()` name with
// probabilities built from the rules; the network is validated again. Rules of other networks
// are ignored, but a file with no rule for this network is an error (it names the networks it
// has). On an error the network is unchanged.
Status apply_table_rules(Network& net, const std::vector<TableRule>& rules,
                         std::string_view file = "rules");

// Reads the file (read_regular_file) and applies it.
Status load_table_rules(Network& net, const std::string& path);

}  // namespace coplan::bn
