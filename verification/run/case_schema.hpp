#pragma once
// The case format as one table: every key a case file may hold, its type, its allowed range or
// names, its default and what it means. parse_case (case.cpp) takes its key lists, ranges and
// names from this table, `--set` checks its keys against it, and the JSON Schema of the format
// (verification/cases/case.schema.json, `ibdem schema`) is generated from it, so the three
// cannot disagree. Elements of the particle array are written "particles.*.KEY".

#include <cmath>
#include <string>
#include <vector>

#include "verification/run/json_io.hpp"

namespace ibdem {

// An interval of numbers; infinite ends are open ends.
struct KeyRange {
  double lo = -INFINITY;
  double hi = INFINITY;
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double v) const;
  std::string describe() const;  // "> 0", "[0, 1]", "any finite number", ...
};

enum class KeyKind {
  object,          // a block of keys (domain, fluid, ...)
  object_array,    // particles: an array of objects
  number,          // a finite number in `range`
  integer,         // a whole number in `range`
  boolean,
  string,          // free text (`pattern` if not empty)
  enumeration,     // one of `names`
  vec2,            // [x, y], finite numbers
  vector,          // [x, y] or, in a box (domain.dimension 3), [x, y, z]
  number_array,    // numbers in `range`
  enum_array,      // names from `names`
  name_or_number,  // one of `names` or a number in `range`
  name_or_list,    // one of `names`, or an array of distinct names from `names` less "none"
};

struct CaseKey {
  std::string path;  // dotted; "*" for the index of a particle
  KeyKind kind = KeyKind::number;
  std::string description;
  KeyRange range;                  // number, integer, number_array, name_or_number
  std::vector<std::string> names;  // enumeration, enum_array, name_or_number, name_or_list
  bool required = false;           // always required where its block is present
  bool nullable = false;           // null is accepted and means the default
  json default_value;              // null: none stated
  std::string pattern;             // string: an ECMAScript regular expression
};

// Every key of the case format, parents before their children.
const std::vector<CaseKey>& case_keys();

// The key at a schema path ("particles.*.density"), or nullptr.
const CaseKey* find_case_key(const std::string& schema_path);
// The schema path of a dotted key of a document: every all-digit component becomes "*".
std::string schema_path_of(const std::string& dotted);
// The names of the keys directly inside the block at `schema_path` ("" : the top level).
std::vector<std::string> child_keys(const std::string& schema_path);

// The valid key closest to `dotted` (edit distance over the dotted keys, the particle index of
// `dotted` put back in), or "" if none is reasonably close.
std::string closest_case_key(const std::string& dotted);
// "; did you mean K?" for the closest key, or "".
std::string did_you_mean(const std::string& dotted);

// Sets `value` at a dotted key of a case document (a --set override or a benchmark's "set").
// The key must be in the format: else InputError(key, "unknown key ... did you mean ...?").
// Blocks on the way that are absent (or null) are created, so that ib.retraction=0.3 on a case
// without "ib" means what the whole block would; a particle must already exist (particles.2.x
// needs three particles; the whole array can be set as "particles"); an element of an array
// value (fluid.body_force.0) must exist.
void set_case_value(json& doc, const std::string& dotted, const json& value);
// Parses "KEY=VALUE" as apply_override does (VALUE as JSON, or a bare word as a string) and
// applies it with set_case_value.
void apply_case_override(json& doc, const std::string& assignment);

// The JSON Schema (draft 2020-12) of the case format, as committed in
// verification/cases/case.schema.json (two-space indent, keys in the table's order, newline).
std::string case_schema_text();
json case_schema();

// Checks `doc` against a schema using only the keywords case_schema() generates (type, enum,
// properties, additionalProperties, required, items, minItems, maxItems, uniqueItems, minimum,
// maximum, exclusiveMinimum, exclusiveMaximum, anyOf, pattern, minLength and the annotations
// $schema, $id, title, description, default). Returns one message per violation ("KEY: ...");
// empty if the document is valid. A keyword outside that subset is std::invalid_argument.
std::vector<std::string> schema_violations(const json& schema, const json& doc);

}  // namespace ibdem
