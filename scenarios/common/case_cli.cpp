#include "scenarios/common/case_cli.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <regex>
#include <thread>

#include "engine/case_builder.hpp"
#include "engine/case_checks.hpp"
#include "engine/case_reader.hpp"
#include "engine/case_schema.hpp"
#include "engine/parallel.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace ibsph::cli {

namespace {

// More threads than this only slow a run down (they share the cores); far more crash the
// OpenMP runtime (100000 did).
int max_thread_count() {
#ifdef _OPENMP
  return 8 * std::max(1, omp_get_num_procs());
#else
  return 1;
#endif
}

// "bodies[0].position_m[1]" -> "bodies[].position_m": the key's place in the format.
std::string format_path(const std::string& path) {
  std::string p = std::regex_replace(path, std::regex(R"(\[[0-9]+\]$)"), "");
  return std::regex_replace(p, std::regex(R"(\[[0-9]+\])"), "[]");
}

const KeyReference* find_key(const std::string& path) {
  static const std::vector<KeyReference> keys = case_key_reference();
  const std::string wanted = format_path(path);
  for (const auto& k : keys) {
    std::string section = std::regex_replace(k.section, std::regex(R"( \(type [a-z_]+\))"), "");
    if ((section.empty() ? k.key : section + "." + k.key) == wanted) return &k;
  }
  return nullptr;
}

struct Built {
  CaseDescription description;
  json resolved;
  std::unique_ptr<Simulation> sim;
  double min_distance = 0;
};

// Read, check, build: everything that may refuse the case, before anything is written.
Built read_check_build(json root, const std::string& default_name, const RunFlags* run) {
  if (run != nullptr)
    for (const auto& o : run->overrides) apply_override(root, o);
  Built b;
  b.description = read_case(root, default_name);
  check_case(b.description);
  b.resolved = write_case(b.description);
  b.sim = build_simulation(b.description);
  b.min_distance = check_particle_layout(*b.sim);
  return b;
}

}  // namespace

// ---- flags --------------------------------------------------------------------------------------

void add_run_flags(CLI::App& app, RunFlags& f) {
  app.add_option("--out", f.out, "output folder (default: NAME_out, NAME the case's name)");
  app.add_option("--set", f.overrides,
                 "override one key of the case: PATH=VALUE, e.g. bodies[0].density_kg_m3=1500 (repeatable)");
  app.add_option("--resume", f.resume,
                 "continue the interrupted run in DIR from DIR/checkpoint.bin: the run's command again, plus "
                 "--resume DIR");
  app.add_option("--threads", f.threads, "OpenMP threads (0: OpenMP's default)")->capture_default_str();
  app.add_option("--checkpoint-interval", f.checkpoint_interval,
                 "write OUT/checkpoint.bin every this many simulated seconds [s] (0: only when stopped by "
                 "SIGINT/SIGTERM)")
      ->capture_default_str();
  app.add_flag("--overwrite", f.overwrite, "write into a non-empty output folder (no effect with --resume)");
  app.add_flag("--quiet", f.quiet, "no progress line on stderr");
  app.add_option("--debug-stop-after-steps", f.debug_stop_after_steps)->group("");  // tests: SIGINT after this step
}

void CaseFlags::key(const std::string& flag, const std::string& key, double scale) {
  const KeyReference* k = find_key(key);
  if (k == nullptr) throw std::logic_error("CaseFlags: no key " + key);
  auto b = std::make_unique<Bound>();
  b->flag = flag;
  b->key = key;
  b->scale = scale;
  std::string help = k->doc + (k->unit.empty() ? "" : " [" + k->unit + "]") + " (" + key + ")";
  const json* current = base_ ? find_path(*base_, key) : nullptr;
  CLI::Option* option = nullptr;
  if (k->type == "number" || k->type == "[x, y]" || k->type == "[min, max]") {
    b->type = ValueType::real;
    if (current && current->is_number()) b->number = current->get<double>() / scale;
    option = app_.add_option(flag, b->number, help);
    if (current) option->capture_default_str();
  } else if (k->type == "integer") {
    b->type = ValueType::integer;
    if (current && current->is_number_integer()) b->integer = current->get<int>();
    option = app_.add_option(flag, b->integer, help);
    if (current) option->capture_default_str();
  } else if (k->type == "true or false") {
    b->type = ValueType::boolean;
    option = app_.add_flag(flag, b->flag_value, help);
  } else {
    b->type = ValueType::choice;
    if (current && current->is_string()) b->text = current->get<std::string>();
    option = app_.add_option(flag, b->text, help + ": " + k->type);
    if (current) option->capture_default_str();
  }
  key_to_flag_[key] = flag;
  const std::string parent = std::regex_replace(key, std::regex(R"(\[[0-9]+\]$)"), "");
  key_to_flag_.emplace(parent, flag);
  bound_.push_back(std::move(b));
}

void CaseFlags::common() {
  key("--t-end", "t_end_s");
  key("--output-interval", "output.record_interval_s");
  key("--snapshot-interval", "output.snapshot_interval_s");
  key("--vtk", "output.vtk");
  key("--method", "solid.method");
  key("--ib-sweeps", "solid.ib.sweeps");
  key("--ib-marker-spacing", "solid.ib.marker_spacing_dx0");
  key("--ib-retraction", "solid.ib.marker_retraction_dx0");
  key("--neighbour-skin", "numerics.neighbour_skin_dx0");
  key("--debug-dt-factor", "numerics.debug_dt_factor");
  app_.get_option("--debug-dt-factor")->group("Debug");
}

void CaseFlags::scenario_numerics() {
  key("--dx", "numerics.dx0_m");
  key("--c", "fluid.sound_speed_m_s");
  key("--shifting", "numerics.shifting.law");
  key("--beta", "numerics.shifting.beta");
  key("--shifting-a", "numerics.shifting.fickian_a");
  key("--alpha", "numerics.time_step_factor");
  key("--rho-f", "fluid.density_kg_m3");
  key("--rho-s", "bodies[0].density_kg_m3");
}

void CaseFlags::maps_to(const std::string& flag, const std::vector<std::string>& keys) {
  for (const auto& k : keys) {
    key_to_flag_[k] = flag;
    key_to_flag_.emplace(std::regex_replace(k, std::regex(R"(\[[0-9]+\]$)"), ""), flag);
  }
}

void CaseFlags::apply(json& case_json) const {
  for (const auto& b : bound_) {
    if (app_.count(b->flag) == 0) continue;
    switch (b->type) {
      case ValueType::real: set_path(case_json, b->key, b->number * b->scale); break;  // NaN stays a number
      case ValueType::integer: set_path(case_json, b->key, b->integer); break;
      case ValueType::boolean: set_path(case_json, b->key, b->flag_value); break;
      default: set_path(case_json, b->key, b->text); break;
    }
  }
}

std::string CaseFlags::message(const ParameterError& e) const {
  if (e.path().rfind("--", 0) == 0) return e.path() + " " + e.value() + ": " + e.rule();  // a flag's own rule
  const auto it = key_to_flag_.find(e.path());
  if (it == key_to_flag_.end() || app_.count(it->second) == 0) return e.what();
  const std::string given = app_.get_option(it->second)->as<std::string>();
  if (given.empty()) return e.what();
  return it->second + " " + given + ": " + e.rule() + " (" + e.path() + ")";
}

void require_positive(const std::string& flag, double value) {
  if (!(value > 0) || !std::isfinite(value)) throw ParameterError(flag, format_number(value), "must be positive and finite");
}

// ---- running --------------------------------------------------------------------------------------

int run_case(json root, const std::string& default_name, const RunFlags& flags, const CaseFlags* named) {
  (void)named;
  if (flags.threads < 0 || flags.threads > max_thread_count()) {
    throw ParameterError("--threads", std::to_string(flags.threads),
                         "must be between 0 (OpenMP's default) and " + std::to_string(max_thread_count()) +
                             " (8 per processor of this machine)");
  }
  const auto require_non_negative = [](const char* flag, double v) {
    if (!(v >= 0) || !std::isfinite(v)) throw ParameterError(flag, format_number(v), "must be >= 0 and finite");
  };
  require_non_negative("--checkpoint-interval", flags.checkpoint_interval);
  if (flags.debug_stop_after_steps < 0) {
    throw ParameterError("--debug-stop-after-steps", std::to_string(flags.debug_stop_after_steps), "must be >= 0");
  }
  set_threads(flags.threads);
  Built b = read_check_build(std::move(root), default_name, &flags);
  RunSettings settings;
  settings.out = flags.out.empty() ? std::filesystem::path(b.description.header.name + "_out") : flags.out;
  settings.t_end = b.description.header.t_end;
  settings.output_interval = b.description.output.record_interval;
  settings.snapshot_interval = b.description.output.snapshot_interval;
  settings.checkpoint_interval = flags.checkpoint_interval;
  if (settings.checkpoint_interval > 0 && settings.t_end / settings.checkpoint_interval > 1e5) {
    throw ParameterError("--checkpoint-interval", format_number(settings.checkpoint_interval),
                         "gives more than 1e5 checkpoints to t_end_s = " + format_number(settings.t_end) + " s");
  }
  settings.overwrite = flags.overwrite;
  settings.quiet = flags.quiet;
  settings.vtk = b.description.output.vtk;
  settings.debug_stop_after_steps = flags.debug_stop_after_steps;
  if (!flags.resume.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!flags.out.empty() && fs::weakly_canonical(flags.out, ec) != fs::weakly_canonical(flags.resume, ec)) {
      throw std::invalid_argument("--out " + flags.out.string() + ": differs from --resume " + flags.resume +
                                  "; a run resumes into its own folder (drop --out)");
    }
    settings.out = flags.resume;
    settings.resume = true;
  }
  prepare_output_folder(settings, b.resolved);
  const int status = run_to_end(*b.sim, settings, b.resolved);
  if (status == 0 && !settings.quiet) {
    std::fprintf(stderr, "wrote %s (bodies.npy, snapshots/, run.json%s)\n", settings.out.c_str(),
                 settings.vtk ? ", vtk/" : "");
  }
  return status;
}

int check_case_only(json root, const std::string& default_name, const CaseFlags* named) {
  (void)named;
  Built b = read_check_build(std::move(root), default_name, nullptr);
  std::cout << pretty_json(b.resolved);
  const Simulation& sim = *b.sim;
  const auto kinds = sim.store()[sim.core_fields().kind];
  int64_t count[3] = {0, 0, 0};
  for (int32_t i = 0; i < sim.store().size(); ++i) ++count[kinds[std::size_t(i)]];
  const CaseSize size = estimate_size(b.description);
  const auto& p = sim.parameters();
  double vmax = 0;
  for (int32_t i = 0; i < sim.store().size(); ++i)
    vmax = std::max(vmax, std::hypot(sim.store()[sim.core_fields().vx][std::size_t(i)],
                                     sim.store()[sim.core_fields().vy][std::size_t(i)]));
  const double d = b.min_distance;
  double dt = d / (p.c + vmax);
  if (p.mu > 0) dt = std::min(dt, p.rho0 * d * d / p.mu);
  dt *= p.alpha * p.dt_factor;
  std::fprintf(stderr,
               "case %s: valid\n  %lld particles: %lld fluid, %lld wall, %lld body; %zu bodies, %zu walls\n"
               "  memory about %.3g GB (%.0f bytes per particle) of %.3g GB available\n"
               "  first time step %.4g s (eq. 29, smallest particle distance %.4g m); about %.3g steps to t = %g s\n",
               b.description.header.name.c_str(), static_cast<long long>(sim.store().size()),
               static_cast<long long>(count[0]), static_cast<long long>(count[1]), static_cast<long long>(count[2]),
               sim.bodies().size(), sim.walls().size(), size.bytes() / 1e9, size.bytes_per_particle,
               available_memory_bytes() / 1e9, dt, d, b.description.header.t_end / dt, b.description.header.t_end);
  return 0;
}

int guarded_main(CLI::App& app, int argc, char** argv, const std::function<int()>& body, const CaseFlags* named) {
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
  } catch (const ParameterError& e) {
    const bool flag = e.path().rfind("--", 0) == 0;
    const std::string text = named ? named->message(e) : flag ? e.path() + " " + e.value() + ": " + e.rule() : e.what();
    std::fprintf(stderr, "error: %s\n", text.c_str());
    return exit_bad_input;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace ibsph::cli
