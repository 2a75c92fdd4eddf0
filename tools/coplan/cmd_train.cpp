// `coplan train`: estimates a network's tables from a CSV file and writes a model file, or prints
// the learned count tables as `cpt ... counts` blocks of the task language.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "compiler/support/file_reader.hpp"
#include "runtime/bn/learning.hpp"
#include "runtime/bn/model_file.hpp"
#include "tools/coplan/command.hpp"
#include "tools/coplan/network_input.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {
namespace {

constexpr std::string_view kUsage =
    "coplan train MODEL [--bn NAME] DATA.csv [--skip-bad] [--prior|--mle] [--model PRIOR.json] [-o "
    "LEARNED.json] [--print-counts]";

int run_train(Args args);
const Command kTrain{"train", "", kUsage, nullptr};
COPLAN_COMMAND("train", "learn Bayesian-network tables from a CSV file", kUsage, run_train);

struct Options {
  NetworkInput network;  // its model: a prior to start from (--model)
  std::string data, output;
  bn::LearnOptions learn;
  bool print_counts = false;  // print `cpt` blocks to stdout; the report goes to stderr
};

std::string parse(Args args, Options& o) {
  OptionParser opts(args);
  o.network.bn = opts.value("--bn").value_or("");
  o.network.model = opts.value("--model").value_or("");
  o.output = opts.value("-o").value_or("");
  o.learn.skip_bad = opts.flag("--skip-bad");
  o.print_counts = opts.flag("--print-counts");
  if (opts.flag("--prior")) o.learn.use_prior = true;
  if (opts.flag("--mle")) o.learn.use_prior = false;
  auto files = opts.positional();
  if (!opts.error().empty()) return opts.error();
  if (files.empty()) return "missing MODEL (the network file)";
  if (files.size() < 2) return "missing DATA.csv";
  if (files.size() > 2) return "unexpected argument '" + files[2] + "'";
  o.network.file = files[0];
  o.data = files[1];
  if (o.output.empty() && !o.print_counts)
    o.output = std::filesystem::path(o.network.file).replace_extension(".model.json").string();
  return "";
}

// The learned nodes' tables as task-file blocks, rows in table order, each labelled with its parent
// values in `given` order: `cpt Human.Action counts {\n  CF, workspace, Got: 18, 2;\n ...}`.
std::string count_blocks(const bn::Network& net, const std::vector<bn::NodeId>& nodes) {
  std::string out;
  for (bn::NodeId id : nodes) {
    const bn::Node& n = net.node(id);
    out += "cpt " + net.name() + "." + n.name + " counts {\n";
    const std::size_t card = n.values.size();
    std::vector<int> parent_values(n.parents.size());
    for (int row = 0; row < net.row_count(id); ++row) {
      int rest = row;  // the last parent varies fastest
      for (std::size_t p = n.parents.size(); p-- > 0;) {
        const int pc = net.cardinality(n.parents[p]);
        parent_values[p] = rest % pc;
        rest /= pc;
      }
      out += "  ";
      for (std::size_t p = 0; p < n.parents.size(); ++p) {
        out += (p ? ", " : "") +
               net.node(n.parents[p]).values[static_cast<std::size_t>(parent_values[p])];
      }
      if (!n.parents.empty()) out += ": ";
      for (std::size_t v = 0; v < card; ++v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.17g", n.table[static_cast<std::size_t>(row) * card + v]);
        out += (v ? ", " : "") + std::string(buf);
      }
      out += ";\n";
    }
    out += "}\n";
  }
  return out;
}

int run_train(Args args) {
  Options o;
  if (std::string message = parse(args, o); !message.empty()) return usage_error(kTrain, message);
  if (FileReadError failure; !check_regular_file(o.data, failure)) {
    std::cerr << "coplan train: cannot read " << o.data << ": " << read_error_reason(failure)
              << "\n";
    return kExitUsage;
  }
  int exit_code = kExitOk;
  auto net = load_network_input("train", o.network, exit_code);
  if (!net) return exit_code;
  auto report = bn::learn_from_csv_file(*net, o.data, o.learn);
  if (!report) {
    std::cerr << report.error().describe() << "\n"
              << "coplan train: data rejected (use --skip-bad to skip bad rows)\n";
    return kExitErrors;
  }
  for (const bn::BadRow& bad : report->bad_rows) {
    std::cerr << o.data << ":" << bad.line << ":" << bad.column << ": skipped: " << bad.message
              << "\n";
  }
  if (!o.output.empty()) {
    if (auto s = bn::save_model(*net, o.output); !s) {
      std::cerr << "coplan train: " << s.error().describe() << "\n";
      return kExitUsage;
    }
  }
  if (o.print_counts) std::cout << count_blocks(*net, report->learned);
  std::ostream& out = o.print_counts ? std::cerr : std::cout;
  out << "learned " << report->learned.size() << " of " << net->size() << " nodes from "
      << report->rows_used << " rows (" << report->rows_skipped << " skipped)\n";
  char ll[64];
  std::snprintf(ll, sizeof ll, "%.17g", report->log_likelihood);
  out << "log-likelihood " << ll << "\n";
  if (!o.output.empty()) out << "wrote " << o.output << "\n";
  return kExitOk;
}

}  // namespace
}  // namespace coplan::cli
