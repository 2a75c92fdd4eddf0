// Writes large valid task files for benchmarks and robustness tests: many parts, operators,
// tasks with BN-chosen methods, and networks with tables. Deterministic for a given size.
#pragma once

#include <algorithm>
#include <random>
#include <string>
#include <vector>

namespace coplan::bench {

// One generated unit is about 1.3 kB; units are appended until `bytes` is reached.
inline std::string generate_task_file(std::size_t bytes) {
  std::string out =
      "/// Generated domain for front-end benchmarks.\n"
      "domain generated;\n\nimport \"std/baxter\";\nimport \"std/human\";\n\n";
  out.reserve(bytes + 2048);
  for (std::size_t i = 0; out.size() < bytes; ++i) {
    std::string n = std::to_string(i);
    out += "object P" + n + "a, P" + n + "b : Part;\n";
    out += "/// Unit " + n + " is finished for this part.\npredicate done" + n + "(p: Part);\n\n";
    out += "operator op" + n + "(a: Arm, p: Part) by a {\n";
    out += "  pre loose(p) and hand_empty(a) and not done" + n + "(p);\n";
    out +=
        "  effect {\n    done" + n + "(p);\n    when held(p) {\n      not held(p);\n    }\n  }\n";
    out += "  duration 2;\n}\n\n";
    out += "task t" + n + "(p: Part)\n  choose N" + n + ".Y given X = x1;\n\n";
    out += "method m" + n + "a for t" + n + "(p) case y0 {\n  vars a: Arm;\n  pre not done" + n +
           "(p);\n  do {\n    op" + n + "(a, p);\n  }\n}\n\n";
    out += "method m" + n + "b for t" + n +
           "(p) case y1 {\n  vars a: Arm, b: Arm;\n  do {\n    parallel {\n      op" + n +
           "(a, p);\n      op" + n + "(b, p);\n    }\n  }\n}\n\n";
    out += "bn N" + n + " {\n  node X { x0, x1, x2 };\n  node Y { y0, y1 } given X;\n";
    out += "  cpt X probabilities { 0.2, 0.3, 0.5; }\n";
    out += "  cpt Y counts {\n    x0: 1, 2;\n    x1: 3, 4;\n    x2: 5, 6;\n  }\n}\n\n";
  }
  return out;
}

// A blocks-world problem for domains/blocks: n blocks in random towers, a random goal
// arrangement, deterministic for a given n. `blocks_task` is the domain file to import.
inline std::string generate_blocks_problem(int n, const std::string& blocks_task) {
  std::mt19937 rng(12345u + static_cast<unsigned>(n));
  auto towers = [&](std::vector<int>& below) {
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
    std::shuffle(order.begin(), order.end(), rng);
    below.assign(static_cast<std::size_t>(n), -1);
    for (std::size_t i = 1; i < order.size(); ++i) {
      if (rng() % 3 != 0) below[static_cast<std::size_t>(order[i])] = order[i - 1];
    }
  };
  std::vector<int> pos, goal;
  towers(pos);
  towers(goal);
  std::vector<int> done(static_cast<std::size_t>(n), -1);  // -1 unknown
  auto is_done = [&](auto&& self, int b) -> bool {
    auto u = static_cast<std::size_t>(b);
    if (done[u] < 0) {
      done[u] = pos[u] == goal[u] && (pos[u] < 0 || self(self, pos[u])) ? 1 : 0;
    }
    return done[u] == 1;
  };
  auto name = [](int b) { return b < 0 ? std::string("table") : "b" + std::to_string(b); };
  std::vector<bool> covered(static_cast<std::size_t>(n), false);
  for (int b = 0; b < n; ++b) {
    if (pos[static_cast<std::size_t>(b)] >= 0)
      covered[static_cast<std::size_t>(pos[static_cast<std::size_t>(b)])] = true;
  }
  std::string s = "import \"" + blocks_task +
                  "\";\nproblem random_blocks for blocks {\n  agent hand : Gripper;\n";
  for (int b = 0; b < n; ++b) s += "  object " + name(b) + " : Block;\n";
  s += "  init {\n";
  for (int b = 0; b < n; ++b) {
    auto u = static_cast<std::size_t>(b);
    s += "    pos(" + name(b) + ") = " + name(pos[u]) + ";\n    goal(" + name(b) +
         ") = " + name(goal[u]) + ";\n";
    if (!covered[u]) s += "    clear(" + name(b) + ");\n";
    if (is_done(is_done, b)) s += "    done(" + name(b) + ");\n";
  }
  return s + "  }\n  tasks {\n    stack_all();\n  }\n}\n";
}

// A fleet domain for large generated problems (generate_fleet_problem): depots joined by
// roads, trucks that carry packages, packages with a place and a destination.
inline std::string fleet_domain() {
  return "/// Generated fleet domain for front-end benchmarks of large problems.\n"
         "domain fleet;\n\nimport \"std/agents\";\n\n"
         "type Place;\ntype Depot : Place;\ntype Package;\nkind Truck : Agent;\n\n"
         "/// A road leads from the first depot to the second.\n"
         "predicate road(a: Depot, b: Depot);\n"
         "/// Where a truck is.\npredicate at(t: Truck, d: Depot);\n"
         "/// The truck carries the package.\npredicate carries(t: Truck, p: Package);\n"
         "/// The package must be handled with care.\npredicate fragile(p: Package);\n"
         "/// Where a package lies.\nstate pos(p: Package) : Place;\n"
         "/// Where a package must go.\nstate dest(p: Package) : Depot;\n\n"
         "/// Drive a truck along a road.\n"
         "operator drive(t: Truck, a: Depot, b: Depot) by t {\n"
         "  pre at(t, a) and road(a, b);\n"
         "  effect {\n    not at(t, a);\n    at(t, b);\n  }\n  duration 3;\n}\n\n"
         "/// Load a package lying where the truck is.\n"
         "operator pick(t: Truck, p: Package, d: Depot) by t {\n"
         "  pre at(t, d) and pos(p) == d;\n"
         "  effect {\n    carries(t, p);\n    when fragile(p) {\n      not fragile(p);\n    }\n  "
         "}\n"
         "  duration 1;\n}\n\n"
         "/// Bring every package to its destination.\ntask deliver_all();\n\n"
         "method deliver_one for deliver_all() {\n"
         "  vars t: Truck, p: Package, d: Depot;\n"
         "  pre at(t, d) and pos(p) == d and pos(p) != dest(p);\n"
         "  do {\n    pick(t, p, d);\n    deliver_all();\n  }\n}\n\n"
         "method move_on for deliver_all() {\n"
         "  vars t: Truck, a: Depot, b: Depot;\n"
         "  pre at(t, a) and road(a, b);\n"
         "  do {\n    drive(t, a, b);\n    deliver_all();\n  }\n}\n\n"
         "method all_delivered for deliver_all() {\n"
         "  pre forall (p: Package) pos(p) == dest(p);\n  do {\n  }\n}\n";
}

// One fact of a generated problem's init, as the generator wrote it: `value` is empty for a
// fact without one. Tests compare these with the initial state the front end builds.
struct GeneratedFact {
  std::string predicate;
  std::vector<std::string> args;
  std::string value;
};

// A fleet or warehouse problem as a user writes one: many objects and agents, and an init of
// many facts (about 26 bytes each), most of them state-variable assignments. `domain_path` is
// the file of fleet_domain() to import. Deterministic for a given size and seed; the facts
// written are appended to `facts` when it is given.
inline std::string generate_fleet_problem(std::size_t bytes, const std::string& domain_path,
                                          unsigned seed = 1,
                                          std::vector<GeneratedFact>* facts = nullptr) {
  std::mt19937 rng(seed);
  // Per package about 2.5 facts and 78 bytes; depots and trucks follow the package count.
  const std::size_t packages = std::max<std::size_t>(8, bytes / 78);
  const std::size_t depots = std::max<std::size_t>(2, packages / 16);
  const std::size_t trucks = std::max<std::size_t>(1, packages / 64);
  std::string out;
  out.reserve(bytes + bytes / 8 + 4096);
  out += "/// Generated fleet problem.\nimport \"" + domain_path + "\";\n\n";
  out += "problem deliveries for fleet {\n";
  auto declare = [&](const char* prefix, std::size_t count, const char* type) {
    for (std::size_t i = 0; i < count; i += 16) {
      out += "  object ";
      for (std::size_t k = i; k < std::min(count, i + 16); ++k) {
        if (k > i) out += ", ";
        out += prefix + std::to_string(k);
      }
      out += std::string(" : ") + type + ";\n";
    }
  };
  declare("d", depots, "Depot");
  declare("p", packages, "Package");
  for (std::size_t i = 0; i < trucks; ++i)
    out += "  agent truck" + std::to_string(i) + " : Truck;\n";
  out += "  init {\n";
  auto fact = [&](const std::string& predicate, std::vector<std::string> args,
                  std::string value = {}) {
    out += "    " + predicate + "(";
    for (std::size_t i = 0; i < args.size(); ++i) out += (i ? ", " : "") + args[i];
    out += ")";
    if (!value.empty()) out += " = " + value;
    out += ";\n";
    if (facts) facts->push_back({predicate, std::move(args), std::move(value)});
  };
  auto depot = [&] { return "d" + std::to_string(rng() % depots); };
  for (std::size_t d = 0; d < depots; ++d) {
    for (int r = 0; r < 3; ++r) {
      std::size_t to = (d + 1 + rng() % (depots - 1)) % depots;
      fact("road", {"d" + std::to_string(d), "d" + std::to_string(to)});
    }
  }
  for (std::size_t t = 0; t < trucks; ++t) fact("at", {"truck" + std::to_string(t), depot()});
  for (std::size_t p = 0; p < packages; ++p) {
    std::string name = "p" + std::to_string(p);
    fact("pos", {name}, depot());
    fact("dest", {name}, depot());
    if (rng() % 4 == 0) fact("fragile", {name});
  }
  out += "  }\n  tasks {\n    deliver_all();\n  }\n}\n";
  return out;
}

}  // namespace coplan::bench
