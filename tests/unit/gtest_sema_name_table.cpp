// The symbol tables' NameTable: the same answers as std::unordered_map, insertion order, and
// entries that survive growth.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <unordered_map>

#include "compiler/sema/name_table.hpp"

namespace coplan::sema {
namespace {

TEST(SemaNameTable, FindsWhatWasAddedAndNothingElse) {
  NameTable<int> t;
  EXPECT_EQ(t.find("left_arm"), t.end());
  EXPECT_TRUE(t.try_emplace("left_arm", 1).second);
  EXPECT_TRUE(t.try_emplace("right_arm", 2).second);
  auto [it, added] = t.try_emplace("left_arm", 3);
  EXPECT_FALSE(added);  // the first declaration stays
  EXPECT_EQ(it->second, 1);
  EXPECT_EQ(t.find("right_arm")->second, 2);
  EXPECT_EQ(t.count("human"), 0u);
  EXPECT_EQ(t.count(""), 0u);
  EXPECT_TRUE(t.try_emplace("", 4).second);  // the empty name is a name like any other
  EXPECT_EQ(t.find("")->second, 4);
}

TEST(SemaNameTable, IteratesInInsertionOrder) {
  NameTable<int> t;
  for (const char* n : {"zeta", "alpha", "mid"}) t.try_emplace(n, 0);
  std::vector<std::string> order;
  for (const auto& [name, value] : t) order.push_back(name);
  EXPECT_EQ(order, (std::vector<std::string>{"zeta", "alpha", "mid"}));
}

TEST(SemaNameTable, AgreesWithUnorderedMapThroughGrowth) {
  std::mt19937 rng(7);
  NameTable<int> t;
  std::unordered_map<std::string, int> reference;
  auto random_name = [&] {
    std::string s(1 + rng() % 6, 'a');
    for (char& c : s) c = static_cast<char>('a' + rng() % 4);  // few letters: many collisions
    return s;
  };
  for (int i = 0; i < 20000; ++i) {
    std::string n = random_name();
    bool added = t.try_emplace(n, i).second;
    EXPECT_EQ(added, reference.try_emplace(n, i).second) << n;
  }
  EXPECT_EQ(t.size(), reference.size());
  for (const auto& [name, value] : reference) {
    auto it = t.find(name);
    ASSERT_NE(it, t.end()) << name;
    EXPECT_EQ(it->second, value);
  }
  for (int i = 0; i < 1000; ++i) {
    std::string absent = random_name() + "x";
    EXPECT_EQ(t.find(absent), t.end());
  }
}

}  // namespace
}  // namespace coplan::sema
