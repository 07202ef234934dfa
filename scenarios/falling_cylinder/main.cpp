// Falling cylinder in a closed channel (the paper's section 6.2): the case of case.json, with a
// flag for each of its physical and numerical values. `build/bin/ibsph run
// scenarios/falling_cylinder/case.json` runs the same case with the same bytes.
#include <CLI/CLI.hpp>

#include "embedded_case.hpp"
#include "engine/case_reader.hpp"
#include "scenarios/common/case_cli.hpp"

using namespace ibsph;

int main(int argc, char** argv) {
  const json base = parse_case_text(embedded_case, "falling_cylinder/case.json");
  CLI::App app{"Falling cylinder in a closed channel (Hashemi, Fatehi & Manzari, section 6.2); the case of "
               "scenarios/falling_cylinder/case.json"};
  cli::RunFlags run;
  cli::add_run_flags(app, run);
  cli::CaseFlags flags(app, &base);
  flags.common();
  flags.scenario_numerics();  // --dx, --c, --shifting, --beta, --shifting-a, --alpha, --rho-f, --rho-s
  // ---- the fluid and the body ----
  flags.key("--mu", "fluid.mu_Pa_s");
  flags.key("--radius", "bodies[0].shape.radius_m");
  flags.key("--start-x", "bodies[0].position_m[0]");
  flags.key("--start-y", "bodies[0].position_m[1]");
  flags.key("--g", "gravity_m_s2[1]", -1);  // downwards
  flags.key("--contact-range", "contact.range_dx0");
  flags.key("--contact-force", "contact.force_net_weights");
  // ---- the box ----
  double width = 0.02, height = 0.06;
  app.add_option("--width", width, "box width [m] (domain.x_m = [0, width])")->capture_default_str();
  app.add_option("--height", height, "box height [m] (domain.y_m = [0, height])")->capture_default_str();
  flags.maps_to("--width", {"domain.x_m[1]"});
  flags.maps_to("--height", {"domain.y_m[1]"});

  return cli::guarded_main(
      app, argc, argv,
      [&] {
        json c = base;
        cli::require_positive("--width", width);
        cli::require_positive("--height", height);
        if (app.count("--width")) set_path(c, "domain.x_m[1]", width);
        if (app.count("--height")) set_path(c, "domain.y_m[1]", height);
        flags.apply(c);
        return cli::run_case(c, "falling_cylinder", run, &flags);
      },
      &flags);
}
