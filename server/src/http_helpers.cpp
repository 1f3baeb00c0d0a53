#include "http_helpers.h"

#include <httplib.h>

#include "shearcell/server/guarded_server.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <regex>
#include <vector>

namespace shearcell::server {
namespace {

using httplib::Request;
using httplib::Response;

constexpr int kMaxJsonDepth = 64;
constexpr const char* kJson = "application/json";

std::string media_type(const Request& req) {
  std::string ct = lower(req.get_header_value("Content-Type"));
  if (auto semi = ct.find(';'); semi != std::string::npos) ct = ct.substr(0, semi);
  while (!ct.empty() && ct.back() == ' ') ct.pop_back();
  return ct;
}

// Deep nesting would recurse through the codec and dump(); refuse it before parsing.
int nesting_depth(const std::string& text) {
  int depth = 0, max_depth = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
    else if (c == '[' || c == '{')
      max_depth = std::max(max_depth, ++depth);
    else if (c == ']' || c == '}')
      --depth;
  }
  return max_depth;
}

// The JSON Pointer of the value the parser stopped at (for errors the parser raises
// while reading a value, such as a number beyond double): a SAX pass that tracks the path.
class PointerTracker : public nlohmann::json::json_sax_t {
 public:
  std::string pointer;
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    enter();
    frames_.push_back({true, "", -1});
    return true;
  }
  bool key(string_t& k) override {
    frames_.back().key = k;
    return true;
  }
  bool end_object() override { return leave(); }
  bool start_array(std::size_t) override {
    enter();
    frames_.push_back({false, "", -1});
    return true;
  }
  bool end_array() override { return leave(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::json::exception&) override {
    enter();
    nlohmann::json::json_pointer p;
    for (const auto& f : frames_) p /= f.object ? f.key : std::to_string(f.index);
    pointer = p.to_string();
    return false;
  }

 private:
  struct Frame {
    bool object;
    std::string key;
    long index;
  };
  void enter() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }
  bool value() {
    enter();
    return true;
  }
  bool leave() {
    frames_.pop_back();
    return true;
  }
  std::vector<Frame> frames_;
};

std::string pointer_at_parse_error(const std::string& text) {
  PointerTracker tracker;
  nlohmann::json::sax_parse(text, &tracker);
  return tracker.pointer;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff = static_cast<unsigned char>(diff | (a[i] ^ (i < b.size() ? b[i] : 0)));
  return diff == 0;
}

bool valid_tag_key(const std::string& k) {
  static const std::regex re("^[A-Za-z0-9_.-]{1,64}$");
  return std::regex_match(k, re);
}

}  // namespace

void send_json(Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  if (status == 204) return;
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), kJson);
}

void send_problem(Response& res, int status, const std::string& slug, const std::string& detail) {
  Problem::make(status, slug, detail).send(res);
}

void send_error(Response& res, const ServiceError& error) {
  to_problem(error).send(res);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool has_body(const Request& req) {
  return (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0") ||
         lower(req.get_header_value("Transfer-Encoding")).find("chunked") != std::string::npos;
}

void drain_body(const Request& req, const httplib::ContentReader& reader) {
  if (has_body(req)) reader([](const char*, std::size_t) { return true; });
}

bool read_json_body(const Request& req, Response& res, const httplib::ContentReader& reader,
                    std::size_t max_bytes, const std::string& what, nlohmann::json& doc) {
  const std::string type = media_type(req);
  if (type.rfind("multipart/", 0) == 0) {
    res.set_header("Connection", "close");
    send_problem(res, 415, "unsupported-media-type",
                 "multipart bodies are not accepted; send " + what + " as application/json");
    return false;
  }
  std::string body;
  bool too_large = false;
  const bool ok = !has_body(req) || reader([&](const char* data, std::size_t n) {
    if (body.size() + n > max_bytes) {
      too_large = true;
      return false;
    }
    body.append(data, n);
    return true;
  });
  if (too_large || res.status == 413) {
    Problem p = Problem::make(413, "body-too-large",
                              "the body exceeds " + std::to_string(max_bytes) + " bytes");
    p.limit = std::make_pair(std::string("max_body_bytes"), nlohmann::json(max_bytes));
    res.set_header("Connection", "close");
    p.send(res);
    return false;
  }
  if (!ok && GuardedServer::body_deadline_passed()) {
    res.set_header("Connection", "close");
    send_problem(res, 408, "request-timeout",
                 "the body stopped arriving (" + std::to_string(body.size()) +
                     " bytes received): it must come within --body-timeout-s of the headers, "
                     "plus 1 s per 64 KiB received; send it without pauses, or ask the "
                     "operator to raise --body-timeout-s");
    return false;
  }
  if (!ok) {
    send_problem(res, 400, "bad-request", "the request body could not be read");
    return false;
  }
  const bool json_type = type == "application/json" ||
                         (type.size() > 5 && type.compare(type.size() - 5, 5, "+json") == 0);
  const bool lenient =
      type.empty() || type == "application/x-www-form-urlencoded" || type == "text/plain";
  if (!json_type && !lenient) {
    send_problem(res, 415, "unsupported-media-type",
                 "Content-Type " + type + " is not JSON; send application/json");
    return false;
  }
  if (body.find_first_not_of(" \t\r\n") == std::string::npos) {
    send_problem(res, json_type ? 400 : 415,
                 json_type ? "malformed-json" : "unsupported-media-type",
                 "the body is empty; send " + what + " as application/json");
    return false;
  }
  if (nesting_depth(body) > kMaxJsonDepth) {
    send_problem(res, 400, "malformed-json",
                 "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    return false;
  }
  try {
    doc = nlohmann::json::parse(body);
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond double (1e400): say where it is.
    const std::string pointer = pointer_at_parse_error(body);
    Problem p = Problem::make(400, "malformed-json",
                              "a number is too large for a double at " +
                                  (pointer.empty() ? std::string("the top level") : pointer) +
                                  " (" + e.what() + "); numbers must be finite doubles");
    p.errors.push_back({pointer, "number out of range (beyond ±1.8e308)"});
    p.send(res);
    return false;
  } catch (const nlohmann::json::parse_error& e) {
    if (json_type) {
      send_problem(res, 400, "malformed-json", e.what());
    } else {
      // A form body (curl -d) is read as JSON when it parses as JSON; this one does not.
      send_problem(res, 415, "unsupported-media-type",
                   "the body is not JSON (" + std::string(e.what()) + "); send " + what +
                       " with Content-Type: application/json (curl --json)");
    }
    return false;
  }
  return true;
}

bool parse_i64(const std::string& text, std::int64_t& out) {
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && p == text.data() + text.size();
}

bool parse_seconds(const std::string& text, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(text, &used);
    return used == text.size() && std::isfinite(out);
  } catch (...) {
    return false;
  }
}

Problem invalid_parameter(const std::string& name, const std::string& detail) {
  Problem p = Problem::make(400, "invalid-parameter", name + ": " + detail);
  p.errors.push_back({"", name + ": " + detail});
  return p;
}

std::optional<Problem> authorization_problem(const Request& req, const std::string& token) {
  const std::string auth = req.get_header_value("Authorization");
  // RFC 7235: the scheme is case-insensitive ("bearer" is "Bearer").
  const auto space = auth.find(' ');
  const bool bearer = space != std::string::npos && lower(auth.substr(0, space)) == "bearer";
  const auto token_at = bearer ? auth.find_first_not_of(' ', space) : std::string::npos;
  const std::string given = token_at == std::string::npos ? "" : auth.substr(token_at);
  if (bearer && constant_time_equal(given, token)) return std::nullopt;
  return Problem::make(401, "unauthorized",
                       auth.empty() ? "this service needs Authorization: Bearer <token>"
                                    : "the bearer token is wrong");
}

void parse_tags(const nlohmann::json& tags, std::map<std::string, std::string>& out,
                std::vector<FieldError>& errors) {
  if (!tags.is_object()) {
    errors.push_back({"/tags", "must be an object of strings"});
    return;
  }
  if (tags.size() > 32) errors.push_back({"/tags", "at most 32 tags"});
  for (const auto& [k, v] : tags.items()) {
    const std::string pointer = (nlohmann::json::json_pointer("/tags") / k).to_string();
    if (!valid_tag_key(k))
      errors.push_back({pointer, "tag names are 1-64 of A-Z a-z 0-9 _ . -"});
    else if (!v.is_string())
      errors.push_back({pointer, "must be a string"});
    else if (v.get<std::string>().size() > 256)
      errors.push_back({pointer, "at most 256 characters"});
    else
      out[k] = v.get<std::string>();
  }
}

bool read_idempotency_key(const httplib::Request& req, httplib::Response& res,
                          const nlohmann::json& body, IdempotencyKey& out) {
  // No key: nothing to hash. (cpp-httplib drops a header with an empty value, so an
  // empty key reads as none.)
  if (!req.has_header("Idempotency-Key")) return true;
  const std::string key = req.get_header_value("Idempotency-Key");
  if (key.size() > 255 || std::any_of(key.begin(), key.end(), [](char c) {
        return static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e;
      })) {
    send_problem(res, 400, "invalid-request", "Idempotency-Key must be 1-255 printable characters");
    return false;
  }
  out.key = key;
  // FNV-1a of the body as parsed: a retry re-serialised with other spacing is the same.
  std::uint64_t h = 1469598103934665603ULL;
  for (char ch : body.dump()) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ULL;
  }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  out.body_hash = buf;
  return true;
}

}  // namespace shearcell::server
