// Two doubles side by side, for kernels that run two contacts' dependent chains of divisions and
// square roots in step (the SSCM film solve, the pair loop's geometry). GCC's vector extension:
// each operation is the IEEE operation of each lane, so a lane's result is the scalar code's,
// bitwise (as long as neither path contracts into FMA: the default build has no -march, so no
// FMA instructions, and SSCM_NATIVE builds with -ffp-contract=off, CMakeLists.txt). On x86-64
// the operations are SSE2 instructions; elsewhere GCC lowers them to what the target has, scalar
// code at worst.
#pragma once
#include <cmath>
#include <cstdint>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dem {

using Double2 = double __attribute__((vector_size(16)));
using Mask2 =
    std::int64_t __attribute__((vector_size(16)));  // a comparison's result: lane true = all bits set

/// Lane-wise |x|.
[[gnu::always_inline]] inline Double2 abs2(Double2 x) { return x < 0.0 ? -x : x; }

/// Lane-wise square root (correctly rounded, as std::sqrt).
[[gnu::always_inline]] inline Double2 sqrt2(Double2 x) {
#if defined(__SSE2__)
  return reinterpret_cast<Double2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(x)));
#else
  return Double2{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}

/// The scalar form, for code written once for double and Double2.
[[gnu::always_inline]] inline double sqrt2(double x) { return std::sqrt(x); }

/// Whether any lane of a mask is true.
[[gnu::always_inline]] inline bool any2(Mask2 m) { return (m[0] | m[1]) != 0; }

}  // namespace dem
