// `coplan summary`: checks task files and prints what they declare: agents and their
// capabilities, operators, tasks and methods, networks, and each problem's initial state.
#include <iostream>
#include <map>

#include "compiler/ast/dump.hpp"
#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/frontend.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage = "coplan summary FILE...";

std::string names_of(const ast::List<ast::Name>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i].text;
  return s;
}

void print_agents(const sema::Model& m) {
  std::cout << "agents:\n";
  for (const auto& o : m.objects) {
    if (!o.agent) continue;
    std::cout << "  " << o.name << " : " << m.types[o.type].name;
    if (o.agent->has_capabilities) std::cout << "  can " << names_of(o.agent->capabilities);
    std::cout << "\n";
  }
}

void print_operators(const sema::Model& m) {
  std::cout << "operators:\n";
  for (const auto& op : m.operators) {
    const auto& d = *op.decl;
    std::cout << "  " << d.name.text << " by " << names_of(d.performers);
    if (d.duration) std::cout << ", " << d.duration->text << " s";
    std::cout << ", " << (d.attempts ? d.attempts->text : std::string("3")) << " attempts";
    if (d.variant) {
      std::cout << ", variant from " << d.variant->query.network.text << "."
                << d.variant->query.node.text;
      if (!d.variant->among.empty()) std::cout << " among {" << names_of(d.variant->among) << "}";
    }
    std::cout << "\n";
  }
}

void print_tasks(const sema::Model& m) {
  std::cout << "tasks:\n";
  for (const auto& t : m.tasks) {
    std::cout << "  " << t.decl->name.text << "(" << t.param_types.size() << ")";
    if (t.decl->choose) {
      std::cout << " chosen by " << t.decl->choose->network.text << "."
                << t.decl->choose->node.text;
      if (t.decl->threshold) std::cout << " (threshold " << t.decl->threshold->text << ")";
    }
    std::cout << ": ";
    for (std::size_t i = 0; i < t.methods.size(); ++i) {
      const auto& md = *m.methods[t.methods[i]].decl;
      std::cout << (i ? ", " : "") << md.name.text;
      if (md.case_value) std::cout << " [" << md.case_value->text << "]";
    }
    std::cout << "\n";
  }
}

void print_networks(const sema::Model& m) {
  std::cout << "networks:\n";
  for (const auto& net : m.networks) {
    std::cout << "  " << net.name << ":";
    for (const auto& n : net.nodes) {
      std::cout << " " << n.name << "(" << n.values.size() << ")";
      if (!n.parents.empty()) {
        std::cout << "<-";
        for (std::size_t i = 0; i < n.parents.size(); ++i)
          std::cout << (i ? "," : "") << net.nodes[n.parents[i]].name;
      }
    }
    std::cout << "\n";
  }
}

void print_problems(const sema::Model& m) {
  for (const auto& p : m.problems) {
    const auto& d = *p.decl;
    std::cout << "problem " << d.name.text << " for " << d.domain.text << ":\n  init:";
    for (const auto& f : d.init) {
      std::cout << " " << ast::to_string(ast::Term{f.atom.head, f.atom.args, f.atom.is_call, {}});
      if (f.value) std::cout << "=" << ast::to_string(*f.value);
    }
    std::cout << "\n  tasks:";
    if (d.tasks) {
      for (const auto& s : d.tasks->children) {
        if (s.kind != ast::Step::Kind::Call) continue;
        std::cout << " " << s.task.text << "(";
        for (std::size_t i = 0; i < s.args.size(); ++i)
          std::cout << (i ? ", " : "") << ast::to_string(s.args[i]);
        std::cout << ")";
      }
    }
    std::cout << "\n";
  }
}

int run_summary(Args args) {
  const Command self{"summary", "", kUsage, nullptr};
  OptionParser opts(args);
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(self, opts.error());
  if (files.empty()) return usage_error(self, "no input files");
  FrontEndResult r = run_front_end(files);
  render_text(r.program->sources, r.diagnostics, std::cerr);
  if (r.io_error) return kExitUsage;
  if (r.diagnostics.has_errors()) return kExitErrors;
  const sema::Model& m = r.model;
  std::size_t facts = m.domain_init.size();
  std::cout << "modules: " << r.program->modules.size() << ", types: " << m.types.size()
            << ", objects: " << m.objects.size()
            << ", predicates and state variables: " << m.predicates.size()
            << ", initial facts: " << facts << "\n";
  print_agents(m);
  print_operators(m);
  print_tasks(m);
  print_networks(m);
  print_problems(m);
  return kExitOk;
}

COPLAN_COMMAND("summary", "check task files and summarise what they declare", kUsage, run_summary);

}  // namespace
}  // namespace coplan::cli
