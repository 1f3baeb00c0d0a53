// Numbers in the engine's messages (failures, warnings, limits): a few significant digits.
#pragma once

#include <sstream>
#include <string>

namespace shearcell {

inline std::string message_number(double v, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace shearcell
