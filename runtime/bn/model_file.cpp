#include "runtime/bn/model_file.hpp"

#include <nlohmann/json.hpp>

#include "compiler/support/file_io.hpp"
#include "compiler/support/file_reader.hpp"
#include "compiler/support/json_text.hpp"

namespace coplan::bn {

namespace {

using nlohmann::json;

Error file_error(std::string_view file, std::string message, std::string node = {}, int row = -1) {
  Error e = make_error(std::move(message), std::move(node), row);
  e.file = std::string(file);
  return e;
}

json rows_of(const Network& net, NodeId id) {
  const Node& n = net.node(id);
  const std::size_t card = n.values.size();
  json rows = json::array();
  for (int r = 0; r < net.row_count(id); ++r) {
    auto begin = n.table.begin() + static_cast<long>(static_cast<std::size_t>(r) * card);
    rows.push_back(std::vector<double>(begin, begin + static_cast<long>(card)));
  }
  return rows;
}

// The node's table from its JSON entry, checked against the network's shape.
Status apply_node(Network& staged, const json& entry, std::string_view file) {
  if (!entry.is_object() || !entry.contains("name") || !entry["name"].is_string()) {
    return file_error(file, "every node entry needs a \"name\" string");
  }
  const std::string name = entry["name"];
  auto id = staged.find(name);
  if (!id) return file_error(file, "node '" + name + "' is not in the network", name);
  const Node& node = staged.node(*id);
  if (!entry.contains("values") || entry["values"] != json(node.values)) {
    return file_error(file, "node '" + name + "' has different values than in the network", name);
  }
  std::vector<std::string> parents;
  for (NodeId p : node.parents) parents.push_back(staged.node(p).name);
  if (!entry.contains("parents") || entry["parents"] != json(parents)) {
    return file_error(file, "node '" + name + "' has different parents than in the network", name);
  }
  const bool counts = entry.contains("counts");
  if (counts == entry.contains("probabilities")) {
    return file_error(
        file, "node '" + name + "' needs exactly one of \"counts\" and \"probabilities\"", name);
  }
  const json& rows = entry[counts ? "counts" : "probabilities"];
  if (!rows.is_array() || static_cast<int>(rows.size()) != staged.row_count(*id)) {
    return file_error(file,
                      "node '" + name + "' has " +
                          std::to_string(rows.is_array() ? rows.size() : 0) + " rows, expected " +
                          std::to_string(staged.row_count(*id)),
                      name);
  }
  std::vector<double> flat;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const json& row = rows[r];
    if (!row.is_array() || row.size() != node.values.size()) {
      return file_error(file,
                        "node '" + name + "', row " + std::to_string(r) + " does not have " +
                            std::to_string(node.values.size()) + " numbers",
                        name, static_cast<int>(r));
    }
    for (const json& x : row) {
      if (!x.is_number())
        return file_error(file,
                          "node '" + name + "', row " + std::to_string(r) + " has a non-number",
                          name, static_cast<int>(r));
      flat.push_back(x.get<double>());
    }
  }
  Status s = counts ? staged.set_counts(*id, std::move(flat))
                    : staged.set_probabilities(*id, std::move(flat), 1e-5);
  if (!s) {
    Error e = s.error();
    e.file = std::string(file);
    return e;
  }
  return ok_status();
}

}  // namespace

std::string model_to_json(const Network& net) {
  json nodes = json::array();
  for (NodeId id = 0; id < net.size(); ++id) {
    const Node& n = net.node(id);
    std::vector<std::string> parents;
    for (NodeId p : n.parents) parents.push_back(net.node(p).name);
    json entry = {{"name", n.name}, {"values", n.values}, {"parents", parents}};
    entry[n.kind == TableKind::counts ? "counts" : "probabilities"] = rows_of(net, id);
    nodes.push_back(std::move(entry));
  }
  json doc = {{"format", "coplan-bn-model"},
              {"version", kModelFormatVersion},
              {"network", net.name()},
              {"nodes", nodes}};
  return doc.dump(1) + "\n";
}

Status save_model(const Network& net, const std::string& path) {
  // The writer's message names the path (and a symbolic link's target) itself.
  std::string error = write_file_atomic(path, model_to_json(net));
  if (!error.empty()) return make_error(std::move(error));
  return ok_status();
}

Status overlay_model(Network& net, std::string_view text, std::string_view file) {
  if (json_nul_offset(text) != std::string_view::npos) return file_error(file, json_nul_message());
  json doc = json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded())
    return file_error(file, "not valid JSON (the file is corrupt or truncated)");
  if (!doc.is_object() || doc.value("format", "") != "coplan-bn-model") {
    return file_error(file, "not a model file (\"format\" must be \"coplan-bn-model\")");
  }
  if (!doc.contains("version") || doc["version"] != kModelFormatVersion) {
    return file_error(file, "unsupported model file version (expected " +
                                std::to_string(kModelFormatVersion) + ")");
  }
  if (!doc.contains("network") || doc["network"] != net.name()) {
    return file_error(file, "the model file is for network " +
                                (doc.contains("network") ? doc["network"].dump() : "?") +
                                ", not '" + net.name() + "'");
  }
  if (!doc.contains("nodes") || !doc["nodes"].is_array())
    return file_error(file, "\"nodes\" must be an array");
  Network staged = net;
  for (const json& entry : doc["nodes"]) {
    if (auto s = apply_node(staged, entry, file); !s) return s;
  }
  if (auto s = staged.validate(); !s) return file_error(file, s.error().message);
  net = std::move(staged);
  return ok_status();
}

Status load_model(Network& net, const std::string& path) {
  FileReadError failure;
  auto text = read_regular_file(path, kDefaultMaxFileBytes, failure);
  if (!text) return file_error(path, "cannot open file: " + read_error_reason(failure));
  return overlay_model(net, *text, path);
}

Result<Network> network_from_model(std::string_view text, std::string_view file) {
  if (json_nul_offset(text) != std::string_view::npos) return file_error(file, json_nul_message());
  json doc = json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded())
    return file_error(file, "not valid JSON (the file is corrupt or truncated)");
  if (!doc.is_object() || !doc.contains("nodes") || !doc["nodes"].is_array() ||
      !doc.contains("network") || !doc["network"].is_string()) {
    return file_error(file, "not a model file (needs \"network\" and \"nodes\")");
  }
  Network net(doc["network"].get<std::string>());
  try {
    for (const json& n : doc["nodes"]) {
      auto id = net.add_node(n.at("name").get<std::string>(),
                             n.at("values").get<std::vector<std::string>>());
      if (!id) return file_error(file, id.error().message, id.error().node);
    }
    for (const json& n : doc["nodes"]) {
      auto parents = n.value("parents", std::vector<std::string>{});
      auto s = net.set_parents(*net.find(n.at("name").get<std::string>()), parents);
      if (!s) return file_error(file, s.error().message, s.error().node);
    }
  } catch (const std::exception& e) {
    return file_error(file, std::string("bad model file: ") + e.what());
  }
  if (auto s = overlay_model(net, text, file); !s) return s.error();
  return net;
}

Result<Network> load_network_from_model(const std::string& path) {
  FileReadError failure;
  auto text = read_regular_file(path, kDefaultMaxFileBytes, failure);
  if (!text) return file_error(path, "cannot open file: " + read_error_reason(failure));
  return network_from_model(*text, path);
}

}  // namespace coplan::bn
