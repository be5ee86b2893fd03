// PKB_LEVELSET_SIMD_CLONES: put before a hot level-set kernel (a non-virtual function with
// contiguous inner loops) to have GCC compile it three times, for AVX-512, AVX2 and the
// baseline x86-64 (SSE2), and pick the best the CPU has when the program loads (GCC's
// target_clones function multiversioning, an ifunc on glibc). The build itself stays
// generic (no -march=native): the same binary runs on any x86-64. The level-set sources are
// compiled with -ffp-contract=off (core/CMakeLists.txt), so the AVX-512 clone (which may use
// FMA) rounds exactly as the others do: results do not depend on the machine. With other
// compilers or targets, and in AddressSanitizer builds (one plain version, simpler to
// instrument and to read in reports; the source is the same), it expands to nothing.
// Not for virtual functions (GCC cannot multiversion them): call a cloned free function.
#ifndef PKBARRIER_LEVELSET_SIMD_CLONES_H_
#define PKBARRIER_LEVELSET_SIMD_CLONES_H_

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(__SANITIZE_ADDRESS__)
#define PKB_LEVELSET_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define PKB_LEVELSET_SIMD_CLONES
#endif

#endif  // PKBARRIER_LEVELSET_SIMD_CLONES_H_
