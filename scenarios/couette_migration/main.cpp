// A neutrally buoyant cylinder migrating in Couette flow: the paper's section 6.1 benchmark
// (Feng 2002). Walls at y = 0 and y = H slide at -U_w/2 and +U_w/2; the channel is periodic in x
// with length L = 5 H. The cylinder starts at rest at y = 0.75 H and migrates to the centreline;
// its height is compared with reference/couette_migration_feng2002_y.csv.
#include <cmath>
#include <cstdio>
#include <memory>

#include "engine/simulation.hpp"
#include "engine/run_driver.hpp"
#include "scenarios/common/scenario_cli.hpp"

using namespace ibsph;

int main(int argc, char** argv) {
  // ---- geometry [m] and physical constants (SI), the paper's values ------------------------
  double height = 0.01;               // channel height H
  double length_over_height = 5;      // periodic length L / H
  double radius_over_height = 0.125;  // R / H
  double start_y_over_height = 0.75;  // initial centre height / H
  double start_x = 0;                 // initial centre x [m] (default: the middle of the channel)
  double wall_speed = 0.01;           // each wall's speed U_w / 2 [m/s]: top +, bottom -
  double rho_f = 1000;                // fluid density [kg/m^3]
  double rho_s = 1000;                // cylinder density [kg/m^3]: neutrally buoyant
  double nu = 5e-6;                   // kinematic viscosity [m^2/s]: Re_p = U_w R^2 / (nu H) = 0.625
  // ---- numerics (paper section 6.1; DESIGN 4) ----------------------------------------------
  double dx = 1.0 / 6000;  // initial particle spacing dx0 [m]
  double c = 0.25;         // speed of sound [m/s]
  scenario::ShiftingOptions shifting;  // the paper: eq. 30 with beta = 0.01; default Fickian (README)
  shifting.beta = 0.01;
  double alpha = 0.5;      // time-step factor (eq. 29)
  double start_y = 0;      // initial centre y [m] (default: start_y_over_height * H)

  CLI::App app{"Neutrally buoyant cylinder migrating in Couette flow (Hashemi, Fatehi & Manzari, section 6.1)"};
  scenario::CommonOptions common;
  scenario::add_common_options(app, common, 70.0, 0.05, 5.0, "couette_migration_out");
  app.add_option("--dx", dx, "initial particle spacing dx0 [m]")->capture_default_str();
  app.add_option("--c", c, "speed of sound [m/s]")->capture_default_str();
  scenario::add_shifting_options(app, shifting);
  app.add_option("--alpha", alpha, "time-step factor of eq. 29 [-]")->capture_default_str();
  app.add_option("--nu", nu, "kinematic viscosity [m^2/s]")->capture_default_str();
  app.add_option("--rho-f", rho_f, "fluid density [kg/m^3]")->capture_default_str();
  app.add_option("--rho-s", rho_s, "cylinder density [kg/m^3]")->capture_default_str();
  app.add_option("--height", height, "channel height H [m]")->capture_default_str();
  app.add_option("--length", length_over_height, "periodic channel length [H]")->capture_default_str();
  app.add_option("--radius", radius_over_height, "cylinder radius [H]")->capture_default_str();
  app.add_option("--wall-speed", wall_speed, "speed of each wall, top +x, bottom -x [m/s]")->capture_default_str();
  app.add_option("--start-x", start_x, "initial centre x [m] (default: mid-channel)");
  app.add_option("--start-y", start_y, "initial centre y [m] (default: 0.75 H)");

  return scenario::guarded_main(app, argc, argv, [&] {
    // ---- every input rule, before anything is built or written -------------------------------
    scenario::validate_common(app, common);
    scenario::require_positive("--height", height);
    scenario::require_positive("--length", length_over_height);
    scenario::require_positive("--radius", radius_over_height);
    const double length = length_over_height * height, radius = radius_over_height * height;
    scenario::validate_resolution(dx, radius);
    scenario::require_positive("--c", c);
    scenario::require_between("--alpha", alpha, 0, 1);
    scenario::require_positive("--nu", nu);
    scenario::require_positive("--rho-f", rho_f);
    scenario::require_positive("--rho-s", rho_s);
    scenario::require_finite("--wall-speed", wall_speed);
    const auto nx = std::lround(length / dx), ny = std::lround(height / dx);
    const double lx = double(nx) * dx;  // the periodic length holds a whole number of spacings
    scenario::validate_periodic_length("--length", length_over_height, lx, 2 * radius, dx);
    if (app.count("--start-x") == 0) start_x = 0.5 * length;
    if (app.count("--start-y") == 0) start_y = start_y_over_height * height;
    scenario::validate_body_placement(start_x, start_y, radius, dx, {0, lx, 0, height, true});

    // ---- the fluid parameters, and everything that identifies the run -----------------------
    FluidParameters p;
    p.dx0 = dx;
    p.rho0 = rho_f;
    p.mu = nu * rho_f;
    p.c = c;
    p.alpha = alpha;
    scenario::apply_shifting_options(shifting, p);
    p.dt_factor = common.debug_dt_factor;
    scenario::apply_method(common, p);
    nlohmann::json parameters{
        {"scenario", "couette_migration"}, {"method", common.method}, {"height_m", height},
        {"length_m", lx},                  {"radius_m", radius},      {"start_x_m", start_x},
        {"start_y_m", start_y},            {"wall_speed_m_s", wall_speed}, {"rho_f_kg_m3", rho_f},
        {"rho_s_kg_m3", rho_s},            {"nu_m2_s", nu},           {"dx_m", dx},
        {"c_m_s", c},                      {"shifting", shifting.law}, {"beta", shifting.beta}, {"shifting_a", shifting.fickian_a},            {"alpha", alpha},
        {"reynolds_particle", 2 * wall_speed * radius * radius / (nu * height)},
        {"t_end_s", common.run.t_end},     {"output_interval_s", common.run.output_interval},
        {"snapshot_interval_s", common.run.snapshot_interval}, {"debug_dt_factor", common.debug_dt_factor}};
    scenario::record_method(common, p, parameters);
    prepare_output_folder(common.run, parameters);
    set_threads(common.threads);
    Simulation sim(p, SearchDomain{0, lx, -dx, height + dx, true, false});

    // ---- walls: one layer each at y = 0 and y = H, sliding along themselves ----------------
    const int32_t bottom = sim.add_wall({{-wall_speed, 0}});
    const int32_t top = sim.add_wall({{wall_speed, 0}});
    sim.add_wall_segment(bottom, {0.5 * dx, 0}, {lx - 0.5 * dx, 0}, {0, 1});
    sim.add_wall_segment(top, {0.5 * dx, height}, {lx - 0.5 * dx, height}, {0, -1});
    sim.add_contact_plane({{0, 0}, {0, 1}});
    sim.add_contact_plane({{0, height}, {0, -1}});

    // ---- the body, at rest -------------------------------------------------------------------
    sim.add_body(std::make_shared<Circle>(radius), rho_s, BodyState{{start_x, start_y}});

    // ---- fluid in the steady linear Couette profile (DESIGN 3.11 [choice]); with ib the lattice
    // fills the body too and the fluid inside the body starts at the body's velocity (at rest) ----
    for (long a = 0; a < nx; ++a)
      for (long b = 1; b < ny; ++b) {
        const Vec2 q{(double(a) + 0.5) * dx, double(b) * dx};
        if (!common.immersed_boundary()) {
          if (sim.inside_any_body(q, 0.5 * dx)) continue;
        } else if (sim.inside_any_body(q, 0.0)) {
          sim.add_fluid_particle(q, {0, 0});
          continue;
        }
        sim.add_fluid_particle(q, {wall_speed * (2 * q.y / height - 1), 0});
      }

    // ---- the run ----------------------------------------------------------------------------
    const int status = run_to_end(sim, common.run, parameters);
    if (status == 0 && !common.run.quiet) {
      std::fprintf(stderr, "wrote %s (bodies.npy, snapshots/, run.json%s)\n", common.run.out.c_str(),
                   common.run.vtk ? ", vtk/" : "");
    }
    return status;
  });
}
