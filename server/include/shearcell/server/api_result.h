// What a manager operation answers: a status with a JSON body, or a problem.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "shearcell/server/problem.h"

namespace shearcell::server {

struct ApiResult {
  int status = 200;
  nlohmann::json body;
  std::optional<Problem> problem;
  std::map<std::string, std::string> headers;

  static ApiResult ok(int status, nlohmann::json body) {
    ApiResult r;
    r.status = status;
    r.body = std::move(body);
    return r;
  }
  static ApiResult fail(Problem p) {
    ApiResult r;
    r.status = p.status;
    r.problem = std::move(p);
    return r;
  }
};

}  // namespace shearcell::server
