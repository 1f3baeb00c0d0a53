// The sweep resource: create, get, cancel. The request is checked field by field here;
// the SweepManager builds and checks the scenes and creates the jobs.
#include <httplib.h>

#include <set>

#include "http_helpers.h"
#include "routes.h"

namespace shearcell::server {
namespace {

using httplib::Request;
using httplib::Response;

constexpr std::size_t kMaxValues = 100;
constexpr std::size_t kMaxSeeds = 32;

// {scene, parameter, values, seeds?, fit?, tags?} into `out`, or invalid_request with
// every wrong field.
std::optional<ServiceError> parse_sweep_request(const nlohmann::json& body, SweepRequest& out) {
  if (!body.is_object()) {
    ServiceError e = ServiceError::make(ErrorKind::invalid_request, "a sweep is a JSON object");
    e.errors.push_back({"", "must be an object {scene, parameter, values, seeds?, fit?}"});
    return e;
  }
  std::vector<FieldError> errors;
  static const std::set<std::string> known{"scene", "parameter", "values", "seeds", "fit", "tags"};
  for (const auto& [k, v] : body.items())
    if (!known.count(k)) errors.push_back({"/" + k, "unknown field"});
  if (!body.contains("scene") || !body["scene"].is_object())
    errors.push_back({"/scene", "required: the base scene (an object)"});
  if (!body.contains("parameter") || !body["parameter"].is_string()) {
    errors.push_back(
        {"/parameter",
         "required: a JSON Pointer into the scene, e.g. /contact/rotation_threshold/mu_c"});
  } else {
    try {
      out.parameter = body["parameter"].get<std::string>();
      const nlohmann::json::json_pointer checked(out.parameter);
      if (out.parameter.empty())
        errors.push_back({"/parameter", "must point into the scene, not be the scene"});
    } catch (const std::exception&) {
      errors.push_back({"/parameter", "not a valid JSON Pointer (RFC 6901)"});
    }
  }
  if (!body.contains("values") || !body["values"].is_array() || body["values"].empty())
    errors.push_back({"/values", "required: a non-empty array"});
  else if (body["values"].size() > kMaxValues)
    errors.push_back({"/values", "at most " + std::to_string(kMaxValues) + " values"});
  if (body.contains("seeds")) {
    const auto& s = body["seeds"];
    if (!s.is_array() || s.empty() || s.size() > kMaxSeeds) {
      errors.push_back({"/seeds", "an array of 1-" + std::to_string(kMaxSeeds) + " seeds"});
    } else {
      out.seed_list.clear();
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (!s[i].is_number_unsigned())
          errors.push_back({"/seeds/" + std::to_string(i), "must be an integer >= 0"});
        else
          out.seed_list.emplace_back(s[i].get<std::uint64_t>());
      }
    }
  }
  if (body.contains("fit")) {
    if (!body["fit"].is_string() ||
        (body["fit"] != "saturating_exponential" && body["fit"] != "none"))
      errors.push_back({"/fit", "one of saturating_exponential, none"});
    else
      out.fit = body["fit"].get<std::string>();
  }
  if (out.fit == "saturating_exponential" && body.contains("values") && body["values"].is_array())
    for (std::size_t i = 0; i < body["values"].size(); ++i)
      if (!body["values"][i].is_number())
        errors.push_back({"/values/" + std::to_string(i), "must be a number to be fitted"});
  // The same rules as a job's tags: they become the tags of every job of the sweep.
  if (body.contains("tags")) parse_tags(body["tags"], out.tags, errors);
  if (!errors.empty()) {
    ServiceError e = ServiceError::make(ErrorKind::invalid_request, "the sweep request is invalid");
    e.errors = std::move(errors);
    return e;
  }
  out.scene = body["scene"];
  out.values = body["values"];
  out.seeds = body.value("seeds", nlohmann::json());
  return std::nullopt;
}

}  // namespace

void install_sweep_routes(httplib::Server& server, const RouteContext& ctx) {
  server.Post("/v1/sweeps",
              [&ctx](const Request& req, Response& res, const httplib::ContentReader& reader) {
                nlohmann::json doc;
                if (!read_json_body(req, res, reader, ctx.config.max_body_bytes,
                                    "a sweep {scene, parameter, values}", doc))
                  return;
                SweepRequest request;
                if (auto error = parse_sweep_request(doc, request)) return send_error(res, *error);
                IdempotencyKey key;
                if (!read_idempotency_key(req, res, doc, key)) return;
                request.idempotency_key = std::move(key.key);
                request.body_hash = std::move(key.body_hash);
                auto created = ctx.sweeps.create(std::move(request));
                if (!created.ok()) return send_error(res, created.error());
                const SweepCreation& c = created.value();
                res.set_header("Location", "/v1/sweeps/" + c.sweep["id"].get<std::string>());
                send_json(res, c.replayed ? 200 : 201, c.sweep);
              });
  server.Get(R"(/v1/sweeps/([^/]+))", [&ctx](const Request& req, Response& res) {
    auto sweep = ctx.sweeps.get(req.matches[1]);
    if (!sweep.ok()) return send_error(res, sweep.error());
    send_json(res, 200, sweep.value());
  });
  server.Post(R"(/v1/sweeps/([^/]+)/cancel)",
              [&ctx](const Request& req, Response& res, const httplib::ContentReader& reader) {
                drain_body(req, reader);
                auto cancelled = ctx.sweeps.cancel(req.matches[1]);
                if (!cancelled.ok()) return send_error(res, cancelled.error());
                send_json(res, cancelled.value().cancelling ? 202 : 200, cancelled.value().sweep);
              });
}

}  // namespace shearcell::server
