#include "engine/run_driver.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "engine/atomic_file.hpp"
#include "engine/npy_writer.hpp"
#include "engine/parallel.hpp"
#include "engine/vtk_writer.hpp"

namespace ibsph {

namespace {

using Clock = std::chrono::steady_clock;

npy::RecordTable make_body_table() {
  return npy::RecordTable({{"t", 'f'}, {"body", 'i'}, {"x", 'f'}, {"y", 'f'}, {"theta", 'f'}, {"vx", 'f'},
                           {"vy", 'f'}, {"omega", 'f'}, {"fx", 'f'}, {"fy", 'f'}, {"torque", 'f'},
                           {"contact_fx", 'f'}, {"contact_fy", 'f'}});
}

void record_bodies(const FluidSimulation& sim, npy::RecordTable& table) {
  const auto& bodies = sim.bodies();
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const auto& b = bodies[k];
    table.append({sim.time(), int32_t(k), b.state.position.x, b.state.position.y, b.state.angle, b.state.velocity.x,
                  b.state.velocity.y, b.state.angular_velocity, b.force.x, b.force.y, b.torque, b.contact_force.x,
                  b.contact_force.y});
  }
}

void write_snapshot(const FluidSimulation& sim, const std::filesystem::path& path) {
  const auto& s = sim.store();
  const auto& f = sim.fields();
  const std::size_t n = std::size_t(s.size());
  auto real = [&](FieldId<double> id) { return std::span<const double>(s[id].data(), n); };
  const std::vector<npy::Column> columns{
      {"id", std::span<const int32_t>(s[f.id].data(), n)},
      {"kind", std::span<const uint8_t>(s[f.kind].data(), n)},
      {"owner", std::span<const int32_t>(s[f.owner].data(), n)},
      {"x", real(f.x)},
      {"y", real(f.y)},
      {"vx", real(f.vx)},
      {"vy", real(f.vy)},
      {"rho", real(f.rho)},
      {"p", real(f.p)},
  };
  npy::write_records(path, columns);
}

class Progress {
 public:
  Progress(bool quiet, double t_end) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), t_end_(t_end) {}
  void update(const FluidSimulation& sim, bool force = false) {
    if (quiet_) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (!force && since < (tty_ ? 0.5 : 5.0)) return;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? double(sim.steps()) * sim.store().size() / elapsed : 0;
    const double eta = sim.time() > 0 ? elapsed * (t_end_ - sim.time()) / sim.time() : 0;
    std::fprintf(stderr, "%st = %.5f s / %.5f s, step %lld, dt = %.3e s, %.3g particle-steps/s, ETA %.0f s%s",
                 tty_ ? "\r" : "", sim.time(), t_end_, static_cast<long long>(sim.steps()), sim.last_dt(), rate,
                 std::max(0.0, eta), tty_ ? "   " : "\n");
    std::fflush(stderr);
    last_ = now;
  }
  void finish() {
    if (!quiet_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_, tty_;
  double t_end_;
  Clock::time_point start_ = Clock::now(), last_ = Clock::now();
};

}  // namespace

void prepare_output_folder(const RunSettings& settings) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(settings.out, ec)) {
    if (!fs::is_directory(settings.out, ec)) {
      throw std::invalid_argument("output folder " + settings.out.string() + " exists and is not a folder");
    }
    if (!fs::is_empty(settings.out, ec) && !settings.overwrite) {
      throw std::invalid_argument("output folder " + settings.out.string() +
                                  " exists and is not empty (pass --overwrite to write into it)");
    }
  }
}

int run_to_end(FluidSimulation& sim, const RunSettings& settings, const nlohmann::json& parameters) {
  namespace fs = std::filesystem;
  prepare_output_folder(settings);
  fs::create_directories(settings.out / "snapshots");
  const auto start = Clock::now();
  nlohmann::json run{{"engine", "ibsph"},
                     {"engine_version", IBSPH_VERSION},
                     {"parameters", parameters},
                     {"threads", max_threads()},
                     {"status", "running"},
                     {"particles", sim.store().size()},
                     {"fluid_particles", sim.fluid_count()},
                     {"bodies", sim.bodies().size()},
                     {"steps", 0},
                     {"wall_seconds", 0.0}};
  const auto write_run = [&] { write_file_atomically(settings.out / "run.json", run.dump(2) + "\n"); };
  write_run();

  npy::RecordTable bodies = make_body_table();
  npy::RecordTable snapshots({{"index", 'i'}, {"step", 'l'}, {"t", 'f'}});
  std::optional<vtk::SnapshotSeries> vtk_series;
  if (settings.vtk) vtk_series.emplace(settings.out / "vtk");
  const auto snapshot = [&] {
    const auto index = static_cast<int32_t>(snapshots.rows());
    char name[64];
    std::snprintf(name, sizeof name, "particles_%06d.npy", index);
    write_snapshot(sim, settings.out / "snapshots" / name);
    snapshots.append({index, sim.steps(), sim.time()});
    snapshots.write(settings.out / "snapshots.npy");
    bodies.write(settings.out / "bodies.npy");
    if (vtk_series) vtk_series->write(sim, index);
  };
  record_bodies(sim, bodies);
  snapshot();

  Progress progress(settings.quiet, settings.t_end);
  double next_record = settings.output_interval;
  double next_snapshot = settings.snapshot_interval > 0 ? settings.snapshot_interval : INFINITY;
  int status = 0;
  try {
    while (sim.time() < settings.t_end) {
      sim.step();
      if (sim.time() >= next_record || sim.time() >= settings.t_end) {
        record_bodies(sim, bodies);
        while (next_record <= sim.time()) next_record += settings.output_interval > 0 ? settings.output_interval : INFINITY;
      }
      if (sim.time() >= next_snapshot) {
        snapshot();
        while (next_snapshot <= sim.time()) next_snapshot += settings.snapshot_interval;
      }
      progress.update(sim);
    }
    progress.update(sim, true);
    progress.finish();
    if (snapshots.rows() == 0 || snapshots.column<double>("t").back() < sim.time()) snapshot();
    run["status"] = "completed";
  } catch (const BlowUpError& e) {
    progress.finish();
    // The state in memory is the bad one; the last good snapshot is the previous file on disk.
    bodies.write(settings.out / "bodies.npy");
    run["status"] = "blew up";
    run["error"] = e.what();
    std::cerr << "error: " << e.what() << "\n";
    status = exit_blow_up;
  }
  run["steps"] = sim.steps();
  run["t_end_reached"] = sim.time();
  run["wall_seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
  write_run();
  return status;
}

}  // namespace ibsph
