#pragma once
// What every scenario binary shares: the run flags (output, end time, intervals, threads,
// method) and the mapping of failures to exit codes (2 bad input, 3 blow-up, 1 anything else).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>

#include "engine/parallel.hpp"
#include "engine/run_driver.hpp"

namespace ibsph::scenario {

inline constexpr int exit_bad_input = 2;

struct CommonOptions {
  RunSettings run;
  int threads = 0;               // 0 = OpenMP's default
  std::string method = "direct";  // solid-boundary treatment of the bodies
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
  app.add_flag("--vtk", o.run.vtk,
               "also write the snapshots for ParaView: OUT/vtk/particles_NNNNNN.vtp, bodies_NNNNNN.vtp, "
               "particles.pvd, bodies.pvd");
  app.add_flag("--overwrite", o.run.overwrite, "write into a non-empty output folder");
  app.add_flag("--quiet", o.run.quiet, "no progress line on stderr");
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
    p.shifting = ShiftingLaw::xu_eq30;
  } else if (o.law == "fickian") {
    p.shifting = ShiftingLaw::fickian;
  } else {
    throw std::invalid_argument("--shifting " + o.law + ": unknown law (fickian or xu)");
  }
  if (!(o.beta >= 0)) throw std::invalid_argument("--beta " + std::to_string(o.beta) + ": must be >= 0");
  if (!(o.fickian_a >= 0)) throw std::invalid_argument("--shifting-a " + std::to_string(o.fickian_a) + ": must be >= 0");
  p.beta = o.beta;
  p.fickian_a = o.fickian_a;
}

// Checks shared by every scenario; throws std::invalid_argument naming the value and the rule.
inline void validate_common(const CommonOptions& o) {
  if (o.method == "ib") {
    throw std::invalid_argument(
        "--method ib: the immersed-boundary method is not implemented yet in this version; use --method direct");
  }
  if (o.method != "direct") throw std::invalid_argument("--method " + o.method + ": unknown method (direct or ib)");
  if (!(o.run.t_end > 0)) throw std::invalid_argument("--t-end " + std::to_string(o.run.t_end) + ": must be positive");
  if (!(o.run.output_interval >= 0)) {
    throw std::invalid_argument("--output-interval " + std::to_string(o.run.output_interval) + ": must be >= 0");
  }
  if (!(o.run.snapshot_interval >= 0)) {
    throw std::invalid_argument("--snapshot-interval " + std::to_string(o.run.snapshot_interval) + ": must be >= 0");
  }
  if (o.threads < 0) throw std::invalid_argument("--threads " + std::to_string(o.threads) + ": must be >= 0");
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
