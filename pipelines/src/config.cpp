// Config files and presets. A config is a flat table; each key is a long CLI option name, so the
// CLI applies a file by turning it into "--key=value" tokens placed before the real arguments
// (the command line is parsed last and wins).
#include "labelmesh/pipelines/config.h"

#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <toml++/toml.h>

namespace labelmesh::pipelines {

namespace fs = std::filesystem;

namespace {

Status bad(const std::string& path, const std::string& what) {
  return InvalidArgument(path + ": " + what);
}

// Shortest text that reads back as the same double ("0.2", not "0.20000000000000001").
std::string number_text(double d) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, d);
  return std::string(buf, r.ptr);
}

StatusOr<std::vector<Setting>> from_json(const std::string& path, const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return bad(path, std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object()) return bad(path, "the top level must be an object of option names");
  std::vector<Setting> out;
  auto scalar = [&](const std::string& key, const nlohmann::json& v) -> Status {
    if (v.is_string()) {
      out.emplace_back(key, v.get<std::string>());
    } else if (v.is_boolean()) {
      out.emplace_back(key, v.get<bool>() ? "true" : "false");
    } else if (v.is_number_integer()) {
      out.emplace_back(key, std::to_string(v.get<long long>()));
    } else if (v.is_number()) {
      out.emplace_back(key, number_text(v.get<double>()));
    } else {
      return bad(path, "option '" + key + "' must be a string, number or boolean");
    }
    return Status::Ok();
  };
  for (const auto& [key, v] : j.items()) {
    if (v.is_array()) {
      for (const auto& e : v) LABELMESH_RETURN_IF_ERROR(scalar(key, e));
    } else {
      LABELMESH_RETURN_IF_ERROR(scalar(key, v));
    }
  }
  return out;
}

StatusOr<std::vector<Setting>> from_toml(const std::string& path, const std::string& text) {
  toml::table t;
  try {
    t = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << "invalid TOML at line " << e.source().begin.line << ": " << e.description();
    return bad(path, m.str());
  }
  std::vector<Setting> out;
  Status error;
  auto scalar = [&](const std::string& key, const toml::node& v) -> bool {
    if (auto s = v.as_string()) {
      out.emplace_back(key, s->get());
    } else if (auto b = v.as_boolean()) {
      out.emplace_back(key, b->get() ? "true" : "false");
    } else if (auto i = v.as_integer()) {
      out.emplace_back(key, std::to_string(i->get()));
    } else if (auto f = v.as_floating_point()) {
      out.emplace_back(key, number_text(f->get()));
    } else {
      error = bad(path, "option '" + key + "' must be a string, number or boolean");
      return false;
    }
    return true;
  };
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (auto arr = v.as_array()) {
      for (const auto& e : *arr)
        if (!scalar(key, e)) return error;
    } else if (v.is_table()) {
      return bad(path, "option '" + key + "' is a table; use flat 'option = value' lines");
    } else if (!scalar(key, v)) {
      return error;
    }
  }
  return out;
}

}  // namespace

StatusOr<std::vector<Setting>> read_config_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return bad(path, "cannot open the config file");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".json") return from_json(path, text);
  if (ext == ".toml") return from_toml(path, text);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') return from_json(path, text);
  return from_toml(path, text);
}

std::vector<std::string> preset_dirs(const std::string& executable_path) {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("LABELMESH_PRESET_DIR")) dirs.emplace_back(env);
#ifdef LABELMESH_PRESET_DIR
  dirs.emplace_back(LABELMESH_PRESET_DIR);
#endif
  std::error_code ec;
  const fs::path exe = fs::weakly_canonical(fs::path(executable_path), ec);
  if (!ec) dirs.push_back((exe.parent_path().parent_path() / "share" / "labelmesh" / "presets").string());
  return dirs;
}

StatusOr<std::string> find_preset(const std::string& name, const std::string& executable_path) {
  std::string available;
  for (const auto& d : preset_dirs(executable_path)) {
    for (const char* ext : {".toml", ".json"}) {
      const fs::path p = fs::path(d) / (name + ext);
      std::error_code ec;
      if (fs::is_regular_file(p, ec)) return p.string();
    }
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const auto ext = e.path().extension();
      if (ext == ".toml" || ext == ".json") available += (available.empty() ? "" : ", ") + e.path().stem().string();
    }
  }
  return InvalidArgument("unknown preset '" + name + "'" +
                         (available.empty() ? "" : " (available: " + available + ")"));
}

std::vector<std::string> settings_to_args(const std::vector<Setting>& settings) {
  std::vector<std::string> args;
  for (const auto& [key, value] : settings) {
    if (value == "true") {
      args.push_back("--" + key);
    } else if (value == "false") {
      // "--no-x = false" means "--x"; "--x = false" means "--no-x".
      if (key.rfind("no-", 0) == 0) {
        args.push_back("--" + key.substr(3));
      } else {
        args.push_back("--no-" + key);
      }
    } else {
      args.push_back("--" + key + "=" + value);
    }
  }
  return args;
}

}  // namespace labelmesh::pipelines
