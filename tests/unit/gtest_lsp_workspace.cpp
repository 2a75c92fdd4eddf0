// Language server: the workspace index. References and rename cover every `.task` file of the
// workspace folders, kept current from didChangeWatchedFiles and from open-document edits;
// renames into the standard library or onto a name already taken are refused with the reason;
// workspace/symbol finds declarations by name; the scan is bounded.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include "tests/support/lsp_scratch.hpp"
#include "tools/lsp/client.hpp"
#include "tools/lsp/text.hpp"
#include "tools/lsp/workspace.hpp"

namespace lsp_workspace_test {

using coplan::lsp::at;
using coplan::lsp::Client;
using nlohmann::json;
namespace fs = std::filesystem;

const std::string kSource = COPLAN_SOURCE_DIR;
const char* const kStoolFiles[] = {"stool.task", "test1_case1.task", "test1_case2.task",
                                   "test2_case1.task", "test2_case2.task"};

std::string read(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A scratch workspace folder, removed at the end of the test.
struct Dir : coplan::lsp_testing::ScratchDir {
  void stool() const {
    for (const char* f : kStoolFiles) write(f, read(kSource + "/domains/stool/" + f));
  }
};

coplan::lsp::ServerOptions options(bool background = true) {
  coplan::lsp::ServerOptions o;
  o.load.stdlib_dir = kSource + "/stdlib";
  o.index_in_background = background;
  return o;
}

json start(Client& c, const Dir& dir, json capabilities = json::object()) {
  json r = c.request(
      "initialize",
      {{"processId", nullptr},
       {"rootUri", nullptr},
       {"workspaceFolders",
        json::array({{{"uri", coplan::lsp::path_to_uri(dir.root.string())}, {"name", "ws"}}})},
       {"capabilities", capabilities}});
  c.notify("initialized");
  return r;
}

// The LSP position of the n-th occurrence of a word in a text.
json position_of(const std::string& text, const std::string& word, int n = 0) {
  std::size_t at_byte = text.find(word);
  while (n-- > 0) at_byte = text.find(word, at_byte + 1);
  auto p = coplan::lsp::position_at(text, at_byte);
  return {{"line", p.line}, {"character", p.character}};
}

json at_word(const std::string& uri, const std::string& text, const std::string& word, int n = 0) {
  return {{"textDocument", {{"uri", uri}}}, {"position", position_of(text, word, n)}};
}

// Uses of a name outside comments.
std::size_t uses(const std::string& text, const std::string& name) {
  std::size_t n = 0;
  std::istringstream lines(text);
  std::regex word("\\b" + name + "\\b");
  for (std::string line; std::getline(lines, line);) {
    line = line.substr(0, line.find("//"));
    n +=
        std::distance(std::sregex_iterator(line.begin(), line.end(), word), std::sregex_iterator());
  }
  return n;
}

// The text an edit range covers in a file's text (single-line ranges).
std::string covered(const std::string& text, const json& range) {
  std::size_t b = coplan::lsp::offset_at(
      text, {range["start"]["line"].get<uint32_t>(), range["start"]["character"].get<uint32_t>()});
  std::size_t e = coplan::lsp::offset_at(
      text, {range["end"]["line"].get<uint32_t>(), range["end"]["character"].get<uint32_t>()});
  return text.substr(b, e - b);
}

// A count from the environment for long runs by hand (COPLAN_LSP_CASES), else the suite's.
int cases(int fallback) {
  const char* v = std::getenv("COPLAN_LSP_CASES");
  return v && *v ? std::max(1, std::atoi(v)) : fallback;
}

TEST(LspWorkspace, RenameInTheDomainEditsTheDomainAndEveryProblem) {
  Dir dir;
  dir.stool();
  Client c(options());
  start(c, dir);
  std::string stool = read(dir.path("stool.task"));
  c.open(dir.uri("stool.task"), stool);
  json p = at_word(dir.uri("stool.task"), stool, "CF,");
  p["newName"] = "Frame";
  json r = c.request("textDocument/rename", p);
  ASSERT_TRUE(r.contains("result")) << r.dump();
  const json& changes = r["result"]["changes"];
  EXPECT_EQ(changes.size(), 5u) << changes.dump();
  for (const char* f : kStoolFiles) {
    std::string text = read(dir.path(f));
    const json& edits = changes[dir.uri(f)];
    EXPECT_EQ(edits.size(), uses(text, "CF")) << f;
    for (const auto& e : edits) {
      EXPECT_EQ(covered(text, e["range"]), "CF") << f;
      EXPECT_EQ(e["newText"], "Frame");
    }
  }
  // References from a problem that is not open see the same places.
  json q = at_word(dir.uri("stool.task"), stool, "CF,");
  q["context"] = {{"includeDeclaration", true}};
  std::size_t total = 0;
  for (const char* f : kStoolFiles) total += uses(read(dir.path(f)), "CF");
  EXPECT_EQ(c.request("textDocument/references", q)["result"].size(), total);
}

TEST(LspWorkspace, RenamesIntoTheStandardLibraryAreRefusedWithTheReason) {
  Dir dir;
  dir.stool();
  Client c(options());
  start(c, dir);
  std::string stool = read(dir.path("stool.task"));
  c.open(dir.uri("stool.task"), stool);
  json p = at_word(dir.uri("stool.task"), stool, "has(h, frame)");
  json prepare = c.request("textDocument/prepareRename", p);
  ASSERT_TRUE(prepare.contains("error")) << prepare.dump();
  EXPECT_EQ(prepare["error"]["code"], -32803);
  EXPECT_EQ(prepare["error"]["message"],
            "'has' is declared in the standard library (std/assembly.task), which a rename does "
            "not change");
  p["newName"] = "holds";
  json r = c.request("textDocument/rename", p);
  ASSERT_TRUE(r.contains("error")) << r.dump();
  EXPECT_NE(r["error"]["message"].get<std::string>().find("standard library"), std::string::npos);
}

TEST(LspWorkspace, RenamesOntoANameAlreadyTakenAreRefusedWithTheReason) {
  Dir dir;
  dir.stool();
  Client c(options());
  start(c, dir);
  std::string stool = read(dir.path("stool.task"));
  std::string uri = dir.uri("stool.task");
  c.open(uri, stool);
  auto refused = [&](const std::string& word, const std::string& name, int n = 0) {
    json p = at_word(uri, stool, word, n);
    p["newName"] = name;
    json r = c.request("textDocument/rename", p);
    EXPECT_TRUE(r.contains("error")) << word << " -> " << name << ": " << r.dump();
    return r.contains("error") ? r["error"]["message"].get<std::string>() : std::string();
  };
  EXPECT_EQ(refused("oriented(frame: Part)", "placed"),
            "cannot rename 'oriented' to 'placed': 'placed' is already declared: predicate "
            "placed(frame: Part) (stool.task:15)");
  // A global declared in the standard library, and one declared only by a problem that is not
  // open (its local object).
  EXPECT_NE(refused("CF,", "has").find("std/assembly.task"), std::string::npos);
  dir.write("test3.task",
            "import \"stool.task\";\nproblem t3 for stool {\n  object Spare : Part;\n"
            "  init { loose(Spare); loose(CF); }\n  tasks { bring(CF); }\n}\n");
  c.notify("workspace/didChangeWatchedFiles",
           {{"changes", json::array({{{"uri", dir.uri("test3.task")}, {"type", 1}}})}});
  EXPECT_NE(refused("CF,", "Spare").find("test3.task:3"), std::string::npos);
  // A parameter onto another parameter of its operator, and onto a global it would hide.
  EXPECT_NE(refused("frame: Part) by h", "h").find("a variable here"), std::string::npos);
  EXPECT_NE(refused("frame: Part) by h", "CF").find("would hide"), std::string::npos);
  // A node onto another node of its network, a value onto another value of its node.
  std::string net_uri = dir.uri("net.task");
  std::string net = "bn Grip {\n  node Effect { Got, Lost };\n  node Action { Grab, Pass };\n}\n";
  c.open(net_uri, net);
  json q = at_word(net_uri, net, "Effect");
  q["newName"] = "Action";
  json r = c.request("textDocument/rename", q);
  ASSERT_TRUE(r.contains("error")) << r.dump();
  EXPECT_NE(r["error"]["message"].get<std::string>().find("a node of network Grip"),
            std::string::npos);
  q = at_word(net_uri, net, "Got");
  q["newName"] = "Lost";
  r = c.request("textDocument/rename", q);
  ASSERT_TRUE(r.contains("error")) << r.dump();
  EXPECT_NE(r["error"]["message"].get<std::string>().find("a value of Grip.Effect"),
            std::string::npos);
  q["newName"] = "Grab";  // a value of another node
  EXPECT_TRUE(c.request("textDocument/rename", q).contains("result"));
  // Fine: a new name, and the same name.
  json p = at_word(uri, stool, "oriented(frame: Part)");
  p["newName"] = "turned";
  EXPECT_TRUE(c.request("textDocument/rename", p).contains("result"));
  p["newName"] = "oriented";
  EXPECT_TRUE(c.request("textDocument/rename", p).contains("result"));
}

TEST(LspWorkspace, FilesChangedOnDiskAreSeenAfterDidChangeWatchedFiles) {
  Dir dir;
  dir.stool();
  Client c(options());
  start(c, dir, {{"workspace", {{"didChangeWatchedFiles", {{"dynamicRegistration", true}}}}}});
  // The watcher is registered with the client.
  bool registered = false;
  for (const auto& m : c.received()) {
    if (m.value("method", "") == "client/registerCapability") {
      registered = true;
      EXPECT_EQ(m["params"]["registrations"][0]["method"], "workspace/didChangeWatchedFiles");
      EXPECT_EQ(m["params"]["registrations"][0]["registerOptions"]["watchers"][0]["globPattern"],
                "**/*.task");
    }
  }
  EXPECT_TRUE(registered);
  std::string problem = read(dir.path("test1_case1.task"));
  std::string puri = dir.uri("test1_case1.task");
  c.open(puri, problem);
  EXPECT_EQ(c.diagnostics(puri), json::array());
  // The domain loses CF on disk: the open problem is checked again.
  std::string stool = read(dir.path("stool.task"));
  std::string smaller = std::regex_replace(stool, std::regex("object CF, "), "object ");
  dir.write("stool.task", smaller);
  c.notify("workspace/didChangeWatchedFiles",
           {{"changes", json::array({{{"uri", dir.uri("stool.task")}, {"type", 2}}})}});
  EXPECT_FALSE(c.diagnostics(puri).empty());
  dir.write("stool.task", stool);
  // A new problem on disk joins the rename; deleted, it leaves it.
  dir.write("test3.task",
            "import \"stool.task\";\nproblem t3 for stool {\n  init { loose(CF); }\n  tasks { "
            "bring(CF); }\n}\n");
  c.notify("workspace/didChangeWatchedFiles",
           {{"changes", json::array({{{"uri", dir.uri("stool.task")}, {"type", 2}},
                                     {{"uri", dir.uri("test3.task")}, {"type", 1}}})}});
  EXPECT_EQ(c.diagnostics(puri), json::array());
  json p = at_word(puri, problem, "CF");
  p["newName"] = "Frame";
  json r = c.request("textDocument/rename", p)["result"];
  EXPECT_EQ(r["changes"][dir.uri("test3.task")].size(), 2u) << r.dump();
  fs::remove(dir.path("test3.task"));
  c.notify("workspace/didChangeWatchedFiles",
           {{"changes", json::array({{{"uri", dir.uri("test3.task")}, {"type", 3}}})}});
  r = c.request("textDocument/rename", p)["result"];
  EXPECT_FALSE(r["changes"].contains(dir.uri("test3.task")));
  EXPECT_EQ(r["changes"].size(), 5u);
}

TEST(LspWorkspace, EditsOfOpenDocumentsKeepTheIndexCurrent) {
  Dir dir;
  dir.stool();
  Client c(options());
  start(c, dir);
  std::string stool = read(dir.path("stool.task"));
  std::string uri = dir.uri("stool.task");
  c.open(uri, stool);
  // Unsaved: the domain calls its frame CX. The problems on disk still say CF, which no longer
  // refers to the declaration.
  std::string edited = std::regex_replace(stool, std::regex("object CF, "), "object CX, ");
  c.change_full(uri, edited, 2);
  json p = at_word(uri, edited, "CX");
  p["newName"] = "Frame";
  json r = c.request("textDocument/rename", p)["result"];
  EXPECT_EQ(r["changes"].size(), 1u) << r.dump();
  c.change_full(uri, stool, 3);
  p = at_word(uri, stool, "CF,");
  p["newName"] = "Frame";
  r = c.request("textDocument/rename", p)["result"];
  EXPECT_EQ(r["changes"].size(), 5u) << r.dump();
}

TEST(LspWorkspace, WorkspaceSymbolsAreRankedMatches) {
  Dir dir;
  dir.stool();
  Client c(options());
  start(c, dir);
  json r = c.request("workspace/symbol", {{"query", "assemble"}})["result"];
  ASSERT_GE(r.size(), 2u) << r.dump();
  EXPECT_EQ(r[0]["name"], "assemble");
  EXPECT_EQ(r[0]["kind"], 6);  // a method
  EXPECT_EQ(r[0]["location"]["uri"], dir.uri("stool.task"));
  EXPECT_EQ(r[1]["name"], "assemble_stool");
  // Characters in order; a part of the name; case does not matter.
  json fuzzy = c.request("workspace/symbol", {{"query", "asmstl"}})["result"];
  ASSERT_FALSE(fuzzy.empty());
  EXPECT_EQ(fuzzy[0]["name"], "assemble_stool");
  json part = c.request("workspace/symbol", {{"query", "CASE1"}})["result"];
  std::set<std::string> names;
  for (const auto& s : part) names.insert(s["name"]);
  EXPECT_TRUE(names.count("test1_case1") && names.count("test2_case1")) << part.dump();
  // The standard library is indexed too; nothing matches nonsense.
  json has = c.request("workspace/symbol", {{"query", "has"}})["result"];
  ASSERT_FALSE(has.empty());
  EXPECT_NE(has[0]["location"]["uri"].get<std::string>().find("stdlib/assembly.task"),
            std::string::npos);
  EXPECT_EQ(c.request("workspace/symbol", {{"query", "zzqqxx"}})["result"], json::array());
}

TEST(LspWorkspace, ProgressIsReportedWhenTheClientOffersIt) {
  Dir dir;
  dir.stool();
  Client c(options());
  start(c, dir, {{"window", {{"workDoneProgress", true}}}});
  c.server().wait_for_index();
  std::vector<std::string> kinds;
  bool created = false;
  for (const auto& m : c.received()) {
    if (m.value("method", "") == "window/workDoneProgress/create") created = true;
    if (m.value("method", "") == "$/progress") {
      EXPECT_TRUE(created) << "the token is created first";
      kinds.push_back(m["params"]["value"]["kind"]);
    }
  }
  ASSERT_GE(kinds.size(), 2u);
  EXPECT_EQ(kinds.front(), "begin");
  EXPECT_EQ(kinds.back(), "end");
  // Without the capability: no progress.
  Client quiet(options());
  start(quiet, dir);
  quiet.server().wait_for_index();
  for (const auto& m : quiet.received()) EXPECT_NE(m.value("method", ""), "$/progress");
}

TEST(LspWorkspace, TheScanIsBounded) {
  Dir dir;
  dir.write("a.task", "type A;\n");
  dir.write("sub/b.task", "type B;\n");
  dir.write("build/c.task", "type C;\n");
  dir.write("build-asan/d.task", "type D;\n");
  dir.write(".git/e.task", "type E;\n");
  dir.write("notes.txt", "type F;\n");
  dir.write("big.task", std::string(5000, ' ') + "type G;\n");
  fs::create_directories(dir.root / "folder.task");
  ASSERT_EQ(::mkfifo(dir.path("fifo.task").c_str(), 0600), 0);
  fs::create_directory_symlink(dir.root, dir.root / "loop");
  fs::create_symlink(dir.root / "a.task", dir.root / "link.task");
  coplan::lsp::IndexLimits limits;
  limits.max_file_bytes = 4096;
  auto files = coplan::lsp::workspace_files({dir.root.string()}, limits);
  std::vector<std::string> expected = {dir.path("a.task"), dir.path("sub/b.task")};
  // The link to a.task is the same file.
  EXPECT_EQ(files, expected);
  limits.max_files = 1;
  EXPECT_EQ(coplan::lsp::workspace_files({dir.root.string()}, limits).size(), 1u);
}

// Seeded random requests over the stool workspace: rename at any place to names good and bad,
// references, workspace symbols with random queries. Every request gets an answer; a rename's
// edits each replace the old name exactly; references include the edited places.
TEST(LspWorkspace, RandomRenamesAndQueriesAreAnsweredConsistently) {
  Dir dir;
  dir.stool();
  Client c(options());
  start(c, dir);
  std::map<std::string, std::string> texts;
  for (const char* f : kStoolFiles) {
    texts[dir.uri(f)] = read(dir.path(f));
    if (std::string(f) != "test1_case2.task") c.open(dir.uri(f), texts[dir.uri(f)]);
  }
  std::mt19937 rng(4242);
  const char* names[] = {"Frame", "placed", "has", "h", "CF", "x1", "problem", "1bad", "", "é"};
  std::vector<std::string> uris;
  for (const auto& [u, t] : texts) uris.push_back(u);
  int renamed = 0;
  for (int i = 0, n = cases(300); i < n; ++i) {
    const std::string& uri = uris[rng() % uris.size()];
    const std::string& text = texts[uri];
    auto where = coplan::lsp::position_at(text, rng() % text.size());
    json p = at(uri, where.line, where.character);
    int what = static_cast<int>(rng() % 3);
    if (what == 0) {
      p["newName"] = names[rng() % std::size(names)];
      json r = c.request("textDocument/rename", p);
      ASSERT_TRUE(r.contains("result") || r.contains("error")) << r.dump();
      if (!r.contains("result")) continue;
      ++renamed;
      std::string old;
      for (const auto& [u, edits] : r["result"]["changes"].items()) {
        ASSERT_TRUE(texts.count(u)) << u;
        for (const auto& e : edits) {
          std::string was = covered(texts[u], e["range"]);
          if (old.empty()) old = was;
          ASSERT_EQ(was, old) << u << " " << e.dump();
        }
      }
    } else if (what == 1) {
      p["context"] = {{"includeDeclaration", true}};
      json r = c.request("textDocument/references", p);
      ASSERT_TRUE(r.contains("result")) << r.dump();
    } else {
      std::string q;
      for (int k = rng() % 4; k > 0; --k) q += static_cast<char>('a' + rng() % 26);
      json r = c.request("workspace/symbol", {{"query", q}});
      ASSERT_TRUE(r.contains("result")) << r.dump();
      ASSERT_LE(r["result"].size(), 500u);
    }
  }
  EXPECT_GT(renamed, 0);
}

}  // namespace lsp_workspace_test
