// The Coplan language server: one JSON-RPC message in, zero or more messages out. handle() is
// synchronous (each message and the diagnostics it causes are done before it returns: the unit
// tests, the benchmark and the transcript mode use it); `coplan lsp` posts what its reader thread
// reads and run() handles it, analysing a changed document only once no message is waiting.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "compiler/driver/loader.hpp"
#include "tools/lsp/analysis.hpp"
#include "tools/lsp/documents.hpp"
#include "tools/lsp/transport.hpp"
#include "tools/lsp/workspace.hpp"

namespace coplan::lsp {

// JSON-RPC and LSP error codes.
enum ErrorCode {
  kParseError = -32700,
  kInvalidRequest = -32600,
  kMethodNotFound = -32601,
  kInvalidParams = -32602,
  kInternalError = -32603,
  kServerNotInitialized = -32002,
  kRequestFailed = -32803,
  kRequestCancelled = -32800,
};

struct RpcError {
  int code;
  std::string message;
};

struct ServerOptions {
  LoadOptions load;
  // Where failures of notifications are reported (they have no response); empty: nowhere.
  std::function<void(const std::string&)> log;
  // The workspace index is first built on a thread of its own; false: while `initialized` is
  // handled (the order of all messages is then fixed, for transcript tests).
  bool index_in_background = true;
  // Where the indexing thread sends its progress notifications; it must be safe to call from
  // that thread while the server sends. Empty: they are queued and sent by the server's thread
  // with the next message it handles.
  std::function<void(const nlohmann::json&)> background_send;
  // Set: the server writes the diagnostics of open documents as JSON text itself (the same text
  // the sink's message would dump to) and sends it here instead of building the message as a
  // JSON value; a large file's thousands of diagnostics then cost a few milliseconds. It is
  // called on the server's thread, in order with the sink.
  std::function<void(std::string)> send_text;
};

class Server {
 public:
  using Sink = std::function<void(const nlohmann::json&)>;
  explicit Server(Sink send, ServerOptions options = {});
  ~Server();

  // Handles one message body; a body that is not JSON gets a ParseError response.
  void handle(const std::string& body);
  void handle(const nlohmann::json& message);
  // Handles what the transport read: a message, or a bad header block (a ParseError response,
  // id null) or a body over the size limit (an InvalidRequest response when it had an id); both
  // are also reported to the client as window/logMessage.
  void handle(const Frame& frame);

  // The message loop of `coplan lsp`. post() (thread-safe) queues what a reader thread read;
  // a `$/cancelRequest` is noted at once, so that the request it names gets RequestCancelled
  // (-32800) if it has not been answered yet. run() handles the queue until `exit` or the end
  // of the input (end_of_input(), thread-safe): changes are applied as they come, but documents
  // are analysed only when no message is waiting, or when a request needs their analysis; the
  // diagnostics of a version are not published when a later change of the document is already
  // waiting. Requests that need only the syntax tree (documentSymbol, formatting) parse the
  // current text and do not wait for the analysis.
  void post(Frame frame);
  void end_of_input();
  void run();
  // Joins the workspace index's thread; no message is handled after it.
  void stop();

  bool exited() const { return exited_; }
  int exit_code() const { return shutdown_ ? 0 : 1; }

  // For features and tests.
  const DocumentStore& documents() const { return docs_; }
  // The analysis of an open document, current with its text when a request is handled (except
  // for requests that need only the syntax tree).
  const Analysis* analysis(const std::string& uri) const;
  // The syntax tree of an open document's current text, parsed on first use per version.
  const SyntaxTree* syntax(const std::string& uri) const;
  std::string uri_of(const std::string& path) const;
  const std::string& stdlib_dir() const { return stdlib_; }
  // The client takes snippets in completion items.
  bool snippet_support() const { return snippet_support_; }
  // The workspace index, current with the open documents and the changes on disk reported so
  // far (waits for the first build; builds it here if `initialized` never came).
  const WorkspaceIndex& workspace() const;
  // Waits for the workspace index and sends what its thread queued.
  void wait_for_index();

 private:
  void handle_message(const nlohmann::json& message);
  nlohmann::json request(const std::string& method, const nlohmann::json& params);
  void notification(const std::string& method, const nlohmann::json& params);
  void reply(const nlohmann::json& id, nlohmann::json result);
  void reply_error(const nlohmann::json& id, int code, const std::string& message);
  void log_error(const std::string& message);  // window/logMessage, and options_.log

  nlohmann::json initialize(const nlohmann::json& params);
  void did_open(const nlohmann::json& params);
  void did_change(const nlohmann::json& params);
  void did_close(const nlohmann::json& params);
  void did_change_watched_files(const nlohmann::json& params);
  void initialized();
  void start_index();
  void send_queued();
  // Requests of the server to the client (their responses are ignored).
  void request_client(const std::string& method, nlohmann::json params);
  // Re-analyses the open documents that are `path` or see it, and publishes their diagnostics.
  // Marks the open documents that are `path` or see it for analysis.
  void refresh(const std::string& path);
  // Analyses the marked documents and publishes their diagnostics, except those of a document
  // with a change waiting; `all`: analyse even those (a request needs them).
  void settle(bool all);
  bool change_waiting(const std::string& uri);
  void analyse(const Document& doc);
  void publish(const Document& doc);
  // Publishes the diagnostics of the files the open documents import and that are not open
  // themselves (what every analysis that loads the file reports there, once), when they
  // changed; a file that no longer has any gets an empty list once.
  void publish_imported();

  Sink send_;
  ServerOptions options_;
  DocumentStore docs_;
  std::map<std::string, std::unique_ptr<Analysis>> analyses_;  // by URI
  std::map<std::string, nlohmann::json> imported_published_;   // by URI: the last list sent
  std::set<std::string> stale_;  // open documents whose analysis is behind (URIs)
  bool imported_stale_ = false;  // publish_imported() is due
  mutable std::map<std::string, std::unique_ptr<SyntaxTree>> syntax_;  // by URI
  bool deferred_ = false;  // in run(): analysis waits until the queue is empty
  struct Posted {
    Frame frame;
    std::optional<nlohmann::json> message;  // parsed by the reader thread when it is valid
    std::string changes;                    // the URI a didOpen, didChange or didClose is about
  };
  std::mutex inbox_mutex_;
  std::condition_variable inbox_ready_;
  std::deque<Posted> inbox_;
  bool input_ended_ = false;
  std::map<std::string, int> changes_waiting_;  // by URI: posted, not yet handled
  std::set<std::string> cancelled_;             // ids (as JSON text) of cancelled requests
  std::string stdlib_;
  std::unique_ptr<WorkspaceIndex> workspace_;
  std::vector<std::string> folders_;  // canonical paths of the workspace folders
  bool work_done_progress_ = false;   // the client accepts window/workDoneProgress/create
  bool watch_registration_ = false;   // ... and registering didChangeWatchedFiles
  bool snippet_support_ = false;
  long long next_request_ = 1;
  std::mutex queue_mutex_;
  std::vector<nlohmann::json> queue_;  // from the indexing thread
  bool initialized_ = false;
  bool shutdown_ = false;
  bool exited_ = false;
};

// The features, over the server's documents and analyses (features.cpp, symbols.cpp,
// completion.cpp).
// The diagnostics of the analysed document itself, with a summary at each of its imports
// through which diagnostics of other files are reached.
nlohmann::json diagnostics_json(const Server& server, const Analysis& a);
// diagnostics_json(server, a).dump() (compact, invalid UTF-8 replaced), written directly.
std::string diagnostics_text(const Server& server, const Analysis& a);
// The diagnostics an analysis reports in one of the files it loaded.
nlohmann::json file_diagnostics_json(const Server& server, const Analysis& a, uint32_t file);
nlohmann::json hover(const Server& server, const nlohmann::json& params);
nlohmann::json definition(const Server& server, const nlohmann::json& params);
nlohmann::json references(const Server& server, const nlohmann::json& params);
nlohmann::json highlights(const Server& server, const nlohmann::json& params);
nlohmann::json prepare_rename(const Server& server, const nlohmann::json& params);
nlohmann::json rename(const Server& server, const nlohmann::json& params);
nlohmann::json formatting(const Server& server, const nlohmann::json& params);
nlohmann::json code_actions(const Server& server, const nlohmann::json& params);
nlohmann::json document_symbols(const Server& server, const nlohmann::json& params);
nlohmann::json completion(const Server& server, const nlohmann::json& params);
nlohmann::json workspace_symbols(const Server& server, const nlohmann::json& params);
nlohmann::json signature_help(const Server& server, const nlohmann::json& params);
nlohmann::json inlay_hints(const Server& server, const nlohmann::json& params);
nlohmann::json range_formatting(const Server& server, const nlohmann::json& params);
// From the syntax tree alone (syntax_features.cpp).
nlohmann::json folding_ranges(const Server& server, const nlohmann::json& params);
nlohmann::json document_links(const Server& server, const nlohmann::json& params);
nlohmann::json semantic_tokens(const Server& server, const nlohmann::json& params);
// The legend of semantic_tokens.
const std::vector<std::string>& semantic_token_types();
const std::vector<std::string>& semantic_token_modifiers();
// The file an import path at `offset` of the tree points to, when it exists.
std::optional<std::string> import_target(const Server& server, const SyntaxTree& tree,
                                         const std::string& path, uint32_t offset);

}  // namespace coplan::lsp
