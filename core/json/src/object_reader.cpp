#include "object_reader.h"

#include <algorithm>

#include "name_suggestion.h"

namespace shearcell::json {

ObjectReader::ObjectReader(const nlohmann::json& value, std::string pointer,
                           std::vector<FieldError>& errors)
    : pointer_(std::move(pointer)), errors_(errors) {
  if (value.is_object()) {
    object_ = &value;
  } else {
    errors_.push_back({pointer_, "expected an object, got " + describe_value(value)});
  }
}

ObjectReader::~ObjectReader() {
  // Reporting allocates, and a destructor must not throw (it may run while an exception
  // unwinds). If it fails (out of memory), the object is reported unchecked when even that
  // fits, so that the scene is not taken as clean.
  try {
    report_unknown_fields();
  } catch (...) {
    try {
      errors_.push_back({pointer_, "could not be checked for unknown fields (out of memory)"});
    } catch (...) {
      // Not even that fits: nothing more can be recorded from a destructor.
    }
  }
}

const nlohmann::json* ObjectReader::field(std::string_view name) {
  if (std::find(known_.begin(), known_.end(), name) == known_.end()) known_.emplace_back(name);
  if (object_ == nullptr) return nullptr;
  const auto it = object_->find(name);
  return it == object_->end() ? nullptr : &*it;
}

void ObjectReader::require(std::string_view name, std::string_view what) {
  if (is_object() && !has(name)) error(name, "required: " + std::string(what));
}

void ObjectReader::forbid(std::string_view name, std::string_view reason) {
  if (has(name)) error(name, "not allowed " + std::string(reason));
}

void ObjectReader::error(std::string_view name, std::string detail) {
  errors_.push_back({pointer(name), std::move(detail)});
}

void ObjectReader::error_here(std::string detail) {
  errors_.push_back({pointer_, std::move(detail)});
}

std::optional<double> ObjectReader::number(std::string_view name, const NumberRange& range,
                                           Presence presence) {
  const auto* value = field(name);
  if (value == nullptr) {
    if (presence == Presence::required) require(name, "a number " + range.describe());
    return std::nullopt;
  }
  return read_number(*value, pointer(name), range, errors_);
}

std::optional<std::int64_t> ObjectReader::integer(std::string_view name, const IntegerRange& range,
                                                  Presence presence) {
  const auto* value = field(name);
  if (value == nullptr) {
    if (presence == Presence::required) {
      require(name, "an integer >= " + std::to_string(range.lower));
    }
    return std::nullopt;
  }
  return read_integer(*value, pointer(name), range, errors_);
}

std::optional<std::uint64_t> ObjectReader::unsigned_integer(std::string_view name) {
  const auto* value = field(name);
  if (value == nullptr) return std::nullopt;
  return read_unsigned(*value, pointer(name), errors_);
}

std::optional<std::string> ObjectReader::string(std::string_view name, bool allow_empty,
                                                Presence presence) {
  const auto* value = field(name);
  if (value == nullptr) {
    if (presence == Presence::required) require(name, "a string");
    return std::nullopt;
  }
  return read_string(*value, pointer(name), allow_empty, errors_);
}

std::optional<std::array<double, 2>> ObjectReader::pair(std::string_view name,
                                                        const NumberRange& range,
                                                        Presence presence) {
  const auto* value = field(name);
  if (value == nullptr) {
    if (presence == Presence::required) require(name, "an array of 2 numbers");
    return std::nullopt;
  }
  return read_pair(*value, pointer(name), range, errors_);
}

std::optional<std::size_t> ObjectReader::choice_index(std::string_view name,
                                                      const std::vector<std::string>& names,
                                                      Presence presence) {
  std::string listing;
  for (const auto& option : names) listing += (listing.empty() ? "'" : ", '") + option + "'";
  const auto* value = field(name);
  if (value == nullptr) {
    if (presence == Presence::required) require(name, "one of " + listing);
    return std::nullopt;
  }
  const auto text = read_string(*value, pointer(name), true, errors_);
  if (!text) return std::nullopt;
  const auto it = std::find(names.begin(), names.end(), *text);
  if (it == names.end()) {
    error(name, "must be one of " + listing + ", got '" + *text + "'" + did_you_mean(*text, names));
    return std::nullopt;
  }
  return static_cast<std::size_t>(it - names.begin());
}

void ObjectReader::report_unknown_fields() {
  if (object_ == nullptr) return;
  for (const auto& [key, value] : object_->items()) {
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    std::string detail = "unknown field" + did_you_mean(key, known_);
    if (detail == "unknown field") {
      std::string listing;
      for (const auto& name : known_) listing += (listing.empty() ? "" : ", ") + name;
      detail += " (expected one of: " + listing + ")";
    }
    errors_.push_back({pointer(key), std::move(detail)});
  }
}

}  // namespace shearcell::json
