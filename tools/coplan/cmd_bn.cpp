// `coplan bn`: posterior queries on a Bayesian network, BIF export and forward sampling.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "compiler/support/file_reader.hpp"
#include "runtime/bn/bif.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/loader.hpp"
#include "runtime/bn/marginals.hpp"
#include "runtime/bn/sampling.hpp"
#include "runtime/bn/table_rules.hpp"
#include "runtime/bn/uai.hpp"
#include "runtime/executor/file_io.hpp"
#include "tools/coplan/command.hpp"
#include "tools/coplan/network_input.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {
namespace {

constexpr std::string_view kUsage =
    "coplan bn query FILE [--bn NAME] [--model MODEL.json] [--rules RULES] [--evidence a=x,b=y] "
    "[--evid FILE.evid] "
    "[--format table|json] NODE... | --all\n"
    "       coplan bn export FILE [--bn NAME] [--model MODEL.json] [--rules RULES] [-o OUT.bif]\n"
    "       coplan bn sample FILE [--bn NAME] [--model MODEL.json] [--rules RULES] -n N --seed S "
    "[--given a=x,b=y] [-o OUT.csv]\n"
    "       coplan bn convert FILE [--bn NAME] [--model MODEL.json] -o OUT.bif|OUT.uai";

int run_bn(Args args);
const Command kBn{"bn", "", kUsage, nullptr};
COPLAN_COMMAND("bn", "query, export or sample a Bayesian network", kUsage, run_bn);

struct Options {
  std::string action;
  NetworkInput network;
  std::string rules;  // --rules FILE: table rules applied after --model
  std::string evidence, format = "table", output;
  std::vector<std::string> nodes;
  bool all = false;           // --all: every node of the network
  std::string evidence_file;  // --evid FILE: UAI evidence (variables and values by index)
  long count = 0;             // sample: -n
  std::uint64_t seed = 0;
};

// Parses the command line; returns an error message or "".
std::string parse(Args args, Options& o) {
  if (args.empty()) return "missing action (query, export or sample)";
  o.action = args[0];
  if (o.action != "query" && o.action != "export" && o.action != "convert" && o.action != "sample")
    return "unknown action '" + o.action + "' (the actions: query, export, sample, convert)";
  OptionParser opts(args.subspan(1));
  o.network.bn = opts.value("--bn").value_or("");
  o.network.model = opts.value("--model").value_or("");
  o.rules = opts.value("--rules").value_or("");
  std::optional<std::string> count, seed, given;
  if (o.action == "sample") {
    count = opts.value("-n");
    seed = opts.value("--seed");
    given = opts.value("--given");
    o.output = opts.value("-o").value_or("");
  } else if (o.action == "query") {
    o.all = opts.flag("--all");
    auto evidence = opts.value("--evidence");
    if (evidence && evidence->find_first_not_of(" \t,") == std::string::npos)
      return "--evidence needs NODE=VALUE items, e.g. --evidence Rain=yes,Grass=wet";
    o.evidence = evidence.value_or("");
    o.format = opts.value("--format").value_or("table");
    o.evidence_file = opts.value("--evid").value_or("");
  } else {
    o.output = opts.value("-o").value_or("");
  }
  auto files = opts.positional();
  if (!opts.error().empty()) return opts.error();
  if (files.empty()) return "missing network FILE";
  if (o.action == "sample") {
    if (!count) return "missing -n N (the number of samples)";
    if (!seed) return "missing --seed S (the same seed gives the same samples)";
    std::string error;
    std::uint64_t n = 0;
    if (!parse_whole_in_range("-n", *count, 0, static_cast<std::uint64_t>(bn::kMaxSamples), n,
                              error))
      return error;
    o.count = static_cast<long>(n);
    if (!parse_whole_in_range("--seed", *seed, 0, UINT64_MAX, o.seed, error)) return error;
    if (given && given->find_first_not_of(" \t,") == std::string::npos)
      return "--given needs NODE=VALUE items, e.g. --given ObjectPosition=table";
    o.evidence = given.value_or("");
  }
  o.network.file = files[0];
  if (o.action != "query" && files.size() > 1) return "unexpected argument '" + files[1] + "'";
  o.nodes.assign(files.begin() + 1, files.end());
  for (const std::string& node : o.nodes) {
    if (node.empty()) return "empty NODE name";
  }
  if (o.action == "query" && o.nodes.empty() && !o.all)
    return "missing NODE: name the nodes to query after FILE, or give --all for every node";
  if (o.all && !o.nodes.empty()) return "give either NODE names or --all, not both";
  if (o.format != "table" && o.format != "json") return "--format must be 'table' or 'json'";
  if (o.action == "convert") {
    const std::string ext = std::filesystem::path(o.output).extension().string();
    if (o.output.empty())
      return "missing -o OUT.bif or -o OUT.uai (its extension chooses the format)";
    if (ext != ".bif" && ext != ".uai")
      return "-o " + o.output +
             ": the output must end in .bif or .uai (its extension chooses the format)";
  }
  return "";
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void print_table(const bn::Network& net, bn::NodeId id, const std::vector<double>& post) {
  std::size_t width = 0;
  for (const std::string& v : net.node(id).values) width = std::max(width, v.size());
  std::cout << net.node(id).name << "\n";
  for (std::size_t v = 0; v < post.size(); ++v) {
    const std::string& name = net.node(id).values[v];
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6f", post[v]);
    std::cout << "  " << name << std::string(width - name.size() + 2, ' ') << buf << "\n";
  }
}

int query(const Options& o, const bn::Network& net) {
  auto evidence = bn::parse_evidence(net, o.evidence);
  if (!evidence) {
    std::cerr << "coplan bn: " << evidence.error().describe() << "\n";
    return kExitErrors;
  }
  if (!o.evidence_file.empty()) {
    auto more = bn::read_uai_evidence_file(net, o.evidence_file);
    if (!more) {
      std::cerr << "coplan bn: " << more.error().describe() << "\n";
      return more.error().line > 0 ? kExitErrors : kExitUsage;
    }
    evidence->insert(evidence->end(), more->begin(), more->end());
    if (auto s = bn::check_evidence(net, *evidence); !s) {
      std::cerr << "coplan bn: evidence: " << s.error().describe()
                << " (--evidence and --evid disagree)\n";
      return kExitErrors;
    }
  }
  std::vector<bn::NodeId> ids;
  for (const std::string& name : o.nodes) {
    auto id = net.node_id(name);
    if (!id) {
      std::string known;
      for (bn::NodeId n = 0; n < net.size() && n < 12; ++n)
        known += (n ? ", " : "") + net.node(n).name;
      if (net.size() > 12) known += ", ...";
      std::cerr << "coplan bn: query: " << id.error().describe()
                << " (the network's nodes: " << known << ")\n";
      return kExitErrors;
    }
    ids.push_back(*id);
  }
  if (o.all) {
    for (bn::NodeId id = 0; id < net.size(); ++id) ids.push_back(id);
  }
  // The method that costs least for the network: see runtime/bn/marginals.hpp.
  auto answers = bn::posteriors(net, ids, *evidence);
  if (!answers) {
    std::cerr << "coplan bn: " << answers.error().describe() << "\n";
    return kExitErrors;
  }
  std::string json = "{";
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::vector<double>& post = answers->posteriors[i];
    if (o.format == "table") print_table(net, ids[i], post);
    json += std::string(i ? ", " : "") + json_string(net.node(ids[i]).name) + ": {";
    for (std::size_t v = 0; v < post.size(); ++v) {
      json += std::string(v ? ", " : "") + json_string(net.node(ids[i]).values[v]) + ": " +
              number(post[v]);
    }
    json += "}";
  }
  if (o.format == "json") std::cout << json << "}\n";
  return kExitOk;
}

int export_bif(const Options& o, const bn::Network& net) {
  const std::string text = bn::write_bif(net);
  if (o.output.empty()) {
    std::cout << text;
    return kExitOk;
  }
  if (std::string error = exec::write_file_atomic(o.output, text); !error.empty()) {
    std::cerr << "coplan bn: " << error << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

// Forward samples as CSV (header: the node names), to stdout or atomically to -o.
int sample(const Options& o, const bn::Network& net) {
  auto given = bn::parse_evidence(net, o.evidence);
  if (!given) {
    std::cerr << "coplan bn: --given: " << given.error().describe() << "\n";
    return kExitErrors;
  }
  auto csv = bn::sample_csv(net, o.count, o.seed, *given);
  if (!csv) {
    std::cerr << "coplan bn: " << csv.error().describe() << "\n";
    return kExitErrors;
  }
  if (o.output.empty()) {
    std::cout << *csv;
    return kExitOk;
  }
  if (std::string error = exec::write_file_atomic(o.output, *csv); !error.empty()) {
    std::cerr << "coplan bn: " << error << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

// The network written as BIF or UAI, chosen by the extension of -o; atomically.
int convert(const Options& o, const bn::Network& net) {
  const bool uai = std::filesystem::path(o.output).extension() == ".uai";
  const std::string text = uai ? bn::write_uai(net) : bn::write_bif(net);
  if (std::string error = exec::write_file_atomic(o.output, text); !error.empty()) {
    std::cerr << "coplan bn: " << error << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

int run_bn(Args args) {
  Options o;
  if (std::string message = parse(args, o); !message.empty()) return usage_error(kBn, message);
  if (FileReadError failure; !o.rules.empty() && !check_regular_file(o.rules, failure)) {
    std::cerr << "coplan bn: cannot read " << o.rules << ": " << read_error_reason(failure) << "\n";
    return kExitUsage;
  }
  int exit_code = kExitOk;
  auto net = load_network_input("bn", o.network, exit_code);
  if (!net) return exit_code;
  if (!o.rules.empty()) {
    if (auto s = bn::load_table_rules(*net, o.rules); !s) {
      std::cerr << s.error().describe() << "\n";
      return kExitErrors;
    }
  }
  if (o.action == "sample") return sample(o, *net);
  if (o.action == "convert") return convert(o, *net);
  return o.action == "query" ? query(o, *net) : export_bif(o, *net);
}

}  // namespace
}  // namespace coplan::cli
