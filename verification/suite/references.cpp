#include "verification/suite/references.hpp"

#include "verification/run/errors.hpp"

namespace ibdem {

namespace {
std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size())
    s.replace(pos, from.size(), to);
  return s;
}
}  // namespace

const json& ReferenceStore::file(const std::string& name) {
  auto it = cache_.find(name);
  if (it == cache_.end()) it = cache_.emplace(name, read_json_file(dir_ / name)).first;
  return it->second;
}

const json& ReferenceStore::at(const std::string& name, const std::string& key) {
  const json* cur = &file(name).at("values");
  std::size_t start = 0;
  while (true) {
    const auto slash = key.find('/', start);
    const std::string part = key.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (!cur->is_object() || !cur->contains(part))
      throw InputError("reference_data/" + name, "has no value at \"" + key + "\"");
    cur = &(*cur)[part];
    if (slash == std::string::npos) return *cur;
    start = slash + 1;
  }
}

ReferenceValue ReferenceStore::resolve(const json& spec, const json& case_doc, const std::string& run_label) {
  if (spec.contains("analytic")) {
    const auto name = spec["analytic"].get<std::string>();
    const auto& reg = analytic_registry();
    auto it = reg.find(name);
    if (it == reg.end()) throw InputError("reference.analytic", "unknown analytical function \"" + name + "\"");
    return {it->second.first(case_doc), it->second.second, "A"};
  }
  if (spec.contains("data")) {
    const auto name = spec["data"].get<std::string>();
    const json& f = file(name);
    const std::string key = replace_all(spec.at("key").get<std::string>(), "{label}", run_label);
    const json* cur = &at(name, key);
    if (!cur->is_number()) throw InputError("reference_data/" + name, "\"" + key + "\" is not a number");
    return {cur->get<double>(), f.at("source").value("short", name), f.at("tag").get<std::string>()};
  }
  throw InputError("reference", "must name \"analytic\" or \"data\"");
}

}  // namespace ibdem
