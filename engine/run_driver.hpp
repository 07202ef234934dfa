#pragma once
// Runs a built case to its end time and writes the output folder, docs/engine.md (outputs):
//   OUT/run.json        the resolved case (`case`), engine version, status, and for the whole run
//                       the keys `particles`, `steps` and `wall_seconds`
//   OUT/bodies.npy      structured array, one row per body per record: t [s], body, x, y [m],
//                       theta [rad], vx, vy [m/s], omega [rad/s], fx, fy [N/m], torque [N],
//                       contact_fx, contact_fy [N/m], contact_torque [N]
//   OUT/fluid.npy       structured array, one row per record (with bodies.npy's): t [s], mass
//                       [kg/m], momentum_x, momentum_y [kg/s], kinetic_energy [J/m], max_speed
//                       [m/s], mean_density, min_density, max_density [kg/m^3] over the fluid
//   OUT/snapshots.npy   structured array, one row per snapshot: index, step, t [s]
//   OUT/snapshots/particles_NNNNNN.npy  structured array, one row per particle: id, kind,
//                       owner, x, y [m], vx, vy [m/s], rho [kg/m^3], p [Pa]
//   OUT/vtk/            with settings.vtk, the same snapshots for ParaView (engine/vtk_writer.hpp):
//                       particles_NNNNNN.vtp, bodies_NNNNNN.vtp, particles.pvd, bodies.pvd
//   OUT/checkpoint.bin  (engine/checkpoint.hpp) the solver's and the driver's whole state, written
//                       every `checkpoint_interval` simulated seconds and when SIGINT or SIGTERM
//                       stops the run; removed when the run completes
// Every file is written whole or not at all (temporary name, then rename).
//
// A run stopped by SIGINT or SIGTERM finishes its step, writes the checkpoint (and bodies.npy,
// snapshots.npy and run.json with status "interrupted") and returns 130 or 143. The same case built
// again and run with `resume` continues from the checkpoint and appends to the same outputs: the
// finished bodies.npy and snapshots have the bytes of an uninterrupted run. The results do not
// depend on the thread count either, so a run may be resumed on another one.
#include <cstdint>
#include <filesystem>
#include <string>

#include "engine/parameter_table.hpp"
#include "engine/simulation.hpp"

namespace ibsph {

struct RunSettings {
  std::filesystem::path out;     // output folder
  double t_end = 0;              // [s]
  double output_interval = 0;    // body records every this many seconds [s] (0 = every step)
  double snapshot_interval = 0;  // particle snapshots every this many seconds [s] (0 = none but the first and last)
  double checkpoint_interval = 0;  // OUT/checkpoint.bin every this many simulated seconds [s] (0 = on a signal and at the end)
  bool overwrite = false;        // allow a non-empty output folder
  bool resume = false;           // continue the run in `out` from out/checkpoint.bin
  bool quiet = false;            // no progress line
  bool vtk = false;              // also write the snapshots as VTK files into OUT/vtk/
  int64_t debug_stop_after_steps = 0;  // debug (tests): raise SIGINT after this step (0 = off)
};

// Checks the output folder; call before building anything expensive. A new run: refuses
// (std::invalid_argument) a path that is not a folder, or a folder that exists and is not empty
// unless settings.overwrite. A resumed run: refuses (CheckpointError, an std::invalid_argument) a
// missing, truncated, corrupted or foreign out/checkpoint.bin, or one written for another case
// (the message names the keys that differ); a completed run (run.json "completed") resumed to its
// own end passes (run_to_end then does nothing), to an earlier end is refused. Writes nothing.
void prepare_output_folder(const RunSettings& settings, const json& case_json);

// Outcome codes the scenario binaries return: 0 done, 3 numerical blow-up, 128 + the signal
// number when stopped by SIGINT (130) or SIGTERM (143) with a checkpoint written.
inline constexpr int exit_blow_up = 3;
inline constexpr int exit_sigint = 130;
inline constexpr int exit_sigterm = 143;

// Steps `sim` to settings.t_end, recording as described above; `case_json` (the resolved case)
// goes into run.json under "case" and identifies the case in the checkpoint. With settings.resume,
// `sim` must be built exactly as for the interrupted run; its state, and the driver's, are then loaded from the checkpoint (a
// mismatch is a CheckpointError, thrown before anything is written). Returns 0, exit_blow_up
// after writing the last good snapshot and the message (also printed on stderr), or exit_sigint /
// exit_sigterm after writing the checkpoint. A run that reaches its end keeps a checkpoint of its
// last step, from which a resume to a later end continues with the bytes of a run made to it.
int run_to_end(Simulation& sim, const RunSettings& settings, const json& case_json);

}  // namespace ibsph
