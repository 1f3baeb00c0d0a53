#include "dashboard_routes.h"

#include <httplib.h>

#include <filesystem>
#include <map>
#include <regex>

#include "shearcell/server/durable_file.h"
#include "shearcell/server/problem.h"

namespace shearcell::server {
namespace {

namespace fs = std::filesystem;

const std::string kAssetPrefix = "/ui/";

// Flat file names only: no folder, no "..", nothing outside the web directory.
bool safe_asset_name(const std::string& name) {
  static const std::regex ok(R"([A-Za-z0-9_-][A-Za-z0-9._-]*)");
  return std::regex_match(name, ok) && name.find("..") == std::string::npos;
}

std::string content_type(const fs::path& file) {
  static const std::map<std::string, std::string> types{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".map", "application/json"},
      {".txt", "text/plain; charset=utf-8"},
  };
  auto it = types.find(file.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

void send_file(httplib::Response& res, const fs::path& file, const std::string& dir) {
  std::string body;
  if (!DurableFile::read(file.string(), body)) {
    const bool built = fs::exists(fs::path(dir) / "index.html");
    Problem p = built ? Problem::make(404, "not-found",
                                      "the dashboard has no file " + file.filename().string())
                      : Problem::make(404, "dashboard-not-built",
                                      "the dashboard was not built: no " + file.string() +
                                          ". Install npm (./scripts/install-deps.sh) and "
                                          "rebuild (cmake --build build), or start shearcelld "
                                          "with --web-dir pointing at a built dashboard");
    return p.send(res);
  }
  // Revalidated on every load, so a rebuilt dashboard is never mixed with a cached one.
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_content(body, content_type(file));
}

}  // namespace

bool is_dashboard_asset_path(const std::string& path) {
  return path == "/" || path.rfind(kAssetPrefix, 0) == 0;
}

std::string default_web_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "share/shearcell/web";
  return (exe.parent_path().parent_path() / "share" / "shearcell" / "web").string();
}

void install_dashboard_routes(httplib::Server& server, const std::string& web_dir) {
  const std::string dir = web_dir.empty() ? default_web_dir() : web_dir;
  server.Get("/", [dir](const httplib::Request&, httplib::Response& res) {
    send_file(res, fs::path(dir) / "index.html", dir);
  });
  server.Get(R"(/ui/([^/]+))", [dir](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    if (!safe_asset_name(name))
      return Problem::make(404, "not-found", "no dashboard file named '" + name.substr(0, 64) + "'")
          .send(res);
    send_file(res, fs::path(dir) / name, dir);
  });
}

}  // namespace shearcell::server
