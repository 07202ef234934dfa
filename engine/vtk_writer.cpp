#include "engine/vtk_writer.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <set>
#include <stdexcept>

#include "engine/atomic_file.hpp"
#include "engine/simulation.hpp"

namespace ibsph::vtk {

// The appended block is the in-memory bytes; the header promises little-endian.
static_assert(std::endian::native == std::endian::little, "the VTK writer assumes a little-endian host");

namespace {

namespace fs = std::filesystem;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("vtk::write_polydata: " + what); }

// Names go verbatim between double quotes of an XML attribute: printable ASCII without the
// characters XML would need escaped.
void check_name(const std::string& name, const std::string& where) {
  if (name.empty()) bad("an array in " + where + " has an empty name");
  for (const char c : name) {
    if (c < 0x20 || c > 0x7e || c == '"' || c == '&' || c == '<' || c == '>') {
      bad("array name '" + name + "' in " + where + " may only contain printable ASCII other than \" & < >");
    }
  }
}

struct ArrayView {
  const char* type;  // VTK type name
  const std::byte* bytes;
  std::size_t size;  // values
  std::size_t size_bytes;
};

ArrayView view(const ArrayValues& values) {
  return std::visit(
      [](auto span) {
        using T = typename decltype(span)::value_type;
        const char* type = std::is_same_v<T, double>    ? "Float64"
                           : std::is_same_v<T, int32_t> ? "Int32"
                           : std::is_same_v<T, int64_t> ? "Int64"
                                                        : "UInt8";
        const auto bytes = std::as_bytes(span);
        return ArrayView{type, bytes.data(), span.size(), bytes.size()};
      },
      values);
}

// Builds the XML part (with the offsets of the appended block filled in) and the list of
// blocks to append after it, in offset order.
class Document {
 public:
  void array(const std::string& indent, const std::string& name, int components, const ArrayValues& values,
             std::size_t tuples) {
    const ArrayView v = view(values);
    xml_ += indent + "<DataArray type=\"" + v.type + "\"";
    if (!name.empty()) xml_ += " Name=\"" + name + "\"";
    if (components != 1) xml_ += " NumberOfComponents=\"" + std::to_string(components) + "\"";
    xml_ += " NumberOfTuples=\"" + std::to_string(tuples) + "\" format=\"appended\" offset=\"" +
            std::to_string(offset_) + "\"/>\n";
    blocks_.push_back(v);
    offset_ += sizeof(uint64_t) + v.size_bytes;
  }
  void line(const std::string& text) { xml_ += text + "\n"; }

  void write(std::ostream& out) const {
    out << xml_ << "  <AppendedData encoding=\"raw\">\n   _";
    for (const ArrayView& b : blocks_) {
      const uint64_t n = b.size_bytes;
      out.write(reinterpret_cast<const char*>(&n), sizeof n);
      out.write(reinterpret_cast<const char*>(b.bytes), std::streamsize(b.size_bytes));
    }
    out << "\n  </AppendedData>\n</VTKFile>\n";
  }

 private:
  std::string xml_;
  std::vector<ArrayView> blocks_;
  std::size_t offset_ = 0;
};

void check_cells(std::span<const int64_t> connectivity, std::span<const int64_t> offsets, std::size_t points,
                 const std::string& what) {
  int64_t previous = 0;
  for (const int64_t o : offsets) {
    if (o < previous) bad(what + " offsets decrease (" + std::to_string(o) + " after " + std::to_string(previous) + ")");
    previous = o;
  }
  if (std::size_t(previous) != connectivity.size()) {
    bad(what + " offsets end at " + std::to_string(previous) + " but the connectivity has " +
        std::to_string(connectivity.size()) + " entries");
  }
  for (const int64_t i : connectivity) {
    if (i < 0 || std::size_t(i) >= points) {
      bad(what + " connectivity refers to point " + std::to_string(i) + " of " + std::to_string(points));
    }
  }
}

void check_section(const std::vector<DataArray>& arrays, std::size_t tuples, const std::string& where,
                   bool any_tuples = false) {
  std::set<std::string> names;
  for (const DataArray& a : arrays) {
    check_name(a.name, where);
    if (!names.insert(a.name).second) bad("array name '" + a.name + "' repeated in " + where);
    if (a.components < 1) bad("array '" + a.name + "' in " + where + " has " + std::to_string(a.components) + " components");
    const std::size_t n = view(a.values).size;
    if (any_tuples ? n % std::size_t(a.components) != 0 : n != tuples * std::size_t(a.components)) {
      bad("array '" + a.name + "' in " + where + " has " + std::to_string(n) + " values for " +
          (any_tuples ? "whole tuples of " : std::to_string(tuples) + " tuples of ") + std::to_string(a.components) +
          " components");
    }
  }
}

std::string time_text(double t) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", t);  // round-trips exactly
  return text;
}

}  // namespace

void write_polydata(const fs::path& path, const PolyData& d) {
  if (d.points.size() % 3 != 0) bad("points hold " + std::to_string(d.points.size()) + " values, not whole triples");
  const std::size_t points = d.points.size() / 3;
  check_cells(d.vert_connectivity, d.vert_offsets, points, "vertex");
  check_cells(d.line_connectivity, d.line_offsets, points, "line");
  const std::size_t cells = d.vert_offsets.size() + d.line_offsets.size();
  check_section(d.point_data, points, "PointData");
  check_section(d.cell_data, cells, "CellData");
  check_section(d.field_data, 0, "FieldData", true);
  const auto is_point_array = [&](const std::string& name) {
    for (const DataArray& a : d.point_data)
      if (a.name == name) return true;
    return false;
  };
  if (!d.active_scalars.empty() && !is_point_array(d.active_scalars)) bad("active scalars '" + d.active_scalars + "' is not a point-data array");
  if (!d.active_vectors.empty() && !is_point_array(d.active_vectors)) bad("active vectors '" + d.active_vectors + "' is not a point-data array");

  Document doc;
  doc.line("<?xml version=\"1.0\"?>");
  doc.line("<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">");
  doc.line(" <PolyData>");
  if (!d.field_data.empty()) {
    doc.line("  <FieldData>");
    for (const DataArray& a : d.field_data) {
      doc.array("   ", a.name, a.components, a.values, view(a.values).size / std::size_t(a.components));
    }
    doc.line("  </FieldData>");
  }
  doc.line("  <Piece NumberOfPoints=\"" + std::to_string(points) + "\" NumberOfVerts=\"" +
           std::to_string(d.vert_offsets.size()) + "\" NumberOfLines=\"" + std::to_string(d.line_offsets.size()) +
           "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");
  std::string point_data = "   <PointData";
  if (!d.active_scalars.empty()) point_data += " Scalars=\"" + d.active_scalars + "\"";
  if (!d.active_vectors.empty()) point_data += " Vectors=\"" + d.active_vectors + "\"";
  doc.line(point_data + ">");
  for (const DataArray& a : d.point_data) doc.array("    ", a.name, a.components, a.values, points);
  doc.line("   </PointData>");
  doc.line("   <CellData>");
  for (const DataArray& a : d.cell_data) doc.array("    ", a.name, a.components, a.values, cells);
  doc.line("   </CellData>");
  doc.line("   <Points>");
  doc.array("    ", "Points", 3, d.points, points);
  doc.line("   </Points>");
  const auto cell_block = [&](const char* tag, std::span<const int64_t> connectivity, std::span<const int64_t> offsets) {
    doc.line(std::string("   <") + tag + ">");
    doc.array("    ", "connectivity", 1, connectivity, connectivity.size());
    doc.array("    ", "offsets", 1, offsets, offsets.size());
    doc.line(std::string("   </") + tag + ">");
  };
  cell_block("Verts", d.vert_connectivity, d.vert_offsets);
  cell_block("Lines", d.line_connectivity, d.line_offsets);
  doc.line("  </Piece>");
  doc.line(" </PolyData>");
  write_file_atomically(path, [&](std::ostream& out) { doc.write(out); });
}

void write_particles(const fs::path& path, const Simulation& sim) {
  const auto& s = sim.store();
  const auto& f = sim.core_fields();
  const std::size_t n = std::size_t(s.size());
  std::vector<double> points(3 * n), velocity(3 * n);
  std::vector<int64_t> connectivity(n), offsets(n);
  const auto x = s[f.x], y = s[f.y], vx = s[f.vx], vy = s[f.vy];
  for (std::size_t i = 0; i < n; ++i) {
    points[3 * i] = x[i];
    points[3 * i + 1] = y[i];
    points[3 * i + 2] = 0;
    velocity[3 * i] = vx[i];
    velocity[3 * i + 1] = vy[i];
    velocity[3 * i + 2] = 0;
    connectivity[i] = int64_t(i);
    offsets[i] = int64_t(i) + 1;
  }
  const double time = sim.time();
  const int64_t step = sim.steps();
  PolyData d;
  d.points = points;
  d.vert_connectivity = connectivity;
  d.vert_offsets = offsets;
  d.point_data = {
      {"id", std::span<const int32_t>(s[f.id].data(), n)},
      {"kind", std::span<const uint8_t>(s[f.kind].data(), n)},
      {"owner", std::span<const int32_t>(s[f.owner].data(), n)},
      {"velocity", std::span<const double>(velocity), 3},
      {"rho", std::span<const double>(s[f.rho].data(), n)},
      {"p", std::span<const double>(s[f.p].data(), n)},
  };
  d.field_data = {{"TimeValue", std::span<const double>(&time, 1)}, {"Step", std::span<const int64_t>(&step, 1)}};
  d.active_scalars = std::string("p");  // not = "p": GCC 12 -Wrestrict false positive
  d.active_vectors = std::string("velocity");
  write_polydata(path, d);
}

void write_bodies(const fs::path& path, const Simulation& sim, int samples_per_body) {
  if (samples_per_body < 3) throw std::invalid_argument("vtk::write_bodies: samples_per_body must be at least 3");
  const auto& bodies = sim.bodies();
  std::vector<double> points, velocity;
  std::vector<int32_t> point_body;
  std::vector<int64_t> connectivity, offsets;
  std::vector<int32_t> body_index;
  std::vector<double> centre, body_velocity, theta, omega, force, torque, contact;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const RigidBody& b = bodies[k];
    const double spacing = 2 * std::numbers::pi * b.shape->bounding_radius() / samples_per_body;
    const SurfaceSamples outline = b.shape->surface(spacing);
    const auto first = int64_t(points.size() / 3);
    for (const Vec2 local : outline.points) {
      const Vec2 r = rotate(local, b.state.angle);
      const Vec2 p = b.state.position + r;
      const Vec2 v = b.state.velocity + cross_z(b.state.angular_velocity, r);
      connectivity.push_back(int64_t(points.size() / 3));
      points.insert(points.end(), {p.x, p.y, 0.0});
      velocity.insert(velocity.end(), {v.x, v.y, 0.0});
      point_body.push_back(int32_t(k));
    }
    if (!outline.points.empty()) connectivity.push_back(first);  // closed
    offsets.push_back(int64_t(connectivity.size()));
    body_index.push_back(int32_t(k));
    centre.insert(centre.end(), {b.state.position.x, b.state.position.y, 0.0});
    body_velocity.insert(body_velocity.end(), {b.state.velocity.x, b.state.velocity.y, 0.0});
    theta.push_back(b.state.angle);
    omega.push_back(b.state.angular_velocity);
    force.insert(force.end(), {b.force.x, b.force.y, 0.0});
    torque.push_back(b.torque);
    contact.insert(contact.end(), {b.contact_force.x, b.contact_force.y, 0.0});
  }
  const double time = sim.time();
  const int64_t step = sim.steps();
  PolyData d;
  d.points = points;
  d.line_connectivity = connectivity;
  d.line_offsets = offsets;
  d.point_data = {{"body", std::span<const int32_t>(point_body)}, {"velocity", std::span<const double>(velocity), 3}};
  d.cell_data = {
      {"body", std::span<const int32_t>(body_index)},
      {"centre", std::span<const double>(centre), 3},
      {"velocity", std::span<const double>(body_velocity), 3},
      {"theta", std::span<const double>(theta)},
      {"omega", std::span<const double>(omega)},
      {"force", std::span<const double>(force), 3},
      {"torque", std::span<const double>(torque)},
      {"contact_force", std::span<const double>(contact), 3},
  };
  d.field_data = {{"TimeValue", std::span<const double>(&time, 1)}, {"Step", std::span<const int64_t>(&step, 1)}};
  d.active_vectors = std::string("velocity");
  write_polydata(path, d);
}

void Collection::add(double time, const std::string& file) {
  entries_.emplace_back(time, file);
  try {
    write();
  } catch (...) {
    entries_.pop_back();  // the file on disk still lists the previous entries
    throw;
  }
}

void Collection::write() const {
  std::string xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                    " <Collection>\n";
  for (const auto& [time, file] : entries_) {
    xml += "  <DataSet timestep=\"" + time_text(time) + "\" group=\"\" part=\"0\" file=\"" + file + "\"/>\n";
  }
  xml += " </Collection>\n</VTKFile>\n";
  write_file_atomically(path_, xml);
}

SnapshotSeries::SnapshotSeries(const fs::path& dir)
    : dir_(dir), particles_(dir / "particles.pvd"), bodies_(dir / "bodies.pvd") {
  fs::create_directories(dir_);
}

namespace {
std::pair<std::string, std::string> snapshot_files(int index) {
  char particles[64], bodies[64];
  std::snprintf(particles, sizeof particles, "particles_%06d.vtp", index);
  std::snprintf(bodies, sizeof bodies, "bodies_%06d.vtp", index);
  return {particles, bodies};
}
}  // namespace

void SnapshotSeries::restore(int index, double time) {
  const auto [particles, bodies] = snapshot_files(index);
  particles_.restore(time, particles);
  bodies_.restore(time, bodies);
}

void SnapshotSeries::write(const Simulation& sim, int index) {
  const auto [particles, bodies] = snapshot_files(index);
  write_particles(dir_ / particles, sim);
  write_bodies(dir_ / bodies, sim);
  particles_.add(sim.time(), particles);
  bodies_.add(sim.time(), bodies);
}

}  // namespace ibsph::vtk
