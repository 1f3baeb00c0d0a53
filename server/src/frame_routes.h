// GET /v1/jobs/{id}/frames/{k}: one stored frame of a job's trajectory as JSON, what the
// dashboard draws the packing from (service.md "Additions (round 2)").
#pragma once

namespace httplib {
class Server;
}

namespace shearcell::server {

class JobManager;

void install_frame_routes(httplib::Server& server, JobManager& jobs);

}  // namespace shearcell::server
