// `coplan train`: estimates a network's tables from a CSV file and writes a model file.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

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
    "LEARNED.json]";

int run_train(Args args);
const Command kTrain{"train", "", kUsage, nullptr};
COPLAN_COMMAND("train", "learn Bayesian-network tables from a CSV file", kUsage, run_train);

struct Options {
  NetworkInput network;  // its model: a prior to start from (--model)
  std::string data, output;
  bn::LearnOptions learn;
};

std::string parse(Args args, Options& o) {
  OptionParser opts(args);
  o.network.bn = opts.value("--bn").value_or("");
  o.network.model = opts.value("--model").value_or("");
  o.output = opts.value("-o").value_or("");
  o.learn.skip_bad = opts.flag("--skip-bad");
  if (opts.flag("--prior")) o.learn.use_prior = true;
  if (opts.flag("--mle")) o.learn.use_prior = false;
  auto files = opts.positional();
  if (!opts.error().empty()) return opts.error();
  if (files.empty()) return "missing MODEL (the network file)";
  if (files.size() < 2) return "missing DATA.csv";
  if (files.size() > 2) return "unexpected argument '" + files[2] + "'";
  o.network.file = files[0];
  o.data = files[1];
  if (o.output.empty())
    o.output = std::filesystem::path(o.network.file).replace_extension(".model.json").string();
  return "";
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
  if (auto s = bn::save_model(*net, o.output); !s) {
    std::cerr << "coplan train: " << s.error().describe() << "\n";
    return kExitUsage;
  }
  std::cout << "learned " << report->learned.size() << " of " << net->size() << " nodes from "
            << report->rows_used << " rows (" << report->rows_skipped << " skipped)\n";
  char ll[64];
  std::snprintf(ll, sizeof ll, "%.17g", report->log_likelihood);
  std::cout << "log-likelihood " << ll << "\nwrote " << o.output << "\n";
  return kExitOk;
}

}  // namespace
}  // namespace coplan::cli
