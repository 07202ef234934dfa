#include "engine/run_driver.hpp"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>

#include "engine/atomic_file.hpp"
#include "engine/checkpoint.hpp"
#include "engine/npy_writer.hpp"
#include "engine/parallel.hpp"
#include "engine/vtk_writer.hpp"

namespace ibsph {

namespace {

using Clock = std::chrono::steady_clock;

npy::RecordTable make_body_table() {
  return npy::RecordTable({{"t", 'f'}, {"body", 'i'}, {"x", 'f'}, {"y", 'f'}, {"theta", 'f'}, {"vx", 'f'},
                           {"vy", 'f'}, {"omega", 'f'}, {"fx", 'f'}, {"fy", 'f'}, {"torque", 'f'},
                           {"contact_fx", 'f'}, {"contact_fy", 'f'}, {"contact_torque", 'f'}});
}

npy::RecordTable make_fluid_table() {
  return npy::RecordTable({{"t", 'f'}, {"mass", 'f'}, {"momentum_x", 'f'}, {"momentum_y", 'f'},
                           {"kinetic_energy", 'f'}, {"max_speed", 'f'}, {"mean_density", 'f'}, {"min_density", 'f'},
                           {"max_density", 'f'}, {"particles", 'i'}, {"entered_mass", 'f'}, {"left_mass", 'f'}});
}

void record_fluid(const Simulation& sim, npy::RecordTable& table) {
  const FluidMonitor m = sim.monitor();
  const OpenBoundaryTotals& open = sim.open_boundary_totals();
  table.append({sim.time(), m.mass, m.momentum.x, m.momentum.y, m.kinetic_energy, m.max_speed, m.mean_density,
                m.min_density, m.max_density, int32_t(m.particles), open.entered_mass, open.left_mass});
}

void record_bodies(const Simulation& sim, npy::RecordTable& table) {
  const auto& bodies = sim.bodies();
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const auto& b = bodies[k];
    table.append({sim.time(), int32_t(k), b.state.position.x, b.state.position.y, b.state.angle, b.state.velocity.x,
                  b.state.velocity.y, b.state.angular_velocity, b.force.x, b.force.y, b.torque, b.contact_force.x,
                  b.contact_force.y, b.contact_torque});
  }
}

void write_snapshot(const Simulation& sim, const std::filesystem::path& path) {
  const auto& s = sim.store();
  const auto& f = sim.core_fields();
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
  Progress(bool quiet, double t_start, double t_end)
      : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), t_start_(t_start), t_end_(t_end) {}
  void update(const Simulation& sim, bool force = false) {
    if (quiet_) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (!force && since < (tty_ ? 0.5 : 5.0)) return;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? double(sim.steps() - steps_start_) * sim.store().size() / elapsed : 0;
    const double done = sim.time() - t_start_;
    const double eta = done > 0 ? elapsed * (t_end_ - sim.time()) / done : 0;
    std::fprintf(stderr, "%st = %.5f s / %.5f s, step %lld, dt = %.3e s, %.3g particle-steps/s, ETA %.0f s%s",
                 tty_ ? "\r" : "", sim.time(), t_end_, static_cast<long long>(sim.steps()), sim.last_dt(), rate,
                 std::max(0.0, eta), tty_ ? "   " : "\n");
    std::fflush(stderr);
    last_ = now;
  }
  void start(const Simulation& sim) { steps_start_ = sim.steps(); }
  void finish() {
    if (!quiet_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_, tty_;
  double t_start_, t_end_;
  int64_t steps_start_ = 0;
  Clock::time_point start_ = Clock::now(), last_ = Clock::now();
};

// ---- SIGINT / SIGTERM ------------------------------------------------------------------------

// Set by the handler, read by the run loop after each step. Writing a volatile sig_atomic_t is
// all the handler does: async-signal-safe.
volatile std::sig_atomic_t stop_signal = 0;

extern "C" void on_stop_signal(int signal_number) { stop_signal = signal_number; }

// Installs the handler for the lifetime of a run and restores the previous dispositions after.
// SA_RESETHAND: a second Ctrl-C while the checkpoint is being written kills the process at once
// (the previous checkpoint, if any, stays whole: files are replaced atomically).
class StopSignals {
 public:
  StopSignals() {
    stop_signal = 0;
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART | SA_RESETHAND;
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

const char* signal_name(int s) { return s == SIGINT ? "SIGINT" : s == SIGTERM ? "SIGTERM" : "a signal"; }

// ---- checkpoint payload ----------------------------------------------------------------------
// [case JSON] [Simulation::save_state] [driver state: next record, snapshot and
// checkpoint times, wall seconds and resumes so far, the bodies, fluid and snapshots tables]

std::filesystem::path checkpoint_path(const RunSettings& s) { return s.out / "checkpoint.bin"; }

char type_code(const npy::ColumnValues& v) {
  static constexpr char codes[] = {'f', 'i', 'l', 'u'};
  return codes[v.index()];
}

void put_table(CheckpointWriter& out, const npy::RecordTable& table) {
  out.put(uint64_t(table.rows()));
  const auto columns = table.columns();
  out.put(uint64_t(columns.size()));
  for (const auto& c : columns) {
    out.put_string(c.name);
    out.put(type_code(c.values));
    std::visit([&](auto values) { out.put_array(values); }, c.values);
  }
}

// Fills `table` (empty, with the expected fields) with the rows of a table put by put_table.
void get_table(CheckpointReader& in, npy::RecordTable& table, const std::string& what) {
  const auto rows = std::size_t(in.get<uint64_t>());
  const auto fields = in.get<uint64_t>();
  const auto expected = table.columns();
  if (fields != expected.size()) in.fail(what + " has " + std::to_string(fields) + " fields, expected " + std::to_string(expected.size()));
  std::vector<std::vector<npy::RecordTable::Value>> cells(rows);
  for (const auto& c : expected) {
    const std::string name = in.get_string();
    const char type = in.get<char>();
    if (name != c.name || type != type_code(c.values)) in.fail(what + ": field '" + name + "' where '" + c.name + "' was expected");
    std::visit(
        [&](auto empty) {
          using T = typename decltype(empty)::value_type;
          std::vector<std::remove_const_t<T>> values(rows);
          in.get_array(std::span<std::remove_const_t<T>>(values), what + " field '" + c.name + "'");
          for (std::size_t r = 0; r < rows; ++r) cells[r].emplace_back(values[r]);
        },
        c.values);
  }
  table.reserve(rows);
  for (const auto& row : cells) table.append(std::span<const npy::RecordTable::Value>(row));
}

// The leaves where two JSON documents differ, as "path = old in the checkpoint, new now".
void list_differences(const json& was, const json& now, const std::string& path, std::vector<std::string>& out) {
  if (was.is_object() && now.is_object()) {
    for (const auto& [key, value] : was.items()) {
      const std::string at = path.empty() ? key : path + "." + key;
      list_differences(value, now.contains(key) ? now.at(key) : json(), at, out);
    }
    for (const auto& [key, value] : now.items()) {
      if (!was.contains(key)) list_differences(json(), value, path.empty() ? key : path + "." + key, out);
    }
    return;
  }
  if (was.is_array() && now.is_array() && was.size() == now.size()) {
    for (std::size_t k = 0; k < was.size(); ++k) {
      list_differences(was[k], now[k], path + "[" + std::to_string(k) + "]", out);
    }
    return;
  }
  if (was != now) {
    out.push_back(path + " = " + (was.is_null() ? "(absent)" : was.dump()) + " in the checkpoint, " +
                  (now.is_null() ? "(absent)" : now.dump()) + " now");
  }
}

// The case without its end time, which is not part of the physics: a run may be resumed to a
// later end than the one it was started for.
json without_end(json c) {
  if (c.is_object()) c.erase("t_end_s");
  return c;
}

// Reads the checkpoint and checks it was written for this case; the reader is left at the
// solver's state. `stored_t_end`, if given, receives the end time of the run that wrote it.
CheckpointReader open_checkpoint(const RunSettings& settings, const json& case_json, double* stored_t_end = nullptr) {
  CheckpointReader in = read_checkpoint_file(checkpoint_path(settings));
  const std::string stored = in.get_string();
  json old;
  try {
    old = json::parse(stored);
  } catch (const json::exception&) {
    in.fail("unreadable case");
  }
  if (stored_t_end != nullptr) {
    *stored_t_end = old.is_object() && old.contains("t_end_s") && old["t_end_s"].is_number()
                        ? old["t_end_s"].get<double>()
                        : std::numeric_limits<double>::quiet_NaN();
  }
  if (stored == case_json.dump()) return in;
  if (without_end(old) == without_end(case_json)) return in;
  if (old.is_object() && case_json.is_object() && old.value("name", "") != case_json.value("name", "")) {
    in.fail("was written by the case " + old.value("name", std::string("?")) + ", not by " +
            case_json.value("name", std::string("?")));
  }
  std::vector<std::string> differences;
  list_differences(old, case_json, "", differences);
  std::string diff;
  for (std::size_t k = 0; k < std::min<std::size_t>(4, differences.size()); ++k) diff += (k ? ", " : "") + differences[k];
  if (differences.size() > 4) diff += " and " + std::to_string(differences.size() - 4) + " more";
  in.fail("was written for another case (" + (diff.empty() ? std::string("it differs") : diff) +
          "); resume with the case and flags of the interrupted run");
}

// A completed run's run.json says "completed"; its checkpoint (kept) is the state at its end.
// Resuming it to that same end is nothing to do (true), to an earlier one is refused, to a later
// one continues from the checkpoint (false, as for a folder that holds no completed run).
bool resume_finds_completed_run(const RunSettings& settings, const json& case_json) {
  std::ifstream in(settings.out / "run.json");
  if (!in) return false;
  json run;
  try {
    run = json::parse(in);
  } catch (const json::exception&) {
    return false;
  }
  if (!run.is_object() || run.value("status", "") != "completed" || !run.contains("case") ||
      !run["case"].is_object() || !run["case"].contains("t_end_s") || !run["case"]["t_end_s"].is_number()) {
    return false;
  }
  if (without_end(run["case"]) != without_end(case_json)) {
    throw std::invalid_argument("--resume " + settings.out.string() +
                                ": the run there completed (run.json) for another case; nothing to resume");
  }
  const double end = run["case"]["t_end_s"].get<double>();
  if (settings.t_end == end) return true;
  if (settings.t_end < end) {
    throw std::invalid_argument("t_end_s = " + format_number(settings.t_end) + ": the run in " +
                                settings.out.string() + " completed to t_end_s = " + format_number(end) +
                                " s; a resumed run must end later than that");
  }
  return false;
}

}  // namespace

void prepare_output_folder(const RunSettings& settings, const json& case_json) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (settings.resume) {
    if (!fs::is_directory(settings.out, ec)) {
      throw std::invalid_argument("--resume " + settings.out.string() + ": no such output folder");
    }
    if (resume_finds_completed_run(settings, case_json)) return;
    (void)open_checkpoint(settings, case_json);
    return;
  }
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

int run_to_end(Simulation& sim, const RunSettings& settings, const json& case_json) {
  namespace fs = std::filesystem;
  if (!settings.resume) prepare_output_folder(settings, case_json);
  if (settings.resume && resume_finds_completed_run(settings, case_json)) {
    std::cerr << "the run in " << settings.out.string() << " has completed to t_end_s = "
              << format_number(settings.t_end) << " s; nothing to resume (a later --t-end continues it)\n";
    return 0;
  }
  const StopSignals signals;  // from here on SIGINT / SIGTERM stop the run after its current step
  const auto start = Clock::now();
  npy::RecordTable bodies = make_body_table();
  npy::RecordTable fluid = make_fluid_table();
  npy::RecordTable snapshots({{"index", 'i'}, {"step", 'l'}, {"t", 'f'}});
  double next_record = settings.output_interval;
  double next_snapshot = settings.snapshot_interval > 0 ? settings.snapshot_interval : INFINITY;
  double next_checkpoint = settings.checkpoint_interval > 0 ? settings.checkpoint_interval : INFINITY;
  double wall_seconds_before = 0;  // of the sessions before a resume
  int64_t resumes = 0;
  if (settings.resume) {
    // Everything is read and checked before anything is written.
    double checkpoint_end = 0;  // the end of the run that wrote the checkpoint
    CheckpointReader in = open_checkpoint(settings, case_json, &checkpoint_end);
    sim.load_state(in);
    next_record = in.get<double>();
    next_snapshot = in.get<double>();
    next_checkpoint = in.get<double>();
    wall_seconds_before = in.get<double>();
    resumes = in.get<int64_t>() + 1;
    get_table(in, bodies, "the bodies table");
    get_table(in, fluid, "the fluid table");
    get_table(in, snapshots, "the snapshots table");
    if (!in.at_end()) in.fail("has trailing bytes (written by another engine version?)");
    // A checkpoint at or past the end it was written for is the last one of a run that reached
    // its end (killed before it finished its outputs): resumed to that end, it only finishes them.
    const bool finishing = settings.t_end == checkpoint_end && sim.time() >= settings.t_end;
    if (!(settings.t_end > sim.time()) && !finishing) {
      throw std::invalid_argument("t_end_s = " + format_number(settings.t_end) + ": the checkpoint in " +
                                  settings.out.string() + " is at t = " + format_number(sim.time()) +
                                  " s; a resumed run must end later than that");
    }
    // The checkpoint interval may change on a resume; the next one is counted from here then.
    if (settings.checkpoint_interval <= 0) {
      next_checkpoint = INFINITY;
    } else if (!std::isfinite(next_checkpoint)) {
      next_checkpoint = sim.time() + settings.checkpoint_interval;
    }
  }
  const double t_start = sim.time();
  const int64_t steps_start = sim.steps();

  json run{{"engine", "ibsph"},
                     {"engine_version", IBSPH_VERSION},
                     {"case", case_json},
                     {"threads", max_threads()},
                     {"checkpoint_interval_s", settings.checkpoint_interval},
                     {"status", "running"},
                     {"particles", sim.store().size()},
                     {"fluid_particles", sim.fluid_count()},
                     {"bodies", sim.bodies().size()},
                     {"steps", sim.steps()},
                     {"neighbour_builds", sim.neighbour_builds()},
                     {"wall_seconds", wall_seconds_before}};
  if (settings.resume) {
    run["resumes"] = resumes;
    run["resumed_from"] = {{"step", steps_start}, {"t", t_start}};
  }
  const auto write_run = [&] { write_file_atomically(settings.out / "run.json", pretty_json(run)); };
  const auto write_tables = [&] {
    snapshots.write(settings.out / "snapshots.npy");
    bodies.write(settings.out / "bodies.npy");
    fluid.write(settings.out / "fluid.npy");
  };
  std::optional<vtk::SnapshotSeries> vtk_series;
  if (settings.vtk) {
    vtk_series.emplace(settings.out / "vtk");
    // A resumed run's collections list the snapshots written before it, too.
    const auto index = snapshots.column<int32_t>("index");
    const auto time = snapshots.column<double>("t");
    for (std::size_t k = 0; k < snapshots.rows(); ++k) vtk_series->restore(index[k], time[k]);
  }
  const auto snapshot = [&] {
    const auto index = static_cast<int32_t>(snapshots.rows());
    char name[64];
    std::snprintf(name, sizeof name, "particles_%06d.npy", index);
    write_snapshot(sim, settings.out / "snapshots" / name);
    snapshots.append({index, sim.steps(), sim.time()});
    write_tables();
    if (vtk_series) vtk_series->write(sim, index);
  };
  const auto wall_seconds = [&] {
    return wall_seconds_before + std::chrono::duration<double>(Clock::now() - start).count();
  };
  const auto write_checkpoint = [&] {
    CheckpointWriter out;
    out.put_string(case_json.dump());
    sim.save_state(out);
    out.put(next_record);
    out.put(next_snapshot);
    out.put(next_checkpoint);
    out.put(wall_seconds());
    out.put(resumes);
    put_table(out, bodies);
    put_table(out, fluid);
    put_table(out, snapshots);
    write_checkpoint_file(checkpoint_path(settings), out);
  };

  if (!settings.resume) {
    fs::create_directories(settings.out / "snapshots");
    fs::remove(checkpoint_path(settings));  // a stale one from an overwritten run
    write_run();
    record_bodies(sim, bodies);
    record_fluid(sim, fluid);
    snapshot();
  } else {
    write_run();
  }

  Progress progress(settings.quiet, t_start, settings.t_end);
  progress.start(sim);
  int status = 0;
  int64_t checkpoint_step = settings.resume ? sim.steps() : -1;  // the step of the checkpoint on disk
  try {
    while (sim.time() < settings.t_end) {
      sim.step();
      if (sim.time() >= next_record) {
        record_bodies(sim, bodies);
        record_fluid(sim, fluid);
        // An interval of 0 records every step: next_record stays at or below the time.
        if (settings.output_interval > 0)
          while (next_record <= sim.time()) next_record += settings.output_interval;
      }
      if (sim.time() >= next_snapshot) {
        snapshot();
        while (next_snapshot <= sim.time()) next_snapshot += settings.snapshot_interval;
      }
      bool checkpointed = false;
      if (sim.time() >= next_checkpoint) {
        while (next_checkpoint <= sim.time()) next_checkpoint += settings.checkpoint_interval;
        write_checkpoint();
        checkpointed = true;
        checkpoint_step = sim.steps();
      }
      // The hidden test hook goes through the real signal path: handler, flag, check.
      if (settings.debug_stop_after_steps > 0 && sim.steps() == settings.debug_stop_after_steps) std::raise(SIGINT);
      if (const int sig = stop_signal; sig != 0) {
        progress.finish();
        write_tables();
        if (!checkpointed) write_checkpoint();
        char where[160];
        std::snprintf(where, sizeof where, "interrupted by %s at step %lld, t = %.9g s", signal_name(sig),
                      static_cast<long long>(sim.steps()), sim.time());
        const std::string message = std::string(where) + ": checkpoint written to " +
                                    checkpoint_path(settings).string() +
                                    "; to continue, run the same command again with --resume " +
                                    settings.out.string();
        run["status"] = "interrupted";
        run["error"] = message;
        run["steps"] = sim.steps();
        run["neighbour_builds"] = sim.neighbour_builds();
        run["t_end_reached"] = sim.time();
        run["wall_seconds"] = wall_seconds();
        write_run();
        std::cerr << message << "\n";
        return 128 + sig;
      }
      progress.update(sim);
    }
    progress.update(sim, true);
    progress.finish();
    // The end's checkpoint is taken before the end's own record and snapshot (off the schedules),
    // so that a resume to a later end continues as if the run had never stopped.
    if (checkpoint_step != sim.steps()) write_checkpoint();
    if (fluid.rows() == 0 || fluid.column<double>("t").back() < sim.time()) {
      record_bodies(sim, bodies);
      record_fluid(sim, fluid);
    }
    if (snapshots.rows() == 0 || snapshots.column<double>("t").back() < sim.time()) snapshot();
    write_tables();
    run["status"] = "completed";
  } catch (const BlowUpError& e) {
    progress.finish();
    // The state in memory is the bad one; the last good snapshot is the previous file on disk.
    write_tables();
    char last[64];
    std::snprintf(last, sizeof last, "particles_%06d.npy", static_cast<int>(snapshots.rows()) - 1);
    const fs::path last_good = settings.out / "snapshots" / last;
    const std::string message = std::string(e.what()) + "; last good snapshot: " + last_good.string() +
                                " (step " + std::to_string(snapshots.column<int64_t>("step").back()) + ")";
    run["status"] = "blew up";
    run["error"] = message;
    run["last_good_snapshot"] = last_good.string();
    std::cerr << "error: " << message << "\n";
    status = exit_blow_up;
  }
  run["steps"] = sim.steps();
  run["neighbour_builds"] = sim.neighbour_builds();
  run["t_end_reached"] = sim.time();
  run["wall_seconds"] = wall_seconds();
  write_run();
  return status;
}

}  // namespace ibsph
