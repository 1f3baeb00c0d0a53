// GET / and GET /ui/<file>: the web dashboard's static page and assets, served from the
// directory the build copied them to (web/ in the source tree; see docs/dashboard.md).
#pragma once

#include <string>

namespace httplib {
class Server;
}

namespace shearcell::server {

/// The page and its assets hold no data, so they load without the token; every /v1 call
/// the page makes then sends it as a bearer header.
bool is_dashboard_asset_path(const std::string& path);

/// `web_dir` empty: <bin>/../share/shearcell/web, where the build puts the dashboard and
/// where `cmake --install` puts it.
void install_dashboard_routes(httplib::Server& server, const std::string& web_dir);

/// Where the dashboard is looked for when --web-dir is not given.
std::string default_web_dir();

}  // namespace shearcell::server
