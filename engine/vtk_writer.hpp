#pragma once
// VTK XML output for ParaView (and any VTK reader): particle and body snapshots as PolyData
// (.vtp) and time collections (.pvd).
//
// Format: VTK XML PolyData, version 1.0, little-endian, every data array in one raw appended
// block with UInt64 size headers (`header_type="UInt64"`, `<AppendedData encoding="raw">`), so
// doubles are stored bit-exactly and nothing is base64- or zlib-encoded. Cells are given the
// way the XML format defines them: a `connectivity` array of point indices and an `offsets`
// array holding the end of each cell in `connectivity`.
//
//   * write_polydata : any PolyData (points, vertex and polyline cells, point/cell/field data).
//   * write_particles: every particle as a point (z = 0) with a vertex cell, and the fields of
//                      the .npy snapshot: id, kind, owner, velocity (3 components, vz = 0), rho, p.
//   * write_bodies   : each body's outline as a closed polyline sampled from its BodyShape, with
//                      the rigid-motion velocity at each outline point and the body's state and
//                      loads as cell data (one cell per body).
//   * Collection     : a .pvd file listing (time, file), rewritten whole after each addition.
//   * SnapshotSeries : the vtk/ folder of a run (particles_NNNNNN.vtp, bodies_NNNNNN.vtp,
//                      particles.pvd, bodies.pvd).
//
// Every file goes through write_file_atomically, so it is whole or absent.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace ibsph {
class Simulation;
}

namespace ibsph::vtk {

// Element types and their VTK type names: Float64, Int32, Int64, UInt8.
using ArrayValues = std::variant<std::span<const double>, std::span<const int32_t>, std::span<const int64_t>,
                                 std::span<const uint8_t>>;

// A named array of tuples, stored tuple by tuple (x0 y0 z0 x1 y1 z1 ... for a 3-vector). The
// values are viewed, not copied.
struct DataArray {
  std::string name;
  ArrayValues values;
  int components = 1;
};

struct PolyData {
  std::span<const double> points;              // x, y, z of each point [m]
  std::span<const int64_t> vert_connectivity;  // vertex cells: point indices
  std::span<const int64_t> vert_offsets;       // end of each vertex cell in vert_connectivity
  std::span<const int64_t> line_connectivity;  // polyline cells: point indices
  std::span<const int64_t> line_offsets;       // end of each polyline cell in line_connectivity
  std::vector<DataArray> point_data;           // one tuple per point
  std::vector<DataArray> cell_data;            // one tuple per cell: vertex cells first, then lines
  std::vector<DataArray> field_data;           // any number of tuples (e.g. TimeValue)
  std::string active_scalars, active_vectors;  // point-data names ParaView colours/glyphs by; may be empty
};

// Writes `data` as a .vtp file. Throws std::invalid_argument if the points are not whole
// triples, an offsets array is not non-decreasing from 0 to its connectivity's size, a point
// index is out of range, a data array's length is not its tuple count times its components, a
// name is empty, repeated within its section or not printable ASCII, or an active name is not a
// point-data array.
void write_polydata(const std::filesystem::path& path, const PolyData& data);

// The particle snapshot of `sim` at its current time, as a .vtp (field data TimeValue [s] and
// Step). Positions are Points with z = 0; point data id (Int32), kind (UInt8: 0 fluid, 1 wall,
// 2 body surface), owner (Int32), velocity (Float64 x3, [m/s], z = 0), rho [kg/m^3], p [Pa].
void write_particles(const std::filesystem::path& path, const Simulation& sim);

// The bodies of `sim` at its current time, as a .vtp: each body's outline a closed polyline of
// `samples_per_body` points (z = 0) taken from BodyShape::surface, which returns the points in
// order along the outline. Point data: body (Int32), velocity (x3, V + omega x r [m/s]). Cell
// data, one cell per body: body, centre (x3) [m], velocity (x3) [m/s], theta [rad],
// omega [rad/s], force (x3) [N/m], torque [N], contact_force (x3) [N/m]. Field data TimeValue, Step.
void write_bodies(const std::filesystem::path& path, const Simulation& sim, int samples_per_body = 128);

// A ParaView collection (.pvd): one DataSet per (time, file), files relative to the .pvd's
// folder. Every add() rewrites the whole file atomically, so a reader always sees a valid list
// of files that already exist (add a file after writing it).
class Collection {
 public:
  explicit Collection(std::filesystem::path path) : path_(std::move(path)) {}
  void add(double time, const std::string& file);
  // Lists a file already written (a resumed run's earlier snapshots) without rewriting anything.
  void restore(double time, const std::string& file) { entries_.emplace_back(time, file); }
  void write() const;
  [[nodiscard]] std::size_t size() const { return entries_.size(); }

 private:
  std::filesystem::path path_;
  std::vector<std::pair<double, std::string>> entries_;
};

// The vtk/ folder of a run:
//   DIR/particles_NNNNNN.vtp, DIR/bodies_NNNNNN.vtp  (NNNNNN = the snapshot index)
//   DIR/particles.pvd, DIR/bodies.pvd                 (every snapshot so far, with its time)
class SnapshotSeries {
 public:
  explicit SnapshotSeries(const std::filesystem::path& dir);  // creates DIR
  // Writes the two .vtp files of snapshot `index`, then rewrites both collections.
  void write(const Simulation& sim, int index);
  // Lists snapshot `index` at `time`, written before a resume, in both collections (no file is
  // written: the next write() lists it again with the new one).
  void restore(int index, double time);

 private:
  std::filesystem::path dir_;
  Collection particles_, bodies_;
};

}  // namespace ibsph::vtk
