openapi: 3.1.0
info:
  title: shearcelld
  version: "1"
  summary: 2D DEM granular-shear simulations as jobs.
  description: |
    The HTTP contract of shearcelld (docs/service.md explains it in prose). Bodies are
    JSON; every error is `application/problem+json` (RFC 9457) with a `type` of the form
    `/v1/problems/<slug>`, listed under `x-problem-types` below.

    Non-finite numbers are never written: a record that would hold one fails the job
    with `numerical_instability`.

    A known path asked with a method it does not take answers 405 (method-not-allowed)
    with an `Allow` header; an unknown path 404 (not-found).

    Streams and long-polls hold one HTTP thread each; their number is capped
    (`--max-streams`, below `--http-threads`) and a request beyond the cap gets 503 with
    `Retry-After`. Long-polls at the cap answer at once instead of waiting.
  license:
    name: see repository
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
tags:
  - name: jobs
  - name: sweeps
  - name: service
  - name: dashboard
paths:
  /healthz:
    get:
      tags: [service]
      operationId: healthz
      summary: Liveness (never needs the token).
      security: [{}]
      responses:
        "200":
          description: The daemon is alive; `auth` says whether the other routes need the bearer token.
          content:
            application/json:
              schema:
                type: object
                properties:
                  status: {const: ok}
                  auth: {type: string, enum: [none, bearer]}
  /readyz:
    get:
      tags: [service]
      operationId: readyz
      summary: Readiness; 503 while shutting down.
      responses:
        "200":
          description: Ready to take jobs.
          content:
            application/json:
              schema: {type: object, properties: {status: {const: ready}}}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "503": {$ref: "#/components/responses/ShuttingDown"}
  /metrics:
    get:
      tags: [service]
      operationId: metrics
      summary: Prometheus text exposition; every name starts with shearcell_.
      responses:
        "200":
          description: Metrics.
          content:
            text/plain:
              schema: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /v1/service-info:
    get:
      tags: [service]
      operationId: serviceInfo
      summary: Limits, versions, workers.
      responses:
        "200":
          description: Service information.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ServiceInfo"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /v1/jobs:
    post:
      tags: [jobs]
      operationId: submitJob
      summary: Submit a scene.
      description: |
        The body is a scene (api/scene.schema.json) or `{"scene": ..., "tags": {...}}`.
        `application/json` is expected; a form content type (what `curl -d` sends) or
        none is read as JSON when the body parses as JSON, else 415. `particles.from_job`
        starts from that (succeeded) job's final checkpoint; `particles.from_file` is
        refused (it would name a server file). The job's folder is fsynced before 201.
      parameters:
        - $ref: "#/components/parameters/IdempotencyKey"
      requestBody:
        required: true
        content:
          application/json:
            schema:
              oneOf:
                - {$ref: "#/components/schemas/Scene"}
                - {$ref: "#/components/schemas/JobRequest"}
      responses:
        "200":
          description: Replay of an Idempotency-Key with the same body.
          headers:
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "201":
          description: Accepted and durable.
          headers:
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "408": {$ref: "#/components/responses/RequestTimeout"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "503": {$ref: "#/components/responses/Unavailable"}
        "507": {$ref: "#/components/responses/InsufficientStorage"}
    get:
      tags: [jobs]
      operationId: listJobs
      summary: List jobs, newest first.
      parameters:
        - name: state
          in: query
          schema: {$ref: "#/components/schemas/JobState"}
        - name: tag
          in: query
          description: KEY:VALUE; repeat for several (all must match).
          schema: {type: string, pattern: "^[^:]+:.*$"}
          style: form
          explode: true
        - name: limit
          in: query
          schema: {type: integer, minimum: 1, maximum: 1000, default: 50}
        - name: page_token
          in: query
          description: next_page_token of the previous page.
          schema: {type: string}
      responses:
        "200":
          description: A page of jobs (without scene and summary).
          content:
            application/json:
              schema:
                type: object
                required: [jobs, next_page_token]
                properties:
                  jobs: {type: array, items: {$ref: "#/components/schemas/Job"}}
                  next_page_token: {type: [string, "null"]}
        "400": {$ref: "#/components/responses/InvalidParameter"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /v1/jobs/{id}:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: getJob
      summary: The job with its scene, progress, timings, error and summary.
      responses:
        "200":
          description: The job.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
    delete:
      tags: [jobs]
      operationId: deleteJob
      summary: Forget a finished job and its files.
      responses:
        "204": {description: Deleted.}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /v1/jobs/{id}/cancel:
    parameters:
      - $ref: "#/components/parameters/JobId"
    post:
      tags: [jobs]
      operationId: cancelJob
      summary: Cancel (idempotent).
      responses:
        "200":
          description: Already cancelled.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "202":
          description: Cancelling (a queued job is cancelled at once).
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /v1/jobs/{id}/resume:
    parameters:
      - $ref: "#/components/parameters/JobId"
    post:
      tags: [jobs]
      operationId: resumeJob
      summary: Continue a failed or cancelled job from its last checkpoint.
      description: >-
        The job goes back to queued (a state event with resumed true, previous_state,
        from_checkpoint and previous_error) and runs again, on the local pool or as a new
        Slurm job, from checkpoint.h5 when there is one, else from the start. The result is
        bit-identical to a run that was never stopped; observable records already in the
        event log are not logged twice. The event log continues after the previous end
        event. 409 job-not-resumable for a job that succeeded or has not finished.
      responses:
        "202":
          description: Queued again.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/jobs/{id}/observables:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: jobObservables
      summary: Observable records after a cursor; long-poll.
      parameters:
        - name: after
          in: query
          description: Event seq; 0 (default) is the start.
          schema: {type: integer, minimum: 0, default: 0}
        - name: limit
          in: query
          schema: {type: integer, minimum: 1, maximum: 10000, default: 1000}
        - name: wait
          in: query
          description: Seconds to wait for a record when there is none yet.
          schema: {type: number, minimum: 0, maximum: 30, default: 0}
      responses:
        "200":
          description: |
            `items` are observables events; pass `next` as `after` next time; `done` is
            true once the job is finished and nothing is left after `next`.
          content:
            application/json:
              schema:
                type: object
                required: [items, next, state, done]
                properties:
                  items: {type: array, items: {$ref: "#/components/schemas/Event"}}
                  next: {type: integer}
                  state: {$ref: "#/components/schemas/JobState"}
                  done: {type: boolean}
        "400": {$ref: "#/components/responses/InvalidParameter"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /v1/jobs/{id}/events:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: jobEvents
      summary: Live event stream (SSE or NDJSON).
      description: |
        `Accept: text/event-stream` gives SSE (`id:` = seq, `event:` = type, `data:` = the
        event JSON; resume with `Last-Event-ID`); anything else gives NDJSON, one event
        per line (`curl -N`). Heartbeats (`: heartbeat` comments in SSE, empty lines in
        NDJSON) keep dead clients from holding a thread. The stream ends after the
        job's `end` event, so a finished job's stream is its whole history.
      parameters:
        - name: after
          in: query
          schema: {type: integer, minimum: 0, default: 0}
        - name: Last-Event-ID
          in: header
          schema: {type: integer, minimum: 0}
        - name: Accept
          in: header
          schema: {type: string}
      responses:
        "200":
          description: The stream.
          content:
            text/event-stream:
              schema: {type: string}
            application/x-ndjson:
              schema: {$ref: "#/components/schemas/Event"}
        "400": {$ref: "#/components/responses/InvalidParameter"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/jobs/{id}/log:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: jobLog
      summary: The job's own log.
      responses:
        "200":
          description: Text, one timestamped line per entry.
          content:
            text/plain:
              schema: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /v1/jobs/{id}/trajectory:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: jobTrajectory
      summary: The H5MD trajectory of a finished job.
      responses:
        "200":
          description: The HDF5 file, with Content-Length.
          content:
            application/x-hdf5:
              schema: {type: string, contentEncoding: binary}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /v1/jobs/{id}/analysis:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: jobAnalysis
      summary: Critical-state averages, distributions, fits, velocity profile.
      description: |
        The analysis of the run (core/analysis to_json(AnalysisSummary)) plus `job_id`,
        `state` and `partial` (true while the job still runs). 409 until shear strain is
        available.
      responses:
        "200":
          description: The analysis.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Analysis"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /v1/jobs/{id}/frames/{k}:
    parameters:
      - $ref: "#/components/parameters/JobId"
      - name: k
        in: path
        required: true
        description: Frame index from 0; negative counts from the end (-1 the latest, also while the job runs).
        schema: {type: integer}
    get:
      tags: [jobs]
      operationId: jobFrame
      summary: One stored frame of the trajectory as JSON (what the dashboard draws).
      description: |
        Read from the job's HDF5 trajectory (the running job's too: only complete frames
        count). 404 frame-not-found past the last frame, with the frame count in `detail`,
        and for a job that has stored no frame yet.
      responses:
        "200":
          description: The frame.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Frame"}
        "400": {$ref: "#/components/responses/InvalidParameter"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /:
    get:
      tags: [dashboard]
      operationId: dashboard
      summary: The web dashboard (docs/dashboard.md).
      description: |
        The page and its assets (/ui/...) hold no data and load without the token; with
        --token-file the page asks for the token and sends it as a bearer header on every
        /v1 call. 404 dashboard-not-built when the build had no npm.
      security: [{}]
      responses:
        "200":
          description: The page.
          content:
            text/html:
              schema: {type: string}
        "404": {$ref: "#/components/responses/NotFound"}
  /ui/{asset}:
    parameters:
      - name: asset
        in: path
        required: true
        description: A flat file name of the built dashboard (app.js, uPlot.iife.min.js, ...).
        schema: {type: string, pattern: "^[A-Za-z0-9_-][A-Za-z0-9._-]*$"}
    get:
      tags: [dashboard]
      operationId: dashboardAsset
      summary: A script, style sheet or example scene of the dashboard.
      security: [{}]
      responses:
        "200":
          description: The file.
          content:
            text/javascript:
              schema: {type: string}
            text/css:
              schema: {type: string}
            application/json:
              schema: {type: object}
        "404": {$ref: "#/components/responses/NotFound"}
  /v1/sweeps:
    post:
      tags: [sweeps]
      operationId: createSweep
      summary: One job per value and seed.
      parameters:
        - $ref: "#/components/parameters/IdempotencyKey"
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/SweepRequest"}
      responses:
        "200":
          description: Replay of an Idempotency-Key with the same body (no new job).
          headers:
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Sweep"}
        "201":
          description: Created; every job is queued.
          headers:
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Sweep"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "408": {$ref: "#/components/responses/RequestTimeout"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "503": {$ref: "#/components/responses/Unavailable"}
        "507": {$ref: "#/components/responses/InsufficientStorage"}
  /v1/sweeps/{id}:
    parameters:
      - $ref: "#/components/parameters/SweepId"
    get:
      tags: [sweeps]
      operationId: getSweep
      summary: Aggregate state, table over seeds, fit.
      responses:
        "200":
          description: The sweep.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Sweep"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /v1/sweeps/{id}/cancel:
    parameters:
      - $ref: "#/components/parameters/SweepId"
    post:
      tags: [sweeps]
      operationId: cancelSweep
      summary: Cancel every unfinished job of the sweep.
      responses:
        "200":
          description: Nothing was left to cancel.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Sweep"}
        "202":
          description: Cancelling.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Sweep"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Only when the daemon runs with --token-file; then every route but /healthz needs it.
  headers:
    Location:
      description: Path of the created resource.
      schema: {type: string}
    Retry-After:
      description: Seconds to wait before retrying.
      schema: {type: integer}
  parameters:
    JobId:
      name: id
      in: path
      required: true
      description: Server-generated; anything else is 404 before any file access.
      schema: {type: string, pattern: "^j[0-9a-f]{20}$"}
    SweepId:
      name: id
      in: path
      required: true
      schema: {type: string, pattern: "^s[0-9a-f]{20}$"}
    IdempotencyKey:
      name: Idempotency-Key
      in: header
      required: false
      description: >-
        Same key and body again answer 200 with what the first request created (also
        after a restart); same key with another body 422 idempotency-key-reused. Jobs
        and sweeps have separate keys.
      schema: {type: string, minLength: 1, maxLength: 255}
  responses:
    BadRequest:
      description: "Malformed JSON (malformed-json) or an unreadable request (bad-request, invalid-request)."
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    InvalidParameter:
      description: A query parameter or header is invalid (invalid-parameter).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Unauthorized:
      description: Missing or wrong bearer token (unauthorized).
      headers:
        WWW-Authenticate: {schema: {type: string}}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    NotFound:
      description: Unknown or malformed id (job-not-found, sweep-not-found, no-trajectory), a frame past the end (frame-not-found), a dashboard not built (dashboard-not-built) or route (not-found).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Conflict:
      description: "The job's state does not allow it: job-finished (cancel), job-running (delete), job-not-finished (trajectory), analysis-unavailable, job-not-resumable (resume)."
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    RequestTimeout:
      description: The body stopped arriving within --body-timeout-s of the headers, plus 1 s per 64 KiB received (request-timeout); the connection is closed.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    InsufficientStorage:
      description: The data directory's disk is full (insufficient-storage); nothing was stored.
      headers:
        Retry-After: {$ref: "#/components/headers/Retry-After"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    TooLarge:
      description: The body exceeds --max-body-bytes (body-too-large, with limit).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    UnsupportedMediaType:
      description: The body is not JSON (unsupported-media-type).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Unprocessable:
      description: "Invalid scene or request, every problem in errors (invalid-scene, invalid-request), a scene limit (limit-exceeded, with limit), or a reused Idempotency-Key (idempotency-key-reused)."
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Unavailable:
      description: Queue full (queue-full), stream cap reached (too-many-streams), shutting down (shutting-down), a read-only store (read-only) or a store that cannot be written (storage-unavailable); see Retry-After.
      headers:
        Retry-After: {$ref: "#/components/headers/Retry-After"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    ShuttingDown:
      description: The daemon is stopping (shutting-down).
      headers:
        Retry-After: {$ref: "#/components/headers/Retry-After"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
  schemas:
    Problem:
      type: object
      required: [type, title, status, detail]
      properties:
        type: {type: string, description: "/v1/problems/<slug>, see x-problem-types"}
        title: {type: string}
        status: {type: integer}
        detail: {type: string}
        errors:
          type: array
          items:
            type: object
            required: [pointer, detail]
            properties:
              pointer: {type: string, description: RFC 6901 pointer into the request body}
              detail: {type: string}
        limit:
          type: object
          required: [name, value]
          properties:
            name: {type: string, enum: [max_body_bytes, max_particles, max_steps, max_queue, max_streams]}
            value: {}
    JobState:
      type: string
      enum: [queued, running, cancelling, succeeded, failed, cancelled]
    Scene:
      type: object
      description: A scene, see api/scene.schema.json and api/scene.md.
    JobRequest:
      type: object
      required: [scene]
      additionalProperties: false
      properties:
        scene: {$ref: "#/components/schemas/Scene"}
        tags: {$ref: "#/components/schemas/Tags"}
    Tags:
      description: Labels to filter by (`?tag=KEY:VALUE`); a sweep passes its tags to its jobs.
      type: object
      maxProperties: 32
      propertyNames: {pattern: "^[A-Za-z0-9_.-]{1,64}$"}
      additionalProperties: {type: string, maxLength: 256}
    Progress:
      type: [object, "null"]
      properties:
        stage: {type: string}
        stage_index: {type: integer}
        stage_count: {type: integer}
        step: {type: integer}
        total_steps: {type: integer}
        strain: {type: number}
        target_strain: {type: number}
        fraction: {type: number}
        sim_time: {type: number}
        wall_elapsed_s: {type: number}
        steps_per_second: {type: number}
        eta_s: {type: number, description: -1 when unknown}
    Error:
      type: [object, "null"]
      required: [kind, message]
      properties:
        kind: {type: string, enum: [invalid_scene, numerical_instability, resource_limit, internal, interrupted, cancelled, time_limit, node_failure, out_of_memory, preempted, slurm_failed, slurm_boot_fail, slurm_deadline, slurm_submit, lost], description: "why the job failed; the Slurm executor adds the kinds after interrupted (docs/cluster.md)"}
        message: {type: string}
        step: {type: integer}
        disc: {type: integer}
        hint: {type: string}
    Job:
      type: object
      required: [id, state, created_at, tags, progress, timings, error, links]
      properties:
        id: {type: string, pattern: "^j[0-9a-f]{20}$"}
        state: {$ref: "#/components/schemas/JobState"}
        created_at: {type: string, format: date-time}
        tags: {type: object, additionalProperties: {type: string}}
        scene_name: {type: [string, "null"], description: "the scene's name, null when it has none"}
        sweep_id: {type: [string, "null"]}
        scene: {$ref: "#/components/schemas/Scene"}
        progress: {$ref: "#/components/schemas/Progress"}
        timings:
          type: object
          properties:
            created_at: {type: string, format: date-time}
            started_at: {type: [string, "null"], format: date-time}
            finished_at: {type: [string, "null"], format: date-time}
            queue_wait_s: {type: number}
            run_s: {type: [number, "null"]}
        error: {$ref: "#/components/schemas/Error"}
        summary:
          oneOf:
            - {$ref: "#/components/schemas/Analysis"}
            - {type: "null"}
        resumes: {type: integer, description: times the job continued after a daemon restart}
        last_seq: {type: integer}
        links: {type: object, additionalProperties: {type: string}}
    Frame:
      type: object
      required: [job_id, index, frame_count, step, time, strain, box, lees_edwards_offset, position, radius, kind, angular_velocity, blocked, contacts]
      properties:
        job_id: {type: string}
        index: {type: integer, description: the frame's index from 0 (a negative k resolved)}
        frame_count: {type: integer, description: complete frames stored when it was read}
        step: {type: integer}
        time: {type: number}
        strain: {type: [number, "null"], description: strain of the last observable record at or before this step}
        box:
          type: object
          required: [boundary, edges]
          properties:
            boundary: {type: string, enum: [periodic, lees_edwards, walls]}
            edges: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "[L_x, height]; walls: height = top_y - bottom_y"}
            bottom_y: {type: number}
            top_y: {type: number}
        lees_edwards_offset: {type: [number, "null"], description: "wrapped into [0, L_x); null off Lees-Edwards"}
        position: {type: array, items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}}
        radius: {type: array, items: {type: number}}
        kind: {type: array, items: {type: integer, enum: [0, 1, 2]}, description: 0 free disc, 1 bottom wall, 2 top wall}
        angular_velocity: {type: array, items: {type: number}}
        blocked: {type: [array, "null"], items: {type: integer, enum: [0, 1]}, description: "1 where mu_c blocked the disc; null when the trajectory stores no angular_velocity"}
        contacts:
          type: [object, "null"]
          description: null unless the scene's output.fields lists contacts
          properties:
            pair: {type: array, items: {type: array, items: {type: integer}, minItems: 2, maxItems: 2}}
            normal_force: {type: array, items: {type: number}}
            tangential_force: {type: array, items: {type: number}}
            sliding: {type: array, items: {type: integer, enum: [0, 1]}}
    Event:
      type: object
      required: [seq, type, time, data]
      properties:
        seq: {type: integer, minimum: 1}
        type: {type: string, enum: [state, progress, observables, log, end]}
        time: {type: string, format: date-time}
        data:
          type: object
          description: |
            state: {state, error?, resumed?, reason?}; progress: the Progress object;
            observables: {step, time, strain, stage, stage_index, kind, stress, ...} with
            the names of trajectory.md; log: {message}; end: {state}.
    Analysis:
      type: object
      properties:
        critical_state: {type: object}
        averages:
          type: object
          additionalProperties:
            type: object
            properties:
              mean: {type: number}
              error: {type: number}
              stddev: {type: number}
              samples: {type: integer}
        distributions: {type: object}
        velocity_profile: {type: object}
        transient_hardness: {type: number}
        peak_q_over_p: {type: number}
        job_id: {type: string}
        state: {$ref: "#/components/schemas/JobState"}
        partial: {type: boolean}
        diagnostics: {$ref: "#/components/schemas/RunDiagnostics"}
        warnings:
          type: array
          items: {$ref: "#/components/schemas/RunWarning"}
    RunDiagnostics:
      description: >
        Cheap accuracy checks of every finished job (docs/diagnostics.md); a job's summary
        holds them even when it never sheared (then without the analysis fields).
      type: object
      properties:
        steps_per_period: {type: number, description: half period of the shortest mode / dt}
        period_mode: {type: string, enum: [normal, tangential, rolling, damping, none]}
        time_step_mode: {type: string, enum: [normal, tangential, rolling, damping, none], description: the mode whose half period dt_fraction divided}
        energy_balance:
          type: object
          properties:
            boundary_work: {type: number}
            kinetic_change: {type: number}
            elastic_change: {type: number}
            dissipation: {type: number}
            scale: {type: number}
            relative_residual: {type: number}
            steps: {type: integer}
        max_overlap: {type: number}
        mean_overlap: {type: number}
        large_overlap_fraction: {type: number}
        sliding_fraction: {type: number}
        records: {type: integer}
        from_step: {type: integer}
    RunWarning:
      type: object
      required: [code, message, parameter]
      properties:
        code: {type: string, enum: [steps_per_period, energy_balance, overlap, sliding]}
        message: {type: string}
        parameter: {type: string, description: JSON Pointer of the scene field to change}
    SweepRequest:
      type: object
      required: [scene, parameter, values]
      additionalProperties: false
      properties:
        scene: {$ref: "#/components/schemas/Scene"}
        parameter: {type: string, description: "JSON Pointer into the scene, e.g. /contact/rotation_threshold/mu_c"}
        values: {type: array, minItems: 1, maxItems: 100}
        seeds: {type: array, minItems: 1, maxItems: 32, items: {type: integer, minimum: 0}}
        fit: {type: string, enum: [saturating_exponential, none], default: none}
        tags: {$ref: "#/components/schemas/Tags"}
    Sweep:
      type: object
      required: [id, state, jobs, table, fit]
      properties:
        id: {type: string, pattern: "^s[0-9a-f]{20}$"}
        state: {type: string, enum: [queued, running, cancelling, succeeded, failed, cancelled]}
        created_at: {type: string, format: date-time}
        parameter: {type: string}
        values: {type: array}
        seeds: {type: [array, "null"]}
        fit_model: {type: string}
        counts: {type: object, additionalProperties: {type: integer}}
        jobs:
          type: array
          items:
            type: object
            required: [value, seed, job_id, state]
            properties:
              value: {}
              seed: {type: integer}
              job_id: {type: string}
              state: {type: string}
        partial:
          type: boolean
          description: "true while any row is not complete: a job of the sweep is unfinished, failed, deleted, or ended without a critical state (each is listed in its row's missing)."
        table:
          type: array
          description: |
            One row per value, always, in submission order. quantities.<name> = mean over
            the seeds whose run reached a critical state of their critical-state means;
            error = max(3 standard errors of the seed means, the runs' error bars propagated
            through the mean). A value none of whose runs reached one has empty quantities
            and a reason.
          items:
            type: object
            required: [value, complete, quantities, missing]
            properties:
              value: {}
              runs_succeeded: {type: integer}
              critical_state_reached: {type: integer}
              complete: {type: boolean, description: every job of the value reached a critical state}
              reason: {type: string, description: "only when quantities is empty: why (the first job's reason)"}
              missing:
                type: array
                description: The jobs of this value that add nothing to quantities, and why.
                items:
                  type: object
                  required: [job_id, state, reason]
                  properties:
                    job_id: {type: string}
                    seed: {type: integer}
                    state: {type: string}
                    reason: {type: string, description: "the job's state and failure, or the critical-state detector's verdict with its numbers"}
              quantities:
                type: object
                additionalProperties:
                  type: object
                  properties:
                    mean: {type: number}
                    error: {type: number}
                    seed_stddev: {type: number}
                    seeds: {type: integer}
        fit:
          type: [object, "null"]
          description: |
            saturating_exponential: mu_star = A - B exp(-C x) over the values with a critical
            state, weighted by 1/sigma^2 with sigma = error / 3 (the table's bars are 3
            standard errors), under A > 0, 0 <= B <= A, C in c_range (core/analysis
            saturating_fit.h). Needs 4 points. converged is false with the reason in message
            when there are too few points, a parameter sits on a bound, or the covariance is
            singular; parameters, chi2 and reduced_chi2 are then absent and no curve is to be
            drawn.
          properties:
            model: {type: string}
            formula: {type: string}
            bounds: {type: string}
            points: {type: integer}
            converged: {type: boolean}
            message: {type: string}
            dof: {type: integer}
            chi2: {type: number}
            reduced_chi2: {type: number, description: chi2 / dof; ~1 when the points scatter as their error bars say}
            c_range: {type: array, items: {type: [number, "null"]}, minItems: 2, maxItems: 2}
            parameters:
              type: object
              properties:
                A: {$ref: "#/components/schemas/FitParameter"}
                B: {$ref: "#/components/schemas/FitParameter"}
                C: {$ref: "#/components/schemas/FitParameter"}
    FitParameter:
      type: object
      properties:
        value: {type: number}
        error: {type: number, description: 1-sigma from the covariance}
    ServiceInfo:
      type: object
      properties:
        service: {type: string}
        version: {type: string}
        api_version: {type: string}
        versions: {type: object}
        executor: {type: string, enum: [local, slurm]}
        slurm:
          description: With executor slurm (else null); docs/cluster.md.
          nullable: true
          type: object
          properties:
            partition: {type: string, description: the partition jobs are submitted to (the default one resolved at start)}
            account: {type: string, description: "'' = the user's default account"}
            time_limit: {type: string, description: sbatch --time of every job}
            cpus_per_task: {type: integer, description: --threads-per-job}
            shared_dir: {type: string, description: where the job directories live}
        workers: {type: integer}
        threads_per_job: {type: integer}
        worker_nice: {type: integer, minimum: 0, maximum: 19, description: nice levels the simulation threads run below the HTTP threads}
        auth: {type: string, enum: [none, bearer]}
        limits:
          type: object
          properties:
            max_queue: {type: integer}
            max_particles: {type: integer}
            max_steps: {type: integer}
            max_body_bytes: {type: integer}
            max_streams: {type: integer}
            http_threads: {type: integer}
            max_wait_s: {type: number}
            heartbeat_s: {type: number}
            retain_days: {type: number}
            max_disk: {type: integer}
        queue: {type: object}
        streams: {type: object}
x-problem-types:
  malformed-json: {status: 400, title: The request body is not well-formed JSON}
  bad-request: {status: 400, title: Bad request}
  invalid-parameter: {status: 400, title: A query parameter is invalid}
  unauthorized: {status: 401, title: Missing or wrong bearer token}
  not-found: {status: 404, title: No such resource}
  job-not-found: {status: 404, title: No such job}
  sweep-not-found: {status: 404, title: No such sweep}
  no-trajectory: {status: 404, title: The job has no trajectory}
  method-not-allowed: {status: 405, title: Method not allowed}
  job-finished: {status: 409, title: The job has already finished}
  job-running: {status: 409, title: The job is still running}
  job-not-finished: {status: 409, title: The job has not finished}
  job-not-resumable: {status: 409, title: Only a failed or cancelled job can be resumed}
  analysis-unavailable: {status: 409, title: No sheared strain to analyse yet}
  frame-not-found: {status: 404, title: No such stored frame}
  dashboard-not-built: {status: 404, title: The dashboard was not built}
  body-too-large: {status: 413, title: The request body exceeds the size limit}
  unsupported-media-type: {status: 415, title: The request body is not JSON}
  invalid-scene: {status: 422, title: The scene is invalid}
  invalid-request: {status: "400 (Idempotency-Key header) or 422 (body)", title: The request is invalid}
  limit-exceeded: {status: 422, title: A service limit is exceeded}
  idempotency-key-reused: {status: 422, title: The Idempotency-Key was used with another body}
  queue-full: {status: 503, title: The job queue is full}
  too-many-streams: {status: 503, title: Too many concurrent streams}
  shutting-down: {status: 503, title: The service is shutting down}
  insufficient-storage: {status: 507, title: "The data directory's disk is full"}
  storage-unavailable: {status: 503, title: The job store cannot be written}
  read-only: {status: 503, title: The service is in read-only degraded mode}
  too-many-connections: {status: 503, title: Too many connections from one address}
  request-timeout: {status: 408, title: The request did not arrive in time}
  internal: {status: 500, title: Internal error}
