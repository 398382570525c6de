// The case format's one table (verification/run/case_schema.cpp) against everything built on it:
// the committed JSON Schema is its output, every shipped case and every benchmark run validates
// against it, parse_case refuses exactly where the table says, --set reaches every key of it,
// unknown keys get the closest valid one suggested, and run.analysis takes a name or a list.

#include <gtest/gtest.h>

#include "tests/verification/input_error.hpp"
#include <unistd.h>

#include <algorithm>
#include <functional>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "verification/run/case.hpp"
#include "verification/run/case_schema.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/json_io.hpp"
#include "verification/suite/suite.hpp"

namespace ibdem {
namespace {

namespace fs = std::filesystem;
using test::expect_input_error;

const fs::path kSource = IBDEM_SOURCE_DIR;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fluid case with particles in which every block of the format is present (TRT, an inlet
// block, contact, ib), and a dry one; together they hold every key the table knows.
json wet() {
  return json::parse(R"({
    "name": "schema_wet", "description": "every block",
    "domain": { "width": 1.0, "height": 2.0, "cells_across_width": 20, "periodic": [],
                "boundaries": { "left": "wall", "right": "wall", "bottom": "wall", "top": "wall" } },
    "fluid": { "density": 1.0, "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0, 0], "initial": "rest",
               "initial_amplitude": 0, "collision": "fused", "relaxation": "trt", "magic": 0.1875,
               "inlet": { "type": "uniform", "max_velocity": 1.0, "ramp_time": 0 }, "outlet_density": 1.0 },
    "gravity": [0, -9.81],
    "particles": [ { "diameter": 0.2, "density": 1.5, "position": [0.5, 1.0], "velocity": [0, 0],
                     "angular_velocity": 0, "markers": 40, "fixed": false, "prescribed": false } ],
    "contact": { "delta_max_over_radius": 0.003, "restitution": 0.9, "friction": 0.1, "impact_velocity": "auto",
                 "tangential_stiffness_ratio": 1.0, "tangential_damping": 0.0, "lubrication": false },
    "run": { "end_time": 0.5, "output_interval": 0.1, "steps_per_contact": 100, "mach_limit": 0.3,
             "analysis": "none", "field_output": [0.5], "steady_tolerance": 0.01, "checkpoint_interval": 0 },
    "ib": { "kernel": "peskin4", "iterations": 1, "walls": "renormalise", "retraction": "calibrated" }
  })");
}

// A box (domain.dimension 3) with the keys only a box has.
json box() {
  return json::parse(R"({
    "name": "schema_box",
    "domain": { "dimension": 3, "width": 1.0, "height": 1.0, "depth": 0.25, "cells_across_width": 8,
                "periodic": ["x"], "boundaries": { "back": "wall", "front": "wall" } },
    "fluid": { "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.0, 0.0, 0.1] },
    "run": { "end_time": 1.0, "analysis": "duct_poiseuille", "decomposition": [1, 2, 1], "ranks": 2, "halo_overlap": false }
  })");
}

json dry() {
  return json::parse(R"({
    "name": "schema_dry", "domain": { "width": 10.0, "height": 10.0 }, "fluid": null,
    "particles": [ { "diameter": 1.0, "mass": 1.0, "position": [5.0, 5.0] } ],
    "run": { "end_time": 1.0, "dt": 0.01 } })");
}

// The dotted key of a table entry in the documents above (particle 0).
std::string doc_key(const CaseKey& k) {
  std::string s = k.path;
  const auto star = s.find('*');
  if (star != std::string::npos) s.replace(star, 1, "0");
  return s;
}

std::string pointer_of(std::string dotted) {
  for (auto& ch : dotted)
    if (ch == '.') ch = '/';
  return dotted;
}

// The base document that holds a key (dry-only keys in the dry case).
json base_for(const std::string& key) {
  if (key == "domain.depth" || key == "domain.boundaries.back" || key == "domain.boundaries.front") return box();
  return key == "run.dt" || key == "particles.0.mass" ? dry() : wet();
}

TEST(CaseSchema, TheCommittedSchemaIsTheGeneratedOne) {
  const std::string committed = read_text(kSource / "verification" / "cases" / "case.schema.json");
  EXPECT_EQ(committed, case_schema_text())
      << "regenerate: build/verification/ibdem schema > verification/cases/case.schema.json";
  const json s = case_schema();
  EXPECT_EQ(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(s["additionalProperties"], false);
}

TEST(CaseSchema, TheFullDocumentsUseEveryKeyOfTheTable) {
  std::set<std::string> used;
  for (const json& d : {wet(), dry(), box()}) {
    const json flat = d.flatten();
    for (const auto& [path, v] : flat.items()) {
      (void)v;
      // The key and every key enclosing it.
      std::string dotted = path.substr(1);
      for (auto& ch : dotted)
        if (ch == '/') ch = '.';
      for (std::size_t end = 0; end != std::string::npos;) {
        end = dotted.find('.', end + 1);
        const std::string k = schema_path_of(dotted.substr(0, end));
        if (find_case_key(k)) used.insert(k);
      }
    }
  }
  for (const auto& k : case_keys())
    if (k.path != "$schema") {
      EXPECT_TRUE(used.count(k.path)) << k.path << " is not in the test documents";
    }
  EXPECT_NO_THROW(parse_case(wet()));
  EXPECT_NO_THROW(parse_case(dry()));
  EXPECT_NO_THROW(parse_case(box()));
}

TEST(CaseSchema, ACaseMayNameItsSchemaForEditors) {
  json d = wet();
  d["$schema"] = "../verification/cases/case.schema.json";
  EXPECT_NO_THROW(parse_case(d));
  EXPECT_TRUE(schema_violations(case_schema(), d).empty());
  d["$schema"] = 1;
  expect_input_error([&] { parse_case(d); }, "$schema", "must be a string");
}

TEST(CaseSchema, EveryShippedCaseValidates) {
  const json schema = case_schema();
  int n = 0;
  for (const auto& e : fs::directory_iterator(kSource / "verification" / "cases")) {
    if (e.path().extension() != ".json" || e.path().filename() == "case.schema.json") continue;
    const json doc = read_json_file(e.path());
    const auto v = schema_violations(schema, doc);
    EXPECT_TRUE(v.empty()) << e.path() << ": " << (v.empty() ? "" : v.front());
    ++n;
  }
  EXPECT_GE(n, 10);
  for (const json& d : {wet(), dry()}) {
    const auto v = schema_violations(schema, d);
    EXPECT_TRUE(v.empty()) << (v.empty() ? "" : v.front());
  }
}

TEST(CaseSchema, EveryBenchmarkRunValidates) {
  const json schema = case_schema();
  int runs = 0;
  for (const char* label : {"verification", "acceptance"}) {
    SuiteOptions opt;
    opt.source_dir = kSource;
    opt.out_dir = fs::temp_directory_path() / "ibdem-schema-test-unused";
    opt.label = label;
    SuiteRuns suite(opt);
    for (const auto& e : suite.entries()) {
      EXPECT_NE(e.spec, nullptr) << e.benchmark << " [" << e.run->label << "]: " << e.run->error;
      const auto v = schema_violations(schema, e.run->case_doc);
      EXPECT_TRUE(v.empty()) << e.benchmark << " [" << e.run->label << "]: " << (v.empty() ? "" : v.front());
      ++runs;
    }
  }
  EXPECT_GT(runs, 50);
}

TEST(CaseSchema, TheCheckerFindsWhatTheLoaderRefuses) {
  const json schema = case_schema();
  auto violations = [&](const std::function<void(json&)>& edit) {
    json d = wet();
    edit(d);
    return schema_violations(schema, d);
  };
  EXPECT_FALSE(violations([](json& d) { d["fluid"]["viscosity"] = 0.1; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["fluid"]["tau"] = "0.8"; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["fluid"]["tau"] = 0.5; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["fluid"]["initial"] = "vortex"; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["domain"]["cells_across_width"] = 8.5; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["fluid"]["body_force"] = {1, 2, 3, 4}; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["run"].erase("end_time"); }).empty());
  EXPECT_FALSE(violations([](json& d) { d["run"]["analysis"] = {"dkt", "dkt"}; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["run"]["analysis"] = {"none"}; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["ib"]["retraction"] = 1.5; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["name"] = "../x"; }).empty());
  EXPECT_FALSE(violations([](json& d) { d["particles"][0]["fixed"] = 1; }).empty());
  EXPECT_TRUE(violations([](json& d) { d["run"]["analysis"] = {"poiseuille", "dkt"}; }).empty());
  EXPECT_TRUE(violations([](json& d) { d["contact"]["impact_velocity"] = 0.5; }).empty());
  EXPECT_TRUE(violations([](json& d) { d["fluid"]["inlet"] = nullptr; }).empty());
  // A keyword the checker does not implement is never silently passed.
  EXPECT_THROW(schema_violations(json{{"oneOf", json::array()}}, json::object()), std::invalid_argument);
}

// A value just outside a range, or nullptr if the range has no finite end.
json outside(const KeyRange& r) {
  if (!std::isinf(r.lo)) return r.lo_open ? r.lo : r.lo - 1.0;
  if (!std::isinf(r.hi)) return r.hi_open ? r.hi : r.hi + 1.0;
  return nullptr;
}

TEST(CaseSchema, TheLoaderRefusesWhereTheTableSays) {
  for (const auto& k : case_keys()) {
    const std::string key = doc_key(k);
    SCOPED_TRACE(key);
    json doc = base_for(key);
    const bool numeric = k.kind == KeyKind::number || k.kind == KeyKind::integer || k.kind == KeyKind::name_or_number;
    if (numeric && !outside(k.range).is_null()) {
      set_case_value(doc, key, outside(k.range));
      expect_input_error([&] { parse_case(doc); }, key, "allowed");
    }
    doc = base_for(key);
    if (k.kind == KeyKind::enumeration || k.kind == KeyKind::name_or_list) {
      set_case_value(doc, key, "no_such_name");
      expect_input_error([&] { parse_case(doc); }, key, "allowed");
    }
    doc = base_for(key);
    if (k.kind == KeyKind::boolean || k.kind == KeyKind::vec2 || k.kind == KeyKind::object) {
      set_case_value(doc, key, "a string");
      expect_input_error([&] { parse_case(doc); }, key, "must be");
    }
    doc = base_for(key);
    if (k.required) {
      const auto dot = key.rfind('.');
      json& parent = dot == std::string::npos ? doc : doc[json::json_pointer("/" + pointer_of(key.substr(0, dot)))];
      parent.erase(key.substr(dot == std::string::npos ? 0 : dot + 1));
      expect_input_error([&] { parse_case(doc); }, key, "required");
    }
    // The stated default is accepted.
    doc = base_for(key);
    if (!k.default_value.is_null() && k.kind != KeyKind::object) {
      if (key == "fluid.relaxation") doc["fluid"].erase("magic");  // TRT's parameter
      set_case_value(doc, key, k.default_value);
      EXPECT_NO_THROW(parse_case(doc)) << key << " = " << k.default_value.dump();
    }
  }
}

TEST(CaseSchema, EveryBlockListsTheTablesKeysWhenAKeyIsUnknown) {
  for (const std::string block : {"domain", "domain.boundaries", "fluid", "fluid.inlet", "particles.0", "contact",
                                  "run", "ib"}) {
    json doc = wet();
    set_path(doc, block + ".zzz_unknown", 1);
    std::string allowed;
    std::vector<std::string> names = child_keys(schema_path_of(block));
    std::sort(names.begin(), names.end());
    for (const auto& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
    expect_input_error([&] { parse_case(doc); }, block + ".zzz_unknown", "unknown key (allowed: " + allowed + ")");
  }
}

TEST(CaseSchema, SuggestsTheClosestKeyOnlyWhenClose) {
  EXPECT_EQ(closest_case_key("ib.iteratons"), "ib.iterations");
  EXPECT_EQ(closest_case_key("ib.iteration"), "ib.iterations");
  EXPECT_EQ(closest_case_key("domian.width"), "domain.width");
  EXPECT_EQ(closest_case_key("fluidx.tau"), "fluid.tau");
  EXPECT_EQ(closest_case_key("particles.3.densty"), "particles.3.density");
  EXPECT_EQ(closest_case_key("tau"), "fluid.tau");  // the right name in the wrong block
  EXPECT_EQ(closest_case_key("run.kernel"), "ib.kernel");
  EXPECT_EQ(closest_case_key("xyz.abc"), "");
  EXPECT_EQ(closest_case_key("banana"), "");
  EXPECT_EQ(did_you_mean("ib.iteratons"), "; did you mean ib.iterations?");
  EXPECT_EQ(did_you_mean("completely.different.thing"), "");
}

TEST(CaseSchema, UnknownKeysInTheFileAndInSetNameTheClosestOne) {
  json d = wet();
  d["ib"]["iteratons"] = 2;
  expect_input_error([&] { parse_case(d); }, "ib.iteratons", "unknown key (allowed: ");
  expect_input_error([&] { parse_case(d); }, "ib.iteratons", "did you mean ib.iterations?");
  json e = json::parse(R"({"name": "x", "domain": {"width": 1, "height": 1}, "run": {"end_time": 1}})");
  const json before = e;
  expect_input_error([&] { apply_case_override(e, "ib.iteratons=2"); }, "ib.iteratons",
                     "unknown key, no such key in the case schema; did you mean ib.iterations?");
  expect_input_error([&] { apply_case_override(e, "fluidx.tau=0.8"); }, "fluidx.tau", "did you mean fluid.tau?");
  expect_input_error([&] { apply_case_override(e, "fluid.tau.x=1"); }, "fluid.tau.x", "no such key");
  expect_input_error([&] { apply_case_override(e, "fluid..tau=1"); }, "fluid..tau", "no such key");
  expect_input_error([&] { apply_case_override(e, "particles.0.density=1"); }, "particles.0.density",
                     "the case has no particles");
  expect_input_error([&] { apply_case_override(e, "fluid.tau"); }, "--set", "KEY=VALUE");
  expect_input_error([&] { apply_case_override(e, "ib.retraction=[0,"); }, "ib.retraction", "malformed JSON");
  EXPECT_EQ(e, before) << "a refused override changed the document";
}

TEST(CaseSchema, SetReachesKeysAbsentFromTheFile) {
  // ib.retraction on a case without "ib" means what the whole block would.
  json base = wet();
  base.erase("ib");
  json by_set = base;
  apply_case_override(by_set, "ib.retraction=0.3");
  json by_block = base;
  by_block["ib"] = {{"retraction", 0.3}};
  EXPECT_EQ(by_set, by_block);
  const CaseSpec c = parse_case(by_set);
  EXPECT_EQ(c.ib.retraction_mode, "given");
  EXPECT_DOUBLE_EQ(c.ib.retraction, 0.3);
  // Blocks inside blocks, and a key absent from an existing block.
  json d = wet();
  d["fluid"].erase("inlet");
  d.erase("contact");
  apply_case_override(d, "fluid.inlet.max_velocity=2");
  apply_case_override(d, "contact.friction=0.4");
  EXPECT_EQ(d["fluid"]["inlet"], json({{"max_velocity", 2}}));
  EXPECT_DOUBLE_EQ(parse_case(d).contact.friction, 0.4);
  // A dry case given a fluid key gets a fluid block, which then needs its required keys.
  json e = dry();
  apply_case_override(e, "fluid.tau=0.8");
  expect_input_error([&] { parse_case(e); }, "domain.cells_across_width", "is required with a fluid");
  apply_case_override(e, "domain.cells_across_width=10");
  expect_input_error([&] { parse_case(e); }, "fluid.kinematic_viscosity", "is required");
  // Particles: existing ones, or the array whole.
  json f = dry();
  apply_case_override(f, "particles.0.velocity=[1,0]");
  apply_case_override(f, "particles.0.position.1=4");
  EXPECT_EQ(f["particles"][0]["position"], json({5.0, 4}));
  expect_input_error([&] { apply_case_override(f, "particles.1.mass=2"); }, "particles.1.mass", "the case has 1 particle");
  apply_case_override(f, "particles=[{\"diameter\": 1, \"mass\": 2, \"position\": [3, 3]}]");
  EXPECT_EQ(parse_case(f).particles.at(0).mass.value(), 2.0);
  apply_case_override(f, "particles.0={\"diameter\": 1, \"mass\": 3, \"position\": [3, 3]}");
  EXPECT_EQ(parse_case(f).particles.at(0).mass.value(), 3.0);
  // An element of an array value must exist.
  expect_input_error([&] { apply_case_override(f, "gravity.0=1"); }, "gravity.0", "no such key");
  // Every key of the table can be set on a minimal case (the value then checked by parse_case).
  for (const auto& k : case_keys()) {
    if (k.path.find('*') != std::string::npos) continue;
    json m = json::parse(R"({"name": "x", "domain": {"width": 1, "height": 1}, "run": {"end_time": 1}})");
    EXPECT_NO_THROW(set_case_value(m, k.path, 1)) << k.path;
  }
}

TEST(CaseSchema, LoadCaseAppliesSchemaAwareOverrides) {
  const fs::path p = fs::temp_directory_path() / ("ibdem-schema-" + std::to_string(::getpid()) + ".json");
  json d = wet();
  d.erase("ib");
  std::ofstream(p) << d.dump();
  const CaseSpec c = load_case(p.string(), {"ib.iterations=3", "ib.kernel=roma3"});
  EXPECT_EQ(c.ib.iterations, 3);
  EXPECT_EQ(c.ib.kernel, "roma3");
  expect_input_error([&] { load_case(p.string(), {"ib.iteratons=3"}); }, "ib.iteratons", "did you mean ib.iterations?");
  fs::remove(p);
}

TEST(CaseSchema, AnalysisIsANameOrAList) {
  json d = wet();
  d["run"]["analysis"] = "none";
  EXPECT_TRUE(parse_case(d).analysis.empty());
  d["run"].erase("analysis");
  EXPECT_TRUE(parse_case(d).analysis.empty());
  d["run"]["analysis"] = json::array();
  EXPECT_TRUE(parse_case(d).analysis.empty());
  d["run"]["analysis"] = "poiseuille";
  CaseSpec c = parse_case(d);
  EXPECT_EQ(c.analysis, std::vector<std::string>{"poiseuille"});
  EXPECT_TRUE(c.has_analysis("poiseuille"));
  EXPECT_FALSE(c.has_analysis("dkt"));
  d["run"]["analysis"] = {"taylor_green", "poiseuille"};
  c = parse_case(d);
  EXPECT_EQ(c.analysis, (std::vector<std::string>{"taylor_green", "poiseuille"}));
  EXPECT_TRUE(c.has_analysis("poiseuille") && c.has_analysis("taylor_green"));
  d["run"]["analysis"] = {"poiseuille", "poiseuille"};
  expect_input_error([&] { parse_case(d); }, "run.analysis.1", "repeats \"poiseuille\"");
  d["run"]["analysis"] = {"poiseuille", "none"};
  expect_input_error([&] { parse_case(d); }, "run.analysis.1", "is \"none\", allowed: ");
  d["run"]["analysis"] = {"poiseuille", "magic"};
  expect_input_error([&] { parse_case(d); }, "run.analysis.1", "is \"magic\", allowed: ");
  d["run"]["analysis"] = 3;
  expect_input_error([&] { parse_case(d); }, "run.analysis", "must be a name or a list of names");
  d["run"]["analysis"] = {"cylinder_drag", "poiseuille"};
  expect_input_error([&] { parse_case(d); }, "run.analysis", "cannot be combined");
}

TEST(CaseSchema, ADryCaseNeedsNoLattice) {
  json d = dry();
  std::vector<std::string> warnings;
  CaseSpec c = parse_case(d, &warnings);
  EXPECT_TRUE(c.dry());
  EXPECT_EQ(c.domain.cells_across_width, 0);
  EXPECT_TRUE(warnings.empty());
  d["domain"]["cells_across_width"] = 100;
  c = parse_case(d, &warnings);
  EXPECT_EQ(c.domain.cells_across_width, 0);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("domain.cells_across_width is ignored without a fluid"), std::string::npos) << warnings[0];
  // Given, it is still checked like any key.
  d["domain"]["cells_across_width"] = 2;
  expect_input_error([&] { parse_case(d); }, "domain.cells_across_width", "an integer in [4, 100000]");
  // With a fluid it is required.
  json w = wet();
  w["domain"].erase("cells_across_width");
  expect_input_error([&] { parse_case(w); }, "domain.cells_across_width", "is required with a fluid");
}

TEST(CaseSchema, OnlySelectsByIdOrName) {
  const std::vector<json> all = load_benchmarks(kSource);
  EXPECT_EQ(selected_benchmarks(all, {"D1"}), std::vector<std::string>{"dkt"});
  EXPECT_EQ(selected_benchmarks(all, {"d1"}), std::vector<std::string>{"dkt"});
  EXPECT_EQ(selected_benchmarks(all, {"b1", "taylor_green", "poiseuille"}),
            (std::vector<std::string>{"poiseuille", "taylor_green"}));
  EXPECT_TRUE(selected_benchmarks(all, {}).empty());
  expect_input_error([&] { selected_benchmarks(all, {"Z9"}); }, "--only", "no benchmark with id or name \"Z9\" (ids: ");
  expect_input_error([&] { selected_benchmarks(all, {"Z9"}); }, "--only", "; names: ");
}

TEST(CaseSchema, TheListingHasEveryBenchmarkWithItsRunsAndWork) {
  SuiteOptions opt;
  opt.source_dir = kSource;
  const auto listing = list_benchmarks(opt);
  EXPECT_EQ(listing.size(), load_benchmarks(kSource).size());
  for (const auto& b : listing) {
    EXPECT_FALSE(b.id.empty()) << b.name;
    ASSERT_FALSE(b.labels.empty()) << b.name;
    EXPECT_EQ(b.labels.front().label, "verification") << b.name;
    for (const auto& l : b.labels) {
      EXPECT_GE(l.runs, 1) << b.name << " " << l.label;
      EXPECT_EQ(l.refused, 0) << b.name << " " << l.label;
      EXPECT_GT(l.work, 0.0) << b.name << " " << l.label;
    }
  }
  opt.only = {"a1"};
  ASSERT_EQ(list_benchmarks(opt).size(), 1u);
  EXPECT_EQ(list_benchmarks(opt).front().name, "dry_elastic");
}

}  // namespace
}  // namespace ibdem
