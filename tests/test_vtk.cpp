// The VTK XML writer (engine/vtk_writer.hpp). Files are read back by tests/support/vtp_check.py, a reader
// written from the file format's definition (xml.etree + numpy, no engine code), and compared
// bit for bit with values the test knows or with the .npy output of the same run.
// (VTK's own Python module is not installed on the development machines, so it is not used.)
#include "support/temp_dir.hpp"
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/case_builder.hpp"
#include "engine/simulation.hpp"
#include "engine/npy_writer.hpp"
#include "engine/run_driver.hpp"
#include "engine/vtk_writer.hpp"

namespace fs = std::filesystem;
using namespace ibsph;

namespace {

using ibsph::test_support::TempDir;

// Runs tests/support/vtp_check.py with the given arguments; true if every check held.
bool vtp_check(const std::string& arguments) {
  const std::string python = IBSPH_PYTHON;
  if (python.empty()) FAIL("numpy is required to read the .vtp files back: configure with -DIBSPH_PYTHON=<python3 with numpy>");
  const std::string command = "'" + python + "' '" IBSPH_SOURCE_DIR "/tests/support/vtp_check.py' " + arguments;
  return std::system(command.c_str()) == 0;
}

// Built by appending: "'" + std::string trips a GCC 12 -Wrestrict false positive.
std::string quoted(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

}  // namespace

TEST_CASE("vtk: every array type and odd values decode bit-exactly with an independent reader", "[vtk]") {
  TempDir dir;
  using L = std::numeric_limits<double>;
  // Four points, two vertex cells (one of two points) and one polyline.
  const std::vector<double> points{0.1, -0.0, 0, L::denorm_min(), L::max(), 0, 1.0 / 3.0, L::lowest(), 0, -1e-300, 2.5, 0};
  const std::vector<int64_t> vert_conn{0, 3, 1}, vert_off{2, 3};
  const std::vector<int64_t> line_conn{0, 1, 2, 3, 0}, line_off{5};
  const std::vector<double> scalar{L::quiet_NaN(), L::infinity(), -L::infinity(), -0.0};
  const std::vector<double> vector{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, L::epsilon()};
  const std::vector<int32_t> ints{INT32_MIN, INT32_MAX, 0, -1};
  const std::vector<uint8_t> bytes{0, 255, 128, 7};
  const std::vector<int64_t> longs{INT64_MIN, INT64_MAX, (int64_t{1} << 53) + 1};  // one per cell
  const std::vector<double> time{0.1 + 0.2};
  const std::vector<int32_t> tags{5, 6, 7};  // field data: any number of tuples

  vtk::PolyData d;
  d.points = points;
  d.vert_connectivity = vert_conn;
  d.vert_offsets = vert_off;
  d.line_connectivity = line_conn;
  d.line_offsets = line_off;
  d.point_data = {{"scalar", std::span<const double>(scalar)},
                  {"vector", std::span<const double>(vector), 3},
                  {"ints", std::span<const int32_t>(ints)},
                  {"bytes", std::span<const uint8_t>(bytes)}};
  d.cell_data = {{"longs", std::span<const int64_t>(longs)}};
  d.field_data = {{"TimeValue", std::span<const double>(time)}, {"tags", std::span<const int32_t>(tags)}};
  d.active_scalars = std::string("scalar");
  d.active_vectors = std::string("vector");
  vtk::write_polydata(dir / "a.vtp", d);

  // The expected arrays, written with the .npy writer (itself tested against numpy).
  const fs::path expected = dir / "expected";
  fs::create_directories(expected);
  npy::write_array<double>(expected / "Points.Points.npy", points, {4, 3});
  npy::write_array<int64_t>(expected / "Verts.connectivity.npy", vert_conn, {3});
  npy::write_array<int64_t>(expected / "Verts.offsets.npy", vert_off, {2});
  npy::write_array<int64_t>(expected / "Lines.connectivity.npy", line_conn, {5});
  npy::write_array<int64_t>(expected / "Lines.offsets.npy", line_off, {1});
  npy::write_array<double>(expected / "PointData.scalar.npy", scalar, {4});
  npy::write_array<double>(expected / "PointData.vector.npy", vector, {4, 3});
  npy::write_array<int32_t>(expected / "PointData.ints.npy", ints, {4});
  npy::write_array<uint8_t>(expected / "PointData.bytes.npy", bytes, {4});
  npy::write_array<int64_t>(expected / "CellData.longs.npy", longs, {3});
  npy::write_array<double>(expected / "FieldData.TimeValue.npy", time, {1});
  npy::write_array<int32_t>(expected / "FieldData.tags.npy", tags, {3});
  CHECK(vtp_check("arrays " + quoted(dir / "a.vtp") + " " + quoted(expected)));

  // An empty data set is a valid file too.
  vtk::write_polydata(dir / "empty.vtp", vtk::PolyData{});
  fs::create_directories(dir / "none");
  npy::write_array<double>(dir / "none" / "Points.Points.npy", std::span<const double>(), {0, 3});
  CHECK(vtp_check("arrays " + quoted(dir / "empty.vtp") + " " + quoted(dir / "none")));
}

TEST_CASE("vtk: malformed poly data is refused and nothing is written", "[vtk]") {
  TempDir dir;
  const std::vector<double> points{0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::vector<int64_t> conn{0, 1, 2}, off{1, 2, 3}, bad_index{0, 1, 3}, decreasing{2, 1, 3}, short_end{1, 2};
  const std::vector<double> three{1, 2, 3}, two{1, 2};
  const auto base = [&] {
    vtk::PolyData d;
    d.points = points;
    d.vert_connectivity = conn;
    d.vert_offsets = off;
    d.point_data = {{"a", std::span<const double>(three)}};
    return d;
  };
  REQUIRE_NOTHROW(vtk::write_polydata(dir / "good.vtp", base()));
  std::vector<vtk::PolyData> bad(9, base());
  bad[0].points = std::span<const double>(points.data(), 8);
  bad[1].vert_connectivity = bad_index;
  bad[2].vert_offsets = decreasing;
  bad[3].vert_offsets = short_end;
  bad[4].point_data = {{"a", std::span<const double>(two)}};
  bad[5].point_data = {{"a", std::span<const double>(three)}, {"a", std::span<const double>(three)}};
  bad[6].point_data = {{"a\"b", std::span<const double>(three)}};
  bad[7].active_scalars = std::string("missing");
  bad[8].cell_data = {{"c", std::span<const double>(two)}};  // 3 cells
  for (std::size_t k = 0; k < bad.size(); ++k) {
    INFO("case " << k);
    CHECK_THROWS_AS(vtk::write_polydata(dir / "bad.vtp", bad[k]), std::invalid_argument);
    CHECK_FALSE(fs::exists(dir / "bad.vtp"));
  }
}

TEST_CASE("vtk: a run's particle and body files equal its .npy snapshots and body records", "[vtk]") {
  // A cylinder falling from rest in a small closed box: moving bodies, non-zero pressures and
  // velocities everywhere after a few steps.
  const double dx = 2.5e-4, side = 0.01, radius = 0.00125;
  FluidParameters p;
  p.dx0 = dx;
  p.rho0 = 1000;
  p.mu = 0.01;
  p.c = 1;
  p.shifting = ShiftingLaw::xu;  // eq. 30
  p.beta = 0.02;
  p.gravity = {0, -9.81};
  Simulation sim(p, SearchDomain{-dx, side + dx, -dx, side + dx, false, false});
  add_box_walls(sim, DomainSpec{{0, side}, {0, side}}, WallSpec{});  // closed, corners on bottom and top
  sim.add_body(std::make_shared<Circle>(radius), 1250, BodyState{{0.5 * side, 0.6 * side}});
  fill_fluid(sim, DomainSpec{{0, side}, {0, side}}, {}, {});  // the lattice, at rest, at P0, outside the body

  TempDir dir;
  RunSettings settings;
  settings.out = dir / "run";
  settings.t_end = 2.5e-3;
  settings.output_interval = 5e-4;
  settings.snapshot_interval = 1e-3;
  settings.quiet = true;
  settings.vtk = true;
  REQUIRE(run_to_end(sim, settings, {{"method", "direct"}}) == 0);
  REQUIRE(sim.bodies()[0].state.velocity.y < 0);

  // Snapshots at t = 0, ~1e-3, ~2e-3 and the end, each as .npy and as .vtp.
  for (const char* name : {"particles_000000.vtp", "particles_000003.vtp", "bodies_000003.vtp", "particles.pvd",
                           "bodies.pvd"}) {
    INFO(name);
    CHECK(fs::is_regular_file(settings.out / "vtk" / name));
  }
  CHECK(vtp_check("run " + quoted(settings.out) + " --radius " + std::to_string(radius)));
}

TEST_CASE("vtk: a collection is rewritten whole with exact times", "[vtk]") {
  TempDir dir;
  vtk::Collection c(dir / "a.pvd");
  c.add(0.0, "x_000000.vtp");
  c.add(0.1 + 0.2, "x_000001.vtp");
  std::ifstream in(dir / "a.pvd");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  CHECK(text.find("timestep=\"0\" group=\"\" part=\"0\" file=\"x_000000.vtp\"") != std::string::npos);
  CHECK(text.find("timestep=\"0.30000000000000004\" group=\"\" part=\"0\" file=\"x_000001.vtp\"") != std::string::npos);
  CHECK(c.size() == 2);
  // Adding to a collection whose folder is gone fails and keeps the entries it had.
  fs::remove_all(dir.path());
  CHECK_THROWS(c.add(1.0, "x_000002.vtp"));
  CHECK(c.size() == 2);
}
