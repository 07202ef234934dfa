// A neutrally buoyant cylinder migrating in Couette flow (the paper's section 6.1): the case of
// case.json, with a flag for each of its physical and numerical values; the geometry flags are in
// units of the channel height H, as the paper gives them. `build/bin/ibsph run
// scenarios/couette_migration/case.json` runs the same case with the same bytes.
#include <CLI/CLI.hpp>

#include <cmath>

#include "embedded_case.hpp"
#include "engine/case_reader.hpp"
#include "scenarios/common/case_cli.hpp"

using namespace ibsph;

int main(int argc, char** argv) {
  const json base = parse_case_text(embedded_case, "couette_migration/case.json");
  CLI::App app{"Neutrally buoyant cylinder migrating in Couette flow (Hashemi, Fatehi & Manzari, section 6.1); the "
               "case of scenarios/couette_migration/case.json"};
  cli::RunFlags run;
  cli::add_run_flags(app, run);
  cli::CaseFlags flags(app, &base);
  flags.common();
  flags.scenario_numerics();  // --dx, --c, --shifting, --beta, --shifting-a, --alpha, --rho-f, --rho-s
  // ---- the fluid and the body ----
  flags.key("--nu", "fluid.nu_m2_s");
  // ---- the geometry, in units of H ----
  double height = 0.01, length = 5, radius = 0.125, wall_speed = 0.01, start_x = 0, start_y = 0;
  app.add_option("--height", height, "channel height H [m]")->capture_default_str();
  app.add_option("--length", length, "periodic channel length [H]")->capture_default_str();
  app.add_option("--radius", radius, "cylinder radius [H]")->capture_default_str();
  app.add_option("--wall-speed", wall_speed, "speed of each wall, top +x, bottom -x [m/s]")->capture_default_str();
  app.add_option("--start-x", start_x, "initial centre x [m] (default: mid-channel)");
  app.add_option("--start-y", start_y, "initial centre y [m] (default: 0.75 H)");
  flags.maps_to("--height", {"domain.y_m[1]"});
  flags.maps_to("--length", {"domain.x_m[1]"});
  flags.maps_to("--radius", {"bodies[0].shape.radius_m"});
  flags.maps_to("--start-x", {"bodies[0].position_m[0]"});
  flags.maps_to("--start-y", {"bodies[0].position_m[1]"});
  flags.maps_to("--wall-speed", {"walls[0].velocity_m_s.bottom[0]", "walls[0].velocity_m_s.top[0]",
                                 "initial_velocity.bottom_m_s[0]", "initial_velocity.top_m_s[0]"});

  return cli::guarded_main(
      app, argc, argv,
      [&] {
        cli::require_positive("--height", height);
        cli::require_positive("--length", length);
        cli::require_positive("--radius", radius);
        // A geometry flag sets the keys it scales; what no flag touches stays as case.json has it.
        json c = base;
        const bool h = app.count("--height") > 0, l = app.count("--length") > 0;
        if (h) set_path(c, "domain.y_m[1]", height);
        if (h || l) set_path(c, "domain.x_m[1]", length * height);
        if (h || app.count("--radius")) set_path(c, "bodies[0].shape.radius_m", radius * height);
        if (app.count("--start-x")) {
          set_path(c, "bodies[0].position_m[0]", start_x);
        } else if (h || l) {
          set_path(c, "bodies[0].position_m[0]", 0.5 * (length * height));
        }
        if (app.count("--start-y")) {
          set_path(c, "bodies[0].position_m[1]", start_y);
        } else if (h) {
          set_path(c, "bodies[0].position_m[1]", 0.75 * height);
        }
        if (app.count("--wall-speed")) {
          for (const char* key : {"walls[0].velocity_m_s.bottom[0]", "initial_velocity.bottom_m_s[0]"})
            set_path(c, key, -wall_speed);
          for (const char* key : {"walls[0].velocity_m_s.top[0]", "initial_velocity.top_m_s[0]"})
            set_path(c, key, wall_speed);
        }
        flags.apply(c);
        return cli::run_case(c, "couette_migration", run, &flags);
      },
      &flags);
}
