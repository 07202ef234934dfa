#pragma once
// How the parts of a case fit together, checked before anything is built or written: a body
// inside the domain and clear of the walls and of the other bodies, a resolution that resolves
// the bodies, periodic lengths the neighbour search can use, outputs that can be written, and a
// size the machine can hold. Each failure is a ParameterError naming the key at fault.
#include <cstdint>

#include "engine/case_description.hpp"

namespace ibsph {

// The particles a case will have, counted from its geometry without building it, and the memory
// they need (the particle store's fields, the neighbour lists, the search's scratch).
struct CaseSize {
  int64_t fluid = 0, wall = 0, body = 0;  // particles
  int64_t markers = 0;                    // immersed-boundary markers
  double bytes_per_particle = 0;
  [[nodiscard]] int64_t particles() const { return fluid + wall + body; }
  [[nodiscard]] double bytes() const { return bytes_per_particle * double(particles()); }
};
CaseSize estimate_size(const CaseDescription& c);

// Memory this process may still use [bytes]: MemAvailable of /proc/meminfo (0 if unknown).
double available_memory_bytes();

// The checks above; throws ParameterError for the first failure.
void check_case(const CaseDescription& c);

// After building, before the first step: no two particles closer than dx0 / 1000 (coincident
// particles, e.g. two wall layers drawn through one corner, would give eq. 29 a time step of 0).
// Throws std::invalid_argument naming both particles. Returns the smallest pair distance.
class Simulation;
double check_particle_layout(const Simulation& sim);

}  // namespace ibsph
