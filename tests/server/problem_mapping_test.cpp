// The one table from domain errors to HTTP answers (problem.cpp): every ErrorKind has a
// status and a problem type, each as api/openapi.yaml documents it under x-problem-types,
// and every failure kind of a job round-trips through its string.
#include <gtest/gtest.h>

#include <cerrno>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "shearcell/server/failure_kind.h"
#include "shearcell/server/problem.h"
#include "shearcell/server/service_error.h"

namespace shearcell::server {
namespace {

struct Documented {
  std::string status;  ///< as written: "503", or "400 (...) or 422 (body)"
  std::string title;
};

// x-problem-types: lines "  slug: {status: N, title: T}" of the OpenAPI document.
std::map<std::string, Documented> documented_problem_types() {
  std::ifstream in(SHEARCELL_OPENAPI);
  EXPECT_TRUE(in) << "cannot read " << SHEARCELL_OPENAPI;
  std::map<std::string, Documented> types;
  static const std::regex line_re(R"re(^  ([a-z-]+): \{status: ("[^"]*"|\d+), title: (.*)\}$)re");
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("x-problem-types:", 0) == 0) {
      inside = true;
      continue;
    }
    if (inside && !line.empty() && line[0] != ' ') break;
    std::smatch m;
    if (inside && std::regex_match(line, m, line_re)) {
      std::string title = m[3];
      if (title.size() >= 2 && title.front() == '"') title = title.substr(1, title.size() - 2);
      types[m[1]] = {m[2], title};
    }
  }
  return types;
}

struct Expected {
  ErrorKind kind;
  int status;
  std::string slug;
  std::optional<int> retry_after_s;
};

// What clients see for each kind (service.md "Errors"); a new kind must be added here.
const std::vector<Expected> kExpected{
    {ErrorKind::job_not_found, 404, "job-not-found", std::nullopt},
    {ErrorKind::sweep_not_found, 404, "sweep-not-found", std::nullopt},
    {ErrorKind::invalid_scene, 422, "invalid-scene", std::nullopt},
    {ErrorKind::invalid_request, 422, "invalid-request", std::nullopt},
    {ErrorKind::limit_exceeded, 422, "limit-exceeded", std::nullopt},
    {ErrorKind::idempotency_key_reused, 422, "idempotency-key-reused", std::nullopt},
    {ErrorKind::job_finished, 409, "job-finished", std::nullopt},
    {ErrorKind::job_running, 409, "job-running", std::nullopt},
    {ErrorKind::job_not_resumable, 409, "job-not-resumable", std::nullopt},
    {ErrorKind::queue_full, 503, "queue-full", 5},
    {ErrorKind::shutting_down, 503, "shutting-down", 5},
    {ErrorKind::read_only, 503, "read-only", 60},
    {ErrorKind::disk_full, 507, "insufficient-storage", 60},
    {ErrorKind::store_busy, 503, "storage-unavailable", 5},
    {ErrorKind::store_unwritable, 503, "storage-unavailable", 60},
};

TEST(ProblemMapping, EveryErrorKindIsMappedAsExpected) {
  std::set<int> seen;
  for (const Expected& e : kExpected) seen.insert(static_cast<int>(e.kind));
  for (int i = 0; i <= static_cast<int>(ErrorKind::last); ++i) {
    const auto kind = static_cast<ErrorKind>(i);
    EXPECT_NE(problem_type(kind).status, 0) << to_string(kind) << " has no HTTP mapping";
    EXPECT_TRUE(seen.count(i)) << to_string(kind) << " is missing from this test's table";
  }
  for (const Expected& e : kExpected) {
    const ProblemType t = problem_type(e.kind);
    EXPECT_EQ(t.status, e.status) << to_string(e.kind);
    EXPECT_EQ(std::string(t.slug), e.slug) << to_string(e.kind);
    EXPECT_EQ(t.retry_after_s, e.retry_after_s) << to_string(e.kind);
  }
}

TEST(ProblemMapping, EveryMappedProblemTypeIsDocumentedWithItsStatusAndTitle) {
  const auto documented = documented_problem_types();
  ASSERT_GT(documented.size(), 20u) << "x-problem-types not found in " << SHEARCELL_OPENAPI;
  for (int i = 0; i <= static_cast<int>(ErrorKind::last); ++i) {
    const auto kind = static_cast<ErrorKind>(i);
    const ProblemType t = problem_type(kind);
    auto it = documented.find(t.slug);
    ASSERT_NE(it, documented.end())
        << to_string(kind) << " -> " << t.slug << " is not under x-problem-types";
    EXPECT_NE(it->second.status.find(std::to_string(t.status)), std::string::npos)
        << to_string(kind) << " -> " << t.status << " but openapi.yaml says " << it->second.status;
    EXPECT_EQ(problem_title(t.slug), it->second.title) << t.slug;
  }
}

TEST(ProblemMapping, TheProblemCarriesTheErrorsTheLimitAndRetryAfter) {
  ServiceError e = ServiceError::limit_error("max_particles", 100, "/particles/count",
                                             "at most 100 particles (--max-particles)");
  const nlohmann::json j = to_problem(e).to_json();
  EXPECT_EQ(j["type"], "/v1/problems/limit-exceeded");
  EXPECT_EQ(j["status"], 422);
  EXPECT_EQ(j["title"], "A service limit is exceeded");
  EXPECT_EQ(j["detail"], "at most 100 particles (--max-particles)");
  EXPECT_EQ(j["limit"], (nlohmann::json{{"name", "max_particles"}, {"value", 100}}));
  ASSERT_EQ(j["errors"].size(), 1u);
  EXPECT_EQ(j["errors"][0]["pointer"], "/particles/count");

  const Problem full = to_problem(store_error(ENOSPC, "writing status.json"));
  EXPECT_EQ(full.status, 507);
  EXPECT_EQ(full.slug, "insufficient-storage");
  EXPECT_EQ(full.retry_after_s, 60);
  EXPECT_EQ(to_problem(store_error(EMFILE, "x")).retry_after_s, 5);
  EXPECT_EQ(to_problem(store_error(EACCES, "x")).slug, "storage-unavailable");
  EXPECT_EQ(to_problem(store_error(EACCES, "x")).retry_after_s, 60);
}

TEST(FailureKinds, EveryKindRoundTripsThroughItsUniqueString) {
  std::set<std::string> names;
  for (int i = 0; i <= static_cast<int>(FailureKind::last); ++i) {
    const auto kind = static_cast<FailureKind>(i);
    const std::string name = to_string(kind);
    EXPECT_TRUE(names.insert(name).second) << name << " names two kinds";
    EXPECT_EQ(failure_kind_from_string(name), kind) << name;
  }
  EXPECT_EQ(failure_kind_from_string("no_such_kind"), std::nullopt);
  EXPECT_EQ(failure_kind_from_string(""), std::nullopt);
}

TEST(FailureKinds, OpenApiDocumentsExactlyTheKindsTheServiceReports) {
  std::ifstream in(SHEARCELL_OPENAPI);
  ASSERT_TRUE(in);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Error.kind: {type: string, enum: [invalid_scene, ...], ...}
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(text, m, std::regex(R"(kind: \{type: string, enum: \[([^\]]*)\])")));
  std::stringstream list(m[1].str());
  std::set<std::string> documented, reported;
  for (std::string item; std::getline(list, item, ',');) {
    item.erase(0, item.find_first_not_of(' '));
    documented.insert(item);
  }
  for (int i = 0; i <= static_cast<int>(FailureKind::last); ++i)
    reported.insert(to_string(static_cast<FailureKind>(i)));
  EXPECT_EQ(documented, reported);
  EXPECT_EQ(make_failure(FailureKind::resource_limit, "m", "h").kind, "resource_limit");
}

}  // namespace
}  // namespace shearcell::server
