// Bits of the pair effects. The force loop is compiled once per valid combination (force_loop.hpp) and chosen
// once per run, so an effect a scene does not name is not in the loop at all.
#pragma once

namespace dpiflow::dem {

enum EffectBit : unsigned {
  kHertz = 1u << 0,    // effects/hertz.hpp
  kJkr = 1u << 1,      // effects/jkr.hpp (replaces hertz as the normal law)
  kDamping = 1u << 2,  // effects/damping.hpp
  kMindlin = 1u << 3,  // effects/mindlin.hpp
  kRolling = 1u << 4,  // effects/rolling.hpp
  kVdw = 1u << 5,      // effects/vdw.hpp
  kLog = 1u << 6,      // not an effect: per-contact history log (start, end, peak overlap, peak force)
};
constexpr unsigned kFlagCombos = 1u << 7;

// A combination is valid when at most one normal law is named and damping, friction and rolling, which act
// only in contact, come with a normal law.
constexpr bool valid_flags(unsigned f) {
  const bool hertz = f & kHertz, jkr = f & kJkr;
  if (hertz && jkr) return false;
  if (!hertz && !jkr && (f & (kDamping | kMindlin | kRolling))) return false;
  return true;
}

}  // namespace dpiflow::dem
