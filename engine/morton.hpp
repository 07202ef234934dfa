#pragma once
// Morton (z-order) codes of 2D cell coordinates: the bits of cx and cy interleaved, so cells close
// in space get close codes and a sort by code keeps neighbourhoods close in memory.
#include <cstdint>

namespace ibsph {

// Spread the low 32 bits of v so that bit k moves to bit 2k.
constexpr uint64_t spread_bits(uint64_t v) {
  v &= 0xffffffffULL;
  v = (v | (v << 16)) & 0x0000ffff0000ffffULL;
  v = (v | (v << 8)) & 0x00ff00ff00ff00ffULL;
  v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | (v << 2)) & 0x3333333333333333ULL;
  v = (v | (v << 1)) & 0x5555555555555555ULL;
  return v;
}

constexpr uint64_t morton_code(uint32_t cx, uint32_t cy) { return spread_bits(cx) | (spread_bits(cy) << 1); }

}  // namespace ibsph
