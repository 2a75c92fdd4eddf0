// The stool's training data (domains/stool/data): the count tables of stool.task are exactly the
// tallies of the shipped CSVs, the CSVs are what the documented command samples from the
// synthetic person, models trained from them plan the four problems as the domain does, and the
// data follows the person's rules. Also `coplan bn sample` and `coplan train --print-counts`
// from the command line: their output, usage errors and exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/learning.hpp"
#include "runtime/bn/loader.hpp"
#include "runtime/bn/table_rules.hpp"
#include "runtime/planner/lower.hpp"
#include "tests/support/cli_fixture.hpp"

namespace stool_training_data_test {

namespace fs = std::filesystem;
using namespace coplan;
using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;

const std::string kSource = COPLAN_SOURCE_DIR;
const std::string kDomain = kSource + "/domains/stool/stool.task";
const std::string kData = kSource + "/domains/stool/data/";

struct Net {
  const char* name;
  const char* csv;
};
const Net kNets[] = {{"Human", "human.csv"}, {"Robot", "robot.csv"}};

bn::Network load(const std::string& name) {
  planner::register_task_network_loader();
  std::vector<std::string> warnings;
  auto net = bn::load_network(kDomain, name, warnings);
  EXPECT_TRUE(net.ok()) << (net.ok() ? "" : net.error().describe());
  return net.ok() ? std::move(*net) : bn::Network();
}

// (a) Every count table of the domain's networks equals the tallies of the shipped data, entry
// for entry, so the tables and the data cannot drift apart.
TEST(StoolTrainingData, CountTablesAreTheTalliesOfTheShippedData) {
  for (const Net& n : kNets) {
    SCOPED_TRACE(n.name);
    bn::Network domain = load(n.name);
    ASSERT_GT(domain.size(), 0);
    bn::Network learned = domain;
    auto report = bn::learn_from_csv_file(learned, kData + n.csv, {});
    ASSERT_TRUE(report.ok()) << report.error().describe();
    EXPECT_EQ(report->rows_skipped, 0);
    int count_tables = 0;
    for (bn::NodeId id = 0; id < domain.size(); ++id) {
      if (domain.node(id).kind != bn::TableKind::counts) continue;
      ++count_tables;
      bool learned_here = false;
      for (bn::NodeId l : report->learned) learned_here = learned_here || l == id;
      ASSERT_TRUE(learned_here) << domain.node(id).name << " has no columns in " << n.csv;
      EXPECT_EQ(domain.node(id).table, learned.node(id).table)
          << domain.node(id).name << ": run tools/stool-training-data";
    }
    EXPECT_GT(count_tables, 0);
  }
}

// The shipped data follows the synthetic person: in every parent configuration the frequency
// of each value is within 5 standard deviations of the rules' probability (and values the rules
// give probability zero never occur).
TEST(StoolTrainingData, TheDataFollowsThePersonsRules) {
  for (const Net& n : kNets) {
    SCOPED_TRACE(n.name);
    bn::Network person = load(n.name);
    ASSERT_TRUE(bn::load_table_rules(person, kData + "person.rules").ok());
    bn::Network tally = person;
    auto report = bn::learn_from_csv_file(tally, kData + n.csv, {});
    ASSERT_TRUE(report.ok()) << report.error().describe();
    for (bn::NodeId id : report->learned) {
      if (person.node(id).parents.empty()) continue;
      const int card = person.cardinality(id);
      for (int r = 0; r < person.row_count(id); ++r) {
        double total = 0;
        for (int v = 0; v < card; ++v)
          total += tally.node(id).table[static_cast<std::size_t>(r * card + v)];
        ASSERT_GT(total, 0) << "row " << r << " of " << person.node(id).name << " has no data";
        int rule_best = 0, data_best = 0;
        for (int v = 0; v < card; ++v) {
          const double p = person.probability(id, r, v);
          const double k = tally.node(id).table[static_cast<std::size_t>(r * card + v)];
          EXPECT_LE(std::fabs(k - total * p), 5 * std::sqrt(total * p * (1 - p)) + 1e-9)
              << person.node(id).name << " row " << r << " value " << v;
          if (p > person.probability(id, r, rule_best)) rule_best = v;
          if (k > tally.node(id).table[static_cast<std::size_t>(r * card + data_best)])
            data_best = v;
        }
        // What the plans follow is each row's most probable value: the data keeps the person's.
        // (Lower ranks may swap in 40 samples a row: RL, Got has GrabCenter 12 > GrabLeft 4
        // where the rules give 0.1 < 0.15.)
        int tied = 0;
        for (int v = 0; v < card; ++v)
          tied += person.probability(id, r, v) == person.probability(id, r, rule_best);
        if (tied == 1) EXPECT_EQ(data_best, rule_best) << person.node(id).name << " row " << r;
      }
    }
  }
}

class StoolTrainingCli : public coplan::testing_cli::CliTest {};

// The first place where two JSON values differ ("" when they agree): numbers within 1e-12
// relative, since a learned model's normalised counts may differ from the task file's in the
// last bits, everything else exactly.
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b,
                             const std::string& at = "") {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::fabs(x - y) <= 1e-12 * std::max(1.0, std::fabs(x))
               ? ""
               : at + ": " + a.dump() + " vs " + b.dump();
  }
  if (a.type() != b.type() || a.size() != b.size()) return at + ": " + a.dump() + " vs " + b.dump();
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return at + "." + it.key() + ": missing";
      std::string d = first_difference(it.value(), b[it.key()], at + "." + it.key());
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      std::string d = first_difference(a[i], b[i], at + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  return a == b ? "" : at + ": " + a.dump() + " vs " + b.dump();
}

// The documented command regenerates exactly the shipped CSVs and count tables.
TEST_F(StoolTrainingCli, RegeneratingGivesTheShippedDataAndTables) {
  const std::string cmd = "COPLAN=" + std::string(COPLAN_BINARY) + " " + kSource +
                          "/tools/stool-training-data --check >" + (dir_ / "out").string() +
                          " 2>&1";
  const int raw = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << slurp(dir_ / "out");
}

// (b) Models trained from the CSVs with `coplan train`, given to `coplan plan --models DIR`, plan
// all four stool problems exactly as the domain's own tables do.
TEST_F(StoolTrainingCli, ModelsTrainedFromTheDataPlanLikeTheDomain) {
  const fs::path models = dir_ / "models";
  fs::create_directories(models);
  for (const Net& n : kNets) {
    std::string lower = n.name;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    Result t = coplan("train " + kDomain + " --bn " + n.name + " " + kData + n.csv + " -o " +
                      (models / (lower + ".json")).string());
    ASSERT_EQ(t.status, 0) << t.err;
    EXPECT_NE(t.out.find("from 640 rows (0 skipped)"), std::string::npos) << t.out;
  }
  for (const char* problem :
       {"test1_case1.task", "test1_case2.task", "test2_case1.task", "test2_case2.task"}) {
    SCOPED_TRACE(problem);
    const std::string file = kSource + "/domains/stool/" + problem;
    Result shipped = coplan("plan " + file + " --format json");
    Result trained = coplan("plan " + file + " --format json --models " + models.string());
    ASSERT_EQ(shipped.status, 0) << shipped.err;
    ASSERT_EQ(trained.status, 0) << trained.err;
    EXPECT_EQ(trained.err, shipped.err);
    EXPECT_EQ(
        first_difference(nlohmann::json::parse(shipped.out), nlohmann::json::parse(trained.out)),
        "");
    // The readable plan (agents, operators, variants, order) is the same text.
    EXPECT_EQ(coplan("plan " + file + " --models " + models.string()).out,
              coplan("plan " + file).out);
  }
}

TEST_F(StoolTrainingCli, PrintCountsGivesTaskFileBlocks) {
  fs::path csv = file("d.csv",
                      "ObjectId,Effect,Action\nCF,Got,GrabCenter\nCF,Got,GrabCenter\n"
                      "TO,Held,HoldSide\n");
  Result r = coplan("train " + kDomain + " --bn Robot " + csv.string() + " --print-counts");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("cpt Robot.ObjectId counts {\n  2, 0, 0, 1;\n}\n"), 0u) << r.out;
  EXPECT_NE(r.out.find("cpt Robot.Action counts {\n  CF, Got: 0, 0, 2, 0, 0, 0, 0"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  TO, Held: 0, 0, 0, 0, 0, 1, 0"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("learned 3 of 3 nodes from 3 rows"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(kSource + "/domains/stool/stool.model.json"));
}

TEST_F(StoolTrainingCli, SampleWritesCsvThatTrainReads) {
  const std::string out = (dir_ / "s.csv").string();
  Result r =
      coplan("bn sample " + kDomain + " --bn Human -n 50 --seed 9 --given Effect=Got -o " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = slurp(out);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "ObjectId,ObjectPosition,Effect,Action");
  EXPECT_EQ(csv.find("Mounted"), std::string::npos);
  Result again = coplan("bn sample " + kDomain + " --bn Human -n 50 --seed 9 --given Effect=Got");
  EXPECT_EQ(again.out, csv);
  Result t =
      coplan("train " + kDomain + " --bn Human " + out + " -o " + (dir_ / "m.json").string());
  EXPECT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("from 50 rows"), std::string::npos) << t.out;
}

struct Bad {
  std::string args;
  int status;
  std::string message;
};

TEST_F(StoolTrainingCli, BadSampleInputIsAClearError) {
  fs::path rules = file("p.rules",
                        "Human.Action given Effect = Got: Act 0.5\n"
                        "Human.Action given Effect = Mounted: Act 0.5, Suport 0.5\n");
  fs::path empty = file("e.rules", "# nothing\n");
  const std::string h = "bn sample " + kDomain + " --bn Human ";
  const std::vector<Bad> cases = {
      {h + "--seed 1", 2, "missing -n N"},
      {h + "-n 5", 2, "missing --seed"},
      {h + "-n 5x --seed 1", 2, "-n"},
      {h + "-n -3 --seed 1", 2, "-n"},
      {h + "-n 10000001 --seed 1", 2, "-n"},
      {h + "-n 5 --seed 1.5", 2, "--seed"},
      {h + "-n 5 --seed 18446744073709551616", 2, "--seed"},
      {h + "-n 5 --seed 1 --given ,", 2, "--given needs NODE=VALUE"},
      {h + "-n 5 --seed 1 --given Effect=Gone", 1, "no value 'Gone'"},
      {h + "-n 5 --seed 1 --given Colour=red", 1, "unknown node 'Colour'"},
      {h + "-n 5 --seed 1 --rules " + (dir_ / "none.rules").string(), 2, "cannot read"},
      {h + "-n 5 --seed 1 --rules " + rules.string(), 1, "p.rules:2:47: 'Suport' is not a value"},
      {h + "-n 5 --seed 1 --rules " + empty.string(), 1, "no rule is for network 'Human'"},
      {h + "-n 5 --seed 1 extra", 2, "unexpected argument 'extra'"},
      {h + "-n 5 --seed 1 -o " + (dir_ / "no/such/dir/x.csv").string(), 2, "cannot"},
      {"bn sampel " + kDomain, 2, "unknown action 'sampel'"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.args);
    Result r = coplan(c.args);
    EXPECT_EQ(r.status, c.status) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

// The person's rules from the command line: a query shows the probabilities the data is drawn
// from.
TEST_F(StoolTrainingCli, QueryWithRulesShowsThePersonsProbabilities) {
  Result r = coplan("bn query " + kDomain + " --bn Human --rules " + kData +
                    "person.rules --evidence ObjectId=LL,ObjectPosition=table,Effect=Got "
                    "--format json Action");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"Support\": 0.94999999999999996"), std::string::npos) << r.out;
}

}  // namespace stool_training_data_test
