// Reads the members of one JSON object, checking each as it is asked for. The fields a
// block asks for are its known names: when the reader goes out of scope every member that
// was never asked for is reported as an unknown field, with a "did you mean" among the known
// names. So each block's reading code is the single list of its field names.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "shearcell/json/scene_codec.h"
#include "value_reader.h"

namespace shearcell::json {

enum class Presence { optional, required };

class ObjectReader {
 public:
  /// A value that is not an object is reported once here; every read then finds nothing.
  ObjectReader(const nlohmann::json& value, std::string pointer, std::vector<FieldError>& errors);
  ~ObjectReader();  ///< reports the unknown fields (never throws)
  ObjectReader(const ObjectReader&) = delete;
  ObjectReader& operator=(const ObjectReader&) = delete;

  bool is_object() const { return object_ != nullptr; }
  const std::string& pointer() const { return pointer_; }
  std::string pointer(std::string_view name) const { return child_pointer(pointer_, name); }

  /// The member, or nullptr when absent. Marks the name as known.
  const nlohmann::json* field(std::string_view name);
  bool has(std::string_view name) { return field(name) != nullptr; }

  std::optional<double> number(std::string_view name, const NumberRange& range,
                               Presence presence = Presence::optional);
  std::optional<std::int64_t> integer(std::string_view name, const IntegerRange& range,
                                      Presence presence = Presence::optional);
  std::optional<std::uint64_t> unsigned_integer(std::string_view name);
  std::optional<std::string> string(std::string_view name, bool allow_empty,
                                    Presence presence = Presence::optional);
  std::optional<std::array<double, 2>> pair(std::string_view name, const NumberRange& range,
                                            Presence presence = Presence::optional);

  /// A string naming one of `options` (their names come from shearcell::to_string, the
  /// single list of enum names); a wrong name gets a "did you mean".
  template <class Enum>
  std::optional<Enum> choice(std::string_view name, const std::vector<Enum>& options,
                             Presence presence = Presence::optional) {
    std::vector<std::string> names;
    names.reserve(options.size());
    for (const Enum option : options) names.emplace_back(to_string(option));
    const auto index = choice_index(name, names, presence);
    if (!index) return std::nullopt;
    return options[*index];
  }
  template <class Enum>
  std::optional<Enum> choice(std::string_view name, std::initializer_list<Enum> options,
                             Presence presence = Presence::optional) {
    return choice(name, std::vector<Enum>(options), presence);
  }

  /// Reports `name` as required (what: "a number > 0") when it is absent.
  void require(std::string_view name, std::string_view what);
  /// Reports a present member that the context forbids ("not allowed <reason>").
  void forbid(std::string_view name, std::string_view reason);
  void error(std::string_view name, std::string detail);
  void error_here(std::string detail);

 private:
  std::optional<std::size_t> choice_index(std::string_view name,
                                          const std::vector<std::string>& names, Presence presence);
  void report_unknown_fields();

  const nlohmann::json* object_ = nullptr;
  std::string pointer_;
  std::vector<FieldError>& errors_;
  std::vector<std::string> known_;
};

}  // namespace shearcell::json
