// api/scene.schema.json and the codec must agree on which names exist where. The test
// walks the schema generically alongside valid scenes: at every object the schema
// describes, each listed property must be known to the codec there, a property listed only
// by a sibling variant (another stage kind, another boundary type) must be rejected, and a
// name the schema does not list must be an unknown field.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "scene_fixtures.h"
#include "shearcell/scene_rules.h"

namespace shearcell::json::testing {
namespace {

using nlohmann::json;

constexpr const char* kNotInSchema = "zz_not_in_schema";

bool is_unknown(const FieldError& e) {
  return e.detail.rfind("unknown field", 0) == 0;
}
bool is_rejected(const FieldError& e) {
  return is_unknown(e) || e.detail.rfind("not allowed", 0) == 0;
}

class SchemaWalker {
 public:
  explicit SchemaWalker(const json& schema) : schema_(schema) {}

  void walk_document(const json& doc) {
    doc_ = &doc;
    walk(schema_, "", json::json_pointer());
  }

  const std::set<std::string>& visited() const { return visited_; }
  const std::set<std::string>& failures() const { return failures_; }

 private:
  struct Node {
    const json* schema;
    std::string pointer;  ///< where in the schema document
  };

  /// Follows local "$ref"s ("#/$defs/x"), so visited nodes are named where they are defined.
  Node resolve(const json& node, std::string pointer) const {
    const json* current = &node;
    while (current->is_object() && current->contains("$ref")) {
      pointer = current->at("$ref").get<std::string>().substr(1);
      current = &schema_.at(json::json_pointer(pointer));
    }
    return {current, pointer};
  }

  /// A variant applies when each of its "const" properties holds in the instance.
  bool matches(const Node& node, const json& instance) const {
    if (!instance.is_object()) return false;
    for (const auto& [name, property] : node.schema->at("properties").items()) {
      const Node sub = resolve(property, node.pointer + "/properties/" + name);
      if (sub.schema->contains("const") &&
          (!instance.contains(name) || instance.at(name) != sub.schema->at("const"))) {
        return false;
      }
    }
    return true;
  }

  void collect(const json& raw, const std::string& raw_pointer, const json& instance,
               std::vector<Node>& applicable, std::vector<Node>& siblings) const {
    const Node node = resolve(raw, raw_pointer);
    if (!node.schema->is_object()) return;
    if (node.schema->contains("properties")) {
      (matches(node, instance) ? applicable : siblings).push_back(node);
    }
    for (const char* combinator : {"oneOf", "anyOf", "allOf"}) {
      if (!node.schema->contains(combinator)) continue;
      const json& branches = node.schema->at(combinator);
      for (std::size_t i = 0; i < branches.size(); ++i) {
        collect(branches[i], node.pointer + "/" + combinator + "/" + std::to_string(i), instance,
                applicable, siblings);
      }
    }
  }

  std::vector<FieldError> errors_with(const json::json_pointer& where, const std::string& name) {
    json doc = *doc_;
    doc[where / name] = nullptr;
    return errors_of(doc);
  }

  void check_names(const json& instance, const json::json_pointer& where,
                   const std::set<std::string>& listed, const std::set<std::string>& sibling_only) {
    const auto errors_at = [&](const std::string& name) {
      std::vector<FieldError> found;
      const std::string pointer = (where / name).to_string();
      for (auto& e : errors_with(where, name)) {
        if (e.pointer == pointer) found.push_back(e);
      }
      return found;
    };
    const std::string place = where.to_string().empty() ? "(root)" : where.to_string();
    for (const auto& name : listed) {
      if (instance.contains(name)) continue;  // the base scene is valid, so it is known
      for (const auto& e : errors_at(name)) {
        if (is_unknown(e))
          failures_.insert(place + ": schema lists '" + name + "' but the codec says: " + e.detail);
      }
    }
    for (const auto& name : sibling_only) {
      const auto errors = errors_at(name);
      if (std::none_of(errors.begin(), errors.end(), is_rejected)) {
        failures_.insert(place + ": the schema does not allow '" + name +
                         "' here but the codec accepts it");
      }
    }
    const auto errors = errors_at(kNotInSchema);
    if (std::none_of(errors.begin(), errors.end(), is_unknown)) {
      failures_.insert(place + ": the codec accepts a name the schema does not list");
    }
  }

  void walk(const json& raw, const std::string& raw_pointer, const json::json_pointer& where) {
    if (!doc_->contains(where)) return;
    const json& instance = doc_->at(where);
    std::vector<Node> applicable, siblings;
    collect(raw, raw_pointer, instance, applicable, siblings);

    if (instance.is_object() && !applicable.empty()) {
      std::set<std::string> listed, sibling_only;
      for (const Node& node : applicable) {
        visited_.insert(node.pointer);
        for (const auto& [name, property] : node.schema->at("properties").items()) {
          listed.insert(name);
        }
      }
      for (const Node& node : siblings) {
        for (const auto& [name, property] : node.schema->at("properties").items()) {
          if (!listed.count(name)) sibling_only.insert(name);
        }
      }
      check_names(instance, where, listed, sibling_only);
      for (const Node& node : applicable) {
        for (const auto& [name, property] : node.schema->at("properties").items()) {
          walk(property, node.pointer + "/properties/" + name, where / name);
        }
      }
    }
    // Arrays: every element against "items" (of the node or of an applicable variant).
    const Node node = resolve(raw, raw_pointer);
    if (instance.is_array() && node.schema->contains("items")) {
      for (std::size_t i = 0; i < instance.size(); ++i) {
        walk(node.schema->at("items"), node.pointer + "/items", where / i);
      }
    }
    for (const char* combinator : {"oneOf", "anyOf", "allOf"}) {
      if (!instance.is_array() || !node.schema->contains(combinator)) continue;
      const json& branches = node.schema->at(combinator);
      for (std::size_t i = 0; i < branches.size(); ++i) {
        walk(branches[i], node.pointer + "/" + combinator + "/" + std::to_string(i), where);
      }
    }
  }

  const json& schema_;
  const json* doc_ = nullptr;
  std::set<std::string> visited_;
  std::set<std::string> failures_;
};

/// Schema pointers of every object description ("properties") in the schema.
void object_nodes(const json& node, const std::string& pointer, std::set<std::string>& out) {
  if (node.is_object()) {
    if (node.contains("properties") && node.at("properties").is_object()) out.insert(pointer);
    for (const auto& [key, child] : node.items()) {
      if (key == "properties") {
        for (const auto& [name, property] : child.items()) {
          object_nodes(property, pointer + "/properties/" + name, out);
        }
      } else {
        object_nodes(child, pointer + "/" + key, out);
      }
    }
  } else if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      object_nodes(node[i], pointer + "/" + std::to_string(i), out);
    }
  }
}

json load_schema() {
  return json::parse(read_api_file("scene.schema.json"));
}

TEST(SchemaAgreement, SchemaIsDraft202012WithClosedObjects) {
  const json schema = load_schema();
  EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
  std::set<std::string> nodes;
  object_nodes(schema, "", nodes);
  EXPECT_GT(nodes.size(), 20u);
  for (const auto& pointer : nodes) {
    const json& node = schema.at(json::json_pointer(pointer));
    EXPECT_EQ(node.value("additionalProperties", true), false) << pointer;
  }
}

TEST(SchemaAgreement, EveryListedNameIsKnownAndNoOtherIs) {
  const json schema = load_schema();
  SchemaWalker walker(schema);
  std::vector<json> scenes{walls_scene(), listed_scene(), packing_scene()};
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(SHEARCELL_API_DIR) + "/examples")) {
    if (entry.path().extension() == ".json") {
      scenes.push_back(json::parse(read_api_file("examples/" + entry.path().filename().string())));
    }
  }
  for (const json& scene : scenes) {
    ASSERT_TRUE(errors_of(scene).empty()) << describe(errors_of(scene));
    walker.walk_document(scene);
  }
  for (const auto& failure : walker.failures()) ADD_FAILURE() << failure;

  // The scenes must reach every object the schema describes, or the walk proves little.
  std::set<std::string> nodes;
  object_nodes(schema, "", nodes);
  for (const auto& pointer : nodes) {
    EXPECT_TRUE(walker.visited().count(pointer)) << "no test scene has an instance of " << pointer;
  }
}

// The normal laws are the engine's table (core/src/laws/normal_laws.h), which the codec
// reads; the schema lists them by hand, so a law added to the table and not to the schema
// (or the reverse) fails here.
TEST(SchemaAgreement, NormalModelEnumIsTheLawRegistry) {
  const json schema = load_schema();
  const json& listed = schema.at(json::json_pointer("/$defs/normal_law/properties/model/enum"));
  std::vector<std::string> registered;
  for (const NormalModel model : normal_models()) registered.emplace_back(to_string(model));
  ASSERT_FALSE(registered.empty());
  EXPECT_EQ(listed.get<std::vector<std::string>>(), registered);
  EXPECT_EQ(schema.at(json::json_pointer("/$defs/normal_law/properties/model/default")),
            to_string(NormalModel::hertz));
  // The codec takes every registered name, and only those.
  for (const std::string& name : registered) {
    auto doc = walls_scene();
    doc["contact"]["normal"]["model"] = name;
    EXPECT_TRUE(errors_of(doc).empty()) << name << ": " << describe(errors_of(doc));
  }
  auto doc = walls_scene();
  doc["contact"]["normal"]["model"] = "quadratic";
  EXPECT_TRUE(has_error(errors_of(doc), "/contact/normal/model", "must be one of"));
}

// The stage cap's default is the engine's (scene_rules.h); scripts read it from the schema
// (scripts/studies/run_study.py scales it with the step).
TEST(SchemaAgreement, MaxStepsDefaultIsTheEngines) {
  const json schema = load_schema();
  for (const char* stage : {"stage_compress", "stage_relax"}) {
    const std::string pointer = std::string("/$defs/") + stage + "/properties/max_steps/default";
    EXPECT_EQ(schema.at(json::json_pointer(pointer)).get<std::int64_t>(), kDefaultMaxSteps)
        << pointer;
  }
}

}  // namespace
}  // namespace shearcell::json::testing
