// Portable builds target baseline x86-64 (SSE2). A few hot loops also get
// an AVX2 clone, picked at load time by the CPU (GCC/clang target_clones).
// The clones give the same IEEE results: no FMA contraction. Not under the
// sanitizers, whose run-time starts after the ifunc resolvers.
#pragma once

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define POSCOM_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
#define POSCOM_SANITIZED 1
#endif
#endif
#if defined(__x86_64__) && defined(__GNUC__) && !defined(POSCOM_SANITIZED)
#define POSCOM_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define POSCOM_SIMD_CLONES
#endif
