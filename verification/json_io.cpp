#include "verification/json_io.hpp"

#include <unistd.h>

#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "verification/errors.hpp"

namespace ibdem {

namespace {

// nlohmann::json keeps the last of duplicate keys silently; a case with two "tau" is a mistake
// that must be named, so the parser callback tracks the keys of every open object.
class DuplicateKeyGuard {
 public:
  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        stack_.emplace_back();
        break;
      case json::parse_event_t::object_end:
        if (!stack_.empty()) stack_.pop_back();
        break;
      case json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        if (!stack_.empty() && !stack_.back().insert(key).second) duplicate = key;
        break;
      }
      default:
        break;
    }
    (void)depth;
    return true;
  }
  std::string duplicate;

 private:
  std::vector<std::set<std::string>> stack_;
};

}  // namespace

json parse_json_strict(const std::string& text, const std::string& what) {
  DuplicateKeyGuard guard;
  json j;
  try {
    j = json::parse(text, [&guard](int d, json::parse_event_t e, json& p) { return guard(d, e, p); });
  } catch (const json::parse_error& e) {
    std::string msg = e.what();
    const auto pos = msg.find("parse error");
    throw InputError(what, "malformed JSON (" + (pos == std::string::npos ? msg : msg.substr(pos)) + ")");
  }
  if (!guard.duplicate.empty())
    throw InputError(what, "duplicate key \"" + guard.duplicate + "\" (each key may appear once)");
  return j;
}

json read_json_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), "no such file");
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_json_strict(ss.str(), path.string());
}

namespace {
std::vector<std::string> split_path(const std::string& dotted) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : dotted) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.size() < 10 && s.find_first_not_of("0123456789") == std::string::npos;
}
}  // namespace

const json* find_path(const json& j, const std::string& dotted) {
  const json* cur = &j;
  for (const auto& part : split_path(dotted)) {
    if (cur->is_object()) {
      auto it = cur->find(part);
      if (it == cur->end()) return nullptr;
      cur = &*it;
    } else if (cur->is_array() && is_index(part)) {
      const std::size_t i = std::stoul(part);
      if (i >= cur->size()) return nullptr;
      cur = &(*cur)[i];
    } else {
      return nullptr;
    }
  }
  return cur;
}

void set_path(json& j, const std::string& dotted, const json& value) {
  json* cur = &j;
  const auto parts = split_path(dotted);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const auto& part = parts[k];
    const bool last = k + 1 == parts.size();
    if (cur->is_object()) {
      auto it = cur->find(part);
      if (it == cur->end()) {
        // A missing leaf of an existing section may be one of the optional keys; the case
        // validator decides whether it is known. A missing section is always an error.
        if (!last) throw InputError(dotted, "no such key in the case (\"" + part + "\" is missing)");
        (*cur)[part] = value;
        return;
      }
      cur = &*it;
    } else if (cur->is_array() && is_index(part)) {
      const std::size_t i = std::stoul(part);
      if (i >= cur->size())
        throw InputError(dotted, "index " + part + " out of range (0 to " +
                                     std::to_string(cur->size()) + " exclusive)");
      cur = &(*cur)[i];
    } else {
      throw InputError(dotted, "no such key in the case (\"" + part + "\" is not inside an object or array)");
    }
  }
  *cur = value;
}

void apply_override(json& j, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set", "expected KEY=VALUE, got \"" + assignment + "\"");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  json value;
  try {
    value = parse_json_strict(text, key);
  } catch (const InputError&) {
    value = text;  // a bare word such as run.kernel=peskin4 is a string
  }
  set_path(j, key, value);
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::create_directories(dir);
  const fs::path tmp = dir / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << content;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace ibdem
