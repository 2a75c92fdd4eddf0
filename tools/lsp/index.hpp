// Every name of a program with the declaration it refers to: the basis of hover, definition,
// references, highlights and rename. Built from the AST and the resolved model.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "compiler/driver/loader.hpp"
#include "compiler/sema/model.hpp"

namespace coplan::lsp {

enum class EntityKind {
  Type,
  Kind,
  Object,
  Agent,
  Predicate,
  State,
  Operator,
  Task,
  Method,
  Network,
  Node,
  Value,
  Domain,
  Problem,
  Variable,
};
std::string_view to_string(EntityKind k);

// A declaration, with what hover shows about it.
struct Entity {
  EntityKind kind = EntityKind::Variable;
  std::string name;
  SourceRange range;      // the declared name
  std::string signature;  // one line of Coplan, such as `predicate loose(p: Part)`
  std::string doc;        // its doc comment
  std::string detail;     // more lines (Markdown): preconditions and effects, values, ...
  std::string type;       // variables and objects: their type
};

struct Occurrence {
  SourceRange range;  // the name as written
  int entity = -1;
  bool declaration = false;
};

class Index {
 public:
  Index(const Program& program, const sema::Model& model);

  const std::vector<Entity>& entities() const { return entities_; }
  const std::vector<Occurrence>& occurrences() const { return occurrences_; }
  // The name at (or ending at) a byte offset of a file.
  const Occurrence* at(uint32_t file, uint32_t offset) const;
  std::vector<const Occurrence*> references(int entity) const;

 private:
  friend class IndexBuilder;
  std::vector<Entity> entities_;
  std::vector<Occurrence> occurrences_;  // sorted by file and position
};

}  // namespace coplan::lsp
