#pragma once

// What every fuzz target shares: the outside bytes become the input of a decoder, whose refusals
// (std::invalid_argument and the other std::exception errors it documents) are the expected
// outcome. A finding is anything else: a crash, a sanitizer report, an allocation over
// libFuzzer's -malloc_limit_mb, a hang, or std::bad_alloc (a decoder must bound what it
// allocates by what it was given).

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string_view>

namespace colocate::fuzz {

inline std::string_view Text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Runs `decode`; returns normally when it succeeds or refuses with a `Refusal` (the exception
// type its caller handles: the file readers' std::exception, the wire checks' WireError, a
// std::invalid_argument), aborts on std::bad_alloc or any other exception so libFuzzer records
// the input: a server that expects an invalid_argument would not answer anything else.
template <class Refusal = std::exception, class F>
void Refusable(F&& decode) {
  try {
    decode();
  } catch (const std::bad_alloc&) {
    std::fputs("fuzz: std::bad_alloc escaped a decoder\n", stderr);
    std::abort();
  } catch (const Refusal&) {
    // A refusal: the documented outcome for bad input.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: a decoder threw an exception its caller does not handle: %s\n",
                 e.what());
    std::abort();
  }
}

}  // namespace colocate::fuzz
