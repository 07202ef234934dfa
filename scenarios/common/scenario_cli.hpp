#pragma once
// What every scenario binary shares: the run flags (output, end time, intervals, threads,
// method) and the mapping of failures to exit codes (2 bad input, 3 blow-up, 1 anything else).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>

#include "engine/fluid_simulation.hpp"
#include "engine/parallel.hpp"
#include "engine/run_driver.hpp"

namespace ibsph::scenario {

inline constexpr int exit_bad_input = 2;

struct CommonOptions {
  RunSettings run;
  int threads = 0;               // 0 = OpenMP's default
  std::string method = "direct";  // solid-boundary treatment of the bodies
  int ib_sweeps = 1;                 // --method ib: forcing sweeps per stage (1 = the paper)
  double ib_marker_spacing = 1.0;    // --method ib: marker spacing [dx0]
  double ib_marker_retraction = 0.0; // --method ib: markers moved inward by this [dx0] (0 = the paper)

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
  app.add_option("--output-interval", o.run.output_interval, "interval of the body records in bodies.npy [s]")
      ->capture_default_str();
  app.add_option("--snapshot-interval", o.run.snapshot_interval,
                 "interval of the particle snapshots [s] (0: first and last only)")
      ->capture_default_str();
  app.add_option("--threads", o.threads, "OpenMP threads (0: OpenMP's default)")->capture_default_str();
  app.add_option("--method", o.method, "solid-boundary treatment of the bodies: direct or ib")->capture_default_str();
  app.add_option("--ib-sweeps", o.ib_sweeps,
                 "--method ib: forcing sweeps per stage (1 = the paper; more = multi-direct forcing)")
      ->capture_default_str();
  app.add_option("--ib-marker-spacing", o.ib_marker_spacing, "--method ib: marker spacing on the body surface [dx0]")
      ->capture_default_str();
  app.add_option("--ib-retraction", o.ib_marker_retraction,
                 "--method ib: markers moved inward from the surface by this [dx0] (0 = on the surface, the paper)")
      ->capture_default_str();
  app.add_flag("--overwrite", o.run.overwrite, "write into a non-empty output folder");
  app.add_flag("--quiet", o.run.quiet, "no progress line on stderr");
}

// Checks shared by every scenario; throws std::invalid_argument naming the value and the rule.
inline void validate_common(const CommonOptions& o) {
  if (o.method != "direct" && o.method != "ib") {
    throw std::invalid_argument("--method " + o.method + ": unknown method (direct or ib)");
  }
  if (o.ib_sweeps < 1) throw std::invalid_argument("--ib-sweeps " + std::to_string(o.ib_sweeps) + ": must be >= 1");
  if (!(o.ib_marker_spacing > 0) || !std::isfinite(o.ib_marker_spacing)) {
    throw std::invalid_argument("--ib-marker-spacing " + std::to_string(o.ib_marker_spacing) + ": must be positive");
  }
  if (!(o.ib_marker_retraction >= 0) || !std::isfinite(o.ib_marker_retraction)) {
    throw std::invalid_argument("--ib-retraction " + std::to_string(o.ib_marker_retraction) + ": must be >= 0");
  }
  if (!(o.run.t_end > 0)) throw std::invalid_argument("--t-end " + std::to_string(o.run.t_end) + ": must be positive");
  if (!(o.run.output_interval >= 0)) {
    throw std::invalid_argument("--output-interval " + std::to_string(o.run.output_interval) + ": must be >= 0");
  }
  if (!(o.run.snapshot_interval >= 0)) {
    throw std::invalid_argument("--snapshot-interval " + std::to_string(o.run.snapshot_interval) + ": must be >= 0");
  }
  if (o.threads < 0) throw std::invalid_argument("--threads " + std::to_string(o.threads) + ": must be >= 0");
}

// The method switch into the solver's parameters (dx0 already set).
inline void apply_method(const CommonOptions& o, FluidParameters& p) {
  p.body_method = o.immersed_boundary() ? BodyMethod::immersed_boundary : BodyMethod::direct;
  p.ib_sweeps = o.ib_sweeps;
  p.ib_marker_spacing = o.ib_marker_spacing * p.dx0;
  p.ib_marker_retraction = o.ib_marker_retraction * p.dx0;
}

// The method's entries of run.json's parameters.
inline void record_method(const CommonOptions& o, const FluidParameters& p, nlohmann::json& parameters) {
  parameters["method"] = o.method;
  if (o.immersed_boundary()) {
    parameters["ib_sweeps"] = p.ib_sweeps;
    parameters["ib_marker_spacing_m"] = p.ib_marker_spacing;
    parameters["ib_marker_retraction_m"] = p.ib_marker_retraction;
  }
}

// The body must be resolved by a few particles per radius for the surface ring and the fluid
// around it to be meaningful (issue 9's rule); dx must be positive.
inline void validate_resolution(double dx, double radius) {
  if (!(dx > 0)) throw std::invalid_argument("--dx " + std::to_string(dx) + ": must be positive");
  if (radius / dx < 4) {
    throw std::invalid_argument("--dx " + std::to_string(dx) + ": only " + std::to_string(radius / dx) +
                                " particles per radius; at least 4 are needed");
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
