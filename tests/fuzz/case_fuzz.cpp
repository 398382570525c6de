// Fuzz target of the case loader: parse_json_strict, apply_case_override (--set), parse_case, check_run_size.
//
// Input: a case document, optionally followed by a line "@@" and then one --set assignment
// (KEY=VALUE) per line. The loader must either accept the input or throw InputError; anything
// else (another exception, a crash, a sanitizer report, a broken invariant below) is a finding.
//
// Built two ways (tests/CMakeLists.txt): with -fsanitize=fuzzer for libFuzzer (IBDEM_FUZZ=ON,
// clang), and linked with replay_main.cpp by the normal compiler, which replays the corpus and
// every input that ever crashed (ctest fuzz.replay, label unit).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "verification/run/case.hpp"
#include "verification/run/case_schema.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/json_io.hpp"
#include "verification/run/runner.hpp"

namespace {

using ibdem::json;

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "case_fuzz: invariant broken: %s\n", what);
  std::abort();
}

void require(bool ok, const char* what) {
  if (!ok) finding(what);
}

bool finite(double v) { return std::isfinite(v); }

// What a case that the loader accepted must satisfy (INTERFACE.md, case.cpp's ranges).
void check_accepted(const ibdem::CaseSpec& c) {
  namespace fs = std::filesystem;
  require(!c.name.empty(), "empty name accepted");
  require(c.name[0] != '.' && c.name.find("..") == std::string::npos, "name with dots accepted");
  for (char ch : c.name)
    require(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.',
            "name with a path character accepted");
  const fs::path out = (fs::path("results") / c.name).lexically_normal();
  require(out.parent_path() == fs::path("results"), "name escapes results/");
  require(finite(c.domain.width) && c.domain.width > 0, "width");
  require(finite(c.domain.height) && c.domain.height > 0, "height");
  // A dry case has no lattice: cells_across_width is ignored (0) without a fluid.
  if (c.fluid) require(c.domain.cells_across_width >= 4 && c.domain.cells_across_width <= 100000, "cells_across_width");
  else require(c.domain.cells_across_width == 0, "cells_across_width of a dry case");
  require(finite(c.gravity.x()) && finite(c.gravity.y()), "gravity");
  require(finite(c.run.end_time) && c.run.end_time > 0, "end_time");
  require(finite(c.run.output_interval) && c.run.output_interval >= 0, "output_interval");
  require(c.run.mach_limit > 0 && c.run.mach_limit <= 0.5, "mach_limit");
  if (c.run.dt) require(finite(*c.run.dt) && *c.run.dt > 0, "dt");
  if (c.fluid) {
    require(finite(c.fluid->tau) && c.fluid->tau > 0.5, "tau");
    require(finite(c.fluid->kinematic_viscosity) && c.fluid->kinematic_viscosity > 0, "viscosity");
    require(finite(c.fluid->density) && c.fluid->density > 0, "fluid density");
    require(finite(c.fluid->body_force.x()) && finite(c.fluid->body_force.y()), "body force");
  } else {
    require(!c.particles.empty(), "dry case without particles accepted");
  }
  for (const auto& p : c.particles) {
    require(finite(p.diameter) && p.diameter > 0, "diameter");
    require(p.density.has_value() != p.mass.has_value(), "density xor mass");
    if (p.density) require(finite(*p.density) && *p.density > 0, "particle density");
    if (p.mass) require(finite(*p.mass) && *p.mass > 0, "mass");
    require(finite(p.position.x()) && finite(p.position.y()), "position");
    require(finite(p.velocity.x()) && finite(p.velocity.y()) && finite(p.angular_velocity), "velocity");
  }
}

void fuzz_one(const std::string& input) {
  std::string text = input;
  std::vector<std::string> sets;
  const auto sep = input.find("\n@@\n");
  if (sep != std::string::npos) {
    text = input.substr(0, sep);
    std::string rest = input.substr(sep + 4), line;
    for (char ch : rest) {
      if (ch == '\n') {
        sets.push_back(line);
        line.clear();
      } else {
        line += ch;
      }
    }
    if (!line.empty()) sets.push_back(line);
  }

  json doc;
  try {
    doc = ibdem::parse_json_strict(text, "case");
  } catch (const ibdem::InputError&) {
    return;
  }
  // The strict reader accepts a subset of JSON, and what it accepts prints and reads back equal.
  require(ibdem::parse_json_strict(doc.dump(), "again") == doc, "dump/parse round trip");

  for (const auto& s : sets) {
    const json before = doc;
    try {
      ibdem::apply_case_override(doc, s);
    } catch (const ibdem::InputError&) {
      require(doc == before, "a refused override changed the document");
      return;
    }
  }

  std::vector<std::string> warnings;
  ibdem::CaseSpec c;
  try {
    c = ibdem::parse_case(doc, &warnings);
  } catch (const ibdem::InputError& e) {
    require(std::string(e.what()).size() > 0, "empty message");
    return;
  }
  check_accepted(c);
  // Validation is a pure function of the document.
  try {
    const ibdem::CaseSpec again = ibdem::parse_case(c.raw);
    require(again.raw == c.raw && again.name == c.name, "parse_case not repeatable");
  } catch (const ibdem::InputError&) {
    finding("an accepted case refused the second time");
  }
  try {
    ibdem::check_run_size(c);
  } catch (const ibdem::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz_one(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
