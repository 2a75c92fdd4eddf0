// Fuzz target: the BIF reader, then inference on what it accepts.
// Properties, for any input:
// - read_bif returns a validated network or an error whose line:col lies inside the text;
// - writing an accepted network and reading it back gives the same nodes and tables;
// - on networks whose joint has at most 4096 entries, every marginal, and each node's posterior
//   given the first node's first value, equals brute-force enumeration within 1e-9.
#include <cmath>
#include <string>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/inference.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

using namespace coplan::bn;

int line_count(std::string_view text) {
  int lines = 1;
  for (char c : text) lines += c == '\n';
  return lines;
}

void expect_close(const std::vector<double>& a, const std::vector<double>& b, const std::string& what) {
  if (a.size() != b.size()) coplan::fuzz::fail("posteriors have one entry per value", what);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!(std::fabs(a[i] - b[i]) <= 1e-9)) {
      coplan::fuzz::fail("inference equals enumeration",
                         what + ": " + std::to_string(a[i]) + " vs " + std::to_string(b[i]));
    }
  }
}

double joint_entries(const Network& net) {
  double n = 1;
  for (int i = 0; i < net.size(); ++i) n *= net.cardinality(i);
  return n;
}

void check_inference(const Network& net) {
  if (net.size() == 0 || joint_entries(net) > 4096) return;
  Engine engine(net);
  std::vector<Evidence> evidences = {{}, {{0, 0}}};
  for (const auto& evidence : evidences) {
    double p_evidence = 0;
    auto reference0 = enumerate_posterior(net, 0, evidence, &p_evidence);
    if (!reference0.ok() || p_evidence <= 1e-12) continue;  // impossible evidence: nothing to compare
    for (NodeId q = 0; q < net.size(); ++q) {
      auto reference = enumerate_posterior(net, q, evidence);
      auto got = engine.posterior(q, evidence);
      if (reference.ok() != got.ok()) coplan::fuzz::fail("inference and enumeration agree on errors", net.node(q).name);
      if (got.ok()) expect_close(got.value(), reference.value(), "P(" + net.node(q).name + ")");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text = coplan::fuzz::as_text(data, size);
  auto net = read_bif(text, "fuzz.bif");
  if (!net.ok()) {
    const Error& e = net.error();
    if (e.line < 0 || e.line > line_count(text) || e.column < 0) {
      coplan::fuzz::fail("a BIF error's position lies inside the text", e.describe());
    }
    return 0;
  }
  if (!net.value().validated()) coplan::fuzz::fail("read_bif returns validated networks", "");
  check_inference(net.value());
  std::string written = write_bif(net.value());
  auto again = read_bif(written, "written.bif");
  if (!again.ok()) coplan::fuzz::fail("write_bif's output reads back", again.error().describe() + "\n" + written);
  if (again.value().size() != net.value().size()) coplan::fuzz::fail("write_bif keeps every node", written);
  for (NodeId i = 0; i < net.value().size(); ++i) {
    const auto& a = net.value().node(i).probs;
    const auto& b = again.value().node(i).probs;
    bool same = a.size() == b.size();
    for (std::size_t k = 0; same && k < a.size(); ++k) same = std::fabs(a[k] - b[k]) <= 1e-12;
    if (!same) coplan::fuzz::fail("write_bif keeps every table", net.value().node(i).name + "\n" + written);
  }
  return 0;
}
