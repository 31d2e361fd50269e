// Which SIMD kernels the detection stages compile (private to core/detect): SSE2 on x86,
// NEON on ARM, the portable loops elsewhere, or everywhere with ZENITH_PORTABLE_KERNELS
// (the CMake option of that name), so that the portable twins are built and tested on
// x86 too. Every kernel's results are identical across the three.
#pragma once

#if defined(__SSE2__) && !defined(ZENITH_PORTABLE_KERNELS)
#define ZENITH_SSE2 1
#endif
#if defined(__ARM_NEON) && !defined(ZENITH_PORTABLE_KERNELS)
#define ZENITH_NEON 1
#endif
