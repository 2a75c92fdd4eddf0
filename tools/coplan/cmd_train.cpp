// `coplan train`: estimates a network's tables from a CSV file and writes a model file.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "runtime/bn/learning.hpp"
#include "runtime/bn/loader.hpp"
#include "runtime/bn/model_file.hpp"
#include "tools/coplan/command.hpp"

namespace coplan::cli {
namespace {

constexpr std::string_view kUsage =
    "coplan train MODEL [--bn NAME] DATA.csv [--skip-bad] [--prior|--mle] [--model PRIOR.json] [-o "
    "LEARNED.json]";

int run_train(Args args);
COPLAN_COMMAND("train", "learn Bayesian-network tables from a CSV file", kUsage, run_train);

const Command& self() {
  for (const Command& c : command_registry()) {
    if (c.name == "train") return c;
  }
  return command_registry().front();
}

struct Options {
  std::string network_file, bn, data, prior_model, output;
  bn::LearnOptions learn;
};

std::string parse(Args args, Options& o) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= args.size()) return false;
      out = args[++i];
      return true;
    };
    bool ok = true;
    if (a == "--bn")
      ok = value(o.bn);
    else if (a == "-o")
      ok = value(o.output);
    else if (a == "--model")
      ok = value(o.prior_model);
    else if (a == "--skip-bad")
      o.learn.skip_bad = true;
    else if (a == "--prior")
      o.learn.use_prior = true;
    else if (a == "--mle")
      o.learn.use_prior = false;
    else if (!a.empty() && a[0] == '-')
      return "unknown option '" + a + "'";
    else if (o.network_file.empty())
      o.network_file = a;
    else if (o.data.empty())
      o.data = a;
    else
      return "unexpected argument '" + a + "'";
    if (!ok) return "option " + a + " needs a value";
  }
  if (o.network_file.empty()) return "missing MODEL (the network file)";
  if (o.data.empty()) return "missing DATA.csv";
  if (o.output.empty())
    o.output = std::filesystem::path(o.network_file).replace_extension(".model.json").string();
  return "";
}

int run_train(Args args) {
  Options o;
  if (std::string message = parse(args, o); !message.empty()) return usage_error(self(), message);
  for (const std::string& path : {o.network_file, o.data, o.prior_model}) {
    if (!path.empty() && !std::ifstream(path)) {
      std::cerr << "coplan train: cannot read " << path << "\n";
      return kExitUsage;
    }
  }
  std::vector<std::string> warnings;
  auto net = bn::load_network(o.network_file, o.bn, warnings);
  for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
  if (!net) {
    std::cerr << net.error().describe() << "\n";
    return kExitErrors;
  }
  if (!o.prior_model.empty()) {
    if (auto s = bn::load_model(*net, o.prior_model); !s) {
      std::cerr << s.error().describe() << "\n";
      return kExitErrors;
    }
  }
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
    std::cerr << s.error().describe() << "\n";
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
