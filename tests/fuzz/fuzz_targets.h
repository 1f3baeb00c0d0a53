// The fuzz targets' bodies, callable without libFuzzer: the fuzz builds wrap each in
// LLVMFuzzerTestOneInput (SHEARCELL_FUZZ_ENTRY), and fuzz_regression_test replays the seed
// corpus and every kept finding through them in the normal build.
#pragma once

#include <cstddef>
#include <cstdint>

namespace shearcell::fuzz {

/// Bytes as a scene document: parse_scene, then the to_json round trip and estimate_work.
int scene_codec_input(const std::uint8_t* data, std::size_t size);
/// Bytes as what a client sends on one connection: httplib's request parser, then the
/// service's routes and handlers on a store in a temporary directory.
int http_request_input(const std::uint8_t* data, std::size_t size);

}  // namespace shearcell::fuzz

/// The libFuzzer entry point for one target body, in the fuzz builds only.
#ifdef SHEARCELL_FUZZ_ENTRY
#define SHEARCELL_FUZZ_TARGET(body)                                                   \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    return body(data, size);                                                          \
  }
#else
#define SHEARCELL_FUZZ_TARGET(body)
#endif
