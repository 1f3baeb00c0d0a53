// The run's random numbers: mt19937_64 (its output is fixed by the standard) with our own
// conversion to [0, 1), so a seed gives the same packing with any standard library.
#pragma once

#include <cstdint>
#include <random>
#include <sstream>
#include <string>

namespace shearcell {

class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  std::string state() const {
    std::ostringstream out;
    out << engine_;
    return out.str();
  }
  bool restore(const std::string& text) {
    std::istringstream in(text);
    in >> engine_;
    return !in.fail();
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace shearcell
