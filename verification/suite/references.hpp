#pragma once
// Where a check's expected value comes from: an analytical function of the case (tag A), or a
// value in reference_data/ with its source and tag (P, V, S, D, U). Nothing else.

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "verification/run/json_io.hpp"

namespace ibdem {

struct ReferenceValue {
  double value = 0.0;
  std::string source;  // short citation, for the report table
  std::string tag;     // A, P, V, S, D, U (REFERENCES.md)
};

// An analytical reference: a function of the resolved case document.
using AnalyticFunction = std::function<double(const json& case_doc)>;
const std::map<std::string, std::pair<AnalyticFunction, std::string>>& analytic_registry();

class ReferenceStore {
 public:
  explicit ReferenceStore(std::filesystem::path dir) : dir_(std::move(dir)) {}
  // spec: {"analytic": NAME} or {"data": FILE, "key": "a/b/c"}; "{label}" in key is replaced by
  // the run label. Throws InputError when the reference does not exist.
  ReferenceValue resolve(const json& spec, const json& case_doc, const std::string& run_label);
  // The provenance block of a data file, for the report.
  const json& file(const std::string& name);
  // The entry at `key` ("a/b/c", "{label}" not replaced) below the "values" of data file `name`;
  // throws InputError naming the file and the key when there is none.
  const json& at(const std::string& name, const std::string& key);

 private:
  std::filesystem::path dir_;
  std::map<std::string, json> cache_;
};

}  // namespace ibdem
