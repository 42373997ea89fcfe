// Whether this test build runs under AddressSanitizer: a few long tests do
// less there (it runs their code about ten times slower), and say so.
#pragma once

namespace quadtrack::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kUnderAsan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kUnderAsan = true;
#else
inline constexpr bool kUnderAsan = false;
#endif
#else
inline constexpr bool kUnderAsan = false;
#endif

}  // namespace quadtrack::test
