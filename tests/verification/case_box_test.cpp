// The case format in three dimensions (domain.dimension 3): a duct case parses to a box with its
// depth, z periodicity and three-component body force; a plane case keeps its meaning without the
// key; every key or combination a box does not have yet is refused naming the key.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/verification/input_error.hpp"
#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {
namespace {

json duct() {
  return json::parse(R"({
    "name": "box",
    "domain": { "dimension": 3, "width": 1.0, "height": 1.0, "depth": 0.25, "cells_across_width": 8,
                "periodic": ["z"] },
    "fluid": { "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.0, 0.0, 0.1] },
    "run": { "end_time": 1.0, "analysis": "duct_poiseuille" }
  })");
}

void expect_box_error(json doc, const std::string& key, const std::string& reason) {
  test::expect_input_error([&] { parse_case(doc); }, key, reason);
}

TEST(CaseBox, DuctParsesToABox) {
  const CaseSpec c = parse_case(duct());
  EXPECT_EQ(c.domain.dimension, 3);
  EXPECT_DOUBLE_EQ(c.domain.depth, 0.25);
  EXPECT_TRUE(c.domain.periodic_z);
  EXPECT_FALSE(c.domain.periodic_x);
  EXPECT_EQ(c.domain.boundaries.back, "periodic");
  EXPECT_EQ(c.domain.boundaries.left, "wall");
  EXPECT_DOUBLE_EQ(c.fluid->body_force_z, 0.1);
  EXPECT_DOUBLE_EQ(c.fluid->body_force.y(), 0.0);
}

TEST(CaseBox, APlaneCaseStaysPlane) {
  json d = duct();
  d["domain"].erase("dimension");
  d["domain"].erase("depth");
  d["domain"]["periodic"] = json::array({"y"});
  d["fluid"]["body_force"] = json::array({0.0, 0.1});
  d["run"]["analysis"] = "poiseuille";
  const CaseSpec c = parse_case(d);
  EXPECT_EQ(c.domain.dimension, 2);
  EXPECT_FALSE(c.domain.periodic_z);
  EXPECT_DOUBLE_EQ(c.fluid->body_force_z, 0.0);
}

TEST(CaseBox, KeysOfABoxNeedDimensionThree) {
  json d = duct();
  d["domain"].erase("dimension");
  expect_box_error(d, "domain.depth", "needs domain.dimension = 3");
  d["domain"].erase("depth");
  expect_box_error(d, "domain.periodic.0", "\"z\" needs domain.dimension = 3");
  d["domain"]["periodic"] = json::array({"y"});
  expect_box_error(d, "fluid.body_force", "needs domain.dimension = 3");
  d["fluid"]["body_force"] = json::array({0.0, 0.1});
  d["domain"]["boundaries"] = {{"back", "wall"}};
  expect_box_error(d, "domain.boundaries.back", "needs domain.dimension = 3");
  d["domain"].erase("boundaries");
  expect_box_error(d, "run.analysis", "needs domain.dimension = 3");
}

TEST(CaseBox, WhatABoxDoesNotHaveYetIsRefused) {
  json d = duct();
  d["domain"]["dimension"] = 4;
  expect_box_error(d, "domain.dimension", "[2, 3]");
  d = duct();
  d["domain"].erase("depth");
  expect_box_error(d, "domain.depth", "required");
  d = duct();
  d["domain"]["depth"] = 0.3;
  expect_box_error(d, "domain.depth", "whole number of lattice spacings");
  d = duct();
  d["particles"] = json::array({{{"diameter", 0.2}, {"density", 2.0}, {"position", {0.5, 0.5}}}});
  expect_box_error(d, "particles.0.position", "needs three components [x, y, z]");
  d["particles"][0]["position"] = {0.5, 0.5, 0.5};
  expect_box_error(d, "particles", "\"sphere_wall\" only so far");
  d = duct();
  d["run"]["analysis"] = "taylor_green";
  expect_box_error(d, "run.analysis", "allowed: duct_poiseuille, sphere_array, spherical_couette, settling_sphere, sphere_wall, dkt, none");
  d = duct();
  d["domain"]["periodic"] = json::array();
  d["domain"]["boundaries"] = {{"back", "velocity_inlet"}, {"front", "pressure_outlet"}};
  d["fluid"]["inlet"] = {{"max_velocity", 0.1}};
  expect_box_error(d, "domain.boundaries.back", "allows wall or periodic so far");
}

// The committed case of S5's rolling sphere.
json dry_spheres() {
  std::ifstream in(std::string(IBDEM_SOURCE_DIR) + "/verification/cases/dry_spheres_rolling.json");
  return json::parse(in);
}

TEST(CaseBox, DrySpheresHaveThreeComponentVelocitiesAndSixWalls) {
  const CaseSpec c = parse_case(dry_spheres());
  ASSERT_EQ(c.particles.size(), 1u);
  EXPECT_TRUE(c.particles[0].velocity_has_z);
  EXPECT_DOUBLE_EQ(c.particles[0].velocity_z, 1.6);
  EXPECT_DOUBLE_EQ(c.domain.depth, 10.0);
  json d = dry_spheres();
  d["particles"][0]["position"] = {1.0, 0.5, 0.4};
  expect_box_error(d, "particles.0.position", "overlaps wall_back");
  d["particles"][0]["position"] = {1.0, 0.5, 10.5};
  expect_box_error(d, "particles.0.position", "x [0, 10]");
  d = dry_spheres();
  d["run"]["analysis"] = "duct_poiseuille";
  expect_box_error(d, "run.analysis", "allowed: head_on, rolling, oblique");
  // A plane's disk cannot have a third velocity component.
  d = dry_spheres();
  d["domain"].erase("dimension");
  d["domain"].erase("depth");
  d["gravity"] = {0.0, -9.81};
  d["particles"][0]["position"] = {1.0, 0.5};
  expect_box_error(d, "particles.0.velocity", "has three components");
}

json sphere_array() {
  return json::parse(R"({
    "name": "spheres",
    "domain": { "dimension": 3, "width": 1.0, "height": 1.0, "depth": 1.0, "cells_across_width": 16,
                "periodic": ["x", "y", "z"] },
    "fluid": { "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.02, 0.0, 0.0] },
    "particles": [ { "diameter": 0.5, "density": 1.0, "position": [0.5, 0.5, 0.25], "fixed": true } ],
    "ib": { "retraction": 0.4 },
    "run": { "end_time": 1.0, "analysis": "sphere_array" }
  })");
}

TEST(CaseBox, ASphereHasThreeCoordinates) {
  const CaseSpec c = parse_case(sphere_array());
  ASSERT_EQ(c.particles.size(), 1u);
  EXPECT_TRUE(c.particles[0].position_has_z);
  EXPECT_DOUBLE_EQ(c.particles[0].position_z, 0.25);
  EXPECT_DOUBLE_EQ(c.particles[0].position.y(), 0.5);
  EXPECT_DOUBLE_EQ(c.ib.retraction, 0.4);
}

TEST(CaseBox, ADiskHasTwoCoordinatesAndASphereThree) {
  json d = sphere_array();
  d["particles"][0]["position"] = {0.5, 0.5};
  expect_box_error(d, "particles.0.position", "needs three components [x, y, z]");
  d = sphere_array();
  d["domain"].erase("dimension");
  d["domain"].erase("depth");
  d["domain"]["periodic"] = {"x", "y"};
  d["fluid"]["body_force"] = {0.02, 0.0};
  d["run"]["analysis"] = "periodic_array";
  expect_box_error(d, "particles.0.position", "has three components: that needs domain.dimension = 3");
  d["particles"][0]["position"] = {0.5, 0.5};
  d["run"]["analysis"] = "sphere_array";
  expect_box_error(d, "run.analysis", "\"sphere_array\" is a flow in a box: it needs domain.dimension = 3");
}

}  // namespace
}  // namespace ibdem

namespace ibdem {
namespace {

// The committed case of S3 (a sphere held near the wall z = 0, its surface moving towards it).
json sphere_wall() {
  std::ifstream in(std::string(IBDEM_SOURCE_DIR) + "/verification/cases/sphere_wall.json");
  return json::parse(in);
}

TEST(CaseBox, LubricationIsASwitchOfFluidCasesOnly) {
  json d = sphere_wall();
  EXPECT_FALSE(parse_case(d).contact.lubrication);
  d["contact"]["lubrication"] = true;
  EXPECT_TRUE(parse_case(d).contact.lubrication);
  d["contact"]["lubrication"] = 1;
  expect_box_error(d, "contact.lubrication", "true or false");
  d["contact"].erase("lubrication");
  d["contact"]["lubrication_cutoff"] = 2.0;  // h_c is the same for every case
  expect_box_error(d, "contact.lubrication_cutoff", "");
  json dry = dry_spheres();
  dry["contact"]["lubrication"] = true;
  expect_box_error(dry, "contact.lubrication", "needs a fluid");
}

// Refused by the run before the lattice is built, naming the key.
void expect_sphere_wall_error(const json& doc, const std::string& key, const std::string& reason) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "ibdem_sphere_wall_refused";
  test::expect_input_error([&] { run_case(parse_case(doc), RunOptions{out, 1, false}); }, key, reason);
  EXPECT_FALSE(std::filesystem::exists(out / "summary.json"));
}

TEST(CaseBox, SphereWallNeedsAPrescribedApproachTowardsTheWall) {
  json d = sphere_wall();
  d["particles"][0]["prescribed"] = false;
  expect_sphere_wall_error(d, "particles", "\"prescribed\": true");
  d = sphere_wall();
  d["particles"][0]["velocity"] = {0.0, 0.0, 0.01};
  expect_sphere_wall_error(d, "particles.0.velocity", "towards the wall z = 0");
  d = sphere_wall();
  d["domain"]["boundaries"]["back"] = "periodic";
  d["domain"]["boundaries"]["front"] = "periodic";
  d["domain"]["periodic"] = {"x", "y", "z"};
  expect_sphere_wall_error(d, "domain.boundaries.back", "back: wall");
}

// S3's plane: the disk held near the wall y = 0 (verification/cases/disk_wall.json).
TEST(CaseBox, DiskWallNeedsAPrescribedApproachTowardsTheWall) {
  std::ifstream in(std::string(IBDEM_SOURCE_DIR) + "/verification/cases/disk_wall.json");
  const json base = json::parse(in);
  json d = base;
  d["particles"][0]["velocity"] = {0.01, -0.01};
  expect_sphere_wall_error(d, "particles.0.velocity", "towards the wall y = 0");
  d = base;
  d["domain"]["boundaries"]["bottom"] = "periodic";
  d["domain"]["boundaries"]["top"] = "periodic";
  d["domain"]["periodic"] = {"x", "y"};
  expect_sphere_wall_error(d, "domain.boundaries.bottom", "bottom: wall");
  d = base;
  d["particles"][0]["prescribed"] = false;
  expect_sphere_wall_error(d, "particles", "\"prescribed\": true");
}

// S7's pair (verification/cases/sphere_pair.json): several free spheres settle in a box with
// walls or a periodic cube (the array of the pair); spheres that overlap at the start are refused
// (by the loader, as disks are).
TEST(CaseBox, SettlingSpheresAreFreeAndApartAndPeriodicOnlyInACube) {
  std::ifstream in(std::string(IBDEM_SOURCE_DIR) + "/verification/cases/sphere_pair.json");
  const json base = json::parse(in);
  json d = base;
  d["particles"][1]["position"] = {0.5, 0.5, 7.15};
  expect_sphere_wall_error(d, "particles.1.position", "overlaps particles.0");
  d = base;
  d["particles"][1]["fixed"] = true;
  expect_sphere_wall_error(d, "particles.1", "no fixed or prescribed motion");
  d = base;
  d["particles"][1]["density"] = 1.0;
  expect_sphere_wall_error(d, "particles.1.density", "must differ from the fluid's");
  d = base;
  for (const char* side : {"left", "right", "bottom", "top", "back", "front"}) d["domain"]["boundaries"][side] = "periodic";
  d["domain"]["periodic"] = {"x", "y", "z"};
  expect_sphere_wall_error(d, "domain", "needs a cube");
}

}  // namespace
}  // namespace ibdem
