// Reliability of the scenario binaries: bad input is refused with exit code 2
// before anything is written; a forced blow-up exits 3 and leaves a loadable last good snapshot; a
// run stopped by SIGINT, SIGTERM or SIGKILL and resumed from its checkpoint ends with the bytes of
// an uninterrupted run; and the bytes do not depend on the thread count. The binaries are run as
// child processes (posix_spawn), with coarse, short cases of a few seconds each; the checkpoint
// round trip is also tested on the library directly.
#include "support/shell_commands.hpp"
#include "support/temp_dir.hpp"
#include "support/child_process.hpp"
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/checkpoint.hpp"
#include "engine/case_builder.hpp"
#include "engine/simulation.hpp"

extern char** environ;

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using namespace ibsph;

namespace {

const std::string falling_cylinder = IBSPH_FALLING_CYLINDER;
const std::string couette_migration = IBSPH_COUETTE_MIGRATION;

using ibsph::test_support::TempDir;
using namespace ibsph::test_support::child;
using ibsph::test_support::numpy_check;

int random_between(int low, int high) {
  static std::mt19937 rng{std::random_device{}()};
  return std::uniform_int_distribution<int>(low, high)(rng);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Coarse, short cases: a few seconds of CPU each.
const std::vector<std::string> falling_case{"--dx", "2.5e-4", "--t-end", "0.01", "--snapshot-interval", "0.004", "--quiet"};
// The coarse falling cylinder with a snapshot every 0.004 s, to `t_end` into `out` (the end-time tests).
const std::vector<std::string> falling_short{"--dx", "2.5e-4", "--snapshot-interval", "0.004", "--quiet"};
std::vector<std::string> falling_short_to(const std::string& t_end, const fs::path& out) {
  return falling_short + std::vector<std::string>{"--t-end", t_end, "--out", out.string()};
}

const std::vector<std::string> couette_case{"--dx",   "2.5e-4", "--t-end",           "0.03",
                                            "--output-interval", "0.001", "--snapshot-interval", "0.01", "--quiet"};

}  // namespace

TEST_CASE("reliability: bad input exits 2 with a message naming the value, and writes nothing", "[reliability][scenario]") {
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  // A folder from an earlier run: every refused run below must leave it exactly as it is.
  const fs::path pre = dir / "earlier_run";
  fs::create_directories(pre / "snapshots");
  std::ofstream(pre / "notes.txt") << "results of an earlier run\n";
  std::ofstream(pre / "snapshots" / "particles_000000.npy") << "not really a snapshot";
  const auto pre_tree = tree(pre);
  const fs::path missing = dir / "does_not_exist";

  // A real checkpoint, for the resume cases: a coarse Couette run stopped after its first step.
  const fs::path interrupted = dir / "interrupted";
  const std::vector<std::string> couette_short{"--dx", "2.5e-4", "--t-end", "0.01", "--quiet"};
  const Outcome stopped = run(couette_migration, couette_short + std::vector<std::string>{"--out", interrupted.string(), "--debug-stop-after-steps", "1"}, dir);
  REQUIRE(stopped.exit_code == 130);
  REQUIRE(fs::exists(interrupted / "checkpoint.bin"));
  const fs::path corrupted = dir / "corrupted";
  fs::copy(interrupted, corrupted, fs::copy_options::recursive);
  {
    std::fstream f(corrupted / "checkpoint.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(5000);
    f.put('\x55');
  }
  const auto interrupted_tree = tree(interrupted);
  const auto corrupted_tree = tree(corrupted);

  struct Case {
    const std::string* binary;
    std::vector<std::string> args;
    std::string expected;  // in the message: the flag and the value as given, or the rule's subject
  };
  const std::vector<std::string> into_pre{"--out", pre.string(), "--overwrite", "--quiet"};
  const auto fc = [&](std::vector<std::string> a, std::string e) { return Case{&falling_cylinder, a + into_pre, e}; };
  const auto cm = [&](std::vector<std::string> a, std::string e) { return Case{&couette_migration, a + into_pre, e}; };
  const std::vector<Case> cases{
      // spacing, resolution, physical constants, sizes
      fc({"--dx", "-1e-4"}, "--dx -1e-4: must be positive"),
      fc({"--dx", "5e-4"}, "--dx 5e-4: only 2.5 particles per radius"),
      fc({"--dx", "abc"}, "--dx = abc"),
      fc({"--rho-f", "0"}, "--rho-f 0: must be positive"),
      fc({"--rho-s", "-1250"}, "--rho-s -1250: must be positive"),
      fc({"--mu", "-0.01"}, "--mu -0.01: must be positive"),
      fc({"--c", "0"}, "--c 0: must be positive"),
      fc({"--radius", "0"}, "--radius 0: must be positive"),
      fc({"--width", "-0.02"}, "--width -0.02: must be positive"),
      fc({"--height", "0"}, "--height 0: must be positive"),
      fc({"--alpha", "1.5"}, "--alpha 1.5: must lie in (0, 1)"),
      fc({"--g", "inf"}, "--g inf: must be finite"),
      cm({"--nu", "0"}, "--nu 0: must be positive"),
      cm({"--height", "-0.01"}, "--height -0.01: must be positive"),
      cm({"--radius", "-0.125"}, "--radius -0.125: must be positive"),
      cm({"--wall-speed", "nan"}, "--wall-speed nan: must be finite"),
      cm({"--length", "0.1"}, "--length 0.1: the periodic length 0.001 m must exceed the body's size"),
      // where the body starts
      fc({"--start-x", "0.03"}, "--start-x 0.03: the body's centre lies outside the domain"),
      fc({"--start-y", "0.0012"}, "--start-y 0.0012: the body (radius 0.00125 m) overlaps the wall at y = 0 m"),
      cm({"--start-y", "0.0099"}, "--start-y 0.0099: the body (radius 0.00125 m) overlaps the wall at y = 0.01 m"),
      cm({"--start-x", "-0.01"}, "--start-x -0.01: the body's centre lies outside the domain"),
      // run flags
      fc({"--t-end", "nan"}, "--t-end nan: must be positive"),
      fc({"--output-interval", "-1"}, "--output-interval -1: must be >= 0"),
      fc({"--checkpoint-interval", "-0.5"}, "--checkpoint-interval -0.5: must be >= 0"),
      fc({"--threads", "-2"}, "--threads -2: must be between 0"),
      // found tried as a new user would: these crashed, hung or started building 1.2e9 particles
      fc({"--threads", "100000"}, "--threads 100000: must be between 0 (OpenMP's default) and"),
      fc({"--output-interval", "1e-300"}, "--output-interval 1e-300: gives 8e+299 body records"),
      fc({"--snapshot-interval", "1e-9"}, "--snapshot-interval 1e-9: gives 8e+08 snapshots"),
      fc({"--dx", "1e-6"}, "--dx 1e-6: the case needs about 1.2e+09 particles and "),
      fc({"--debug-dt-factor", "0"}, "--debug-dt-factor 0: must be positive"),
      fc({"--bogus-flag", "1"}, "--bogus-flag"),
      cm({"--method", "sph-magic"}, "--method sph-magic: unknown value; must be one of direct, ib"),
      // output folder
      {&falling_cylinder, {"--out", pre.string(), "--quiet"}, "output folder " + pre.string() + " exists and is not empty"},
      {&falling_cylinder, {"--out", (pre / "notes.txt").string(), "--quiet"}, "notes.txt exists and is not a folder"},
      // resume
      {&falling_cylinder, {"--resume", missing.string(), "--quiet"}, "--resume " + missing.string() + ": no such output folder"},
      {&falling_cylinder, {"--resume", pre.string(), "--quiet"}, pre.string() + "/checkpoint.bin: no such file"},
      {&couette_migration, couette_short + std::vector<std::string>{"--resume", interrupted.string(), "--c", "0.5"}, "fluid.sound_speed_m_s = 0.25 in the checkpoint, 0.5 now"},
      {&falling_cylinder, {"--dx", "2.5e-4", "--t-end", "0.01", "--resume", interrupted.string(), "--quiet"}, "written by the case couette_migration, not by falling_cylinder"},
      {&couette_migration, couette_short + std::vector<std::string>{"--resume", interrupted.string(), "--out", pre.string()}, "--out " + pre.string() + ": differs from --resume"},
      {&couette_migration, couette_short + std::vector<std::string>{"--resume", interrupted.string(), "--beta", "0.02"}, "beta = 0.01 in the checkpoint, 0.02 now"},
      {&couette_migration, couette_short + std::vector<std::string>{"--resume", corrupted.string()}, "payload hash mismatch"},
  };
  int refused = 0;
  for (const auto& c : cases) {
    std::string command = fs::path(*c.binary).filename().string();
    for (const auto& a : c.args) command += " " + a;
    INFO(command);
    const Outcome o = run(*c.binary, c.args, dir);
    INFO("stderr: " << o.stderr_text);
    CHECK(o.exit_code == 2);
    CHECK_THAT(o.stderr_text, Contains(c.expected));
    CHECK(tree(pre) == pre_tree);
    CHECK(!fs::exists(missing));
    CHECK(tree(interrupted) == interrupted_tree);
    CHECK(tree(corrupted) == corrupted_tree);
    refused += (o.exit_code == 2) ? 1 : 0;
  }
  // The immersed-boundary method's own flags (it runs since the IB merge, so `--method ib` alone is
  // no longer bad input).
  const Outcome ib = run(falling_cylinder, std::vector<std::string>{"--method", "ib", "--ib-sweeps", "0"} + into_pre, dir);
  CHECK(ib.exit_code == 2);
  CHECK_THAT(ib.stderr_text, Contains("--ib-sweeps 0"));
  CHECK(tree(pre) == pre_tree);
  std::printf("bad input: %d of %zu distinct bad inputs refused with exit code 2, nothing written (%.1f s)\n", refused,
              cases.size(), seconds_since(t0));
  REQUIRE(refused == int(cases.size()));
}

TEST_CASE("reliability: a forced blow-up exits 3 naming step, time and particle, and the last good snapshot loads",
          "[reliability][scenario]") {
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  const fs::path out = dir / "out";
  // Four times the eq. 29 time step: the acoustic CFL number is 2, the run blows up in a few steps.
  const Outcome o = run(falling_cylinder,
                        {"--dx", "2.5e-4", "--t-end", "0.01", "--snapshot-interval", "1e-4", "--debug-dt-factor", "4",
                         "--out", out.string(), "--quiet"},
                        dir);
  INFO("stderr: " << o.stderr_text);
  REQUIRE(o.exit_code == 3);
  const std::regex message(R"(blow-up at step (\d+), t = ([0-9.e+-]+) s: particle id (\d+) \((fluid|boundary)\) at \()");
  std::smatch m;
  REQUIRE(std::regex_search(o.stderr_text, m, message));
  const int step = std::stoi(m[1]);
  REQUIRE(step >= 1);
  REQUIRE(std::stod(m[2]) > 0);
  REQUIRE_THAT(o.stderr_text, Contains("last good snapshot: "));
  const auto run_json = read_json(out / "run.json");
  REQUIRE(run_json["status"] == "blew up");
  REQUIRE(run_json["steps"] == step);
  const std::string last_good = run_json["last_good_snapshot"];
  REQUIRE_THAT(o.stderr_text, Contains(last_good));
  REQUIRE(fs::exists(last_good));
  // The last snapshot listed in snapshots.npy is the one named, taken before the bad step, and it
  // loads in numpy with finite values and densities inside the guard's bound.
  REQUIRE(numpy_check(dir, "out = '" + out.string() + "'\n" + "last = '" + last_good + "'\n" + R"(
run = json.load(open(out + '/run.json'))
s = np.load(out + '/snapshots.npy')
expect(len(s) >= 2, 'several snapshots before the blow-up')
expect(last.endswith('particles_%06d.npy' % s['index'][-1]), 'the last listed snapshot is the one named')
expect(s['step'][-1] < run['steps'], 'the last snapshot precedes the bad step')
p = np.load(last)
expect(len(p) == run['particles'], 'every particle in the snapshot')
for name in ('x', 'y', 'vx', 'vy', 'rho', 'p'):
    expect(np.all(np.isfinite(p[name])), name + ' finite')
expect(np.all(np.abs(p['rho'] / 1000 - 1) <= 0.5), 'densities inside the bound')
b = np.load(out + '/bodies.npy')
expect(len(b) >= 1 and np.all(np.isfinite(b['vy'])), 'bodies.npy loads')
)"));
  std::printf("forced blow-up: exit 3 at step %d, last good snapshot %s (%.1f s)\n", step,
              fs::path(last_good).filename().c_str(), seconds_since(t0));
}

TEST_CASE("reliability: falling_cylinder stopped by SIGINT or SIGTERM and resumed ends with the bytes of an "
          "uninterrupted run",
          "[reliability][scenario]") {
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  const fs::path whole = dir / "whole";
  REQUIRE(run(falling_cylinder, falling_case + std::vector<std::string>{"--out", whole.string()}, dir).exit_code == 0);
  const int steps = read_json(whole / "run.json")["steps"];
  REQUIRE(steps > 10);
  REQUIRE(fs::exists(whole / "checkpoint.bin"));  // a completed run keeps its end's checkpoint

  {  // SIGINT raised at a random step (the hidden --debug-stop-after-steps goes through the handler)
    const int stop = random_between(1, steps - 1);
    INFO("stopped after step " << stop << " of " << steps);
    const fs::path out = dir / "sigint";
    const std::vector<std::string> args = falling_case + std::vector<std::string>{"--out", out.string()};
    const Outcome first = run(falling_cylinder, args + std::vector<std::string>{"--debug-stop-after-steps", std::to_string(stop)}, dir);
    INFO("stderr: " << first.stderr_text);
    REQUIRE(first.exit_code == 130);
    REQUIRE_THAT(first.stderr_text, Contains("interrupted by SIGINT at step " + std::to_string(stop)));
    REQUIRE_THAT(first.stderr_text, Contains("--resume " + out.string()));
    REQUIRE(read_json(out / "run.json")["status"] == "interrupted");
    REQUIRE(fs::exists(out / "checkpoint.bin"));
    const Outcome second = run(falling_cylinder, falling_case + std::vector<std::string>{"--resume", out.string()}, dir);
    INFO("resume stderr: " << second.stderr_text);
    REQUIRE(second.exit_code == 0);
    require_same_outputs(out, whole);
    REQUIRE(read_json(out / "run.json")["status"] == "completed");
    std::printf("falling_cylinder: SIGINT after step %d of %d, resumed: bodies.npy and snapshots byte-identical\n",
                stop, steps);
  }
  {  // SIGTERM from outside at a random time, with periodic checkpoints, resumed on 2 threads
    const fs::path out = dir / "sigterm";
    const std::vector<std::string> args =
        falling_case + std::vector<std::string>{"--out", out.string(), "--checkpoint-interval", "0.002"};
    const fs::path err = dir / "sigterm_stderr.txt";
    const pid_t child = spawn(falling_cylinder, args, err);
    // Once the first periodic checkpoint exists the run is under way, with most of it still ahead.
    const bool started = wait_for_file(out / "checkpoint.bin", child);
    const int delay_ms = random_between(0, 300);
    if (started) {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      kill(child, SIGTERM);
    }
    const Outcome first = wait_for(child, err);
    INFO("signal sent " << delay_ms << " ms after the first checkpoint; stderr: " << first.stderr_text);
    if (first.exit_code == 0) {
      WARN("the run finished before the signal arrived; only the uninterrupted bytes are compared");
    } else {
      REQUIRE(first.exit_code == 143);
      REQUIRE_THAT(first.stderr_text, Contains("interrupted by SIGTERM at step "));
      // What the message says: the same command again, with --resume OUT (and here another thread count).
      const Outcome resumed =
          run(falling_cylinder, args + std::vector<std::string>{"--resume", out.string(), "--threads", "2"}, dir);
      INFO("resume stderr: " << resumed.stderr_text);
      REQUIRE(resumed.exit_code == 0);
      std::printf("falling_cylinder: SIGTERM %d ms after the first checkpoint (%s), resumed on 2 threads\n", delay_ms,
                  first.stderr_text.substr(0, first.stderr_text.find(':')).c_str());
    }
    require_same_outputs(out, whole);
  }
  std::printf("falling_cylinder interruption test: %.1f s\n", seconds_since(t0));
}

TEST_CASE("reliability: a run resumed with a later --t-end ends with the bytes of a run to that end, and an end "
          "before the checkpoint is refused",
          "[reliability][scenario]") {
  // The end time is not part of the physics: a run stopped on its way to t = 0.006 s and resumed
  // to 0.01 s gives the bytes of a run to 0.01 s; asking for an end before the checkpoint's time
  // exits 2 and leaves the folder as it was.
  TempDir dir;
  const auto& with_end = falling_short_to;
  const fs::path whole = dir / "whole";
  REQUIRE(run(falling_cylinder, with_end("0.01", whole), dir).exit_code == 0);
  const int steps = read_json(whole / "run.json")["steps"];
  REQUIRE(steps > 10);
  const int stop = random_between(1, steps / 3);  // before t = 0.006 s: about 0.6 of the steps
  INFO("stopped after step " << stop << " of " << steps);
  const fs::path out = dir / "extended";
  const Outcome first =
      run(falling_cylinder, with_end("0.006", out) + std::vector<std::string>{"--debug-stop-after-steps", std::to_string(stop)}, dir);
  REQUIRE(first.exit_code == 130);
  const std::string checkpoint = read_bytes(out / "checkpoint.bin"), bodies = read_bytes(out / "bodies.npy");
  const Outcome early = run(falling_cylinder, with_end("1e-6", out) + std::vector<std::string>{"--resume", out.string()}, dir);
  INFO("early stderr: " << early.stderr_text);
  CHECK(early.exit_code == 2);
  CHECK_THAT(early.stderr_text, Contains("t_end_s = 1e-06") && Contains("a resumed run must end later"));
  CHECK(read_bytes(out / "checkpoint.bin") == checkpoint);
  CHECK(read_bytes(out / "bodies.npy") == bodies);
  const Outcome second = run(falling_cylinder, with_end("0.01", out) + std::vector<std::string>{"--resume", out.string()}, dir);
  INFO("resume stderr: " << second.stderr_text);
  REQUIRE(second.exit_code == 0);
  require_same_outputs(out, whole);
  CHECK(read_json(out / "run.json")["case"]["t_end_s"] == 0.01);
}

TEST_CASE("reliability: a completed run resumed to a later end ends with the bytes of a run to that end, "
          "to its own end it does nothing, and to an earlier end or for another case it is refused",
          "[reliability][scenario]") {
  // A completed run keeps the checkpoint of its last step, taken before the end's own record and
  // snapshot, so that it can be extended as if it had never stopped.
  TempDir dir;
  const auto& base = falling_short;
  const auto& ending = falling_short_to;
  const fs::path whole = dir / "whole", out = dir / "extended";
  REQUIRE(run(falling_cylinder, ending("0.01", whole), dir).exit_code == 0);
  REQUIRE(run(falling_cylinder, ending("0.005", out), dir).exit_code == 0);
  REQUIRE(fs::exists(out / "checkpoint.bin"));
  const auto resume = [&](const std::vector<std::string>& extra) {
    return base + extra + std::vector<std::string>{"--resume", out.string()};
  };
  const std::string run_json = read_bytes(out / "run.json"), bodies = read_bytes(out / "bodies.npy"),
                    checkpoint = read_bytes(out / "checkpoint.bin");
  const auto untouched = [&] {
    return read_bytes(out / "run.json") == run_json && read_bytes(out / "bodies.npy") == bodies &&
           read_bytes(out / "checkpoint.bin") == checkpoint;
  };

  const Outcome same = run(falling_cylinder, resume({"--t-end", "0.005"}), dir);
  INFO("same-end stderr: " << same.stderr_text);
  CHECK(same.exit_code == 0);
  CHECK_THAT(same.stderr_text, Contains("has completed") && Contains("nothing to resume"));
  CHECK(untouched());

  const Outcome earlier = run(falling_cylinder, resume({"--t-end", "0.004"}), dir);
  INFO("earlier-end stderr: " << earlier.stderr_text);
  CHECK(earlier.exit_code == 2);
  CHECK_THAT(earlier.stderr_text, Contains("t_end_s = 0.004") && Contains("must end later"));
  CHECK(untouched());

  const Outcome other = run(falling_cylinder, resume({"--t-end", "0.01", "--output-interval", "0.002"}), dir);
  INFO("other-case stderr: " << other.stderr_text);
  CHECK(other.exit_code == 2);
  CHECK_THAT(other.stderr_text, Contains("for another case"));
  CHECK(untouched());

  const Outcome later = run(falling_cylinder, resume({"--t-end", "0.01"}), dir);
  INFO("later-end stderr: " << later.stderr_text);
  REQUIRE(later.exit_code == 0);
  require_same_outputs(out, whole);
  CHECK(read_json(out / "run.json")["resumes"] == 1);
}

TEST_CASE("reliability: a run stopped at its last step, before its end's outputs, resumed to its end finishes "
          "them with the bytes of an uninterrupted run, its VTK collections listing every snapshot",
          "[reliability][scenario]") {
  // The window a kill can hit while a run finishes: the end's checkpoint is on disk, its record,
  // snapshot and run.json are not. The resume only writes those.
  TempDir dir;
  const std::vector<std::string> args{"--dx", "2.5e-4", "--t-end", "0.005", "--snapshot-interval", "0.002",
                                      "--vtk", "--quiet"};
  const fs::path whole = dir / "whole", out = dir / "last";
  REQUIRE(run(falling_cylinder, args + std::vector<std::string>{"--out", whole.string()}, dir).exit_code == 0);
  const int steps = read_json(whole / "run.json")["steps"];
  const Outcome first = run(
      falling_cylinder,
      args + std::vector<std::string>{"--out", out.string(), "--debug-stop-after-steps", std::to_string(steps)}, dir);
  INFO("first stderr: " << first.stderr_text);
  REQUIRE(first.exit_code == 130);
  const Outcome second = run(falling_cylinder, args + std::vector<std::string>{"--resume", out.string()}, dir);
  INFO("resume stderr: " << second.stderr_text);
  REQUIRE(second.exit_code == 0);
  require_same_outputs(out, whole);
  CHECK(read_json(out / "run.json")["status"] == "completed");
  CHECK(read_json(out / "run.json")["steps"] == steps);
  // Interrupted mid-run and resumed, the collections still list the snapshots before the stop.
  const fs::path mid = dir / "mid";
  REQUIRE(run(falling_cylinder,
              args + std::vector<std::string>{"--out", mid.string(), "--debug-stop-after-steps", std::to_string(steps / 2)},
              dir)
              .exit_code == 130);
  REQUIRE(run(falling_cylinder, args + std::vector<std::string>{"--resume", mid.string()}, dir).exit_code == 0);
  CHECK(read_bytes(mid / "vtk" / "particles.pvd") == read_bytes(whole / "vtk" / "particles.pvd"));
  CHECK(read_bytes(mid / "vtk" / "bodies.pvd") == read_bytes(whole / "vtk" / "bodies.pvd"));
  CHECK(read_bytes(out / "vtk" / "particles.pvd") == read_bytes(whole / "vtk" / "particles.pvd"));
}

TEST_CASE("reliability: couette_migration stopped by SIGINT or killed by SIGKILL and resumed ends with the bytes "
          "of an uninterrupted run",
          "[reliability][scenario]") {
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  const fs::path whole = dir / "whole";
  REQUIRE(run(couette_migration, couette_case + std::vector<std::string>{"--out", whole.string()}, dir).exit_code == 0);
  const int steps = read_json(whole / "run.json")["steps"];
  REQUIRE(steps > 10);

  {  // SIGINT at a random step, then again at a later random step of the resumed run
    const int stop = random_between(1, steps - 2), stop_again = random_between(stop + 1, steps - 1);
    INFO("stopped after steps " << stop << " and " << stop_again << " of " << steps);
    const fs::path out = dir / "sigint";
    const std::vector<std::string> args = couette_case + std::vector<std::string>{"--out", out.string()};
    const Outcome first =
        run(couette_migration, args + std::vector<std::string>{"--debug-stop-after-steps", std::to_string(stop)}, dir);
    INFO("stderr: " << first.stderr_text);
    REQUIRE(first.exit_code == 130);
    const Outcome second = run(
        couette_migration,
        args + std::vector<std::string>{"--resume", out.string(), "--debug-stop-after-steps", std::to_string(stop_again)},
        dir);
    INFO("second stderr: " << second.stderr_text);
    REQUIRE(second.exit_code == 130);
    REQUIRE_THAT(second.stderr_text, Contains("interrupted by SIGINT at step " + std::to_string(stop_again)));
    const Outcome third = run(couette_migration, args + std::vector<std::string>{"--resume", out.string()}, dir);
    INFO("third stderr: " << third.stderr_text);
    REQUIRE(third.exit_code == 0);
    require_same_outputs(out, whole);
    const auto run_json = read_json(out / "run.json");
    REQUIRE(run_json["resumes"] == 2);
    REQUIRE(run_json["resumed_from"]["step"] == stop_again);
    REQUIRE(run_json["steps"] == steps);
    std::printf("couette_migration: SIGINT after steps %d and %d of %d, resumed twice: bodies.npy and snapshots "
                "byte-identical\n",
                stop, stop_again, steps);
  }
  {  // SIGKILL (no chance to write anything) after a periodic checkpoint
    const fs::path out = dir / "sigkill";
    const std::vector<std::string> extra{"--checkpoint-interval", "0.005"};
    const fs::path err = dir / "sigkill_stderr.txt";
    const pid_t child = spawn(couette_migration, couette_case + extra + std::vector<std::string>{"--out", out.string()}, err);
    const bool started = wait_for_file(out / "checkpoint.bin", child);
    const int delay_ms = random_between(0, 200);
    if (started) {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      kill(child, SIGKILL);
    }
    const Outcome first = wait_for(child, err);
    if (first.signal != SIGKILL) {
      WARN("the run finished before SIGKILL arrived; only the uninterrupted bytes are compared");
      REQUIRE(first.exit_code == 0);
    } else {
      const Outcome second =
          run(couette_migration, couette_case + extra + std::vector<std::string>{"--resume", out.string()}, dir);
      INFO("resume stderr: " << second.stderr_text);
      REQUIRE(second.exit_code == 0);
      std::printf("couette_migration: SIGKILL %d ms after the first periodic checkpoint, resumed\n", delay_ms);
    }
    require_same_outputs(out, whole);
  }
  std::printf("couette_migration interruption test: %.1f s\n", seconds_since(t0));
}

TEST_CASE("reliability: both scenarios with --method ib stopped by SIGINT and resumed end with the bytes of an "
          "uninterrupted run, on 1 or 2 threads",
          "[reliability][ib][scenario]") {
  TempDir dir;
  for (const auto& [binary, base] : {std::pair{falling_cylinder, falling_case}, std::pair{couette_migration, couette_case}}) {
    const auto ib_case = base + std::vector<std::string>{"--method", "ib"};
    const fs::path whole = dir / "whole";
    fs::remove_all(whole);
    REQUIRE(run(binary, ib_case + std::vector<std::string>{"--out", whole.string()}, dir).exit_code == 0);
    const int steps = read_json(whole / "run.json")["steps"];
    REQUIRE(steps > 10);
    const int stop = random_between(1, steps - 1);
    INFO(binary << ": stopped after step " << stop << " of " << steps);
    const fs::path out = dir / "sigint";
    fs::remove_all(out);
    const auto args = ib_case + std::vector<std::string>{"--out", out.string()};
    const Outcome first = run(binary, args + std::vector<std::string>{"--debug-stop-after-steps", std::to_string(stop)}, dir);
    INFO("stderr: " << first.stderr_text);
    REQUIRE(first.exit_code == 130);
    const Outcome second = run(binary, ib_case + std::vector<std::string>{"--resume", out.string(), "--threads", "2"}, dir);
    INFO("resume stderr: " << second.stderr_text);
    REQUIRE(second.exit_code == 0);
    require_same_outputs(out, whole);
    std::printf("%s --method ib: SIGINT after step %d of %d, resumed on 2 threads: outputs byte-identical\n",
                binary.c_str(), stop, steps);
  }
}

TEST_CASE("reliability: an open channel stopped by SIGINT and resumed ends with the bytes of an uninterrupted run",
          "[reliability][scenario][open]") {
  // scenarios/open_channel shortened: a 0.5 s ramp and 3 s, so that about 25 columns enter and
  // leave (the particle count changes, new ids are issued) on each side of the interruption.
  TempDir dir;
  const std::string runner = IBSPH_RUNNER;
  const std::string open_case = std::string(IBSPH_SOURCE_DIR) + "/scenarios/open_channel/case.json";
  const std::vector<std::string> args{"run", open_case, "--set", "open_boundaries[0].ramp_time_s=0.5", "--t-end", "3",
                                      "--set", "output.snapshot_interval_s=0.5", "--quiet"};
  const fs::path whole = dir / "whole";
  REQUIRE(run(runner, args + std::vector<std::string>{"--out", whole.string()}, dir).exit_code == 0);
  const int steps = read_json(whole / "run.json")["steps"];
  REQUIRE(steps > 100);
  const int stop = random_between(steps / 4, 3 * steps / 4);
  INFO("stopped after step " << stop << " of " << steps);
  const fs::path out = dir / "sigint";
  const Outcome first = run(
      runner, args + std::vector<std::string>{"--out", out.string(), "--debug-stop-after-steps", std::to_string(stop)}, dir);
  INFO("stderr: " << first.stderr_text);
  REQUIRE(first.exit_code == 130);
  const Outcome second =
      run(runner, args + std::vector<std::string>{"--out", out.string(), "--resume", out.string(), "--threads", "2"}, dir);
  INFO("resume stderr: " << second.stderr_text);
  REQUIRE(second.exit_code == 0);
  require_same_outputs(out, whole);
  REQUIRE(read_bytes(out / "fluid.npy") == read_bytes(whole / "fluid.npy"));  // counts and crossed mass too
  std::printf("open channel: SIGINT after step %d of %d, resumed on 2 threads: fluid.npy and snapshots byte-identical\n",
              stop, steps);
}

TEST_CASE("reliability: 1 and 2 threads give the same bytes", "[reliability][scenario]") {
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  for (const auto* binary : {&falling_cylinder, &couette_migration}) {
    const auto& base = binary == &falling_cylinder ? falling_case : couette_case;
    const std::string name = fs::path(*binary).filename().string();
    const fs::path one = dir / (name + "_1"), two = dir / (name + "_2");
    REQUIRE(run(*binary, base + std::vector<std::string>{"--out", one.string(), "--threads", "1"}, dir).exit_code == 0);
    REQUIRE(run(*binary, base + std::vector<std::string>{"--out", two.string(), "--threads", "2"}, dir).exit_code == 0);
    REQUIRE(read_json(one / "run.json")["threads"] == 1);
    REQUIRE(read_json(two / "run.json")["threads"] == 2);
    require_same_outputs(two, one);
    std::printf("%s: 1 and 2 threads, bodies.npy (%zu bytes) and snapshots byte-identical\n", name.c_str(),
                read_bytes(one / "bodies.npy").size());
  }
  std::printf("thread-count test: %.1f s\n", seconds_since(t0));
}

namespace {

// A small closed box with a heavy body falling under gravity: walls, body particles, bodies and
// fluid all move, in about 1.6e3 particles.
std::unique_ptr<Simulation> small_case(double mu = 0.01) {
  const double dx = 2.5e-4, side = 0.01;
  FluidParameters p;
  p.dx0 = dx;
  p.mu = mu;
  p.shifting = ShiftingLaw::xu;  // eq. 30
  p.beta = 0.02;
  p.gravity = {0, -9.81};
  auto sim = std::make_unique<Simulation>(p, SearchDomain{-dx, side + dx, -dx, side + dx, false, false});
  add_box_walls(*sim, DomainSpec{{0, side}, {0, side}}, WallSpec{});  // closed, corners on bottom and top
  sim->add_body(std::make_shared<Circle>(0.00125), 1500, BodyState{{0.45 * side, 0.6 * side}});
  fill_fluid(*sim, DomainSpec{{0, side}, {0, side}}, {}, {});  // the lattice, at rest, at P0, outside the body
  // A state field registered by someone else later: the checkpoint must carry it without being told.
  const auto tag = sim->store().add_real("test_tag");
  for (int32_t i = 0; i < sim->store().size(); ++i) sim->store()[tag][i] = 0.5 + i;
  return sim;
}

// Every state field's bytes (padding included) and every body's state.
std::string state_bytes(const Simulation& sim) {
  CheckpointWriter w;
  sim.save_state(w);
  return w.bytes();
}

}  // namespace

TEST_CASE("checkpoint: save_state / load_state continue a simulation bit-exactly, fields added later included",
          "[reliability]") {
  auto a = small_case();
  for (int k = 0; k < 15; ++k) a->step();
  CheckpointWriter saved;
  a->save_state(saved);

  auto b = small_case();
  CheckpointReader in(saved.bytes(), "in memory");
  b->load_state(in);
  REQUIRE(in.at_end());
  REQUIRE(b->steps() == 15);
  REQUIRE(b->time() == a->time());
  REQUIRE(state_bytes(*b) == state_bytes(*a));
  for (int k = 0; k < 15; ++k) {
    a->step();
    b->step();
  }
  REQUIRE(state_bytes(*b) == state_bytes(*a));  // includes test_tag, permuted by 30 sorts
  const auto tag_a = a->store()[a->store().find_real("test_tag")];
  const auto tag_b = b->store()[b->store().find_real("test_tag")];
  REQUIRE(std::memcmp(tag_a.data(), tag_b.data(), tag_a.size_bytes()) == 0);
  REQUIRE(a->bodies()[0].state.velocity.y < 0);  // the body did fall: the test exercises moving state

  SECTION("a checkpoint of another case is refused and leaves the simulation unchanged") {
    auto other = small_case(0.02);
    const std::string before = state_bytes(*other);
    CheckpointReader again(saved.bytes(), "in memory");
    REQUIRE_THROWS_WITH(other->load_state(again), Contains("fluid.mu_Pa_s = 0.01; this case has 0.02"));
    REQUIRE(state_bytes(*other) == before);
  }
  SECTION("a truncated payload is refused") {
    auto c = small_case();
    CheckpointReader cut(saved.bytes().substr(0, saved.bytes().size() / 2), "cut");
    REQUIRE_THROWS_AS(c->load_state(cut), CheckpointError);
  }
}

TEST_CASE("reliability: --output-interval 0 records the body at every step", "[reliability][scenario]") {
  TempDir dir;
  const fs::path out = dir / "run";
  const Outcome o = run(couette_migration,
                        {"--dx", "2.5e-4", "--t-end", "0.01", "--output-interval", "0", "--quiet", "--out", out.string()}, dir);
  INFO(o.stderr_text);
  REQUIRE(o.exit_code == 0);
  REQUIRE(numpy_check(dir, "out = '" + out.string() + "'\n" + R"(
run = json.load(open(out + '/run.json'))
b = np.load(out + '/bodies.npy')
expect(run['steps'] >= 20, 'a few dozen steps')
expect(len(b) == run['steps'] + 1, 'the t = 0 row and one per step: %d rows for %d steps' % (len(b), run['steps']))
expect(b['t'][0] == 0, 'the first row at t = 0')
expect(np.all(np.diff(b['t']) > 0), 'times increasing')
)"));
}
