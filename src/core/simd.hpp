#pragma once
// MBEMU_SIMD_CLONES: marks a hot, vectorisable kernel to be compiled three times (AVX-512,
// AVX2 + FMA, baseline x86-64) with the best one picked at load time for the CPU running it
// (GCC/Clang function multi-versioning through ifunc). The binary stays portable (no
// -march=native needed) and uses the wide vectors where they exist. Elsewhere it is empty.
// A machine always runs the same clone, so results are reproducible on it; between machines
// they may differ in the last bits (fused multiply-add).

#if defined(__x86_64__) && defined(__linux__) && (defined(__GNUC__) || defined(__clang__)) && \
    !defined(MBEMU_NO_SIMD_CLONES)
#define MBEMU_SIMD_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define MBEMU_SIMD_CLONES
#endif
