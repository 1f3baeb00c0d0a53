// Reading single JSON values with the checks every field shares: the type, finiteness and
// an allowed range, each failure reported as a FieldError that says what was expected and
// what was found. ObjectReader builds on these for named fields.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "shearcell/json/scene_codec.h"

namespace shearcell::json {

/// The allowed interval of a number; bounds may be open or closed, or absent.
struct NumberRange {
  std::optional<double> lower;
  bool lower_open = false;
  std::optional<double> upper;
  bool upper_open = false;

  static NumberRange any() { return {}; }
  static NumberRange positive() { return {0.0, true, std::nullopt, false}; }
  static NumberRange non_negative() { return {0.0, false, std::nullopt, false}; }
  /// (lower, upper]
  static NumberRange open_closed(double lo, double hi) { return {lo, true, hi, false}; }
  /// (lower, upper)
  static NumberRange open(double lo, double hi) { return {lo, true, hi, true}; }

  bool contains(double value) const;
  /// "> 0", ">= 0", "in (0, 0.5]": the phrase that follows "must be".
  std::string describe() const;
};

/// The allowed interval of an integer (both bounds closed).
struct IntegerRange {
  std::int64_t lower = INT64_MIN;
  std::int64_t upper = INT64_MAX;

  static IntegerRange at_least(std::int64_t lo) { return {lo, INT64_MAX}; }
};

/// "a string", "an array", "null", ... with the value for scalars ("a string ('abc')").
std::string describe_value(const nlohmann::json& value);
/// Shortest text that reads back as the same double ("0.5", "1e+06").
std::string format_number(double value);

/// RFC 6901 pointer of a member or element (escapes '~' and '/').
std::string child_pointer(const std::string& parent, std::string_view key);
std::string child_pointer(const std::string& parent, std::size_t index);

std::optional<double> read_number(const nlohmann::json& value, const std::string& pointer,
                                  const NumberRange& range, std::vector<FieldError>& errors);
/// Integers may be written as integral floats (2e6), which users do for step counts.
std::optional<std::int64_t> read_integer(const nlohmann::json& value, const std::string& pointer,
                                         const IntegerRange& range,
                                         std::vector<FieldError>& errors);
std::optional<std::uint64_t> read_unsigned(const nlohmann::json& value, const std::string& pointer,
                                           std::vector<FieldError>& errors);
std::optional<std::string> read_string(const nlohmann::json& value, const std::string& pointer,
                                       bool allow_empty, std::vector<FieldError>& errors);
/// A pair [x, y] of numbers, each in range.
std::optional<std::array<double, 2>> read_pair(const nlohmann::json& value,
                                               const std::string& pointer, const NumberRange& range,
                                               std::vector<FieldError>& errors);

}  // namespace shearcell::json
