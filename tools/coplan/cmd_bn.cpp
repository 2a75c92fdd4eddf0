// `coplan bn`: posterior queries on a Bayesian network and BIF export.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/inference.hpp"
#include "runtime/bn/loader.hpp"
#include "runtime/bn/model_file.hpp"
#include "tools/coplan/command.hpp"

namespace coplan::cli {
namespace {

constexpr std::string_view kUsage =
    "coplan bn query FILE [--bn NAME] [--model MODEL.json] [--evidence a=x,b=y] [--format "
    "table|json] [NODE...]\n"
    "       coplan bn export FILE [--bn NAME] [--model MODEL.json] [-o OUT.bif]";

int run_bn(Args args);
COPLAN_COMMAND("bn", "query or export a Bayesian network", kUsage, run_bn);

const Command& self() {
  for (const Command& c : command_registry()) {
    if (c.name == "bn") return c;
  }
  return command_registry().front();
}

struct Options {
  std::string action, file, bn, model, evidence, format = "table", output;
  std::vector<std::string> nodes;
};

// Parses the command line; returns an error message or "".
std::string parse(Args args, Options& o) {
  if (args.empty()) return "missing action (query or export)";
  o.action = args[0];
  if (o.action != "query" && o.action != "export") return "unknown action '" + o.action + "'";
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= args.size()) return false;
      out = args[++i];
      return true;
    };
    bool ok = true;
    if (a == "--bn")
      ok = value(o.bn);
    else if (a == "--model")
      ok = value(o.model);
    else if (a == "--evidence" && o.action == "query")
      ok = value(o.evidence);
    else if (a == "--format" && o.action == "query")
      ok = value(o.format);
    else if (a == "-o" && o.action == "export")
      ok = value(o.output);
    else if (!a.empty() && a[0] == '-')
      return "unknown option '" + a + "'";
    else if (o.file.empty())
      o.file = a;
    else if (o.action == "query")
      o.nodes.push_back(a);
    else
      return "unexpected argument '" + a + "'";
    if (!ok) return "option " + a + " needs a value";
  }
  if (o.file.empty()) return "missing network FILE";
  if (o.format != "table" && o.format != "json") return "--format must be 'table' or 'json'";
  return "";
}

// Loads the network (and model overlay); prints errors and sets `exit_code` on failure.
std::optional<bn::Network> load(const Options& o, int& exit_code) {
  for (const std::string& path : {o.file, o.model}) {
    if (!path.empty() && !std::ifstream(path)) {
      std::cerr << "coplan bn: cannot read " << path << "\n";
      exit_code = kExitUsage;
      return std::nullopt;
    }
  }
  std::vector<std::string> warnings;
  auto net = bn::load_network(o.file, o.bn, warnings);
  for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
  if (!net) {
    std::cerr << net.error().describe() << "\n";
    exit_code = kExitErrors;
    return std::nullopt;
  }
  if (!o.model.empty()) {
    if (auto s = bn::load_model(*net, o.model); !s) {
      std::cerr << s.error().describe() << "\n";
      exit_code = kExitErrors;
      return std::nullopt;
    }
  }
  return std::move(*net);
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
  std::vector<bn::NodeId> ids;
  for (const std::string& name : o.nodes) {
    auto id = net.node_id(name);
    if (!id) {
      std::cerr << "coplan bn: " << id.error().describe() << "\n";
      return kExitErrors;
    }
    ids.push_back(*id);
  }
  if (ids.empty()) {
    for (bn::NodeId id = 0; id < net.size(); ++id) ids.push_back(id);
  }
  bn::Engine engine(net);
  std::string json = "{";
  for (std::size_t i = 0; i < ids.size(); ++i) {
    auto post = engine.posterior(ids[i], *evidence);
    if (!post) {
      std::cerr << "coplan bn: " << post.error().describe() << "\n";
      return kExitErrors;
    }
    if (o.format == "table") print_table(net, ids[i], *post);
    json += std::string(i ? ", " : "") + json_string(net.node(ids[i]).name) + ": {";
    for (std::size_t v = 0; v < post->size(); ++v) {
      json += std::string(v ? ", " : "") + json_string(net.node(ids[i]).values[v]) + ": " +
              number((*post)[v]);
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
  std::ofstream out(o.output, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::cerr << "coplan bn: cannot write " << o.output << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

int run_bn(Args args) {
  Options o;
  if (std::string message = parse(args, o); !message.empty()) return usage_error(self(), message);
  int exit_code = kExitOk;
  auto net = load(o, exit_code);
  if (!net) return exit_code;
  return o.action == "query" ? query(o, *net) : export_bif(o, *net);
}

}  // namespace
}  // namespace coplan::cli
