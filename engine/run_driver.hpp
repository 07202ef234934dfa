#pragma once
// Runs a built case to its end time and writes the output folder (DESIGN 5):
//   OUT/run.json        parameters, engine version, status, and for the whole run the keys
//                       `particles`, `steps` and `wall_seconds`
//   OUT/bodies.npy      structured array, one row per body per record: t [s], body, x, y [m],
//                       theta [rad], vx, vy [m/s], omega [rad/s], fx, fy [N/m], torque [N],
//                       contact_fx, contact_fy [N/m]
//   OUT/snapshots.npy   structured array, one row per snapshot: index, step, t [s]
//   OUT/snapshots/particles_NNNNNN.npy  structured array, one row per particle: id, kind,
//                       owner, x, y [m], vx, vy [m/s], rho [kg/m^3], p [Pa]
//   OUT/vtk/            with settings.vtk, the same snapshots for ParaView (engine/vtk_writer.hpp):
//                       particles_NNNNNN.vtp, bodies_NNNNNN.vtp, particles.pvd, bodies.pvd
// Every file is written whole or not at all (temporary name, then rename).
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/fluid_simulation.hpp"

namespace ibsph {

struct RunSettings {
  std::filesystem::path out;     // output folder
  double t_end = 0;              // [s]
  double output_interval = 0;    // body records every this many seconds [s] (0 = every step)
  double snapshot_interval = 0;  // particle snapshots every this many seconds [s] (0 = none but the first and last)
  bool overwrite = false;        // allow a non-empty output folder
  bool quiet = false;            // no progress line
  bool vtk = false;              // also write the snapshots as VTK files into OUT/vtk/
};

// Refuses (std::invalid_argument) an output folder that exists and is not empty unless
// settings.overwrite, or that cannot be created. Call before building anything expensive.
void prepare_output_folder(const RunSettings& settings);

// Outcome codes the scenario binaries return: 0 done, 3 numerical blow-up.
inline constexpr int exit_blow_up = 3;

// Steps `sim` to settings.t_end, recording as described above; `parameters` goes into run.json
// under "parameters". Returns 0, or exit_blow_up after writing the last good snapshot and the
// message (also printed on stderr).
int run_to_end(FluidSimulation& sim, const RunSettings& settings, const nlohmann::json& parameters);

}  // namespace ibsph
