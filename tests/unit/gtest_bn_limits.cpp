// Size limits of tables and inference factors, and BIF input that used to be accepted silently:
// every case is an error with file:line:col (or, for engine calls, a message naming the size).
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/compiled_query.hpp"
#include "runtime/bn/inference.hpp"

namespace coplan::bn::limits_test {
namespace {

// Exact 128-bit products, to check the saturating 64-bit ones against.
__extension__ typedef unsigned __int128 u128;

const std::string kBifData = COPLAN_SOURCE_DIR "/tests/data/bn/";

Error bif_error(std::string_view text) {
  auto net = read_bif(text, "t.bif");
  EXPECT_FALSE(net.ok()) << text;
  return net.ok() ? Error{} : net.error();
}

std::string at(const Error& e) {
  return std::to_string(e.line) + ":" + std::to_string(e.column);
}

std::string variable(const std::string& name, int values) {
  std::string out = "variable " + name + " {\n  type discrete [ " + std::to_string(values) + " ] {";
  for (int v = 0; v < values; ++v) out += (v ? ", v" : " v") + std::to_string(v);
  return out + " };\n}\n";
}

TEST(BnLimits, SaturatingSizes) {
  EXPECT_EQ(saturating_multiply(1u << 20, 1u << 20), std::uint64_t{1} << 40);
  EXPECT_EQ(saturating_multiply(UINT64_MAX / 2, 3), UINT64_MAX);
  EXPECT_EQ(describe_size(16777216), "16777216 (2^24)");
  EXPECT_EQ(describe_size(12), "12");
  EXPECT_TRUE(check_table_size("X", std::uint64_t{1} << 23, 2).ok());
  auto big = check_table_size("X", std::uint64_t{1} << 23, 3);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().message,
            "the table of 'X' would have 25165824 entries (8388608 (2^23) parent configurations "
            "× 3 values), over the limit of 16777216 (2^24); give the node fewer parents or "
            "fewer values");
}

// Over random parent cardinalities: the saturating product and check_table_size agree with exact
// 128-bit arithmetic, however far past 2^64 the true size is.
TEST(BnLimits, SizeChecksAgreeWithWideArithmetic) {
  std::mt19937_64 rng(2024);
  for (int k = 0; k < 500; ++k) {
    const int parents = std::uniform_int_distribution<int>(0, 12)(rng);
    const int bits = std::uniform_int_distribution<int>(1, 31)(rng);
    std::uniform_int_distribution<std::uint64_t> card(1, (std::uint64_t{1} << bits) - 1);
    u128 exact = 1;
    std::uint64_t rows = 1;
    bool overflowed = false;
    for (int p = 0; p < parents; ++p) {
      const std::uint64_t c = card(rng);
      rows = saturating_multiply(rows, c);
      exact *= c;
      if (exact > UINT64_MAX) {
        overflowed = true;
        exact = static_cast<u128>(UINT64_MAX) + 1;  // stays above 2^64 from here
      }
    }
    EXPECT_EQ(rows, overflowed ? UINT64_MAX : static_cast<std::uint64_t>(exact)) << k;
    const std::uint64_t values = card(rng);
    const u128 entries = exact * values;
    EXPECT_EQ(check_table_size("X", rows, values).ok(), entries <= kMaxTableEntries) << k;
  }
}

TEST(BnLimits, TwoParentsOf65537ValuesAreRefusedAtTheBlock) {
  // Used to overflow int in row_count and crash in inference.
  std::string text = "network big {\n}\n";
  text += "probability ( C | A, B ) {\n  default 0.5, 0.5;\n}\n";
  text += variable("A", 65537) + variable("B", 65537) + variable("C", 2);
  Error e = bif_error(text);
  EXPECT_EQ(at(e), "3:1") << e.describe();
  EXPECT_EQ(e.node, "C");
  EXPECT_NE(e.message.find("4295098369 parent configurations × 2 values"), std::string::npos)
      << e.message;
  EXPECT_NE(e.message.find("over the limit of 16777216 (2^24)"), std::string::npos);
}

TEST(BnLimits, ThirtyBinaryParentsAreRefusedBeforeAllocating) {
  // The 3 KB file that used to end with "cannot create std::vector larger than max_size()".
  auto net = read_bif_file(kBifData + "thirty_parents.bif");
  ASSERT_FALSE(net.ok());
  EXPECT_EQ(net.error().describe(),
            kBifData +
                "thirty_parents.bif:65:1: the table of 'C' would have 2147483648 (2^31) entries "
                "(1073741824 (2^30) parent configurations × 2 values), over the limit of "
                "16777216 (2^24); give the node fewer parents or fewer values");
}

TEST(BnLimits, NetworkRefusesTablesOverTheLimit) {
  Network net;
  std::vector<NodeId> parents;
  for (int i = 0; i < 24; ++i)
    parents.push_back(*net.add_node("P" + std::to_string(i), {"a", "b"}));
  NodeId child = *net.add_node("C", {"x", "y"});
  auto s = net.set_parents(child, parents);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().node, "C");
  EXPECT_TRUE(net.node(child).parents.empty());  // unchanged
  parents.pop_back();
  ASSERT_TRUE(net.set_parents(child, parents).ok());
  EXPECT_EQ(net.row_count(child), 1 << 23);
}

TEST(BnLimits, DeclaredCardinalityOverTheLimitIsRefusedAtTheCount) {
  Error e = bif_error("variable A {\n  type discrete [ 16777217 ] { a };\n}\n");
  EXPECT_EQ(at(e), "2:19") << e.describe();
  EXPECT_NE(e.message.find("over the limit of 16777216 (2^24)"), std::string::npos);
  Error more = bif_error("variable A { type discrete [ 2 ] { a, b, c }; }");
  EXPECT_EQ(at(more), "1:42") << more.describe();
}

// Roots R0..R(k-1) and one observed child per pair of roots: with all children observed the moral
// graph over the roots is complete, so eliminating any root needs a factor over all of them,
// although every CPT has 8 entries.
Network pairwise(int k, Evidence* evidence) {
  Network net("pairs");
  for (int i = 0; i < k; ++i) (void)net.add_node("R" + std::to_string(i), {"a", "b"});
  for (int i = 0; i < k; ++i) {
    EXPECT_TRUE(net.set_probabilities(i, {0.5, 0.5}).ok());
  }
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) {
      NodeId c = *net.add_node("C" + std::to_string(i) + "_" + std::to_string(j), {"y", "n"});
      EXPECT_TRUE(net.set_parents(c, std::vector<NodeId>{i, j}).ok());
      EXPECT_TRUE(net.set_probabilities(c, {0.9, 0.1, 0.4, 0.6, 0.3, 0.7, 0.2, 0.8}).ok());
      if (evidence) evidence->push_back({c, 0});
    }
  }
  EXPECT_TRUE(net.validate().ok());
  return net;
}

TEST(BnLimits, EliminationOverTheFactorLimitIsAnErrorNamingTheSize) {
  Evidence evidence;
  Network net = pairwise(26, &evidence);
  Engine engine(net);
  auto post = engine.posterior(0, evidence);
  ASSERT_FALSE(post.ok());
  EXPECT_NE(post.error().message.find("intermediate factor of 67108864 (2^26) entries over R0, "
                                      "R1"),
            std::string::npos)
      << post.error().message;
  EXPECT_NE(post.error().message.find("over the limit of 16777216 (2^24)"), std::string::npos);
  auto p = engine.evidence_probability(evidence);
  EXPECT_FALSE(p.ok());
  // Without the evidence the children are barren and the query is cheap.
  auto prior = engine.posterior(0, {});
  ASSERT_TRUE(prior.ok()) << prior.error().describe();
  EXPECT_DOUBLE_EQ((*prior)[0], 0.5);
  // Small enough: 18 roots give a largest factor of 2^18.
  Evidence small_evidence;
  Network small = pairwise(18, &small_evidence);
  Engine small_engine(small);
  EXPECT_TRUE(small_engine.posterior(0, small_evidence).ok());
}

TEST(BnLimits, JointAndCompiledQueriesAreBounded) {
  Evidence evidence;
  Network net = pairwise(26, &evidence);
  Engine engine(net);
  std::vector<NodeId> roots;
  for (NodeId i = 0; i < 26; ++i) roots.push_back(i);
  auto joint = engine.joint(roots, {});
  ASSERT_FALSE(joint.ok());
  EXPECT_NE(joint.error().message.find("over the limit of 16777216 (2^24)"), std::string::npos)
      << joint.error().message;
  std::vector<NodeId> observed;
  for (const Observation& o : evidence) observed.push_back(o.node);
  auto cq = CompiledQuery::compile(net, 0, observed);
  ASSERT_FALSE(cq.ok());
  EXPECT_NE(cq.error().message.find("more than 2^64 entries"), std::string::npos)
      << cq.error().message;
  auto huge_limit = CompiledQuery::compile(net, 0, observed, SIZE_MAX);
  EXPECT_FALSE(huge_limit.ok());
}

TEST(BnSilentInput, EmptyFilesAndNetworksAreErrors) {
  EXPECT_EQ(bif_error("").describe(),
            "t.bif:1:1: the file declares no variables; a network needs at least one 'variable "
            "NAME { type discrete [ N ] { VALUES }; }' and its 'probability ( NAME ) { table "
            "...; }'");
  EXPECT_EQ(at(bif_error("// only a comment\n\n")), "3:1");
  Error e = bif_error("// x\nnetwork x {}");
  EXPECT_EQ(at(e), "2:1");
  EXPECT_NE(e.message.find("network 'x' declares no variables"), std::string::npos);
  Network empty("e");
  auto s = empty.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("has no nodes"), std::string::npos);
}

const std::string kA = "variable A { type discrete [ 2 ] { x, y }; }\n";
const std::string kB = "variable B { type discrete [ 2 ] { u, v }; }\n";
const std::string kBlockA = "probability ( A ) { table 0.5, 0.5; }\n";

TEST(BnSilentInput, DuplicatesAreErrorsAtTheSecondOccurrence) {
  Error var = bif_error(kA + kA + kBlockA);
  EXPECT_EQ(at(var), "2:10");
  EXPECT_NE(var.message.find("declared twice"), std::string::npos);
  Error block = bif_error(kA + kBlockA + kBlockA);
  EXPECT_EQ(at(block), "3:1");
  EXPECT_NE(block.message.find("second probability block for 'A' (the first is at line 2)"),
            std::string::npos);
  Error value = bif_error("variable A { type discrete [ 2 ] { x, x }; }\n" + kBlockA);
  EXPECT_EQ(at(value), "1:39");
  EXPECT_NE(value.message.find("lists the value 'x' twice"), std::string::npos);
  Error network = bif_error("network a {}\nnetwork b {}\n" + kA + kBlockA);
  EXPECT_EQ(at(network), "2:1");
  Error type = bif_error(
      "variable A { type discrete [ 2 ] { x, y }; type discrete [ 2 ] { x, y }; }\n" + kBlockA);
  EXPECT_EQ(at(type), "1:44");
  Error parent = bif_error(kA + kB + kBlockA + "probability ( B | A, A ) { default 0.5, 0.5; }");
  EXPECT_EQ(at(parent), "4:22");
  EXPECT_NE(parent.message.find("parent 'A' is listed twice"), std::string::npos);
  Error row =
      bif_error(kA + kB + kBlockA + "probability ( B | A ) { (x) 1, 0; (y) 1, 0; (x) 0, 1; }");
  EXPECT_EQ(at(row), "4:45");
  EXPECT_NE(row.message.find("given twice"), std::string::npos);
}

TEST(BnSilentInput, ConflictingTableFormsAreErrors) {
  const std::string head = kA + kB + kBlockA;
  Error two_tables =
      bif_error(head + "probability ( B | A ) { table 1, 0, 0, 1; table 1, 0, 0, 1; }");
  EXPECT_EQ(at(two_tables), "4:43");
  EXPECT_NE(two_tables.message.find("second 'table'"), std::string::npos);
  Error mixed = bif_error(head + "probability ( B | A ) { (x) 0.5, 0.5; table 1, 0, 0, 1; }");
  EXPECT_NE(mixed.message.find("both rows and a 'table'"), std::string::npos);
  Error mixed_after = bif_error(head + "probability ( B | A ) { table 1, 0, 0, 1; (x) 1, 0; }");
  EXPECT_NE(mixed_after.message.find("both a 'table' and rows"), std::string::npos);
  Error two_defaults =
      bif_error(head + "probability ( B | A ) { default 1, 0; (x) 1, 0; default 0, 1; }");
  EXPECT_NE(two_defaults.message.find("second 'default'"), std::string::npos);
  Error table_default =
      bif_error(head + "probability ( B | A ) { table 1, 0, 0, 1; default 1, 0; }");
  EXPECT_NE(table_default.message.find("both a 'table' and a 'default'"), std::string::npos);
  // A default with rows that override it is the documented form.
  auto ok = read_bif(head + "probability ( B | A ) { default 1, 0; (y) 0.25, 0.75; }", "t.bif");
  ASSERT_TRUE(ok.ok()) << ok.error().describe();
  EXPECT_EQ(ok->probability(1, 0, 0), 1.0);
  EXPECT_EQ(ok->probability(1, 1, 1), 0.75);
}

TEST(BnSilentInput, UndeclaredNamesAndBadParentListsAreLocated) {
  Error parent = bif_error(kA + kBlockA + "variable B { type discrete [ 1 ] { u }; }\n" +
                           "probability ( B | Q ) { default 1; }");
  EXPECT_EQ(at(parent), "4:19");
  EXPECT_NE(parent.message.find("names parent 'Q', which is not a declared variable"),
            std::string::npos);
  Error empty_parents = bif_error(kA + "probability ( A | ) { table 0.5, 0.5; }");
  EXPECT_EQ(at(empty_parents), "2:19");
  Error self = bif_error(kA + "probability ( A | A ) { default 0.5, 0.5; }");
  EXPECT_NE(self.message.find("its own parent"), std::string::npos);
  Error keyword = bif_error(kA + "probabilty ( A ) { table 0.5, 0.5; }");
  EXPECT_EQ(at(keyword), "2:1");
  Error in_block = bif_error(kA + "probability ( A ) { tabel 0.5, 0.5; }");
  EXPECT_EQ(at(in_block), "2:21");
  Error sum = bif_error(kA + "probability ( A ) { table 0.5, 0.49998; }");
  EXPECT_NE(sum.message.find("sums to 0.99998, not 1"), std::string::npos);
  std::vector<std::string> warnings;
  EXPECT_TRUE(read_bif(kA + "probability ( A ) { table 0.5, 0.499991; }", "w.bif", &warnings).ok());
  EXPECT_EQ(warnings.size(), 1u);
}

TEST(BnSilentInput, EvidenceErrorsNameWhatExists) {
  auto net = read_bif(kA + kBlockA, "t.bif");
  ASSERT_TRUE(net.ok());
  auto node = parse_evidence(*net, "Z=x");
  ASSERT_FALSE(node.ok());
  EXPECT_EQ(node.error().message, "evidence: unknown node 'Z' (the network's nodes: A)");
  auto value = parse_evidence(*net, "A=q");
  ASSERT_FALSE(value.ok());
  EXPECT_EQ(value.error().message, "evidence: node 'A' has no value 'q' (its values: x, y)");
  EXPECT_FALSE(parse_evidence(*net, "A=x,A=y").ok());
  EXPECT_FALSE(parse_evidence(*net, "A").ok());
}

}  // namespace
}  // namespace coplan::bn::limits_test
