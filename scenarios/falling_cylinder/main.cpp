// Falling cylinder in a closed channel: the paper's section 6.2 benchmark (Glowinski, Pan, Hesla,
// Joseph & Periaux 2001). A cylinder of density rho_s starts at rest and falls under gravity in a
// closed box of fluid at rest; its fall velocity is compared with the reference in
// reference/falling_cylinder_glowinski2001_v.csv.
#include <cmath>
#include <cstdio>
#include <memory>

#include "engine/simulation.hpp"
#include "engine/run_driver.hpp"
#include "scenarios/common/scenario_cli.hpp"

using namespace ibsph;

int main(int argc, char** argv) {
  // ---- geometry [m] and physical constants (SI), the paper's values ------------------------
  double width = 0.02, height = 0.06;   // box, walls on all four sides
  double radius = 0.00125;              // cylinder radius R
  double start_x = 0.01, start_y = 0.04;  // initial centre
  double rho_f = 1000, rho_s = 1250;    // fluid and solid densities [kg/m^3]
  double mu = 0.01;                     // dynamic viscosity [Pa s]
  double g = 9.81;                      // gravity, downwards [m/s^2]
  // ---- numerics (paper section 6.2; DESIGN 4) ----------------------------------------------
  double dx = 1e-4;    // initial particle spacing dx0 [m]
  double c = 1.0;      // speed of sound [m/s]
  scenario::ShiftingOptions shifting;  // the paper: eq. 30 with beta = 0.02; default Fickian (README)
  shifting.beta = 0.02;
  double alpha = 0.5;  // time-step factor (eq. 29)
  double contact_range_dx = 2.0;   // body-wall contact range [dx0]
  double contact_weights = 10.0;   // contact force at touching, in net weights (M - rho_f A) g

  CLI::App app{"Falling cylinder in a closed channel (Hashemi, Fatehi & Manzari, section 6.2)"};
  scenario::CommonOptions common;
  scenario::add_common_options(app, common, 0.8, 1e-3, 0.1, "falling_cylinder_out");
  app.add_option("--dx", dx, "initial particle spacing dx0 [m]")->capture_default_str();
  app.add_option("--c", c, "speed of sound [m/s]")->capture_default_str();
  scenario::add_shifting_options(app, shifting);
  app.add_option("--alpha", alpha, "time-step factor of eq. 29 [-]")->capture_default_str();
  app.add_option("--mu", mu, "dynamic viscosity [Pa s]")->capture_default_str();
  app.add_option("--rho-f", rho_f, "fluid density [kg/m^3]")->capture_default_str();
  app.add_option("--rho-s", rho_s, "cylinder density [kg/m^3]")->capture_default_str();
  app.add_option("--radius", radius, "cylinder radius [m]")->capture_default_str();
  app.add_option("--width", width, "box width [m]")->capture_default_str();
  app.add_option("--height", height, "box height [m]")->capture_default_str();
  app.add_option("--start-x", start_x, "initial centre x [m]")->capture_default_str();
  app.add_option("--start-y", start_y, "initial centre y [m]")->capture_default_str();
  app.add_option("--g", g, "gravity, acting downwards on the body as net weight [m/s^2]")->capture_default_str();
  app.add_option("--contact-range", contact_range_dx, "body-wall contact range [dx0]")->capture_default_str();
  app.add_option("--contact-force", contact_weights, "body-wall contact force at touching [net weights]")
      ->capture_default_str();

  return scenario::guarded_main(app, argc, argv, [&] {
    // ---- every input rule, before anything is built or written -------------------------------
    scenario::validate_common(app, common);
    scenario::require_positive("--width", width);
    scenario::require_positive("--height", height);
    scenario::require_positive("--radius", radius);
    scenario::validate_resolution(dx, radius);
    scenario::require_positive("--c", c);
    scenario::require_between("--alpha", alpha, 0, 1);
    scenario::require_positive("--mu", mu);
    scenario::require_positive("--rho-f", rho_f);
    scenario::require_positive("--rho-s", rho_s);
    scenario::require_finite("--g", g);
    scenario::require_non_negative("--contact-range", contact_range_dx);
    scenario::require_non_negative("--contact-force", contact_weights);
    scenario::validate_body_placement(start_x, start_y, radius, dx, {0, width, 0, height});

    // ---- the fluid parameters, and everything that identifies the run -----------------------
    FluidParameters p;
    p.dx0 = dx;
    p.rho0 = rho_f;
    p.mu = mu;
    p.c = c;
    p.alpha = alpha;
    scenario::apply_shifting_options(shifting, p);
    p.dt_factor = common.debug_dt_factor;
    scenario::apply_method(common, p);
    p.gravity = {0, -g};  // on the body only, as net weight (DESIGN 3.5)
    const double area = M_PI * radius * radius;
    const double net_weight = std::abs(rho_s - rho_f) * area * g;
    p.contact_range_dx0 = contact_range_dx;
    p.contact_force_net_weights = contact_weights;
    nlohmann::json parameters{
        {"scenario", "falling_cylinder"}, {"method", common.method}, {"width_m", width},     {"height_m", height},
        {"radius_m", radius},             {"start_x_m", start_x},     {"start_y_m", start_y}, {"rho_f_kg_m3", rho_f},
        {"rho_s_kg_m3", rho_s},           {"mu_Pa_s", mu},            {"g_m_s2", g},          {"dx_m", dx},
        {"c_m_s", c},                     {"shifting", shifting.law}, {"beta", shifting.beta}, {"shifting_a", shifting.fickian_a},             {"alpha", alpha},
        {"contact_range_m", contact_range_dx * dx}, {"contact_force_N_m", contact_weights * net_weight},
        {"t_end_s", common.run.t_end},    {"output_interval_s", common.run.output_interval},
        {"snapshot_interval_s", common.run.snapshot_interval}, {"debug_dt_factor", common.debug_dt_factor}};
    scenario::record_method(common, p, parameters);
    prepare_output_folder(common.run, parameters);
    set_threads(common.threads);
    Simulation sim(p, SearchDomain{-dx, width + dx, -dx, height + dx, false, false});

    // ---- walls: one layer of boundary particles on each side, corners on the horizontal walls --
    const int32_t wall = sim.add_wall({});
    sim.add_wall_segment(wall, {0, 0}, {width, 0}, {0, 1});
    sim.add_wall_segment(wall, {0, height}, {width, height}, {0, -1});
    sim.add_wall_segment(wall, {0, dx}, {0, height - dx}, {1, 0});
    sim.add_wall_segment(wall, {width, dx}, {width, height - dx}, {-1, 0});
    sim.add_contact_plane({{0, 0}, {0, 1}});
    sim.add_contact_plane({{0, height}, {0, -1}});
    sim.add_contact_plane({{0, 0}, {1, 0}});
    sim.add_contact_plane({{width, 0}, {-1, 0}});

    // ---- the body, at rest ---------------------------------------------------------------------
    sim.add_body(std::make_shared<Circle>(radius), rho_s, BodyState{{start_x, start_y}});

    // ---- fluid at rest on the lattice (DESIGN 3.11): outside the body (direct), or filling the
    // box, body included (ib) ------------------------------------------------------------------
    const auto nx = std::lround(width / dx), ny = std::lround(height / dx);
    for (long a = 1; a < nx; ++a)
      for (long b = 1; b < ny; ++b) {
        const Vec2 q{double(a) * dx, double(b) * dx};
        if (common.immersed_boundary() || !sim.inside_any_body(q, 0.5 * dx)) sim.add_fluid_particle(q);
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
