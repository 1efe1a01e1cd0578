#pragma once
// Whether this build runs under AddressSanitizer: GCC says so with __SANITIZE_ADDRESS__, clang (14) only through
// __has_feature. VXP_UNDER_ASAN is defined (as 1) under it and not otherwise.
#if defined(__SANITIZE_ADDRESS__)
#define VXP_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VXP_UNDER_ASAN 1
#endif
#endif
