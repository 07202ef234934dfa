#pragma once
// What every scenario binary shares: the run flags (output, end time, intervals, checkpoints,
// resume, threads, method, debug), the input rules, and the mapping of failures to exit codes
// (2 bad input, 3 blow-up, 130 / 143 stopped by SIGINT / SIGTERM with a checkpoint, 1 anything else).
//
// Every input rule lives in one helper below; a scenario calls them for its flags before anything
// is built or written, and each failure is an std::invalid_argument whose message starts with the
// flag and its value and states the rule ("--dx -0.001: must be positive and finite").
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "engine/simulation.hpp"
#include "engine/parallel.hpp"
#include "engine/run_driver.hpp"

namespace ibsph::scenario {

inline constexpr int exit_bad_input = 2;

struct CommonOptions {
  RunSettings run;
  int threads = 0;                // 0 = OpenMP's default
  std::string method = "direct";  // solid-boundary treatment of the bodies
  std::string resume;             // --resume DIR: continue the run in DIR
  double debug_dt_factor = 1;     // debug: multiplies the eq. 29 time step
  int ib_sweeps = 1;                 // --method ib: forcing sweeps per stage (1 = the paper)
  double ib_marker_spacing = 1.0;    // --method ib: marker spacing [dx0]
  // --method ib: markers moved inward by this [dx0]. 0 is the paper's placement (on the surface);
  // the default 0.75 is what both benchmarks pass with (README, "Benchmarks at the paper's
  // resolution": the diffuse forcing otherwise makes the body act larger than R).
  double ib_marker_retraction = 0.75;
  // Skin of the neighbour lists [dx0]: the engine's default (FluidParameters).
  double neighbour_skin = FluidParameters{}.neighbour_skin_dx0;

  [[nodiscard]] bool immersed_boundary() const { return method == "ib"; }
};

inline void add_common_options(CLI::App& app, CommonOptions& o, double t_end, double output_interval,
                               double snapshot_interval, const std::string& default_out) {
  o.run.t_end = t_end;
  o.run.output_interval = output_interval;
  o.run.snapshot_interval = snapshot_interval;
  o.run.out = default_out;
  app.add_option("--out", o.run.out, "output folder")->capture_default_str();
  app.add_option("--t-end", o.run.t_end, "simulated end time [s]")->capture_default_str();
  app.add_option("--output-interval", o.run.output_interval, "interval of the body records in bodies.npy [s] (0: every step)")
      ->capture_default_str();
  app.add_option("--snapshot-interval", o.run.snapshot_interval,
                 "interval of the particle snapshots [s] (0: first and last only)")
      ->capture_default_str();
  app.add_option("--checkpoint-interval", o.run.checkpoint_interval,
                 "write OUT/checkpoint.bin every this many simulated seconds [s] (0: only when stopped by "
                 "SIGINT/SIGTERM)")
      ->capture_default_str();
  app.add_flag("--overwrite", o.run.overwrite, "write into a non-empty output folder (no effect with --resume)");
  app.add_option("--resume", o.resume,
                 "continue the interrupted run in DIR from DIR/checkpoint.bin: the run's command again, plus "
                 "--resume DIR");
  app.add_option("--threads", o.threads, "OpenMP threads (0: OpenMP's default)")->capture_default_str();
  app.add_option("--method", o.method, "solid-boundary treatment of the bodies: direct or ib")->capture_default_str();
  app.add_flag("--vtk", o.run.vtk,
               "also write the snapshots for ParaView: OUT/vtk/particles_NNNNNN.vtp, bodies_NNNNNN.vtp, "
               "particles.pvd, bodies.pvd");
  app.add_option("--ib-sweeps", o.ib_sweeps,
                 "--method ib: forcing sweeps per stage (1 = the paper; more = multi-direct forcing)")
      ->capture_default_str();
  app.add_option("--ib-marker-spacing", o.ib_marker_spacing, "--method ib: marker spacing on the body surface [dx0]")
      ->capture_default_str();
  app.add_option("--ib-retraction", o.ib_marker_retraction,
                 "--method ib: markers moved inward from the surface by this [dx0] (0 = on the surface, the "
                 "paper's placement; the default compensates the width of the diffuse interface)")
      ->capture_default_str();
  app.add_option("--neighbour-skin", o.neighbour_skin,
                 "skin of the neighbour lists [dx0]: lists reach the support plus this and are rebuilt (with "
                 "the Morton sort) once a particle has moved half of it (0: whenever anything moved); "
                 "speed only, the pairs inside the support are always all listed")
      ->capture_default_str();
  app.add_flag("--quiet", o.run.quiet, "no progress line on stderr");
  app.add_option("--debug-dt-factor", o.debug_dt_factor,
                 "debug: multiply the eq. 29 time step by this factor (> 1 makes the run unstable)")
      ->capture_default_str()
      ->group("Debug");
  // Hidden (tests): raise SIGINT after this step, through the real signal handler.
  app.add_option("--debug-stop-after-steps", o.run.debug_stop_after_steps)->group("");
}

// ---- one helper per rule ---------------------------------------------------------------------

inline std::string format_value(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

[[noreturn]] inline void refuse(const std::string& flag, double value, const std::string& rule) {
  throw std::invalid_argument(flag + " " + format_value(value) + ": " + rule);
}

inline void require_finite(const std::string& flag, double v) {
  if (!std::isfinite(v)) refuse(flag, v, "must be finite");
}
inline void require_positive(const std::string& flag, double v) {
  if (!(v > 0) || !std::isfinite(v)) refuse(flag, v, "must be positive and finite");
}
inline void require_non_negative(const std::string& flag, double v) {
  if (!(v >= 0) || !std::isfinite(v)) refuse(flag, v, "must be >= 0 and finite");
}
inline void require_between(const std::string& flag, double v, double low, double high) {
  if (!(v > low && v < high)) refuse(flag, v, "must lie in (" + format_value(low) + ", " + format_value(high) + ")");
}

// Particle shifting: the law and its coefficient (section 3.9 of DESIGN; kernels/shifting.hpp).
struct ShiftingOptions {
  std::string law = "fickian";
  double beta = 0;       // eq. 30
  double fickian_a = 2;  // Fickian: D = A (h/2) V_max dt
};

inline void add_shifting_options(CLI::App& app, ShiftingOptions& o) {
  app.add_option("--shifting", o.law, "particle shifting law: fickian (Lind/Sun, continuous) or xu (eq. 30)")
      ->capture_default_str();
  app.add_option("--beta", o.beta, "shifting coefficient of eq. 30 (--shifting xu) [-]")->capture_default_str();
  app.add_option("--shifting-a", o.fickian_a, "Fickian shifting coefficient A, D = A (h/2) V_max dt [-]")
      ->capture_default_str();
}

inline void apply_shifting_options(const ShiftingOptions& o, FluidParameters& p) {
  if (o.law == "xu") {
    p.shifting = ShiftingLaw::xu;
  } else if (o.law == "fickian") {
    p.shifting = ShiftingLaw::fickian;
  } else {
    throw std::invalid_argument("--shifting " + o.law + ": unknown law (fickian or xu)");
  }
  require_non_negative("--beta", o.beta);
  require_non_negative("--shifting-a", o.fickian_a);
  p.beta = o.beta;
  p.fickian_a = o.fickian_a;
}

// Checks shared by every scenario; resolves --resume DIR into the run settings (the output folder
// becomes DIR; --out, if given, must name the same folder).
inline void validate_common(const CLI::App& app, CommonOptions& o) {
  if (o.method != "direct" && o.method != "ib") throw std::invalid_argument("--method " + o.method + ": unknown method (direct or ib)");
  if (o.ib_sweeps < 1) refuse("--ib-sweeps", o.ib_sweeps, "must be >= 1");
  require_positive("--ib-marker-spacing", o.ib_marker_spacing);
  require_non_negative("--ib-retraction", o.ib_marker_retraction);
  require_non_negative("--neighbour-skin", o.neighbour_skin);
  require_positive("--t-end", o.run.t_end);
  require_non_negative("--output-interval", o.run.output_interval);
  require_non_negative("--snapshot-interval", o.run.snapshot_interval);
  require_non_negative("--checkpoint-interval", o.run.checkpoint_interval);
  if (o.threads < 0) refuse("--threads", o.threads, "must be >= 0");
  require_positive("--debug-dt-factor", o.debug_dt_factor);
  if (o.run.debug_stop_after_steps < 0) refuse("--debug-stop-after-steps", double(o.run.debug_stop_after_steps), "must be >= 0");
  if (!o.resume.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (app.count("--out") > 0 && fs::weakly_canonical(o.run.out, ec) != fs::weakly_canonical(o.resume, ec)) {
      throw std::invalid_argument("--out " + o.run.out.string() + ": differs from --resume " + o.resume +
                                  "; a run resumes into its own folder (drop --out)");
    }
    o.run.out = o.resume;
    o.run.resume = true;
  }
}

// The method switch into the solver's parameters (dx0 already set).
inline void apply_method(const CommonOptions& o, FluidParameters& p) {
  p.body_method = o.immersed_boundary() ? BodyMethod::immersed_boundary : BodyMethod::direct;
  p.ib_sweeps = o.ib_sweeps;
  p.ib_marker_spacing_dx0 = o.ib_marker_spacing;
  p.ib_marker_retraction_dx0 = o.ib_marker_retraction;
  p.neighbour_skin_dx0 = o.neighbour_skin;
}

// The method's entries of run.json's parameters.
inline void record_method(const CommonOptions& o, const FluidParameters& p, nlohmann::json& parameters) {
  parameters["method"] = o.method;
  parameters["neighbour_skin_dx0"] = p.neighbour_skin_dx0;
  if (o.immersed_boundary()) {
    parameters["ib_sweeps"] = p.ib_sweeps;
    parameters["ib_marker_spacing_m"] = p.ib_marker_spacing_dx0 * p.dx0;
    parameters["ib_marker_retraction_m"] = p.ib_marker_retraction_dx0 * p.dx0;
  }
}

// The body must be resolved by a few particles per radius for the surface ring and the fluid
// around it to be meaningful (issue 9's rule); dx must be positive.
inline void validate_resolution(double dx, double radius) {
  require_positive("--dx", dx);
  if (radius / dx < 4) {
    refuse("--dx", dx, "only " + format_value(radius / dx) + " particles per radius " + format_value(radius) +
                           " m; at least 4 are needed");
  }
}

// Where a body may start: its centre inside the domain [x0, x1] x [y0, y1] (x may be periodic,
// then only y has walls), and its surface at least one spacing dx from every wall, so that the
// ring of body particles and the wall's layer do not overlap.
struct Box {
  double x0, x1, y0, y1;
  bool periodic_x = false;
};
inline void validate_body_placement(double cx, double cy, double radius, double dx, const Box& box) {
  require_finite("--start-x", cx);
  require_finite("--start-y", cy);
  const std::string domain = "[" + format_value(box.x0) + ", " + format_value(box.x1) + "] x [" +
                             format_value(box.y0) + ", " + format_value(box.y1) + "] m";
  if (box.periodic_x ? !(cx >= box.x0 && cx < box.x1) : !(cx > box.x0 && cx < box.x1)) {
    refuse("--start-x", cx, "the body's centre lies outside the domain " + domain);
  }
  if (!(cy > box.y0 && cy < box.y1)) refuse("--start-y", cy, "the body's centre lies outside the domain " + domain);
  const std::string rule = "; its surface must be at least dx0 = " + format_value(dx) + " m from every wall";
  const auto check_wall = [&](const char* flag, double centre, double wall, const char* axis) {
    const double gap = std::abs(centre - wall) - radius;
    if (gap < dx) {
      refuse(flag, centre,
             "the body (radius " + format_value(radius) + " m) " + (gap < 0 ? "overlaps" : "is closer than dx0 to") +
                 " the wall at " + axis + " = " + format_value(wall) + " m" + rule);
    }
  };
  if (!box.periodic_x) {
    check_wall("--start-x", cx, box.x0, "x");
    check_wall("--start-x", cx, box.x1, "x");
  }
  check_wall("--start-y", cy, box.y0, "y");
  check_wall("--start-y", cy, box.y1, "y");
}

// A body in a periodic direction must be shorter than the period, with a spacing to spare, or it
// would overlap its own periodic image. `flag` and `value` are what the user gave for the length.
inline void validate_periodic_length(const std::string& flag, double value, double period, double body_size, double dx) {
  if (!(period >= body_size + dx)) {
    refuse(flag, value, "the periodic length " + format_value(period) + " m must exceed the body's size " +
                            format_value(body_size) + " m by at least dx0 = " + format_value(dx) + " m");
  }
}

// Parses, then runs `body` with failures mapped to exit codes.
inline int guarded_main(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s (see --help)\n", e.what());
    return exit_bad_input;
  }
  try {
    return body();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace ibsph::scenario
