#include "runtime/bn/loader.hpp"

#include <filesystem>
#include <map>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/uai.hpp"

namespace coplan::bn {

namespace {

Result<Network> load_bif(const std::string& path, const std::string& name,
                         std::vector<std::string>& warnings) {
  auto net = read_bif_file(path, &warnings);
  if (net && !name.empty() && net->name() != name) {
    Error e = make_error("no network '" + name + "' here (the file defines '" + net->name() + "')");
    e.file = path;
    return e;
  }
  return net;
}

Result<Network> load_uai(const std::string& path, const std::string& name,
                         std::vector<std::string>& warnings) {
  auto net = read_uai_file(path, &warnings);
  if (net && !name.empty()) {
    Error e = make_error("--bn " + name + ": a UAI file holds one unnamed network");
    e.file = path;
    return e;
  }
  return net;
}

Result<Network> task_files_not_supported(const std::string& path, const std::string&,
                                         std::vector<std::string>&) {
  Error e = make_error("task-file networks are not supported yet");
  e.file = path;
  return e;
}

std::map<std::string, NetworkLoader>& loaders() {
  static std::map<std::string, NetworkLoader> table = {
      {".bif", load_bif}, {".uai", load_uai}, {".task", task_files_not_supported}};
  return table;
}

}  // namespace

void register_network_loader(const std::string& extension, NetworkLoader loader) {
  loaders()[extension] = loader;
}

Result<Network> load_network(const std::string& path, const std::string& name,
                             std::vector<std::string>& warnings) {
  const std::string ext = std::filesystem::path(path).extension().string();
  auto it = loaders().find(ext);
  if (it == loaders().end()) {
    std::string known;
    for (const auto& [extension, loader] : loaders())
      known += (known.empty() ? "" : ", ") + extension;
    Error e = make_error((ext.empty() ? std::string("a network file needs an extension")
                                      : "unknown network file type '" + ext + "'") +
                         " (known: " + known + "); give a file ending in one of them");
    e.file = path;
    return e;
  }
  return it->second(path, name, warnings);
}

}  // namespace coplan::bn
