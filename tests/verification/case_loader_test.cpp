// The case loader called directly: parse_json_strict, apply_override, parse_case and
// check_run_size. Each error is an InputError whose key() is exactly the offending key.

#include <gtest/gtest.h>

#include "tests/verification/input_error.hpp"
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/json_io.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {
namespace {

namespace fs = std::filesystem;
using test::expect_input_error;

json base() {
  return json::parse(R"({
    "name": "loader",
    "domain": { "width": 1.0, "height": 0.5, "cells_across_width": 8, "periodic": ["y"] },
    "fluid": { "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.0, 0.1] },
    "run": { "end_time": 0.5 }
  })");
}

void expect_case_error(const json& doc, const std::string& key, const std::string& reason) {
  expect_input_error([&] { parse_case(doc); }, key, reason);
}

TEST(CaseLoader, EveryShippedCaseLoads) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(IBDEM_SOURCE_DIR) / "verification" / "cases")) {
    if (e.path().extension() != ".json" || e.path().filename() == "case.schema.json") continue;
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    const json doc = parse_json_strict(ss.str(), e.path().string());
    EXPECT_NO_THROW({
      const CaseSpec c = parse_case(doc);
      check_run_size(c);
    }) << e.path();
    ++n;
  }
  EXPECT_GE(n, 2);
}

TEST(CaseLoader, ValidBaseParsesToItsValues) {
  const CaseSpec c = parse_case(base());
  EXPECT_EQ(c.name, "loader");
  EXPECT_EQ(c.domain.cells_across_width, 8);
  EXPECT_TRUE(c.domain.periodic_y);
  EXPECT_FALSE(c.domain.periodic_x);
  ASSERT_TRUE(c.fluid.has_value());
  EXPECT_EQ(c.fluid->tau, 0.8);
  EXPECT_EQ(c.fluid->density, 1.0);  // the default
  EXPECT_EQ(c.fluid->body_force.y(), 0.1);
  EXPECT_EQ(c.run.end_time, 0.5);
  EXPECT_FALSE(c.dry());
}

TEST(CaseLoader, RoundTripThroughTextGivesTheSameCase) {
  const json doc = base();
  const json again = parse_json_strict(doc.dump(), "text");
  EXPECT_EQ(doc, again);
  EXPECT_EQ(parse_case(again).raw, parse_case(doc).raw);
}

TEST(CaseLoader, TypesAndRanges) {
  auto edit = [](auto f) {
    json d = base();
    f(d);
    return d;
  };
  expect_case_error(json::array(), "case", "must be a JSON object");
  expect_case_error(edit([](json& d) { d.erase("name"); }), "name", "is required");
  expect_case_error(edit([](json& d) { d["name"] = 5; }), "name", "is required");
  expect_case_error(edit([](json& d) { d.erase("domain"); }), "domain", "is required");
  expect_case_error(edit([](json& d) { d.erase("run"); }), "run", "is required");
  expect_case_error(edit([](json& d) { d["run"] = nullptr; }), "run", "must be an object");
  expect_case_error(edit([](json& d) { d["fluid"] = 3; }), "fluid", "must be an object");
  expect_case_error(edit([](json& d) { d["fluid"]["tau"] = 0.5; }), "fluid.tau", "(0.5, 1e+06]");
  expect_case_error(edit([](json& d) { d["fluid"]["tau"] = -1; }), "fluid.tau", "(0.5, 1e+06]");
  expect_case_error(edit([](json& d) { d["fluid"]["tau"] = "0.8"; }), "fluid.tau", "must be a number");
  expect_case_error(edit([](json& d) { d["fluid"]["tau"] = true; }), "fluid.tau", "must be a number");
  expect_case_error(edit([](json& d) { d["fluid"]["kinematic_viscosity"] = 0; }), "fluid.kinematic_viscosity", "> 0");
  expect_case_error(edit([](json& d) { d["fluid"]["relaxation"] = "mrt"; }), "fluid.relaxation", "allowed: bgk, trt");
  expect_case_error(edit([](json& d) { d["fluid"]["relaxation"] = "trt"; d["fluid"]["magic"] = 0; }), "fluid.magic",
                    "allowed > 0");
  expect_case_error(edit([](json& d) { d["fluid"]["relaxation"] = "trt"; d["fluid"]["magic"] = -0.1875; }),
                    "fluid.magic", "allowed > 0");
  expect_case_error(edit([](json& d) { d["fluid"]["magic"] = 0.25; }), "fluid.magic", "needs fluid.relaxation");
  EXPECT_EQ(parse_case(edit([](json& d) { d["fluid"]["relaxation"] = "trt"; })).fluid->magic, 3.0 / 16.0);
  EXPECT_EQ(parse_case(edit([](json& d) { d["fluid"]["relaxation"] = "trt"; d["fluid"]["magic"] = 0.25; }))
                .fluid->magic, 0.25);
  expect_case_error(edit([](json& d) { d["domain"]["width"] = -1; }), "domain.width", "> 0");
  expect_case_error(edit([](json& d) { d["domain"]["cells_across_width"] = 3; }), "domain.cells_across_width",
                    "[4, 100000]");
  expect_case_error(edit([](json& d) { d["domain"]["cells_across_width"] = 1e12; }), "domain.cells_across_width",
                    "[4, 100000]");
  expect_case_error(edit([](json& d) { d["domain"]["cells_across_width"] = 8.5; }), "domain.cells_across_width",
                    "[4, 100000]");
  expect_case_error(edit([](json& d) { d["domain"]["periodic"] = json::array({"z"}); }), "domain.periodic.0",
                    "\"z\" needs domain.dimension = 3 (allowed here: \"x\", \"y\")");
  expect_case_error(edit([](json& d) { d["domain"]["height"] = 0.51; }), "domain.height", "whole number");
  expect_case_error(edit([](json& d) { d["fluid"]["body_force"] = {1, 2, 3}; }), "fluid.body_force",
                    "has three components: that needs domain.dimension = 3");
  expect_case_error(edit([](json& d) { d["fluid"]["body_force"] = {1, 2, 3, 4}; }), "fluid.body_force",
                    "array of two numbers");
  expect_case_error(edit([](json& d) { d["fluid"]["body_force"] = {1, "x"}; }), "fluid.body_force.1",
                    "must be a number");
  expect_case_error(edit([](json& d) { d["run"]["end_time"] = 0; }), "run.end_time", "> 0");
  expect_case_error(edit([](json& d) { d["run"]["output_interval"] = -1; }), "run.output_interval", ">= 0");
  expect_case_error(edit([](json& d) { d["run"]["mach_limit"] = 0.6; }), "run.mach_limit", "(0, 0.5]");
  expect_case_error(edit([](json& d) { d["run"]["dt"] = 0.1; }), "run.dt", "only allowed in dry cases");
  expect_case_error(edit([](json& d) { d["run"]["analysis"] = "magic"; }), "run.analysis", "allowed:");
  expect_case_error(edit([](json& d) { d["contact"] = {{"restitution", 1.5}}; }), "contact.restitution", "(0, 1]");
  expect_case_error(edit([](json& d) { d["contact"] = {{"restitution", 0}}; }), "contact.restitution", "(0, 1]");
  expect_case_error(edit([](json& d) { d["contact"] = {{"friction", -0.1}}; }), "contact.friction", ">= 0");
  expect_case_error(edit([](json& d) { d["contact"] = {{"impact_velocity", "fast"}}; }), "contact.impact_velocity",
                    "must be a number");
}

TEST(CaseLoader, UnknownKeysAndWrongNestingAreNamed) {
  json d = base();
  d["fluid"]["viscosity"] = 0.1;
  expect_case_error(d, "fluid.viscosity", "unknown key (allowed: ");
  d = base();
  d["tau"] = 0.8;
  expect_case_error(d, "tau", "unknown key");
  d = base();
  d["run"]["domain"] = d["domain"];
  expect_case_error(d, "run.domain", "unknown key");
}

TEST(CaseLoader, ParticlesAndDryCases) {
  json dry = json::parse(R"({
    "name": "dry", "domain": { "width": 10.0, "height": 10.0, "cells_across_width": 10 }, "fluid": null,
    "particles": [ { "diameter": 1.0, "mass": 1.0, "position": [5.0, 5.0] } ],
    "run": { "end_time": 1.0, "dt": 0.01 } })");
  EXPECT_TRUE(parse_case(dry).dry());
  json d = dry;
  d["particles"] = json::array();
  expect_case_error(d, "particles", "at least one particle");
  d = dry;
  d.erase("particles");
  expect_case_error(d, "particles", "at least one particle");
  d = dry;
  d["particles"] = json::object();
  expect_case_error(d, "particles", "must be an array");
  d = dry;
  d["particles"][0] = 7;
  expect_case_error(d, "particles.0", "must be an object");
  d = dry;
  d["particles"][0]["density"] = 1.0;
  expect_case_error(d, "particles.0", "density or mass, not both");
  d = dry;
  d["particles"][0].erase("mass");
  expect_case_error(d, "particles.0.density", "is required");
  d = dry;
  d["particles"][0]["position"] = {0.2, 5.0};  // overlaps the left wall by 0.3 R
  expect_case_error(d, "particles.0.position", "overlaps wall_left");
  d = dry;
  d["particles"].push_back(d["particles"][0]);  // two disks at the same place
  expect_case_error(d, "particles.1.position", "overlaps particles.0");
  // Mass is for dry cases only.
  json wet = base();
  wet["particles"] = json::array({{{"diameter", 0.1}, {"mass", 1.0}, {"position", {0.5, 0.25}}}});
  expect_case_error(wet, "particles.0.mass", "only allowed in dry cases");
}

TEST(JsonStrict, DuplicateKeysAreRefusedWithTheirPath) {
  expect_input_error([] { parse_json_strict(R"({"a": 1, "a": 2})", "f"); }, "f", "duplicate key \"a\"");
  expect_input_error([] { parse_json_strict(R"({"p": [{"d": 1}, {"d": 1, "d": 2}]})", "f"); }, "f",
                     "duplicate key \"p.1.d\"");
  // The same key in two different objects is fine.
  EXPECT_NO_THROW(parse_json_strict(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})", "f"));
}

TEST(JsonStrict, SyntaxErrorsAndOverflowNameWhere) {
  expect_input_error([] { parse_json_strict("", "f"); }, "f", "malformed JSON");
  expect_input_error([] { parse_json_strict("{\"a\": }", "f"); }, "f", "malformed JSON");
  expect_input_error([] { parse_json_strict("{\"a\": NaN}", "f"); }, "f", "malformed JSON");
  expect_input_error([] { parse_json_strict("{\"a\": 1} x", "f"); }, "f", "malformed JSON");
  // JSON has no infinity; a number that overflows a double is named by its path.
  expect_input_error([] { parse_json_strict(R"({"a": {"b": [0, -1e999]}})", "f"); }, "f: a.b.1", "not a finite number");
  expect_input_error([] { parse_json_strict("1e400", "f"); }, "f", "not a finite number");
  // Denormal and huge-but-finite numbers are numbers.
  EXPECT_EQ(parse_json_strict("1e-320", "f").get<double>(), 1e-320);
  EXPECT_EQ(parse_json_strict("1.7e308", "f").get<double>(), 1.7e308);
}

TEST(JsonStrict, FilesLargerThan64MiBAreRefusedUnread) {
  // A sparse file: 65 MiB long, no disk used.
  const fs::path p = fs::temp_directory_path() / ("ibdem-big-" + std::to_string(::getpid()) + ".json");
  {
    std::ofstream out(p);
  }
  fs::resize_file(p, 65u << 20);
  expect_input_error([&] { read_json_file(p); }, p.string(), "allowed at most 67108864 (64 MiB)");
  fs::remove(p);
  expect_input_error([&] { read_json_file(p); }, p.string(), "no such file");
}

TEST(JsonStrict, DeepNestingIsRefusedBeforeItCanOverflowTheStack) {
  // Copying a parsed document recurses once per level; two million levels crashed the loader.
  const std::string deep = "{\"a\": " + std::string(2000000, '[') + std::string(2000000, ']') + "}";
  std::string where = "f: a";  // the object holding "a" is level 1, the 99 arrays inside it the rest
  for (int k = 0; k < 99; ++k) where += ".0";
  expect_input_error([&] { parse_json_strict(deep, "f"); }, where, "nested deeper than 100 levels");
  // A hundred levels are fine.
  EXPECT_NO_THROW(parse_json_strict(std::string(99, '[') + std::string(99, ']'), "f"));
}

TEST(Override, SetsExistingAndOptionalKeysOnly) {
  json d = base();
  apply_override(d, "fluid.tau=0.9");
  EXPECT_EQ(d["fluid"]["tau"], 0.9);
  apply_override(d, "fluid.body_force.0=0.5");
  EXPECT_EQ(d["fluid"]["body_force"][0], 0.5);
  apply_override(d, "fluid.collision=reference");  // a bare word is a string
  EXPECT_EQ(d["fluid"]["collision"], "reference");
  apply_override(d, "fluid.initial=\"rest\"");
  EXPECT_EQ(d["fluid"]["initial"], "rest");
  apply_override(d, "domain.periodic=[\"x\",\"y\"]");
  EXPECT_EQ(d["domain"]["periodic"].size(), 2u);
  EXPECT_NO_THROW(parse_case(d));
  // A new leaf in an existing section is left for the validator to judge.
  apply_override(d, "fluid.viscosity=1");
  expect_case_error(d, "fluid.viscosity", "unknown key");

  json e = base();
  expect_input_error([&] { apply_override(e, "fluidx.tau=1"); }, "fluidx.tau", "no such key");
  expect_input_error([&] { apply_override(e, "fluid.body_force.5=1"); }, "fluid.body_force.5", "out of range");
  expect_input_error([&] { apply_override(e, "fluid.tau.x=1"); }, "fluid.tau.x", "no such key");
  expect_input_error([&] { apply_override(e, "fluid..tau=1"); }, "fluid..tau", "no such key");
  expect_input_error([&] { apply_override(e, "=1"); }, "--set", "KEY=VALUE");
  expect_input_error([&] { apply_override(e, "fluid.tau"); }, "--set", "KEY=VALUE");
  expect_input_error([&] { apply_override(e, "fluid.tau=1e999"); }, "fluid.tau", "not a finite number");
  expect_input_error([&] { apply_override(e, "fluid.body_force=[0,"); }, "fluid.body_force", "malformed JSON");
  expect_input_error([&] { apply_override(e, "fluid.tau=0.8.1"); }, "fluid.tau", "malformed JSON");
  EXPECT_EQ(e, base()) << "a refused override must leave the document unchanged";
}

TEST(RunSize, LimitsBeforeAllocation) {
  auto edit = [](auto f) {
    json d = base();
    f(d);
    return parse_case(d);
  };
  EXPECT_NO_THROW(check_run_size(parse_case(base())));
  expect_input_error([&] { check_run_size(edit([](json& d) { d["run"]["end_time"] = 1e300; })); }, "run.end_time",
                     "allowed at most 2e+09 steps");
  expect_input_error(
      [&] {
        check_run_size(edit([](json& d) {
          d["domain"]["cells_across_width"] = 100000;
          d["domain"]["height"] = 10.0;
        }));
      },
      "domain.cells_across_width", "GB of memory");
  expect_input_error([&] { check_run_size(edit([](json& d) { d["domain"]["height"] = 1e12; })); }, "domain.height",
                     "GB of memory");
  // A square lattice of 150 bytes a node of this machine's memory: it fits with the in-place
  // kernel's one population buffer (the default), not with the two of the fused kernel.
  const int n = static_cast<int>(std::sqrt(machine_memory_bytes() / 150.0));
  auto square = [&](const char* collision) {
    return edit([&](json& d) {
      d["domain"]["cells_across_width"] = n;
      d["domain"]["height"] = d["domain"]["width"];
      d["run"]["end_time"] = 1e-12;
      d["fluid"]["collision"] = collision;
    });
  };
  EXPECT_NO_THROW(check_run_size(square("in_place")));
  expect_input_error([&] { check_run_size(square("fused")); }, "domain.cells_across_width", "GB of memory");
  expect_input_error(
      [&] {
        check_run_size(edit([](json& d) {
          d["run"]["end_time"] = 1e6;
          d["run"]["output_interval"] = 1e-9;
        }));
      },
      "run.output_interval", "allowed at most 1e+07");
  // An output interval longer than the run is the end only, not an error.
  EXPECT_NO_THROW(check_run_size(edit([](json& d) { d["run"]["output_interval"] = 1e300; })));
}

}  // namespace
}  // namespace ibdem
