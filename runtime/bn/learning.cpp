#include "runtime/bn/learning.hpp"

#include "runtime/bn/text_input.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace coplan::bn {

namespace {

std::string_view trim_field(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// A CSV line without its newline, and where the next one starts.
std::string_view next_line(std::string_view text, std::size_t& at) {
  const std::size_t begin = at;
  const void* nl = std::memchr(text.data() + begin, '\n', text.size() - begin);
  const std::size_t end =
      nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - text.data()) : text.size();
  at = end + 1;
  return text.substr(begin, end - begin);
}

struct Column {
  NodeId node = -1;
  std::vector<std::string_view> values;
};

// Per learned node: where its family sits in a parsed row and its data counts.
struct Family {
  NodeId node = 0;
  int column = 0;
  int card = 0;
  std::vector<std::pair<int, int>> parents;  // (column, stride in rows)
  std::vector<double> counts;
};

class CsvLearner {
 public:
  CsvLearner(const Network& net, std::string_view csv, const LearnOptions& options,
             std::string_view file)
      : net_(net), csv_(csv), options_(options), file_(file) {}

  Result<LearnReport> run() {
    if (auto s = read_header(); !s) return s.error();
    if (auto s = plan_families(); !s) return s.error();
    std::vector<int> row(columns_.size());
    int line_no = 1;
    while (at_ < csv_.size()) {
      std::string_view line = next_line(csv_, at_);
      ++line_no;
      if (trim_field(line).empty()) continue;
      BadRow bad;
      if (parse_row(line, row, bad)) {
        count(row);
        ++report_.rows_used;
        continue;
      }
      bad.line = line_no;
      if (!options_.skip_bad) return located(bad);
      ++report_.rows_skipped;
      if (report_.bad_rows.size() < 100) report_.bad_rows.push_back(std::move(bad));
    }
    return std::move(report_);
  }

  const std::vector<Family>& families() const { return families_; }

 private:
  Error located(const BadRow& bad) const {
    Error e = make_error(bad.message);
    e.file = std::string(file_);
    e.line = bad.line;
    e.column = bad.column;
    return e;
  }

  Status read_header() {
    std::string_view header = next_line(csv_, at_);
    if (trim_field(header).empty()) return located({1, 1, "the header line (node names) is empty"});
    std::size_t begin = 0;
    while (true) {
      std::size_t comma = header.find(',', begin);
      std::string_view name = trim_field(
          header.substr(begin, comma == std::string_view::npos ? header.npos : comma - begin));
      const int col = static_cast<int>(begin) + 1;
      auto id = net_.find(name);
      if (!id)
        return located({1, col, "column '" + std::string(name) + "' is not a node of the network"});
      for (const Column& c : columns_) {
        if (c.node == *id)
          return located({1, col, "column '" + std::string(name) + "' appears twice"});
      }
      Column c;
      c.node = *id;
      for (const std::string& v : net_.node(*id).values) c.values.push_back(v);
      columns_.push_back(std::move(c));
      if (comma == std::string_view::npos) break;
      begin = comma + 1;
    }
    return ok_status();
  }

  int column_of(NodeId n) const {
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      if (columns_[c].node == n) return static_cast<int>(c);
    }
    return -1;
  }

  Status plan_families() {
    for (NodeId n = 0; n < net_.size(); ++n) {
      Family f;
      f.node = n;
      f.column = column_of(n);
      f.card = net_.cardinality(n);
      bool complete = f.column >= 0;
      int stride = 1;
      const auto& parents = net_.node(n).parents;
      for (auto p = parents.rbegin(); p != parents.rend() && complete; ++p) {
        complete = column_of(*p) >= 0;
        f.parents.emplace_back(column_of(*p), stride);
        stride *= net_.cardinality(*p);
      }
      if (!complete) continue;
      // Network::set_parents bounds rows × values by kMaxTableEntries, so the ints above fit.
      f.counts.assign(
          static_cast<std::size_t>(net_.row_count(n)) * static_cast<std::size_t>(f.card), 0.0);
      report_.learned.push_back(n);
      families_.push_back(std::move(f));
    }
    if (families_.empty())
      return located({1, 1, "the columns do not cover any node together with its parents"});
    return ok_status();
  }

  bool parse_row(std::string_view line, std::vector<int>& row, BadRow& bad) const {
    std::size_t begin = 0, field = 0;
    while (true) {
      std::size_t comma = line.find(',', begin);
      std::size_t end = comma == std::string_view::npos ? line.size() : comma;
      if (field >= columns_.size()) {
        bad = {0, static_cast<int>(begin) + 1,
               "more than " + std::to_string(columns_.size()) + " fields"};
        return false;
      }
      std::string_view text = trim_field(line.substr(begin, end - begin));
      int v = lookup(columns_[field], text);
      if (v < 0) {
        bad = {0, static_cast<int>(begin) + 1,
               "'" + std::string(text) + "' is not a value of node '" +
                   net_.node(columns_[field].node).name + "'"};
        return false;
      }
      row[field++] = v;
      if (comma == std::string_view::npos) break;
      begin = comma + 1;
    }
    if (field != columns_.size()) {
      bad = {0, static_cast<int>(line.size()) + 1,
             "expected " + std::to_string(columns_.size()) + " fields, found " +
                 std::to_string(field)};
      return false;
    }
    return true;
  }

  static int lookup(const Column& c, std::string_view text) {
    for (std::size_t v = 0; v < c.values.size(); ++v) {
      if (c.values[v].size() == text.size() &&
          std::memcmp(c.values[v].data(), text.data(), text.size()) == 0) {
        return static_cast<int>(v);
      }
    }
    return -1;
  }

  void count(const std::vector<int>& row) {
    for (Family& f : families_) {
      int r = 0;
      for (auto [col, stride] : f.parents) r += row[static_cast<std::size_t>(col)] * stride;
      f.counts[static_cast<std::size_t>(r * f.card + row[static_cast<std::size_t>(f.column)])] +=
          1.0;
    }
  }

  const Network& net_;
  std::string_view csv_;
  LearnOptions options_;
  std::string_view file_;
  std::size_t at_ = 0;
  std::vector<Column> columns_;
  std::vector<Family> families_;
  LearnReport report_;
};

}  // namespace

Result<LearnReport> learn_from_csv(Network& net, std::string_view csv, const LearnOptions& options,
                                   std::string_view file_name) {
  if (!net.validated()) return make_error("the network has not been validated");
  CsvLearner learner(net, csv, options, file_name);
  auto report = learner.run();
  if (!report) return report;
  double ll = 0;
  for (const Family& f : learner.families()) {
    std::vector<double> counts = f.counts;
    const Node& node = net.node(f.node);
    if (options.use_prior && node.kind == TableKind::counts) {
      for (std::size_t i = 0; i < counts.size(); ++i) counts[i] += node.table[i];
    }
    if (auto s = net.set_counts(f.node, std::move(counts)); !s) return s.error();
    const double* probs = net.cpt(f.node);
    for (std::size_t i = 0; i < f.counts.size(); ++i) {
      if (f.counts[i] > 0) ll += f.counts[i] * std::log(probs[i]);
    }
  }
  report->log_likelihood = ll;
  return report;
}

Result<LearnReport> learn_from_csv_file(Network& net, const std::string& path,
                                        const LearnOptions& options) {
  auto text = read_network_text(path);
  if (!text) return text.error();
  return learn_from_csv(net, *text, options, path);
}

Status observe(Network& net, const Evidence& observation, double forgetting) {
  if (auto s = check_evidence(net, observation); !s) return s;
  std::vector<int> a(static_cast<std::size_t>(net.size()), -1);
  for (const Observation& o : observation) a[static_cast<std::size_t>(o.node)] = o.value;
  std::vector<NodeId> touched;
  for (NodeId n = 0; n < net.size(); ++n) {
    bool complete = a[static_cast<std::size_t>(n)] >= 0;
    for (NodeId p : net.node(n).parents) complete = complete && a[static_cast<std::size_t>(p)] >= 0;
    if (!complete) continue;
    if (net.node(n).kind != TableKind::counts) {
      return make_error("node '" + net.node(n).name + "' holds probabilities, not counts",
                        net.node(n).name);
    }
    touched.push_back(n);
  }
  if (touched.empty())
    return make_error("the observation does not fix any node together with its parents");
  for (NodeId n : touched) {
    if (auto s =
            net.add_count(n, net.row_of(n, a), a[static_cast<std::size_t>(n)], 1.0, forgetting);
        !s)
      return s;
  }
  return ok_status();
}

Status feedback(Network& net, NodeId node, const Evidence& given, int preferred, double weight,
                double forgetting) {
  if (node < 0 || node >= net.size())
    return make_error("feedback names a node id that does not exist");
  if (auto s = check_evidence(net, given); !s) return s;
  const std::string& name = net.node(node).name;
  if (preferred < 0 || preferred >= net.cardinality(node))
    return make_error("preferred value out of range", name);
  std::vector<int> a(static_cast<std::size_t>(net.size()), -1);
  for (const Observation& o : given) a[static_cast<std::size_t>(o.node)] = o.value;
  for (NodeId p : net.node(node).parents) {
    if (a[static_cast<std::size_t>(p)] < 0) {
      return make_error("feedback on '" + name + "' must give parent '" + net.node(p).name + "'",
                        name);
    }
  }
  return net.add_count(node, net.row_of(node, a), preferred, weight, forgetting);
}

}  // namespace coplan::bn
