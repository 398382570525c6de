// The JSON Schema of the case format, generated from the table of case_schema.cpp, and a checker
// of documents against the subset of JSON Schema that the generator writes.

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>
#include <stdexcept>

#include "verification/run/case_schema.hpp"

namespace ibdem {

namespace {

using ojson = nlohmann::ordered_json;

ojson type_of(const char* type, bool nullable) { return nullable ? ojson::array({type, "null"}) : ojson(type); }

ojson bound(double v, bool integral) {
  return integral ? ojson(static_cast<long long>(v)) : ojson(v);
}

void add_range(ojson& s, const KeyRange& r, bool integral = false) {
  if (!std::isinf(r.lo)) s[r.lo_open ? "exclusiveMinimum" : "minimum"] = bound(r.lo, integral);
  if (!std::isinf(r.hi)) s[r.hi_open ? "exclusiveMaximum" : "maximum"] = bound(r.hi, integral);
}

ojson names_schema(const std::vector<std::string>& names) {
  return ojson{{"type", "string"}, {"enum", names}};
}

ojson number_schema(const KeyRange& r, bool nullable = false) {
  ojson s{{"type", type_of("number", nullable)}};
  add_range(s, r);
  return s;
}

ojson object_schema(const std::string& path, bool nullable);

ojson value_schema(const CaseKey& k) {
  ojson s{{"description", k.description}};
  switch (k.kind) {
    case KeyKind::object: {
      const ojson o = object_schema(k.path, k.nullable);
      for (const auto& [key, v] : o.items()) s[key] = v;
      break;
    }
    case KeyKind::object_array:
      s["type"] = "array";
      s["items"] = object_schema(k.path + ".*", false);
      break;
    case KeyKind::number: {
      const ojson n = number_schema(k.range, k.nullable);
      for (const auto& [key, v] : n.items()) s[key] = v;
      break;
    }
    case KeyKind::integer:
      s["type"] = "integer";
      add_range(s, k.range, true);
      break;
    case KeyKind::boolean: s["type"] = "boolean"; break;
    case KeyKind::string:
      s["type"] = "string";
      if (!k.pattern.empty()) s["pattern"] = k.pattern;
      break;
    case KeyKind::enumeration:
      s["type"] = "string";
      s["enum"] = k.names;
      break;
    case KeyKind::vec2:
    case KeyKind::vector:  // [x, y], or [x, y, z] in a box
      s["type"] = "array";
      s["items"] = {{"type", "number"}};
      s["minItems"] = 2;
      s["maxItems"] = k.kind == KeyKind::vector ? 3 : 2;
      break;
    case KeyKind::number_array:
      s["type"] = "array";
      s["items"] = number_schema(k.range);
      break;
    case KeyKind::enum_array:
      s["type"] = "array";
      s["items"] = names_schema(k.names);
      break;
    case KeyKind::name_or_number:
      s["anyOf"] = ojson::array({names_schema(k.names), number_schema(k.range)});
      break;
    case KeyKind::name_or_list: {
      std::vector<std::string> list;
      for (const auto& n : k.names)
        if (n != "none") list.push_back(n);
      s["anyOf"] = ojson::array(
          {names_schema(k.names), {{"type", "array"}, {"items", names_schema(list)}, {"uniqueItems", true}}});
      break;
    }
  }
  if (!k.default_value.is_null()) s["default"] = ojson::parse(k.default_value.dump());
  return s;
}

// The block at `path` ("" : the case itself; "particles.*" : one particle).
ojson object_schema(const std::string& path, bool nullable) {
  ojson s{{"type", type_of("object", nullable)}};
  ojson props = ojson::object();
  ojson required = ojson::array();
  for (const auto& name : child_keys(path)) {
    const CaseKey& k = *find_case_key(path.empty() ? name : path + "." + name);
    props[name] = value_schema(k);
    if (k.required) required.push_back(name);
  }
  s["properties"] = props;
  s["additionalProperties"] = false;
  if (!required.empty()) s["required"] = required;
  return s;
}

std::string join(const std::string& at, const std::string& key) { return at.empty() ? key : at + "." + key; }
std::string where(const std::string& at) { return at.empty() ? "case" : at; }

bool has_type(const json& v, const std::string& t) {
  if (t == "object") return v.is_object();
  if (t == "array") return v.is_array();
  if (t == "string") return v.is_string();
  if (t == "boolean") return v.is_boolean();
  if (t == "null") return v.is_null();
  if (t == "number") return v.is_number();
  if (t == "integer") return v.is_number() && std::floor(v.get<double>()) == v.get<double>();
  throw std::invalid_argument("schema: unsupported type \"" + t + "\"");
}

void check(const json& s, const json& v, const std::string& at, std::vector<std::string>& out);

void check_number(const json& s, double x, const std::string& at, std::vector<std::string>& out) {
  if (s.contains("minimum") && !(x >= s["minimum"].get<double>())) out.push_back(where(at) + ": below minimum");
  if (s.contains("maximum") && !(x <= s["maximum"].get<double>())) out.push_back(where(at) + ": above maximum");
  if (s.contains("exclusiveMinimum") && !(x > s["exclusiveMinimum"].get<double>()))
    out.push_back(where(at) + ": not above exclusiveMinimum");
  if (s.contains("exclusiveMaximum") && !(x < s["exclusiveMaximum"].get<double>()))
    out.push_back(where(at) + ": not below exclusiveMaximum");
}

void check_array(const json& s, const json& v, const std::string& at, std::vector<std::string>& out) {
  if (s.contains("minItems") && v.size() < s["minItems"].get<std::size_t>()) out.push_back(where(at) + ": too few items");
  if (s.contains("maxItems") && v.size() > s["maxItems"].get<std::size_t>()) out.push_back(where(at) + ": too many items");
  if (s.value("uniqueItems", false))
    for (std::size_t i = 0; i < v.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (v[i] == v[j]) out.push_back(join(at, std::to_string(i)) + ": repeats item " + std::to_string(j));
  if (s.contains("items"))
    for (std::size_t i = 0; i < v.size(); ++i) check(s["items"], v[i], join(at, std::to_string(i)), out);
}

void check_object(const json& s, const json& v, const std::string& at, std::vector<std::string>& out) {
  for (const auto& r : s.value("required", json::array()))
    if (!v.contains(r.get<std::string>())) out.push_back(join(at, r.get<std::string>()) + ": required");
  const json props = s.value("properties", json::object());
  for (const auto& [key, value] : v.items()) {
    if (props.contains(key)) check(props[key], value, join(at, key), out);
    else if (s.contains("additionalProperties") && s["additionalProperties"] == false)
      out.push_back(join(at, key) + ": not allowed (additionalProperties)");
  }
}

void check(const json& s, const json& v, const std::string& at, std::vector<std::string>& out) {
  static const std::set<std::string> known = {
      "$schema", "$id", "title", "description", "default", "type", "enum", "properties", "additionalProperties",
      "required", "items", "minItems", "maxItems", "uniqueItems", "minimum", "maximum", "exclusiveMinimum",
      "exclusiveMaximum", "anyOf", "pattern", "minLength"};
  for (const auto& [key, value] : s.items())
    if (!known.count(key)) throw std::invalid_argument("schema: unsupported keyword \"" + key + "\"");
  if (s.contains("anyOf")) {
    bool any = false;
    for (const auto& branch : s["anyOf"]) {
      std::vector<std::string> errors;
      check(branch, v, at, errors);
      any = any || errors.empty();
    }
    if (!any) out.push_back(where(at) + ": matches none of anyOf");
  }
  if (s.contains("type")) {
    const json types = s["type"].is_array() ? s["type"] : json::array({s["type"]});
    bool ok = false;
    for (const auto& t : types) ok = ok || has_type(v, t.get<std::string>());
    if (!ok) {
      out.push_back(where(at) + ": must be of type " + s["type"].dump());
      return;
    }
  }
  if (s.contains("enum") && std::find(s["enum"].begin(), s["enum"].end(), v) == s["enum"].end())
    out.push_back(where(at) + ": not one of " + s["enum"].dump());
  if (v.is_string()) {
    const auto str = v.get<std::string>();
    if (s.contains("minLength") && str.size() < s["minLength"].get<std::size_t>()) out.push_back(where(at) + ": too short");
    if (s.contains("pattern") && !std::regex_search(str, std::regex(s["pattern"].get<std::string>())))
      out.push_back(where(at) + ": does not match " + s["pattern"].get<std::string>());
  }
  if (v.is_number()) check_number(s, v.get<double>(), at, out);
  if (v.is_array()) check_array(s, v, at, out);
  if (v.is_object()) check_object(s, v, at, out);
}

}  // namespace

std::string case_schema_text() {
  ojson s;
  s["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  s["title"] = "ibdem case";
  s["description"] =
      "A case of ibdem (README.md, Case format), in the case's own physical units. Generated from the "
      "loader's table of keys (verification/run/case_schema.cpp) by `ibdem schema`; the loader also checks "
      "what a schema cannot (conditional keys, positions inside the domain, overlaps).";
  const ojson root = object_schema("", false);
  for (const auto& [key, v] : root.items()) s[key] = v;
  return s.dump(2) + "\n";
}

json case_schema() { return json::parse(case_schema_text()); }

std::vector<std::string> schema_violations(const json& schema, const json& doc) {
  std::vector<std::string> out;
  check(schema, doc, "", out);
  return out;
}

}  // namespace ibdem
