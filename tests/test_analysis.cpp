// The analysis scripts (scenarios/*/analyse.py) on real scenario output: a coarse, short
// falling_cylinder run with --vtk, its figures, and --check passing on the run and failing on a
// corrupted copy, on a run marked as blown up, or on times the run does not reach; the Couette
// checks with their default (acceptance) bounds on a run whose body record is replaced by the reference curve itself; the
// oscillating cylinder's Morison fit on a force of Morison's form; the falling cylinder's
// convergence study on runs whose fall speed has a known order and limit.
#include "support/shell_commands.hpp"

using namespace ibsph::test_support;

namespace {

// Runs a Python snippet (numpy available) that edits a run folder.
void edit_with_numpy(const TempDir& dir, const std::string& code) {
  const fs::path file = dir / "edit.py";
  std::ofstream(file) << "import numpy as np\n" << code << "\n";
  const Result r = run(python() + " " + quoted(file), dir / "edit.log");
  INFO(r.out);
  REQUIRE(r.status == 0);
}


}  // namespace

TEST_CASE("analysis: coarse falling_cylinder run with --vtk, figures, --check on it and on a corrupted copy",
          "[analysis][scenario]") {
  TempDir dir;
  const fs::path out = dir / "run";
  {
    // dx0 = 2.5e-4 m, t = 0 to 0.05 s: about 600 steps of 2e4 particles (~10 s on one core).
    const Result r = run(quoted(std::string(IBSPH_FALLING_CYLINDER)) +
                             " --dx 2.5e-4 --t-end 0.05 --snapshot-interval 0.025 --vtk --quiet --threads 1 --out " +
                             quoted(out),
                         dir / "run.log");
    INFO(r.out);
    REQUIRE(r.status == 0);
  }
  for (const char* name : {"run.json", "bodies.npy", "snapshots/particles_000002.npy", "vtk/particles_000002.vtp",
                           "vtk/bodies_000002.vtp", "vtk/particles.pvd", "vtk/bodies.pvd"}) {
    INFO(name);
    CHECK(fs::is_regular_file(out / name));
  }
  {  // the scenario's --vtk output equals its .npy output
    const Result r = run(python() + " " + quoted(std::string(IBSPH_SOURCE_DIR) + "/tests/support/vtp_check.py") + " run " +
                             quoted(out),
                         dir / "vtp.log");
    INFO(r.out);
    CHECK(r.status == 0);
  }

  // Bounds for the short run: the reference points at 0.022 and 0.043 s (the run is 5.3 % and
  // 1.1 % slow there), no peak-speed check (the cylinder is far from its terminal speed).
  const std::string short_bounds = " --check --times 0.022,0.043 --v-tol 0.08 --peak-tol off";
  {
    const Result r = run(script("falling_cylinder") + " " + quoted(out) + short_bounds, dir / "a.log");
    INFO(r.out);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("check: all 2 checks passed"));
    CHECK_THAT(r.out, Catch::Contains("3 of 28 reference times"));
    for (const fs::path& png : {out / "falling_v.png", out / "falling_snapshot_000002.png"}) {
      INFO(png);
      CHECK(is_png(png));
      CHECK_THAT(r.out, Catch::Contains("wrote " + png.string()));
    }
  }
  {  // the default (acceptance) bounds need times the run does not reach
    const Result r = run(script("falling_cylinder") + " " + quoted(out) + " --check --no-figures", dir / "b.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("the velocity check needs t = 0.1 s, but the run covers only t = 0 to 0.05"));
    CHECK_THAT(r.out, Catch::Contains("the peak-speed check (reference maximum) needs t = 0.5233 s"));
  }
  {  // the peak-speed bound itself: 0.028 m/s is far from 0.05575 m/s
    const Result r = run(script("falling_cylinder") + " " + quoted(out) +
                             " --check --no-figures --v-tol off --peak-time 0.05",
                         dir / "c.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("CHECK FAILED: " + out.string() + ": peak fall speed 0.028"));
  }
  {  // a corrupted copy: the fall velocity 1.5 times too large
    const fs::path bad = dir / "corrupted";
    fs::copy(out, bad, fs::copy_options::recursive);
    edit_with_numpy(dir, "b = np.load(" + quoted(bad / "bodies.npy") + ")\nb['vy'] *= 1.5\nnp.save(" +
                             quoted(bad / "bodies.npy") + ", b)");
    const Result r = run(script("falling_cylinder") + " " + quoted(bad) + short_bounds + " --no-figures", dir / "d.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("CHECK FAILED: " + bad.string() + ": v(0.043 s)"));
    CHECK_THAT(r.out, Catch::Contains("check: 2 of 2 checks failed"));
  }
  {  // a run that blew up fails --check, even where what it recorded is within the bounds
    const fs::path blown = dir / "blown";
    fs::copy(out, blown, fs::copy_options::recursive);
    edit_with_numpy(dir, "import json\np = " + quoted(blown / "run.json") +
                             "\nm = json.load(open(p))\nm['status'] = 'blew up'\nm['error'] = 'blow-up at step 7'"
                             "\njson.dump(m, open(p, 'w'))");
    const Result r = run(script("falling_cylinder") + " " + quoted(blown) + short_bounds + " --no-figures", dir / "e.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("check passed: " + blown.string() + ": v(0.043 s)"));
    CHECK_THAT(r.out, Catch::Contains("CHECK FAILED: " + blown.string() + ": the run blew up (blow-up at step 7)"));
  }
}

TEST_CASE("analysis: couette_migration figures, and --check with the default bounds on the reference curve",
          "[analysis][scenario]") {
  TempDir dir;
  const fs::path out = dir / "run";
  {
    const Result r = run(quoted(std::string(IBSPH_COUETTE_MIGRATION)) +
                             " --dx 2.5e-4 --t-end 0.02 --snapshot-interval 0.01 --quiet --threads 1 --out " +
                             quoted(out),
                         dir / "run.log");
    INFO(r.out);
    REQUIRE(r.status == 0);
  }
  {
    const Result r = run(script("couette_migration") + " " + quoted(out) + " --snapshot 1 --colour p", dir / "a.log");
    INFO(r.out);
    CHECK(r.status == 0);
    for (const fs::path& png : {out / "couette_y.png", out / "couette_snapshot_000001.png"}) {
      INFO(png);
      CHECK(is_png(png));
      CHECK_THAT(r.out, Catch::Contains("wrote " + png.string()));
    }
  }
  {  // 0.02 s does not reach the reference times
    const Result r = run(script("couette_migration") + " " + quoted(out) + " --check --no-figures", dir / "b.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("needs t = 69.82 s, but the run covers only t = 0 to 0.02"));
  }
  // The run's body record replaced by the reference itself (sampled every 0.05 s from 0 to 70 s,
  // linear between the reference points): the default bounds hold; 0.05 H higher, they do not.
  const std::string reference = std::string(IBSPH_SOURCE_DIR) + "/scenarios/couette_migration/reference_feng2002_y.csv";
  const auto replace_body_record = [&](const fs::path& run_dir, double offset_over_h) {
    edit_with_numpy(dir, "import sys\nsys.path.insert(0, " + quoted(std::string(IBSPH_SOURCE_DIR) + "/scenarios/common") +
                             ")\nfrom results import load_reference_csv\n"
                             "ref = np.array(load_reference_csv(" + quoted(reference) + ")).T\n"
                    "b = np.load(" + quoted(run_dir / "bodies.npy") + ")\n"
                    "t = np.arange(0, 1401) * 0.05\n"
                    "new = np.zeros(len(t), b.dtype)\n"
                    "new['t'] = t\n"
                    "new['y'] = np.interp(t, np.r_[0, ref[:, 0]], np.r_[0.0075, ref[:, 1]]) + " +
                        std::to_string(offset_over_h) + " * 0.01\n"
                    "new['x'] = b['x'][0]\n"
                    "np.save(" + quoted(run_dir / "bodies.npy") + ", new)");
  };
  {
    const fs::path good = dir / "reference_as_run";
    fs::copy(out, good, fs::copy_options::recursive);
    replace_body_record(good, 0.0);
    const Result r = run(script("couette_migration") + " " + quoted(good) + " --check --no-figures", dir / "c.log");
    INFO(r.out);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("17 of 17 reference times, 100.0% of the reference range"));
    CHECK_THAT(r.out, Catch::Contains("check: all 2 checks passed"));
  }
  {
    const fs::path bad = dir / "offset";
    fs::copy(out, bad, fs::copy_options::recursive);
    replace_body_record(bad, 0.05);
    const Result r = run(script("couette_migration") + " " + quoted(bad) + " --check --no-figures", dir / "d.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("check: 2 of 2 checks failed"));
    CHECK_THAT(r.out, Catch::Contains("max 0.0500 at t = "));
  }
}

TEST_CASE("analysis: oscillating_cylinder recovers the Morison coefficients of a force of Morison's form",
          "[analysis][scenario]") {
  // A short coarse run gives a real run folder; its force record is then replaced by Morison's
  // equation itself, F = -Ci rho0 (pi D^2 / 4) dV/dt - Cd rho0 D |V| V / 2 with V = U sin(2 pi f t),
  // sampled every 2.5 ms over 5 periods. Both fits must return the coefficients put in (least
  // squares exactly; the Fourier averages to the trapezoid rule's error, measured below 1e-4 at
  // 200 samples per period), and --check must pass at Dutsch et al.'s pair and fail 10 % off it.
  TempDir dir;
  const fs::path out = dir / "run";
  {
    const Result r = run(quoted(std::string(IBSPH_RUNNER)) + " run " +
                             quoted(std::string(IBSPH_SOURCE_DIR) + "/scenarios/oscillating_cylinder/case.json") +
                             " --set numerics.dx0_m=1.25e-3 --t-end 0.002 --quiet --threads 1 --out " + quoted(out),
                         dir / "run.log");
    INFO(r.out);
    REQUIRE(r.status == 0);
  }
  const auto replace_force = [&](const fs::path& run_dir, double cd, double ci) {
    edit_with_numpy(dir, "import math\n"
                         "b = np.load(" + quoted(run_dir / "bodies.npy") + ")\n"
                         "U, f, D, rho = 0.1, 2.0, 0.01, 1000.0\n"
                         "t = np.arange(0, 1001) * 0.0025\n"
                         "w = 2 * math.pi * f\n"
                         "v, a = U * np.sin(w * t), U * w * np.cos(w * t)\n"
                         "new = np.zeros(len(t), b.dtype)\n"
                         "new['t'] = t\n"
                         "new['vx'] = v\n"
                         "new['fx'] = -" + std::to_string(ci) + " * rho * math.pi * D * D / 4 * a - " +
                             std::to_string(cd) + " * rho * D * np.abs(v) * v / 2\n"
                         "np.save(" + quoted(run_dir / "bodies.npy") + ", new)");
  };
  {
    const fs::path good = dir / "morison";
    fs::copy(out, good, fs::copy_options::recursive);
    replace_force(good, 2.09, 1.45);
    const Result r = run(script("oscillating_cylinder") + " " + quoted(good) + " --check", dir / "a.log");
    INFO(r.out);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("least squares Cd = 2.0900 (+0.00% against 2.09), Ci = 1.4500 ("));
    CHECK_THAT(r.out, Catch::Contains("Fourier averages: Cd = 2.0900 (+0.00%), Ci = 1.4500 ("));
    CHECK_THAT(r.out, Catch::Contains("check: all 5 checks passed"));
    CHECK(is_png(good / "oscillating_force.png"));
  }
  {
    const fs::path bad = dir / "drag_high";
    fs::copy(out, bad, fs::copy_options::recursive);
    replace_force(bad, 2.09 * 1.1, 1.45);
    const Result r = run(script("oscillating_cylinder") + " " + quoted(bad) + " --check --no-figures", dir / "b.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("check: 2 of 5 checks failed"));
    CHECK_THAT(r.out, Catch::Contains("Cd (least squares) = 2.2990 against Dutsch et al.'s 2.09: +10.00%"));
  }
  {  // the short run itself has no whole period to fit
    const Result r = run(script("oscillating_cylinder") + " " + quoted(out) + " --check --no-figures", dir / "c.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("at least 4 whole periods needed, the run has 0"));
  }
}

TEST_CASE("analysis: the falling cylinder's convergence study recovers the order and limit put into its runs",
          "[analysis][scenario]") {
  // A short coarse run gives a real run folder; copies of it get a fall speed of the form
  // -v = -v_ref(t) (1 + bias + 0.02 (dx0 / 1e-4)^1.5 + 0.005 / c^2) on the reference's own times
  // (plus a 1 ms grid) and their run.json the dx0 and c of a study. The three-grid procedure is exact
  // for such data (three unknowns from three values), so the script must print order 1.50 over
  // dx0, 2.00 over 1 / c, and the limit v_ref (1 + bias + 0.005 / c^2); --check passes with no bias
  // and fails with a bias of 2 % (the extrapolated peak's bound is 1 %).
  TempDir dir;
  const fs::path out = dir / "run";
  {
    const Result r = run(quoted(std::string(IBSPH_FALLING_CYLINDER)) +
                             " --dx 2.5e-4 --t-end 0.002 --quiet --threads 1 --out " + quoted(out),
                         dir / "run.log");
    INFO(r.out);
    REQUIRE(r.status == 0);
  }
  const std::string reference = std::string(IBSPH_SOURCE_DIR) + "/scenarios/falling_cylinder/reference_glowinski2001_v.csv";
  const auto make_runs = [&](const std::string& prefix, double bias) {
    std::string folders;
    for (const auto& [dx, c] : std::vector<std::pair<double, double>>{{2.5e-4, 1}, {1.4e-4, 1}, {1e-4, 1}, {7e-5, 1},
                                                                       {1.4e-4, 2}, {1.4e-4, 4}}) {
      const fs::path run_dir = dir / (prefix + std::to_string(dx) + "_" + std::to_string(int(c)));
      fs::copy(out, run_dir, fs::copy_options::recursive);
      edit_with_numpy(dir, "import json\n"
                           "d = " + quoted(run_dir) + "\n"
                           "dx, c, bias = " + std::to_string(dx) + ", " + std::to_string(c) + ", " +
                               std::to_string(bias) + "\n"
                           "ref = np.loadtxt(" + quoted(reference) + ", delimiter=',', comments='#', skiprows=9)\n"
                           "t = np.union1d(np.arange(0, 0.8005, 1e-3), ref[:, 0])\n"
                           "b = np.load(d + '/bodies.npy')\n"
                           "new = np.zeros(len(t), b.dtype)\n"
                           "new['t'] = t\n"
                           "new['vy'] = np.interp(t, ref[:, 0], ref[:, 1]) * (1 + bias + 0.02 * (dx / 1e-4) ** 1.5"
                           " + 0.005 / c ** 2)\n"
                           "np.save(d + '/bodies.npy', new)\n"
                           "meta = json.load(open(d + '/run.json'))\n"
                           "meta['case']['numerics']['dx0_m'] = dx\n"
                           "meta['case']['fluid']['sound_speed_m_s'] = c\n"
                           "json.dump(meta, open(d + '/run.json', 'w'))");
      folders += " " + quoted(run_dir);
    }
    return folders;
  };
  const std::string convergence =
      python() + " " + quoted(std::string(IBSPH_SOURCE_DIR) + "/scenarios/falling_cylinder/convergence.py");
  {
    const Result r = run(convergence + make_runs("exact_", 0.0) + " --check --png " + quoted(dir / "study_"),
                         dir / "a.log");
    INFO(r.out);
    CHECK(r.status == 0);
    // c = 1: the limit over dx0 is v_ref (1.005); the reference maximum is 0.0557538 m/s
    CHECK_THAT(r.out, Catch::Contains("peak: extrapolated 0.05603, observed order 1.50"));
    CHECK_THAT(r.out, Catch::Contains("against Glowinski +0.51%"));
    CHECK_THAT(r.out, Catch::Contains("v(0.1 s): extrapolated 0.04297, observed order 1.50"));
    CHECK_THAT(r.out, Catch::Contains("against the reference +0.50%"));
    // over c at dx0 = 1.4e-4: the limit is v_ref (1 + 0.02 * 1.4^1.5)
    CHECK_THAT(r.out, Catch::Contains("direct, dx0 = 0.00014 m: over the sound speed (extrapolated in 1 / c)"));
    CHECK_THAT(r.out, Catch::Contains("observed order 2.00"));
    CHECK_THAT(r.out, Catch::Contains("v(0.2 s): extrapolated 0.05398, observed order 2.00"));
    CHECK_THAT(r.out, Catch::Contains("against the reference +3.31%"));  // 0.02 * 1.4^1.5 = 0.0331
    CHECK_THAT(r.out, Catch::Contains("check: all 2 checks passed"));
    CHECK(is_png(dir / "study_falling_convergence.png"));
    CHECK(is_png(dir / "study_falling_deviation.png"));
  }
  {
    const Result r = run(convergence + make_runs("biased_", 0.02) + " --check --no-figures", dir / "b.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("extrapolated peak 0.05715 m/s, +2.51% of 0.05575 (bound 1%)"));
  }
  {
    // --to limits the compared reference times; --landing compares by time and by gap. A run whose
    // fall speed is the reference's, and whose height is that speed integrated from rest, is 0 %
    // off at every landing time by both measures (up to the integrals' grids).
    const fs::path exact = dir / "landing_exact";
    fs::copy(out, exact, fs::copy_options::recursive);
    edit_with_numpy(dir, "d = " + quoted(exact) + "\n"
                         "ref = np.loadtxt(" + quoted(reference) + ", delimiter=',', comments='#', skiprows=9)\n"
                         "t = np.union1d(np.arange(0, 0.8005, 1e-4), ref[:, 0])\n"
                         "b = np.load(d + '/bodies.npy')\n"
                         "new = np.zeros(len(t), b.dtype)\n"
                         "new['t'] = t\n"
                         "new['vy'] = np.interp(t, np.r_[0, ref[:, 0]], np.r_[0, ref[:, 1]])\n"
                         "new['y'] = 0.04 + np.r_[0, np.cumsum(0.5 * (new['vy'][1:] + new['vy'][:-1]) * np.diff(t))]\n"
                         "np.save(d + '/bodies.npy', new)\n");
    const Result r = run(convergence + " " + quoted(exact) + " --to 0.7 --landing 0.65 --no-figures", dir / "c.log");
    INFO(r.out);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("reference times from 0.05 s to 0.7 s: worst"));
    CHECK_THAT(r.out, Catch::Contains("landing (gaps in R, speeds against the reference)"));
    CHECK_THAT(r.out, Catch::Matches("[\\s\\S]*0\\.6546 +4\\.93\\d +4\\.93\\d +[+-]0\\.00% +[+-]0\\.0\\d% [\\s\\S]*"));
  }
}

TEST_CASE("analysis: the Couette convergence study recovers the limit put into its runs and measures the wobble",
          "[analysis][scenario]") {
  // Copies of a short coarse run get a body height y = y_ref(t) + 0.01 H (dx0 / 2.5e-4)^2 on the
  // reference's times (plus a 0.05 s grid), at H / dx0 = 40, 60 and 80; the finest also gets a
  // wobble of amplitude A sin(2 pi t / 1 s). The three-grid procedure is exact for such data at
  // every reference time, so the extrapolated curve must lie on Feng's (0.0000 H) with order 2.00.
  // The finest run's own deviation is 0.01 (40 / 80)^2 = 0.0025 H, inside the 0.01 H bound. With
  // the wobble (A = 1e-3 H) its oscillation about a quadratic trend over the last 10 s is 2 A,
  // which fails the 0.001 H bound; without it the trend check passes (the piecewise-linear
  // reference itself leaves about 2e-4 H about a quadratic).
  TempDir dir;
  const fs::path out = dir / "run";
  {
    const Result r = run(quoted(std::string(IBSPH_COUETTE_MIGRATION)) + " --dx 2.5e-4 --t-end 0.01 --quiet --threads 1 --out " +
                             quoted(out),
                         dir / "run.log");
    INFO(r.out);
    REQUIRE(r.status == 0);
  }
  const std::string reference = std::string(IBSPH_SOURCE_DIR) + "/scenarios/couette_migration/reference_feng2002_y.csv";
  const auto make_runs = [&](const std::string& prefix, double wobble) {
    std::string folders;
    for (int n : {40, 60, 80}) {
      const fs::path run_dir = dir / (prefix + std::to_string(n));
      fs::copy(out, run_dir, fs::copy_options::recursive);
      edit_with_numpy(dir, "import json, math\n"
                           "d = " + quoted(run_dir) + "\n"
                           "H = 0.01\n"
                           "dx = H / " + std::to_string(n) + "\n"
                           "a = " + std::to_string(n == 80 ? wobble : 0.0) + " * H\n"
                           "ref = np.loadtxt(" + quoted(reference) + ", delimiter=',', comments='#', skiprows=7)\n"
                           "t = np.union1d(np.arange(0, 70.001, 0.05), ref[:, 0])\n"
                           "b = np.load(d + '/bodies.npy')\n"
                           "new = np.zeros(len(t), b.dtype)\n"
                           "new['t'] = t\n"
                           "new['y'] = np.interp(t, ref[:, 0], ref[:, 1]) + 0.01 * H * (dx / 2.5e-4) ** 2"
                           " + a * np.sin(2 * math.pi * t)\n"
                           "np.save(d + '/bodies.npy', new)\n"
                           "meta = json.load(open(d + '/run.json'))\n"
                           "meta['case']['numerics']['dx0_m'] = dx\n"
                           "json.dump(meta, open(d + '/run.json', 'w'))");
      folders += " " + quoted(run_dir);
    }
    return folders;
  };
  const std::string convergence =
      python() + " " + quoted(std::string(IBSPH_SOURCE_DIR) + "/scenarios/couette_migration/convergence.py");
  {
    const Result r = run(convergence + make_runs("smooth_", 0.0) + " --check --png " + quoted(dir / "study_"),
                         dir / "a.log");
    INFO(r.out);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("extrapolated curve: max |y - y_ref| / H = 0.0000"));
    CHECK_THAT(r.out, Catch::Contains("extrapolated at 17 reference times (monotone, observed order >= 0.5)"));
    CHECK_THAT(r.out, Catch::Contains("  2.00   2.00"));
    CHECK_THAT(r.out, Catch::Contains("max |y - y_ref| / H = 0.0025 H"));
    CHECK_THAT(r.out, Catch::Contains("check: all 2 checks passed"));
    CHECK(is_png(dir / "study_couette_deviation.png"));
  }
  {
    const Result r = run(convergence + make_runs("wobbly_", 1e-3) + " --check --no-figures", dir / "b.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("oscillation about the trend over the last 10 s 0.002"));  // 2 A + 2e-4
    CHECK_THAT(r.out, Catch::Contains("check passed: direct, c = 0.25 m/s, dx0 = 0.000125 m: max |y - y_ref| / H = 0.00"));
    CHECK_THAT(r.out, Catch::Contains("check: 1 of 2 checks failed"));
  }
}

TEST_CASE("analysis: the sedimentation script measures the gaps between outlines, and fails --check on an overlap",
          "[analysis][scenario]") {
  // A real run folder of scenarios/sedimentation_box (a few steps), whose body record is then
  // replaced by three records of the bodies on a 4 mm grid (every gap at least 1 mm = 4 dx0),
  // with the circles 0 and 4 taken out of the grid and put side by side: 1.5 dx0 apart, then 1.2
  // dx0, then overlapping by 0.2 dx0. The script's outlines (256 points) lie within 1e-4 R of the
  // circles, so it must report 1.200 dx0 on the first two and -0.200 dx0 with the third.
  TempDir dir;
  const fs::path out = dir / "run";
  {
    const Result r = run(quoted(std::string(IBSPH_RUNNER)) + " run " +
                             quoted(std::string(IBSPH_SOURCE_DIR) + "/scenarios/sedimentation_box/case.json") +
                             " --t-end 2e-4 --quiet --threads 1 --out " + quoted(out),
                         dir / "run.log");
    INFO(r.out);
    REQUIRE(r.status == 0);
  }
  const auto place = [&](const fs::path& run_dir, const std::string& gaps_dx0) {
    edit_with_numpy(dir, "b = np.load(" + quoted(run_dir / "bodies.npy") + ")\n"
                         "dx0, R = 2.5e-4, 1.25e-3\n"
                         "rows = []\n"
                         "for rec, g in enumerate(" + gaps_dx0 + "):\n"
                         "    r = np.zeros(100, b.dtype)\n"
                         "    r['t'] = 0.1 * rec\n"
                         "    r['body'] = np.arange(100)\n"
                         "    k = np.arange(100)\n"
                         "    r['x'] = 2.5e-3 + 4e-3 * (k % 10)\n"
                         "    r['y'] = 2.5e-3 + 4e-3 * (k // 10)\n"
                         "    r['theta'] = 0.3 * k\n"
                         "    r['x'][0], r['y'][0] = 0.01, 0.042\n"
                         "    r['x'][4], r['y'][4] = 0.01 + 2 * R + g * dx0, 0.042\n"
                         "    rows.append(r)\n"
                         "np.save(" + quoted(run_dir / "bodies.npy") + ", np.concatenate(rows))");
  };
  {
    const fs::path apart = dir / "apart";
    fs::copy(out, apart, fs::copy_options::recursive);
    place(apart, "[1.5, 1.2, 1.2]");
    const Result r = run(script("sedimentation_box") + " " + quoted(apart) + " --check --no-figures --rest-tol 2", dir / "a.log");
    INFO(r.out);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("smallest body-body gap 1.200 dx0 (bodies 0 and 4, t = 0.100 s)"));
  }
  {
    const fs::path overlap = dir / "overlap";
    fs::copy(out, overlap, fs::copy_options::recursive);
    place(overlap, "[1.5, 1.2, -0.2]");
    const Result r = run(script("sedimentation_box") + " " + quoted(overlap) + " --check --no-figures --rest-tol 2", dir / "b.log");
    INFO(r.out);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Catch::Contains("smallest body-body gap -0.200 dx0 (bodies 0 and 4, t = 0.200 s)"));
  }
}
