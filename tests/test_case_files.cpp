// Case files (engine/case_reader.hpp, engine/case_checks.hpp, build/bin/ibsph): the reader and
// the resolved case round-trip bit for bit; bad case files are refused with exit code 2, naming
// the key, the value and the rule, before anything is written; the paper's scenarios run from
// their case files with the scenario binaries' bytes; run.json's case reproduces its run; a case
// without a numerics block gets the validated configuration; coincident particles are refused.
#include <catch2/catch.hpp>

#include <fstream>
#include <string>
#include <vector>

#include "engine/case_builder.hpp"
#include "engine/case_checks.hpp"
#include "engine/case_reader.hpp"
#include "engine/case_schema.hpp"
#include "support/child_process.hpp"
#include "support/temp_dir.hpp"

using namespace ibsph;
using namespace ibsph::test_support::child;
using ibsph::test_support::TempDir;
using Catch::Matchers::Contains;

namespace {

const std::string runner = IBSPH_RUNNER;
const std::string falling_cylinder = IBSPH_FALLING_CYLINDER;
const std::string couette_migration = IBSPH_COUETTE_MIGRATION;
const std::string source_dir = IBSPH_SOURCE_DIR;

json scenario_case(const std::string& name) {
  return load_case_file(source_dir + "/scenarios/" + name + "/case.json");
}

// A short coarse falling cylinder, valid: the base that each bad case below breaks in one place.
json coarse_falling() {
  json c = scenario_case("falling_cylinder");
  set_path(c, "numerics.dx0_m", 2.5e-4);
  set_path(c, "t_end_s", 0.01);
  return c;
}

fs::path write_case(const TempDir& dir, const std::string& name, const std::string& text) {
  const fs::path path = dir / name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("case files: read, write, read again gives the same case, bit for bit", "[case]") {
  for (const char* name : {"falling_cylinder", "couette_migration", "open_channel"}) {
    INFO(name);
    const CaseDescription first = read_case(scenario_case(name), name);
    const json resolved = write_case(first);
    const CaseDescription again = read_case(resolved, "other");
    REQUIRE(write_case(again).dump() == resolved.dump());
    // Every key of the format appears in the resolved case of its type (defaults filled in).
    CHECK(resolved["numerics"]["shifting"]["law"] == "fickian");
    CHECK(resolved["solid"]["ib"]["marker_retraction_dx0"] == 0.75);
    CHECK(resolved["contact"]["range_dx0"] == 2.0);
    std::vector<std::pair<std::string, double>> a, b;
    append_numbers(fluid_parameter_table(), first.fluid, "", a);
    append_numbers(fluid_parameter_table(), again.fluid, "", b);
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      INFO(a[k].first);
      CHECK(std::memcmp(&a[k].second, &b[k].second, sizeof(double)) == 0);
    }
  }
}

TEST_CASE("case files: overrides address keys, list entries and components by the messages' path syntax", "[case]") {
  json c = coarse_falling();
  apply_override(c, "bodies[0].density_kg_m3=1500");
  apply_override(c, "bodies[0].position_m[1]=0.03");
  apply_override(c, "solid.method=ib");  // a bare word is a name
  apply_override(c, "numerics.shifting.law=\"xu\"");
  const CaseDescription d = read_case(c, "x");
  CHECK(d.bodies[0].density == 1500);
  CHECK(d.bodies[0].position.y == 0.03);
  CHECK(d.fluid.body_method == BodyMethod::immersed_boundary);
  CHECK(d.fluid.shifting == ShiftingLaw::xu);
  REQUIRE_THROWS_WITH(apply_override(c, "bodies[3].density_kg_m3=1"), Contains("no entry [3] at bodies"));
  REQUIRE_THROWS_WITH(apply_override(c, "bodies[x].density_kg_m3=1"), Contains("an index is written [N]"));
  REQUIRE_THROWS_WITH(apply_override(c, "numerics.dx0_m"), Contains("an override is PATH=VALUE"));
  REQUIRE_THROWS_WITH(apply_override(c, "t_end_s.x=1"), Contains("t_end_s is not an object"));
}

TEST_CASE("case files: bad case files exit 2 naming key, value and rule, and write nothing", "[case][scenario]") {
  TempDir dir;
  // An earlier run's folder: every refused run below is pointed at it (with --overwrite) and must
  // leave it exactly as it is.
  const fs::path pre = dir / "earlier_run";
  fs::create_directories(pre / "snapshots");
  std::ofstream(pre / "notes.txt") << "results of an earlier run\n";
  const auto pre_tree = tree(pre);

  struct Bad {
    std::string what;
    std::function<void(json&)> edit;  // applied to the valid coarse case
    std::string expected;             // in the message: the key path, the value and the rule
  };
  const auto set = [](const std::string& path, json v) { return [=](json& c) { set_path(c, path, v); }; };
  const auto erase = [](const std::string& section, const std::string& key) {
    return [=](json& c) { (section.empty() ? c : c[section]).erase(key); };
  };
  const std::vector<Bad> bad{
      {"unknown top-level key", set("t_endd_s", 1), "t_endd_s = 1: unknown key; did you mean 't_end_s'?"},
      {"unknown key in a section", set("fluid.densty_kg_m3", 1000),
       "fluid.densty_kg_m3 = 1000: unknown key; did you mean 'density_kg_m3'?"},
      {"unknown key in a body", set("bodies[0].positon_m", json::array({0.01, 0.04})),
       "bodies[0].positon_m = [0.01,0.04]: unknown key; did you mean 'position_m'?"},
      {"unknown key in a shape", set("bodies[0].shape.radius", 0.001),
       "bodies[0].shape.radius = 0.001: unknown key; did you mean 'radius_m'?"},
      {"wrong type: text for a number", set("t_end_s", "long"), "t_end_s = \"long\": must be a number"},
      {"wrong type: a number for a pair", set("gravity_m_s2", 9.81), "gravity_m_s2 = 9.81: must be a pair of numbers"},
      {"wrong type: a number for a section", set("fluid", 1), "fluid = 1: must be an object"},
      {"wrong type: not an integer", set("solid.ib.sweeps", 1.5), "solid.ib.sweeps = 1.5: must be an integer"},
      {"missing required value", erase("", "t_end_s"), "t_end_s = (missing): required"},
      {"missing viscosity", [](json& c) { c["fluid"].erase("mu_Pa_s"); }, "fluid.mu_Pa_s = (missing): required"},
      {"both viscosities", set("fluid.nu_m2_s", 1e-5), "fluid.nu_m2_s = 1e-05: give fluid.mu_Pa_s or fluid.nu_m2_s"},
      {"missing shape radius", [](json& c) { c["bodies"][0]["shape"].erase("radius_m"); },
       "bodies[0].shape.radius_m = (missing): required"},
      {"non-positive density", set("fluid.density_kg_m3", -1000),
       "fluid.density_kg_m3 = -1000: must be positive and finite"},
      {"zero sound speed", set("fluid.sound_speed_m_s", 0), "fluid.sound_speed_m_s = 0: must be positive and finite"},
      {"a number beyond a double (JSON has no infinity)", set("fluid.mu_Pa_s", "<1e999>"),
       "not valid JSON: number overflow parsing '1e999' (numbers must be finite doubles)"},
      {"time-step factor outside (0, 1)", set("numerics.time_step_factor", 1.5),
       "numerics.time_step_factor = 1.5: must lie in (0, 1)"},
      {"body density zero", set("bodies[0].density_kg_m3", 0), "bodies[0].density_kg_m3 = 0: must be positive"},
      {"empty range", set("domain.y_m", json::array({0.06, 0.0})),
       "domain.y_m[1] = 0: must be greater than the minimum 0.06"},
      {"body outside the domain", set("bodies[0].position_m[0]", 0.03),
       "bodies[0].position_m[0] = 0.03: the body's centre lies outside the domain"},
      {"body overlapping a wall", set("bodies[0].position_m[1]", 0.001),
       "bodies[0].position_m[1] = 0.001: the body (radius 0.00125 m) overlaps the wall at y = 0 m"},
      {"body overlapping another body",
       [](json& c) { c["bodies"].push_back(c["bodies"][0]); },
       "bodies[1].position_m = [0.01, 0.04]: overlaps bodies[0]"},
      {"body too close to another body",
       [](json& c) {
         c["bodies"].push_back(c["bodies"][0]);
         c["bodies"][1]["position_m"] = json::array({0.01 + 2 * 0.00125 + 1e-4, 0.04});
       },
       "is closer than dx0 = 0.00025 m to bodies[0]"},
      {"periodic length too short for the support",
       [](json& c) {
         c["bodies"] = json::array();
         c["domain"]["periodic_x"] = true;
         c["domain"]["x_m"] = json::array({0, 1e-3});
       },
       "domain.x_m = [0, 0.001]: the periodic length in x (0.001 m) must be at least two search radii"},
      {"periodic length shorter than a body",
       [](json& c) {
         c["domain"]["periodic_x"] = true;
         c["domain"]["x_m"] = json::array({0, 2e-3});
         c["bodies"][0]["position_m"][0] = 1e-3;
       },
       "domain.x_m = [0, 0.002]: the periodic length 0.002 m must exceed the body's size 0.0025 m"},
      {"unknown shape", set("bodies[0].shape.type", "triangle"),
       "bodies[0].shape.type = \"triangle\": unknown type; must be one of circle"},
      {"a polygon that is not convex",
       set("bodies[0].shape", {{"type", "polygon"},
                               {"vertices_m", {{0, 0}, {0.002, 0}, {0.001, 0.0005}, {0.002, 0.002}, {0, 0.002}}}}),
       "bodies[0].shape.vertices_m = [[0, 0], [0.002, 0], [0.001, 0.0005], [0.002, 0.002], [0, 0.002]]: polygon is "
       "not strictly convex at vertex 2"},
      {"a polygon with a repeated vertex",
       set("bodies[0].shape", {{"type", "polygon"}, {"vertices_m", {{0, 0}, {0.002, 0}, {0.002, 0}, {0, 0.002}}}}),
       "polygon vertices 1 and 2 coincide"},
      {"a rectangle's corner radius beyond its half-width",
       set("bodies[0].shape", {{"type", "rectangle"}, {"size_m", {0.002, 0.004}}, {"corner_radius_m", 0.0015}}),
       "bodies[0].shape.corner_radius_m = 0.0015: rectangle corner radius must lie in [0, the smaller half-width "
       "0.001 m]"},
      {"an ellipse too thin for the spacing", set("bodies[0].shape", {{"type", "ellipse"}, {"semi_axes_m", {0.002, 0.0005}}}),
       "numerics.dx0_m = 0.00025: only 2 spacings per half-thickness 0.0005 m of bodies[0]; at least 4 are needed"},
      {"an ellipse reaching a wall its centre is far from",
       set("bodies[0].shape", {{"type", "ellipse"}, {"semi_axes_m", {0.0098, 0.001}}}),
       "bodies[0].position_m[0] = 0.01: the body (reaching 0.0098 m from its centroid toward it) is closer than dx0 "
       "to the wall at x = 0 m"},
      {"a motion table whose times do not increase",
       set("bodies[0].motion", {{"type", "table"}, {"t_s", {0, 1, 1}}, {"velocity_m_s", {{0, 0}, {0, 0}, {0, 0}}},
                                {"angular_velocity_rad_s", {0, 0, 0}}}),
       "bodies[0].motion.t_s[2] = 1: the times must increase"},
      {"a motion table with rows missing",
       set("bodies[0].motion", {{"type", "table"}, {"t_s", {0, 1}}, {"velocity_m_s", {{0, 0}, {0, 0}, {0, 0}}},
                                {"angular_velocity_rad_s", {0, 0}}}),
       "bodies[0].motion.velocity_m_s = 3 rows: must have as many rows as t_s (2)"},
      {"an oscillation without a frequency", set("bodies[0].motion", {{"type", "sinusoidal"}, {"frequency_Hz", 0}}),
       "bodies[0].motion.frequency_Hz = 0: must be positive and finite"},
      {"an unknown motion", set("bodies[0].motion", "glued"),
       "bodies[0].motion = \"glued\": must be free, fixed or an object"},
      {"unknown method", set("solid.method", "magic"), "solid.method = \"magic\": unknown value; must be one of direct, ib"},
      {"unknown wall type", set("walls[0].type", "arc"), "walls[0].type = \"arc\": unknown type; must be one of box, segment"},
      {"a box side across a periodic direction",
       [](json& c) {
         c["domain"]["periodic_x"] = true;
         c["walls"][0]["velocity_m_s"] = {{"left", json::array({0, 0})}};
       },
       "walls[0].velocity_m_s.left = [0,0]: the domain is periodic in x: the box has no left side"},
      {"a segment outside the domain",
       [](json& c) {
         c["walls"].push_back({{"type", "segment"}, {"from_m", {0.005, 0.01}}, {"to_m", {0.03, 0.01}}, {"normal", {0, 1}}});
       },
       "walls[1].to_m = [0.03, 0.01]: lies outside the domain"},
      {"too coarse for the body", set("numerics.dx0_m", 5e-4),
       "numerics.dx0_m = 0.0005: only 2.5 particles per radius 0.00125 m of bodies[0]; at least 4 are needed"},
      {"an interval that cannot be kept", set("output.record_interval_s", 1e-300),
       "output.record_interval_s = 1e-300: gives 1e+298 body records"},
      {"more memory than the machine has", set("numerics.dx0_m", 1e-6), "GB of memory; this machine has"},
      {"another format version", set("ibsph_case", 2), "ibsph_case = 2: this engine reads case format 1"},
      {"another dimension", set("dimension", 3), "dimension = 3: must be 2 (this engine is 2D)"},
      {"Taylor-Green without periodic sides", set("initial_velocity", {{"type", "taylor_green"}, {"amplitude_m_s", 1}}),
       "initial_velocity.type = \"taylor_green\": needs a square domain periodic in x and in y"},
      {"walls not a list", set("walls", {{"type", "box"}}), "walls = {\"type\":\"box\"}: must be a list"},
      {"IB retraction as large as the body",
       [](json& c) {
         set_path(c, "solid.method", "ib");
         set_path(c, "solid.ib.marker_retraction_dx0", 3);
       },
       "solid.ib.marker_retraction_dx0 = 3: the retraction 0.00075 m must be less than half the radius"},
  };
  int refused = 0;
  // Each bad case: `base` broken by its edit, run into the earlier run's folder.
  const auto refuse = [&](const Bad& b, json c) {
    b.edit(c);
    std::string text = c.dump(2);
    if (const auto at = text.find("\"<1e999>\""); at != std::string::npos) text.replace(at, 9, "1e999");
    const fs::path file = write_case(dir, "bad.json", text);
    INFO(b.what << ": " << text);
    const Outcome o = run(runner, {"run", file.string(), "--out", pre.string(), "--overwrite", "--quiet"}, dir);
    INFO("stderr: " << o.stderr_text);
    CHECK(o.exit_code == 2);
    CHECK_THAT(o.stderr_text, Contains(b.expected));
    CHECK(tree(pre) == pre_tree);
    refused += o.exit_code == 2 ? 1 : 0;
  };
  for (const auto& b : bad) refuse(b, coarse_falling());
  // Open boundaries, each breaking the open channel (scenarios/open_channel) in one place.
  const std::vector<Bad> bad_open{
      {"outflow without an inflow", [](json& c) { c["open_boundaries"].erase(0); },
       "open_boundaries = 0 inflow(s), 1 outflow(s): a through-flow needs at least one inflow and one outflow"},
      {"buffer thinner than the support", set("open_boundaries[1].layers", 2),
       "open_boundaries[1].layers = 2: the buffer (0.02 m) must be at least the kernel support plus half the neighbour skin"},
      {"inflow through a periodic side",
       [](json& c) {
         c["domain"]["periodic_x"] = true;
         c["domain"].erase("periodic_y");
       },
       "open_boundaries[0].side = \"x_min\": the domain is periodic in x: an open boundary must open a non-periodic side"},
      {"zero ramp time", set("open_boundaries[0].ramp_time_s", 0), "open_boundaries[0].ramp_time_s = 0: must be positive"},
      {"negative ramp time", set("open_boundaries[0].ramp_time_s", -1),
       "open_boundaries[0].ramp_time_s = -1: must be positive"},
      {"two boundaries on one side", set("open_boundaries[1].side", "x_min"),
       "open_boundaries[1].side = \"x_min\": open_boundaries[0] already opens this side"},
      {"unknown open-boundary type", set("open_boundaries[1].type", "exit"),
       "open_boundaries[1].type = \"exit\": unknown type; must be one of inflow, outflow"},
      {"volume held with open boundaries", set("numerics.hold_fluid_volume", true),
       "numerics.hold_fluid_volume = true: must be false with open boundaries"},
  };
  json open_channel = scenario_case("open_channel");
  set_path(open_channel, "t_end_s", 0.01);
  for (const auto& b : bad_open) refuse(b, open_channel);
  // Files that are not valid JSON, or not JSON the format can hold.
  const std::vector<std::pair<std::string, std::string>> texts{
      {"{\n  \"t_end_s\": 0.01\n  \"name\": \"x\"\n}\n", "bad.json: line 3, column 8: not valid JSON: syntax error while parsing object"},
      {"{\"t_end_s\": 0.01, \"t_end_s\": 0.02}", "the key 't_end_s' appears twice in one object"},
      {"[1, 2, 3]", "(the case) = [1,2,3]: must be an object"},
  };
  for (const auto& [text, expected] : texts) {
    const fs::path file = write_case(dir, "bad.json", text);
    const Outcome o = run(runner, {"run", file.string(), "--out", pre.string(), "--overwrite", "--quiet"}, dir);
    INFO(text << "\nstderr: " << o.stderr_text);
    CHECK(o.exit_code == 2);
    CHECK_THAT(o.stderr_text, Contains(expected));
    CHECK(tree(pre) == pre_tree);
    refused += o.exit_code == 2 ? 1 : 0;
  }
  // A missing file, and a bad override on the command line.
  {
    const Outcome o = run(runner, {"run", (dir / "nowhere.json").string(), "--out", pre.string(), "--overwrite"}, dir);
    CHECK(o.exit_code == 2);
    CHECK_THAT(o.stderr_text, Contains("nowhere.json: cannot be read"));
    const fs::path file = write_case(dir, "good.json", coarse_falling().dump(2));
    const Outcome p = run(runner, {"run", file.string(), "--set", "bodies[2].density_kg_m3=1", "--out", pre.string(),
                                   "--overwrite"},
                          dir);
    CHECK(p.exit_code == 2);
    CHECK_THAT(p.stderr_text, Contains("bodies[2].density_kg_m3 = 1: no entry [2] at bodies (it has 1)"));
    CHECK(tree(pre) == pre_tree);
    refused += (o.exit_code == 2) + (p.exit_code == 2);
  }
  const std::size_t total = bad.size() + bad_open.size() + texts.size() + 2;
  std::printf("case files: %d of %zu distinct bad cases refused with exit code 2, nothing written\n", refused, total);
  REQUIRE(refused == int(total));
}

TEST_CASE("case files: walls drawn corner to corner put two particles on a corner, refused by name", "[case]") {
  // A new user's closed box: four segments, each from corner to corner.
  json c = coarse_falling();
  c["walls"] = json::array();
  const double w = 0.02, h = 0.06;
  const auto segment = [&](std::array<double, 2> a, std::array<double, 2> b, std::array<double, 2> n) {
    c["walls"].push_back({{"type", "segment"}, {"from_m", a}, {"to_m", b}, {"normal", n}});
  };
  segment({0, 0}, {w, 0}, {0, 1});
  segment({w, 0}, {w, h}, {-1, 0});
  segment({w, h}, {0, h}, {0, -1});
  segment({0, h}, {0, 0}, {1, 0});
  const CaseDescription d = read_case(c, "corners");
  check_case(d);
  auto sim = build_simulation(d);
  // The first corner: the bottom wall's first particle and the left wall's last.
  REQUIRE_THROWS_WITH(check_particle_layout(*sim), Contains("particles coincide: id 0 (wall 0) at (0, 0) m and id ") &&
                                                       Contains(" (wall 3) at (0, 0) m are 0 m apart"));
  // Stepping it anyway: eq. 29 gives dt = 0 at the first step, refused naming the pair (it used
  // to loop forever in run_until).
  REQUIRE_THROWS_AS(sim->step(), std::invalid_argument);
  try {
    build_simulation(d)->run_until(0.01);
    FAIL("a zero time step was not refused");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Contains("the time step of eq. 29 is 0 s at step 0") && Contains("particles coincide"));
  }
  // Through the runner: exit 2, nothing written.
  TempDir dir;
  const fs::path file = write_case(dir, "corners.json", c.dump(2));
  const Outcome o = run(runner, {"run", file.string(), "--out", (dir / "out").string(), "--quiet"}, dir);
  CHECK(o.exit_code == 2);
  CHECK_THAT(o.stderr_text, Contains("particles coincide"));
  CHECK(!fs::exists(dir / "out"));
}

TEST_CASE("case files: the scenario binaries, ibsph run and run.json's case give the same bytes", "[case][scenario]") {
  TempDir dir;
  const std::string fc = source_dir + "/scenarios/falling_cylinder/case.json";
  const std::string cm = source_dir + "/scenarios/couette_migration/case.json";
  const std::vector<std::string> quiet{"--quiet", "--threads", "1"};
  struct Pair {
    std::string name, binary;
    std::vector<std::string> flags, sets;
  };
  const std::vector<Pair> pairs{
      {"falling, direct", falling_cylinder, {"--dx", "2.5e-4", "--t-end", "0.02", "--snapshot-interval", "0.01"},
       {"numerics.dx0_m=2.5e-4", "t_end_s=0.02", "output.snapshot_interval_s=0.01"}},
      {"falling, ib", falling_cylinder, {"--dx", "2.5e-4", "--t-end", "0.02", "--method", "ib", "--snapshot-interval", "0.01"},
       {"numerics.dx0_m=2.5e-4", "t_end_s=0.02", "solid.method=ib", "output.snapshot_interval_s=0.01"}},
      {"Couette, direct", couette_migration, {"--dx", "2.5e-4", "--t-end", "0.1", "--output-interval", "0.005"},
       {"numerics.dx0_m=2.5e-4", "t_end_s=0.1", "output.record_interval_s=0.005"}},
      {"Couette, ib", couette_migration, {"--dx", "2.5e-4", "--t-end", "0.1", "--method", "ib", "--ib-sweeps", "3"},
       {"numerics.dx0_m=2.5e-4", "t_end_s=0.1", "solid.method=ib", "solid.ib.sweeps=3"}},
  };
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& p = pairs[k];
    INFO(p.name);
    const fs::path a = dir / ("binary_" + std::to_string(k)), b = dir / ("runner_" + std::to_string(k)),
                   again = dir / ("again_" + std::to_string(k));
    REQUIRE(run(p.binary, p.flags + quiet + std::vector<std::string>{"--out", a.string()}, dir).exit_code == 0);
    std::vector<std::string> args{"run", p.binary == falling_cylinder ? fc : cm, "--out", b.string()};
    for (const auto& s : p.sets) args.insert(args.end(), {"--set", s});
    REQUIRE(run(runner, args + quiet, dir).exit_code == 0);
    require_same_outputs(b, a);
    // run.json holds the resolved case; run as a case file it gives the run again.
    REQUIRE(read_json(a / "run.json")["case"] == read_json(b / "run.json")["case"]);
    REQUIRE(run(runner, std::vector<std::string>{"run", (a / "run.json").string(), "--out", again.string()} + quiet, dir)
                .exit_code == 0);
    require_same_outputs(again, a);
  }
}

TEST_CASE("case files: a case with only the keys it needs gets the validated configuration", "[case][scenario]") {
  // The falling cylinder as a newcomer would write it: no numerics, solid or contact block.
  TempDir dir;
  const fs::path file = write_case(dir, "falling_cylinder.json", R"({
  // only what the problem is: the fluid, the box, gravity, the body, the outputs, the end time
  "fluid": {"density_kg_m3": 1000, "mu_Pa_s": 0.01, "sound_speed_m_s": 1.0},
  "domain": {"x_m": [0, 0.02], "y_m": [0, 0.06]},
  "walls": [{"type": "box"}],
  "gravity_m_s2": [0, -9.81],
  "bodies": [{"shape": {"type": "circle", "radius_m": 0.00125}, "density_kg_m3": 1250, "position_m": [0.01, 0.04]}],
  "output": {"record_interval_s": 0.001, "snapshot_interval_s": 0.1},
  "t_end_s": 0.8
})");
  // Its resolved case is the scenario's, but for the name and description: the same defaults,
  // dx0 = R / 12.5 = 1e-4 m included.
  json minimal = write_case(read_case(load_case_file(file), "falling_cylinder"));
  json scenario = write_case(read_case(scenario_case("falling_cylinder"), "falling_cylinder"));
  minimal.erase("description");
  scenario.erase("description");
  REQUIRE(minimal == scenario);
  // And the bytes of the scenario binary (coarse and short, so both override the same keys).
  const fs::path a = dir / "binary", b = dir / "minimal";
  REQUIRE(run(falling_cylinder, {"--dx", "2.5e-4", "--t-end", "0.01", "--quiet", "--threads", "1", "--out", a.string()}, dir)
              .exit_code == 0);
  REQUIRE(run(runner, {"run", file.string(), "--set", "numerics.dx0_m=2.5e-4", "--t-end", "0.01", "--quiet", "--threads",
                       "1", "--out", b.string()},
              dir)
              .exit_code == 0);
  require_same_outputs(b, a);
}

TEST_CASE("case files: ibsph check prints the resolved case, which checks to itself, and writes nothing", "[case][scenario]") {
  TempDir dir;
  const fs::path first = dir / "first.json", second = dir / "second.json";
  const std::string fc = source_dir + "/scenarios/couette_migration/case.json";
  REQUIRE(std::system(("'" + runner + "' check '" + fc + "' > '" + first.string() + "' 2> '" + (dir / "e1").string() + "'")
                          .c_str()) == 0);
  REQUIRE(std::system(("'" + runner + "' check '" + first.string() + "' > '" + second.string() + "' 2> '" +
                       (dir / "e2").string() + "'")
                          .c_str()) == 0);
  CHECK(read_bytes(first) == read_bytes(second));
  CHECK_THAT(read_bytes(dir / "e1"), Contains("case couette_migration: valid") && Contains("particles:"));
  const json resolved = read_json(first);
  CHECK(resolved["fluid"]["nu_m2_s"] == 5e-6);  // the viscosity as the file gives it
  CHECK(!resolved["fluid"].contains("mu_Pa_s"));
  CHECK(resolved["numerics"]["dx0_m"] == 1.0 / 6000);
}

TEST_CASE("case files: docs/case-format.md holds the key reference of this engine", "[case]") {
  // The tables of docs/case-format.md are `ibsph keys`; a key added to a table and not to the
  // document (or the other way round) fails here.
  TempDir dir;
  REQUIRE(std::system(("'" + runner + "' keys > '" + (dir / "keys.md").string() + "'").c_str()) == 0);
  const std::string doc = read_bytes(source_dir + "/docs/case-format.md");
  const std::string keys = read_bytes(dir / "keys.md");
  REQUIRE(!keys.empty());
  CHECK(doc.find(keys) != std::string::npos);
}

TEST_CASE("case files: the README's own case checks, and its bad variant gives the README's message", "[case][scenario]") {
  // The README walks a newcomer through a case file; the file it shows must be valid, and the
  // error it quotes must be what the engine says.
  const std::string readme = read_bytes(source_dir + "/README.md");
  const auto section = readme.find("## Write your own case");
  REQUIRE(section != std::string::npos);
  const auto begin = readme.find("```jsonc\n", section);
  const auto end = readme.find("```\n", begin + 9);
  REQUIRE(begin != std::string::npos);
  REQUIRE(end != std::string::npos);
  const std::string text = readme.substr(begin + 9, end - begin - 9);
  TempDir dir;
  const fs::path file = write_case(dir, "settling.json", text);
  const Outcome ok = run(runner, {"check", file.string()}, dir);
  INFO(ok.stderr_text);
  CHECK(ok.exit_code == 0);
  json c = load_case_file(file);
  set_path(c, "bodies[0].position_m[1]", 0.079);
  const fs::path bad = write_case(dir, "bad.json", c.dump(2));
  const Outcome refused = run(runner, {"run", bad.string(), "--out", (dir / "out").string()}, dir);
  const auto quote = readme.find("error: bodies[0].position_m[1] = 0.079");
  REQUIRE(quote != std::string::npos);
  const std::string quoted_message = readme.substr(quote, readme.find('\n', quote) - quote);
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.stderr_text, Contains(quoted_message));
  CHECK(!fs::exists(dir / "out"));
}
