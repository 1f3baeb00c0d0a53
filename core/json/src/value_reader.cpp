#include "value_reader.h"

#include <charconv>
#include <cmath>

namespace shearcell::json {
namespace {

void add(std::vector<FieldError>& errors, const std::string& pointer, std::string detail) {
  errors.push_back(FieldError{pointer, std::move(detail)});
}

std::string expected(std::string_view what, const nlohmann::json& found) {
  return "expected " + std::string(what) + ", got " + describe_value(found);
}

}  // namespace

bool NumberRange::contains(double value) const {
  if (lower && (lower_open ? !(value > *lower) : !(value >= *lower))) return false;
  if (upper && (upper_open ? !(value < *upper) : !(value <= *upper))) return false;
  return true;
}

std::string NumberRange::describe() const {
  if (lower && upper) {
    return "in " + std::string(lower_open ? "(" : "[") + format_number(*lower) + ", " +
           format_number(*upper) + (upper_open ? ")" : "]");
  }
  if (lower) return (lower_open ? "> " : ">= ") + format_number(*lower);
  if (upper) return (upper_open ? "< " : "<= ") + format_number(*upper);
  return "a finite number";
}

std::string describe_value(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::string: {
      auto text = value.get<std::string>();
      if (text.size() > 40) text = text.substr(0, 37) + "...";
      return "a string ('" + text + "')";
    }
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float:
      return "a number (" + value.dump() + ")";
    default:
      return "binary data";
  }
}

std::string format_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string child_pointer(const std::string& parent, std::string_view key) {
  std::string pointer = parent + "/";
  for (char c : key) {
    if (c == '~') {
      pointer += "~0";
    } else if (c == '/') {
      pointer += "~1";
    } else {
      pointer += c;
    }
  }
  return pointer;
}

std::string child_pointer(const std::string& parent, std::size_t index) {
  return parent + "/" + std::to_string(index);
}

std::optional<double> read_number(const nlohmann::json& value, const std::string& pointer,
                                  const NumberRange& range, std::vector<FieldError>& errors) {
  if (!value.is_number()) {
    add(errors, pointer, expected("a number", value));
    return std::nullopt;
  }
  const double number = value.get<double>();
  if (!std::isfinite(number)) {
    add(errors, pointer, "must be a finite number");
    return std::nullopt;
  }
  if (!range.contains(number)) {
    add(errors, pointer, "must be " + range.describe() + ", got " + format_number(number));
    return std::nullopt;
  }
  return number;
}

std::optional<std::int64_t> read_integer(const nlohmann::json& value, const std::string& pointer,
                                         const IntegerRange& range,
                                         std::vector<FieldError>& errors) {
  const auto out_of_range = [&](const std::string& found) {
    std::string bounds;
    if (range.lower != INT64_MIN && range.upper != INT64_MAX) {
      bounds = "in [" + std::to_string(range.lower) + ", " + std::to_string(range.upper) + "]";
    } else if (range.lower != INT64_MIN) {
      bounds = ">= " + std::to_string(range.lower);
    } else {
      bounds = "<= " + std::to_string(range.upper);
    }
    add(errors, pointer, "must be an integer " + bounds + ", got " + found);
    return std::nullopt;
  };
  std::int64_t number = 0;
  if (value.is_number_unsigned()) {
    const auto unsigned_value = value.get<std::uint64_t>();
    if (unsigned_value > static_cast<std::uint64_t>(INT64_MAX)) {
      return out_of_range(value.dump());
    }
    number = static_cast<std::int64_t>(unsigned_value);
  } else if (value.is_number_integer()) {
    number = value.get<std::int64_t>();
  } else if (value.is_number_float()) {
    const double real = value.get<double>();
    if (!std::isfinite(real) || std::trunc(real) != real) {
      add(errors, pointer, expected("an integer", value));
      return std::nullopt;
    }
    // 2^63 is exactly representable; anything at or beyond it does not fit.
    if (real >= 9223372036854775808.0 || real < -9223372036854775808.0) {
      return out_of_range(value.dump());
    }
    number = static_cast<std::int64_t>(real);
  } else {
    add(errors, pointer, expected("an integer", value));
    return std::nullopt;
  }
  if (number < range.lower || number > range.upper) return out_of_range(std::to_string(number));
  return number;
}

std::optional<std::uint64_t> read_unsigned(const nlohmann::json& value, const std::string& pointer,
                                           std::vector<FieldError>& errors) {
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_integer()) {
    // nlohmann stores non-negative integers as unsigned, so this one is negative.
    add(errors, pointer, "must be a non-negative integer, got " + value.dump());
    return std::nullopt;
  }
  if (value.is_number_float()) {
    const double real = value.get<double>();
    if (std::isfinite(real) && std::trunc(real) == real && real >= 0 &&
        real < 18446744073709551616.0) {
      return static_cast<std::uint64_t>(real);
    }
  }
  add(errors, pointer, expected("a non-negative integer", value));
  return std::nullopt;
}

std::optional<std::string> read_string(const nlohmann::json& value, const std::string& pointer,
                                       bool allow_empty, std::vector<FieldError>& errors) {
  if (!value.is_string()) {
    add(errors, pointer, expected("a string", value));
    return std::nullopt;
  }
  auto text = value.get<std::string>();
  if (!allow_empty && text.empty()) {
    add(errors, pointer, "must not be empty");
    return std::nullopt;
  }
  return text;
}

std::optional<std::array<double, 2>> read_pair(const nlohmann::json& value,
                                               const std::string& pointer, const NumberRange& range,
                                               std::vector<FieldError>& errors) {
  if (!value.is_array() || value.size() != 2) {
    add(errors, pointer,
        value.is_array()
            ? "expected an array of 2 numbers, got " + std::to_string(value.size()) + " elements"
            : expected("an array of 2 numbers", value));
    return std::nullopt;
  }
  const auto x = read_number(value[0], child_pointer(pointer, std::size_t{0}), range, errors);
  const auto y = read_number(value[1], child_pointer(pointer, std::size_t{1}), range, errors);
  if (!x || !y) return std::nullopt;
  return std::array<double, 2>{*x, *y};
}

}  // namespace shearcell::json
