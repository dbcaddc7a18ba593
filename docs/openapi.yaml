# The WetExplorer REST API v1 as OpenAPI 3.1. Built into the server and
# served as JSON at GET /api/v1/openapi.json. It documents exactly the
# route table of server/routes.cpp: tests/integration/openapi_test.cpp
# fails when a route is served but not here, here but not served, when an
# operation's x-access is not what the server enforces, and (through
# tests/integration/openapi_check.py) when an example or a live answer does
# not validate against its schema. The WebSocket protocol is docs/websocket.md.
openapi: 3.1.0
info:
  title: WetExplorer API
  version: "set by the server"
  summary: A tracked robot that samples greenhouse-gas fluxes in wetlands.
  description: |
    JSON over HTTP on the robot's Wi-Fi. Log in (POST /api/v1/auth/login) for
    a session cookie, or send a script token as `Authorization: Bearer TOKEN`
    (`wetexplorer token create`). Each operation's `x-access` is the least
    role that may call it: public, viewer, operator or admin. A request with
    a body must be `Content-Type: application/json`; a request that changes
    something must not carry an `Origin` other than its `Host` (the e-stop
    excepted). Errors are `application/problem+json` (RFC 9457) naming the
    field at fault. A robot command answers with its id and what the robot
    loop made of it: 200 applied, 409 refused with the reason, or 202 when
    the loop did not answer within `server.command_reply_timeout_s` (the
    outcome follows on the WebSocket's events channel as
    `{"type": "command", "id": ...}`).
  license:
    name: see the repository
servers:
  - url: /
security:
  - bearer: []
  - session: []
tags:
  - name: system
  - name: auth
  - name: robot
  - name: sites
  - name: missions
  - name: schedules
  - name: history
# The responses of every robot command (an OpenAPI Responses Object has no
# $ref, so a YAML alias repeats it; the JSON holds it expanded).
x-command-responses: &command_responses
  "200": {$ref: "#/components/responses/CommandApplied"}
  "202": {$ref: "#/components/responses/CommandQueued"}
  "400": {$ref: "#/components/responses/BadRequest"}
  "401": {$ref: "#/components/responses/Unauthorized"}
  "403": {$ref: "#/components/responses/Forbidden"}
  "404": {$ref: "#/components/responses/NotFound"}
  "409": {$ref: "#/components/responses/CommandRefused"}
paths:
  /healthz:
    get:
      tags: [system]
      summary: Liveness; no login
      operationId: health
      x-access: public
      security: []
      responses:
        "200":
          description: The server answers.
          content:
            application/json:
              schema:
                type: object
                required: [status]
                properties:
                  status: {const: ok}
              example: {status: ok}
  /metrics:
    get:
      tags: [system]
      summary: Prometheus text format 0.0.4
      operationId: metrics
      x-access: viewer
      responses:
        "200":
          description: HTTP, WebSocket, storage writer and robot loop figures.
          content:
            text/plain:
              schema: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/openapi.json:
    get:
      tags: [system]
      summary: This document
      operationId: openapi
      x-access: public
      security: []
      responses:
        "200":
          description: The OpenAPI 3.1 document.
          content:
            application/json:
              schema:
                type: object
                required: [openapi, info, paths]
  /api/v1/auth/session:
    get:
      tags: [auth]
      summary: Who the caller is
      operationId: getSession
      x-access: public
      security: []
      responses:
        "200":
          description: The caller's login, if any, and whether the first admin is still to be made.
          content:
            application/json:
              schema:
                type: object
                required: [authenticated, setup_required, estop_requires_login]
                properties:
                  authenticated: {type: boolean}
                  setup_required: {type: boolean}
                  estop_requires_login: {type: boolean}
                  user: {type: string}
                  role: {$ref: "#/components/schemas/Role"}
                  kind: {enum: [session, script]}
                  expires_utc: {type: string}
              example:
                authenticated: true
                setup_required: false
                estop_requires_login: false
                user: olga
                role: operator
                kind: session
                expires_utc: "2027-01-05T10:00:00Z"
  /api/v1/auth/login:
    post:
      tags: [auth]
      summary: Log in; sets the session cookie (or returns a token with "bearer")
      operationId: login
      x-access: public
      security: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [user, password]
              properties:
                user: {type: string, minLength: 1}
                password: {type: string, minLength: 1}
                bearer: {type: boolean, description: return the token in the body instead of a cookie}
                label: {type: string, maxLength: 64}
            example: {user: olga, password: correct horse battery staple}
      responses:
        "200":
          description: Logged in.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/LoginReply"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "429": {$ref: "#/components/responses/TooManyRequests"}
  /api/v1/auth/setup:
    post:
      tags: [auth]
      summary: Make the first admin with the secret the server printed on its first start
      operationId: setup
      x-access: public
      security: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [secret, user, password]
              properties:
                secret: {type: string, description: "XXXX-XXXX-XXXX-XXXX"}
                user: {type: string, minLength: 1}
                password: {type: string}
                bearer: {type: boolean}
                label: {type: string}
            example: {secret: 7K3M-QX2P-9H4D-R8TV, user: ada, password: a long admin password}
      responses:
        "200":
          description: The admin exists and is logged in.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/LoginReply"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "409": {$ref: "#/components/responses/Conflict"}
        "429": {$ref: "#/components/responses/TooManyRequests"}
  /api/v1/auth/logout:
    post:
      tags: [auth]
      summary: Revoke the caller's token (its WebSockets close) and clear the cookie
      operationId: logout
      x-access: viewer
      responses:
        "204": {description: Logged out.}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/auth/tokens:
    get:
      tags: [auth]
      summary: The caller's tokens (never the tokens themselves); ?all=true for an admin's view of everyone's
      operationId: listTokens
      x-access: viewer
      parameters:
        - {name: all, in: query, schema: {type: boolean}}
      responses:
        "200":
          description: Tokens, newest first.
          content:
            application/json:
              schema:
                type: object
                required: [tokens]
                properties:
                  tokens:
                    type: array
                    items: {$ref: "#/components/schemas/Token"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
    post:
      tags: [auth]
      summary: A script token with the caller's role, shown once
      operationId: createToken
      x-access: viewer
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [label]
              properties:
                label: {type: string, minLength: 1, maxLength: 64}
                ttl_days: {type: number, exclusiveMinimum: 0}
            example: {label: field laptop, ttl_days: 30}
      responses:
        "201":
          description: The token; only its hash is kept.
          content:
            application/json:
              schema:
                type: object
                required: [id, token, expires_utc]
                properties:
                  id: {type: integer}
                  token: {type: string}
                  label: {type: string}
                  expires_utc: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/auth/tokens/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    delete:
      tags: [auth]
      summary: Revoke one of the caller's tokens (an admin's, anyone's)
      operationId: revokeToken
      x-access: viewer
      responses:
        "204": {description: Revoked; its WebSockets close.}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /api/v1/users:
    get:
      tags: [auth]
      summary: Users
      operationId: listUsers
      x-access: admin
      responses:
        "200":
          description: Every user.
          content:
            application/json:
              schema:
                type: object
                required: [users]
                properties:
                  users:
                    type: array
                    items: {$ref: "#/components/schemas/User"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
    post:
      tags: [auth]
      summary: Add a user
      operationId: addUser
      x-access: admin
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [name, role, password]
              properties:
                name: {type: string, minLength: 1, maxLength: 64}
                role: {$ref: "#/components/schemas/Role"}
                password: {type: string}
            example: {name: vic, role: viewer, password: a long viewer password}
      responses:
        "201":
          description: The user.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/User"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Conflict"}
  /api/v1/users/{name}:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string, minLength: 1}, example: vic}
    get:
      tags: [auth]
      summary: One user with their tokens
      operationId: getUser
      x-access: admin
      responses:
        "200":
          description: The user.
          content:
            application/json:
              schema:
                allOf:
                  - {$ref: "#/components/schemas/User"}
                  - type: object
                    required: [tokens]
                    properties:
                      tokens:
                        type: array
                        items: {$ref: "#/components/schemas/Token"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
    put:
      tags: [auth]
      summary: Change a role or password (ends the user's logins)
      operationId: updateUser
      x-access: admin
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              minProperties: 1
              properties:
                role: {$ref: "#/components/schemas/Role"}
                password: {type: string}
            example: {role: operator}
      responses:
        "200":
          description: The user.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/User"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
    delete:
      tags: [auth]
      summary: Remove a user (not the last admin)
      operationId: removeUser
      x-access: admin
      responses:
        "204": {description: Removed; their tokens are revoked.}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /api/v1/status:
    get:
      tags: [robot]
      summary: The robot now (telemetry, 20 Hz on the WebSocket)
      operationId: getStatus
      x-access: viewer
      responses:
        "200":
          description: Mode, pose in map, WGS84, twist, motors, battery, lift, sampling, localization, GNSS, navigation, mission, storage, the server's figures.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Status"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/config:
    get:
      tags: [robot]
      summary: The configuration in effect (config/wetexplorer.yaml with its overrides) as JSON
      operationId: getConfig
      x-access: viewer
      responses:
        "200":
          description: The file it came from and its sections.
          content:
            application/json:
              schema:
                type: object
                required: [file, config]
                properties:
                  file: {type: string}
                  config:
                    type: object
                    required: [robot, server, database]
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/site:
    get:
      tags: [robot]
      summary: The robot's site in map metres (datum, rings, no-go zones, start pose, demo route)
      operationId: getSite
      x-access: viewer
      responses:
        "200":
          description: The site.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Site"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/zones:
    get:
      tags: [robot]
      summary: The no-go zones and the boundary as GeoJSON (RFC 7946, WGS84 through the site's datum)
      operationId: getZones
      x-access: viewer
      responses:
        "200":
          description: A FeatureCollection of Polygons, exterior rings closed and counterclockwise; properties name, kind and polygon_m (map metres).
          content:
            application/geo+json:
              schema: {$ref: "#/components/schemas/Zones"}
              example:
                type: FeatureCollection
                name: demo
                features:
                  - type: Feature
                    geometry: {type: Polygon, coordinates: [[[9.5810, 56.2295], [9.5811, 56.2295], [9.5811, 56.2296], [9.5810, 56.2295]]]}
                    properties: {name: pond, kind: pond, polygon_m: [[0.0, 0.0], [6.2, 0.0], [6.2, 11.1]]}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/costmap.png:
    get:
      tags: [robot]
      summary: The costmap as an 8-bit greyscale PNG, north up
      operationId: getCostmapPng
      x-access: viewer
      description: |
        One pixel per cell, the pixel the cell's cost (0 free ... 253
        inscribed, 254 lethal). The image's bottom-left pixel is cell (0, 0),
        whose lower-left corner is at the origin in map.
      responses:
        "200":
          description: The PNG.
          headers:
            X-Costmap-Resolution-M: {schema: {type: number}, description: "cell size [m]"}
            X-Costmap-Origin-X-M: {schema: {type: number}, description: "map x of the grid's corner [m]"}
            X-Costmap-Origin-Y-M: {schema: {type: number}, description: "map y of the grid's corner [m]"}
          content:
            image/png:
              schema: {type: string, contentMediaType: image/png}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/ws:
    get:
      tags: [robot]
      summary: The WebSocket (protocol v1, subprotocol wetexplorer.v1; docs/websocket.md)
      operationId: websocket
      x-access: viewer
      description: |
        Upgrade with `Sec-WebSocket-Protocol: wetexplorer.v1`; authenticated
        by the cookie, a Bearer header, or a first message
        `{"type": "auth", "token": T}`. A plain GET is 426.
      responses:
        "101": {description: Switching protocols.}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "426": {$ref: "#/components/responses/Problem"}
  /api/v1/robot/estop:
    post:
      tags: [robot]
      summary: Latch the emergency stop (motors zero, lift stopped); anyone, in every mode
      operationId: estop
      x-access: public
      security: []
      description: Public unless server.auth.estop_requires_login; exempt from the Origin check; never rate limited.
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses:
        "200": {$ref: "#/components/responses/CommandApplied"}
        "202": {$ref: "#/components/responses/CommandQueued"}
  /api/v1/robot/estop/release:
    post:
      tags: [robot]
      summary: Release the e-stop (the lift re-homes, the robot goes idle)
      operationId: releaseEstop
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/robot/demo:
    post:
      tags: [robot]
      summary: Drive or stop the site's demo route
      operationId: demo
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [enabled]
              properties:
                enabled: {type: boolean}
            example: {enabled: false}
      responses: *command_responses
  /api/v1/robot/sample:
    post:
      tags: [robot]
      summary: One closure at the ring under the chamber (nearest within reach, or the one named)
      operationId: sample
      x-access: operator
      requestBody:
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                ring: {type: string}
            example: {ring: R1}
      responses: *command_responses
  /api/v1/robot/navigate:
    post:
      tags: [robot]
      summary: Drive to a ring (its staging pose, then the chamber over it) or to a pose in map
      operationId: navigate
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Goal"}
            example: {ring: R2, align: true}
      responses: *command_responses
  /api/v1/robot/navigate/cancel:
    post:
      tags: [robot]
      summary: Stop navigating (motors zero)
      operationId: cancelNavigation
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/robot/navigation/path:
    get:
      tags: [robot]
      summary: The path the navigator follows
      operationId: getNavigationPath
      x-access: viewer
      responses:
        "200":
          description: "`seq` is telemetry's navigation.path_seq."
          content:
            application/json:
              schema:
                type: object
                required: [seq, path, path_format]
                properties:
                  seq: {type: integer, minimum: 0}
                  path: {$ref: "#/components/schemas/Path"}
                  path_format: {const: "[x_m, y_m, yaw_rad, reverse]"}
              example: {seq: 3, path: [[1.0, 2.0, 0.0, false], [1.1, 2.0, 0.0, false]], path_format: "[x_m, y_m, yaw_rad, reverse]"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/robot/lift/home:
    post:
      tags: [robot]
      summary: Lift maintenance - re-home and lock (the robot idle, standing, no mission)
      operationId: liftHome
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/robot/lift/lower:
    post:
      tags: [robot]
      summary: Lift maintenance - lower the chamber to the ground (the tracks wait until it is up)
      operationId: liftLower
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/robot/lift/raise:
    post:
      tags: [robot]
      summary: Lift maintenance - raise the chamber and lock it
      operationId: liftRaise
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/plan:
    post:
      tags: [robot]
      summary: A plan preview (nothing moves) from the estimate to a ring's staging pose or a pose, on the robot's planning worker
      operationId: planPreview
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                ring: {type: string}
                goal: {$ref: "#/components/schemas/Pose"}
            example: {ring: R1}
      responses:
        "200":
          description: The smoothed path.
          content:
            application/json:
              schema:
                type: object
                required: [status, path, length_m, cost]
                properties:
                  status: {type: string}
                  message: {type: string}
                  path: {$ref: "#/components/schemas/Path"}
                  length_m: {type: number}
                  cost: {type: number}
                  min_clearance_m: {type: number}
                  direction_changes: {type: integer}
                  iterations: {type: integer}
                  goal: {$ref: "#/components/schemas/Pose"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "422": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}
  /api/v1/rings/teach:
    post:
      tags: [missions]
      summary: Teach mode - record the ring under the chamber (RTK fixed only)
      operationId: teachRing
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [name]
              properties:
                name: {type: string, minLength: 1, maxLength: 64}
                collar_height_m: {type: number, minimum: 0, maximum: 0.5}
                inner_diameter_m: {type: number, exclusiveMinimum: 0, maximum: 1}
            example: {name: R7, collar_height_m: 0.05, inner_diameter_m: 0.2}
      responses: *command_responses
  /api/v1/sites:
    get:
      tags: [sites]
      summary: Every stored site; `robot` marks the one the robot works on
      operationId: listSites
      x-access: viewer
      responses:
        "200":
          description: The sites.
          content:
            application/json:
              schema:
                type: object
                required: [sites]
                properties:
                  sites: {type: array, items: {$ref: "#/components/schemas/SiteSummary"}}
        "401": {$ref: "#/components/responses/Unauthorized"}
    post:
      tags: [sites]
      summary: A new site, with no rings or zones yet
      operationId: createSite
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema:
              allOf:
                - {$ref: "#/components/schemas/SiteBody"}
                - {required: [name, datum]}
            example: {name: fen-2, datum: {lat_deg: 55.7, lon_deg: 12.4, alt_m: 3.0}, time_zone: Europe/Copenhagen}
      responses:
        "201":
          description: The site.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredSite"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Conflict"}
  /api/v1/sites/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      tags: [sites]
      summary: One site with its rings (map metres and WGS-84) and no-go zones (GeoJSON); the robot's as the robot has it now
      operationId: getStoredSite
      x-access: viewer
      responses:
        "200":
          description: The site.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredSite"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
    put:
      tags: [sites]
      summary: A site's datum and time zone (409 for the robot's site, whose datum frames every ring and pose)
      operationId: updateSite
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/SiteUpdate"}
            example: {time_zone: Europe/Copenhagen}
      responses:
        "200":
          description: The site.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredSite"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
    delete:
      tags: [sites]
      summary: Delete a site with its rings and zones (409 for the robot's, or while missions or measurements refer to it)
      operationId: deleteSite
      x-access: operator
      responses:
        "200":
          description: Deleted.
          content:
            application/json:
              schema:
                type: object
                required: [deleted]
                properties:
                  deleted: {type: integer}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /api/v1/sites/{id}/zones:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      tags: [sites]
      summary: A site's no-go zones and boundary as GeoJSON
      operationId: getSiteZones
      x-access: viewer
      responses:
        "200":
          description: A FeatureCollection, as GET /api/v1/zones gives the robot's.
          content:
            application/geo+json:
              schema: {$ref: "#/components/schemas/Zones"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
    put:
      tags: [sites]
      summary: Replace every no-go zone (and the boundary); on the robot's site a robot command that rebuilds the costmap
      operationId: replaceSiteZones
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/ZonesBody"}
            example:
              type: FeatureCollection
              features:
                - type: Feature
                  properties: {name: peat cutting, kind: pond}
                  geometry: {type: Polygon, coordinates: [[[9.58113, 56.22955], [9.58116, 56.22955], [9.58116, 56.22957], [9.58113, 56.22957], [9.58113, 56.22955]]]}
      responses: &site_edit_responses
        "200": {$ref: "#/components/responses/SiteEdited"}
        "202": {$ref: "#/components/responses/CommandQueued"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/CommandRefused"}
  /api/v1/sites/{id}/rings/{name}:
    parameters:
      - $ref: "#/components/parameters/Id"
      - {name: name, in: path, required: true, description: "the ring's name, %-escaped", schema: {type: string, minLength: 1, maxLength: 64}, example: R7}
    put:
      tags: [sites]
      summary: Add the ring or move it; on the robot's site a robot command (refused while a mission drives or the robot navigates)
      operationId: putRing
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/RingBody"}
            example: {x_m: 6.5, y_m: 6.5, collar_height_m: 0.05, inner_diameter_m: 0.2}
      responses: *site_edit_responses
    delete:
      tags: [sites]
      summary: Retire the ring (its visits and samples keep it)
      operationId: retireRing
      x-access: operator
      responses: *site_edit_responses
  /api/v1/missions/run:
    post:
      tags: [missions]
      summary: Run a mission on the robot's site now (not stored)
      operationId: runMission
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/MissionBody"}
            example: {rings: [R1, R2], closure_s: 120, retries_per_ring: 1, on_ring_failure: skip}
      responses: *command_responses
  /api/v1/missions/pause:
    post:
      tags: [missions]
      summary: Pause (at once while driving, after the closure while sampling)
      operationId: pauseMission
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/missions/resume:
    post:
      tags: [missions]
      summary: Go on with the same ring
      operationId: resumeMission
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/missions/abort:
    post:
      tags: [missions]
      summary: End the mission (chamber raised, every sample kept)
      operationId: abortMission
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/missions:
    get:
      tags: [missions]
      summary: Stored missions
      operationId: listMissions
      x-access: viewer
      responses:
        "200":
          description: Every stored mission.
          content:
            application/json:
              schema:
                type: object
                required: [missions]
                properties:
                  missions:
                    type: array
                    items: {$ref: "#/components/schemas/StoredMission"}
        "401": {$ref: "#/components/responses/Unauthorized"}
    post:
      tags: [missions]
      summary: Store a mission
      operationId: createMission
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema:
              allOf:
                - {$ref: "#/components/schemas/MissionBody"}
                - {required: [name]}
            example: {name: night round, rings: [R1, R2, R3], optimise_order: true, closure_s: 300}
      responses:
        "201":
          description: The stored mission.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredMission"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /api/v1/missions/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      tags: [missions]
      summary: One stored mission
      operationId: getMission
      x-access: viewer
      responses:
        "200":
          description: The mission.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredMission"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
    put:
      tags: [missions]
      summary: Replace a stored mission
      operationId: replaceMission
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema:
              allOf:
                - {$ref: "#/components/schemas/MissionBody"}
                - {required: [name]}
            example: {name: night round, rings: [R2, R1], closure_s: 240}
      responses:
        "200":
          description: The mission.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredMission"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
    delete:
      tags: [missions]
      summary: Delete a stored mission (409 while runs or schedules refer to it)
      operationId: deleteMission
      x-access: operator
      responses:
        "200":
          description: Deleted.
          content:
            application/json:
              schema:
                type: object
                required: [deleted]
                properties:
                  deleted: {type: integer}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /api/v1/missions/{id}/run:
    parameters:
      - $ref: "#/components/parameters/Id"
    post:
      tags: [missions]
      summary: Run a stored mission now
      operationId: runStoredMission
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses: *command_responses
  /api/v1/schedules:
    get:
      tags: [schedules]
      summary: Schedules, each with its next three runs (UTC and local)
      operationId: listSchedules
      x-access: viewer
      responses:
        "200":
          description: Every schedule.
          content:
            application/json:
              schema:
                type: object
                required: [schedules]
                properties:
                  schedules:
                    type: array
                    items: {$ref: "#/components/schemas/Schedule"}
        "401": {$ref: "#/components/responses/Unauthorized"}
    post:
      tags: [schedules]
      summary: Add a schedule
      operationId: createSchedule
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/ScheduleBody"}
            example: {name: nightly, mission_id: 1, kind: cron, cron: "30 2 * * *", window: {start: "22:00", end: "05:00"}, catch_up: skip}
      responses:
        "201":
          description: The schedule.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Schedule"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /api/v1/schedules/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      tags: [schedules]
      summary: One schedule
      operationId: getSchedule
      x-access: viewer
      responses:
        "200":
          description: The schedule.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Schedule"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
    put:
      tags: [schedules]
      summary: Replace a schedule's rule (nothing before now is owed)
      operationId: replaceSchedule
      x-access: operator
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/ScheduleBody"}
            example: {name: every six hours, mission_id: 1, kind: interval, anchor: "2026-06-01T22:00", every_s: 21600}
      responses:
        "200":
          description: The schedule.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Schedule"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
    delete:
      tags: [schedules]
      summary: Delete a schedule
      operationId: deleteSchedule
      x-access: operator
      responses:
        "200":
          description: Deleted.
          content:
            application/json:
              schema:
                type: object
                required: [deleted]
                properties:
                  deleted: {type: integer}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
  /api/v1/schedules/{id}/enable:
    parameters:
      - $ref: "#/components/parameters/Id"
    post:
      tags: [schedules]
      summary: Enable (nothing from while it was off is owed)
      operationId: enableSchedule
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses:
        "200":
          description: The schedule.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Schedule"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
  /api/v1/schedules/{id}/disable:
    parameters:
      - $ref: "#/components/parameters/Id"
    post:
      tags: [schedules]
      summary: Disable
      operationId: disableSchedule
      x-access: operator
      requestBody: {$ref: "#/components/requestBodies/None"}
      responses:
        "200":
          description: The schedule.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Schedule"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
  /api/v1/schedules/{id}/next:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      tags: [schedules]
      summary: The next runs, UTC and local to the site
      operationId: nextRuns
      x-access: viewer
      parameters:
        - {name: count, in: query, schema: {type: integer, minimum: 1, maximum: 100, default: 10}}
      responses:
        "200":
          description: The next runs.
          content:
            application/json:
              schema:
                type: object
                required: [schedule, enabled, time_zone, next]
                properties:
                  schedule: {type: integer}
                  enabled: {type: boolean}
                  time_zone: {type: string}
                  next:
                    type: array
                    items: {$ref: "#/components/schemas/Occurrence"}
              example:
                schedule: 1
                enabled: true
                time_zone: Europe/Copenhagen
                next: [{utc: "2026-12-23T01:30:00Z", local: "2026-12-23T02:30:00+01:00"}]
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /api/v1/schedules/{id}/firings:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      tags: [schedules]
      summary: What became of each occurrence, newest first
      operationId: firings
      x-access: viewer
      parameters:
        - {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 1000}}
      responses:
        "200":
          description: Firings.
          content:
            application/json:
              schema:
                type: object
                required: [schedule, firings]
                properties:
                  schedule: {type: integer}
                  firings:
                    type: array
                    items:
                      type: object
                      required: [outcome]
                      properties:
                        due_utc: {type: string}
                        outcome: {type: string}
                        missed: {type: integer}
                        run_key: {type: [string, "null"]}
                        message: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /api/v1/runs:
    get:
      tags: [history]
      summary: Stored runs, a page at a time
      operationId: listRuns
      x-access: viewer
      parameters: [{$ref: "#/components/parameters/Site"}, {$ref: "#/components/parameters/Ring"}, {$ref: "#/components/parameters/Run"}, {$ref: "#/components/parameters/From"}, {$ref: "#/components/parameters/To"}, {$ref: "#/components/parameters/After"}, {$ref: "#/components/parameters/Limit"}]
      responses:
        "200":
          description: A page of runs.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Page"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/runs/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      tags: [history]
      summary: One run with its visits, each with its fluxes
      operationId: getRun
      x-access: viewer
      responses:
        "200":
          description: The run.
          content:
            application/json:
              schema:
                type: object
                required: [id, run_key, status, visits]
                properties:
                  id: {type: integer}
                  run_key: {type: string}
                  status: {type: string}
                  visits: {type: [array, integer]}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /api/v1/fluxes:
    get:
      tags: [history]
      summary: Flux rows (linear and exponential models, every diagnostic), a page at a time
      operationId: listFluxes
      x-access: viewer
      parameters: [{$ref: "#/components/parameters/Site"}, {$ref: "#/components/parameters/Ring"}, {$ref: "#/components/parameters/Run"}, {$ref: "#/components/parameters/From"}, {$ref: "#/components/parameters/To"}, {$ref: "#/components/parameters/After"}, {$ref: "#/components/parameters/Limit"}]
      responses:
        "200":
          description: A page of fluxes.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Page"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/samples:
    get:
      tags: [history]
      summary: Gas samples (the analyzers' records), a page at a time
      operationId: listSamples
      x-access: viewer
      parameters: [{$ref: "#/components/parameters/Site"}, {$ref: "#/components/parameters/Ring"}, {$ref: "#/components/parameters/Run"}, {$ref: "#/components/parameters/From"}, {$ref: "#/components/parameters/To"}, {$ref: "#/components/parameters/After"}, {$ref: "#/components/parameters/Limit"}]
      responses:
        "200":
          description: A page of samples.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Page"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/poses:
    get:
      tags: [history]
      summary: The stored trail (pose log, 5 Hz)
      operationId: listPoses
      x-access: viewer
      parameters: [{$ref: "#/components/parameters/After"}, {$ref: "#/components/parameters/Limit"}, {$ref: "#/components/parameters/From"}, {$ref: "#/components/parameters/To"}]
      responses:
        "200":
          description: A page of poses.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Page"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/events:
    get:
      tags: [history]
      summary: Stored events after a sequence number (a WebSocket client resumes here after close 4001)
      operationId: listEvents
      x-access: viewer
      parameters:
        - {name: since, in: query, description: the last sequence number seen, schema: {type: integer, minimum: 0}}
        - {$ref: "#/components/parameters/Limit"}
        - {$ref: "#/components/parameters/From"}
        - {$ref: "#/components/parameters/To"}
      responses:
        "200":
          description: A page of events, oldest first.
          content:
            application/json:
              schema:
                allOf:
                  - {$ref: "#/components/schemas/Page"}
                  - properties:
                      rows:
                        items: {$ref: "#/components/schemas/StoredEvent"}
              example:
                rows: [{seq: 41, t_s: 12.5, wall_utc_s: 1797916503.66, level: warning, kind: sampling, message: "sampling refused: the robot is moving"}]
                next_after: 41
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/v1/exports/{format}:
    parameters:
      - name: format
        in: path
        required: true
        schema: {enum: [csv, fluxes-csv, geojson, json]}
        example: csv
    get:
      tags: [history]
      summary: A download of `wetexplorer export`'s file (streamed from disk)
      operationId: export
      x-access: viewer
      parameters: [{$ref: "#/components/parameters/Site"}, {$ref: "#/components/parameters/Ring"}, {$ref: "#/components/parameters/Run"}, {$ref: "#/components/parameters/From"}, {$ref: "#/components/parameters/To"}]
      responses:
        "200":
          description: "The file, sent with `Content-Disposition: attachment`."
          headers:
            Content-Disposition: {schema: {type: string}}
            X-Export-Rows: {schema: {type: integer}}
          content:
            text/csv: {schema: {type: string}}
            application/geo+json: {schema: {type: object}}
            application/json: {schema: {type: object}}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
components:
  securitySchemes:
    bearer: {type: http, scheme: bearer, description: "a script token (wetexplorer token create) or the token of a login with \"bearer\": true"}
    session: {type: apiKey, in: cookie, name: wetexplorer_session}
  parameters:
    Id: {name: id, in: path, required: true, schema: {type: integer, minimum: 1}, example: 1}
    Site: {name: site, in: query, schema: {type: string}}
    Ring: {name: ring, in: query, schema: {type: string}}
    Run: {name: run, in: query, description: a run's key, schema: {type: string}}
    From: {name: from, in: query, description: ISO 8601 instant, schema: {type: string}}
    To: {name: to, in: query, description: ISO 8601 instant, schema: {type: string}}
    After: {name: after, in: query, description: the page's next_after, schema: {type: integer, minimum: 0}}
    Limit: {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 1000, default: 100}}
  requestBodies:
    None:
      description: No body, or {}.
      content:
        application/json:
          schema: {type: object, additionalProperties: false, maxProperties: 0}
          example: {}
  responses:
    Problem:
      description: A problem (RFC 9457).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    BadRequest:
      description: The request is malformed; `field` names the member at fault.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
          example: {type: about:blank, title: Bad Request, status: 400, detail: "unknown member 'closure'", field: closure}
    Unauthorized:
      description: No live login (WWW-Authenticate - Bearer).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Forbidden:
      description: The caller's role is too low, or a foreign Origin.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    NotFound:
      description: No such thing.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Conflict:
      description: Refused in the present state, with the reason.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    TooManyRequests:
      description: Login throttled; Retry-After says when to try again.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    CommandApplied:
      description: The robot loop applied the command (its effect has begun).
      content:
        application/json:
          schema: {$ref: "#/components/schemas/CommandOutcome"}
          example: {id: 12, outcome: accepted, accepted: true, message: applied, sim_time_s: 144.04}
    SiteEdited:
      description: The robot applied the edit (`outcome` accepted, with the command's `id`), or, for another site, it is stored.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/SiteEdit"}
          example: {id: 14, outcome: accepted, accepted: true, message: applied, sim_time_s: 52.1, site: 1, ring: {name: R7, x_m: 6.5, y_m: 6.5, lat_deg: 56.22956, lon_deg: 9.58111, collar_height_m: 0.05, inner_diameter_m: 0.2, tilt_rad: 0.0}}
    CommandQueued:
      description: Queued; the loop did not answer in time. The outcome follows on the WebSocket's events channel under the id.
      content:
        application/json:
          schema:
            type: object
            required: [id, outcome]
            properties:
              id: {type: integer, minimum: 1}
              outcome: {const: queued}
              accepted: {const: true}
              message: {type: string}
    CommandRefused:
      description: The robot refused the command; `command_id` is its id when the loop refused it.
      content:
        application/problem+json:
          schema:
            allOf:
              - {$ref: "#/components/schemas/Problem"}
              - properties:
                  command_id: {type: integer, minimum: 1}
                  outcome: {const: refused}
          example: {type: about:blank, title: Conflict, status: 409, detail: "sampling refused: the robot is moving", command_id: 12, outcome: refused}
  schemas:
    Role: {enum: [viewer, operator, admin]}
    Problem:
      type: object
      required: [type, title, status, detail]
      properties:
        type: {type: string}
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string}
        field: {type: string, description: the request member at fault}
        error: {type: string, description: the detail again (the first API version's clients)}
    CommandOutcome:
      type: object
      required: [id, outcome, accepted, message]
      properties:
        id: {type: integer, minimum: 1}
        outcome: {enum: [accepted, refused]}
        accepted: {type: boolean}
        message: {type: string}
        sim_time_s: {type: number}
        goal: {type: object, description: navigate's goal as understood}
    LoginReply:
      type: object
      required: [user, role, expires_utc]
      properties:
        user: {type: string}
        role: {$ref: "#/components/schemas/Role"}
        expires_utc: {type: string}
        token: {type: string, description: only with "bearer"}
    Token:
      type: object
      required: [id, user, kind, label, created_utc, expires_utc, revoked]
      properties:
        id: {type: integer}
        user: {type: string}
        kind: {enum: [session, script]}
        label: {type: string}
        created_utc: {type: string}
        expires_utc: {type: string}
        last_used_utc: {type: [string, "null"]}
        revoked: {type: boolean}
        current: {type: boolean, description: the token of this request}
    User:
      type: object
      required: [name, role, created_utc]
      properties:
        name: {type: string}
        role: {$ref: "#/components/schemas/Role"}
        created_utc: {type: string}
    Pose:
      type: object
      additionalProperties: false
      required: [x_m, y_m]
      properties:
        x_m: {type: number}
        y_m: {type: number}
        yaw_rad: {type: number}
    Goal:
      type: object
      additionalProperties: false
      properties:
        ring: {type: string}
        goal: {$ref: "#/components/schemas/Pose"}
        align: {type: boolean, description: "a ring: false stops at its staging pose"}
      oneOf:
        - {required: [ring]}
        - {required: [goal]}
    Path:
      type: array
      items:
        type: array
        prefixItems: [{type: number}, {type: number}, {type: number}, {type: boolean}]
        minItems: 4
        maxItems: 4
    Datum:
      type: object
      additionalProperties: false
      required: [lat_deg, lon_deg]
      properties:
        lat_deg: {type: number, minimum: -90, maximum: 90}
        lon_deg: {type: number, minimum: -180, maximum: 180}
        alt_m: {type: number, minimum: -500, maximum: 9000}
    SiteBody:
      type: object
      additionalProperties: false
      properties:
        name: {type: string, minLength: 1, maxLength: 64}
        datum: {$ref: "#/components/schemas/Datum"}
        time_zone: {type: string, description: an IANA time zone}
    SiteUpdate:
      type: object
      additionalProperties: false
      properties:
        datum: {$ref: "#/components/schemas/Datum"}
        time_zone: {type: string, description: an IANA time zone}
    SiteSummary:
      type: object
      required: [id, name, robot, datum, time_zone, rings, zones, updated_utc]
      properties:
        id: {type: integer, minimum: 1}
        name: {type: string}
        robot: {type: boolean, description: the site the robot works on}
        datum: {$ref: "#/components/schemas/Datum"}
        time_zone: {type: string}
        rings: {type: integer, minimum: 0}
        zones: {type: integer, minimum: 0}
        updated_utc: {type: string}
    SiteRing:
      type: object
      required: [name, x_m, y_m, lat_deg, lon_deg, collar_height_m, inner_diameter_m, tilt_rad]
      properties:
        name: {type: string}
        x_m: {type: number}
        y_m: {type: number}
        lat_deg: {type: number}
        lon_deg: {type: number}
        collar_height_m: {type: number}
        inner_diameter_m: {type: number}
        tilt_rad: {type: number}
    StoredSite:
      type: object
      required: [id, name, robot, datum, time_zone, rings, zones, updated_utc]
      properties:
        id: {type: integer, minimum: 1}
        name: {type: string}
        robot: {type: boolean}
        datum: {$ref: "#/components/schemas/Datum"}
        time_zone: {type: string}
        rings: {type: array, items: {$ref: "#/components/schemas/SiteRing"}}
        zones: {$ref: "#/components/schemas/Zones"}
        updated_utc: {type: string}
    RingBody:
      type: object
      additionalProperties: false
      description: Where the ring is, by map metres or by WGS-84 through the site's datum (one of the two), and its collar.
      properties:
        x_m: {type: number}
        y_m: {type: number}
        lat_deg: {type: number, minimum: -90, maximum: 90}
        lon_deg: {type: number, minimum: -180, maximum: 180}
        collar_height_m: {type: number, minimum: 0, exclusiveMaximum: 0.5}
        inner_diameter_m: {type: number, exclusiveMinimum: 0.05, exclusiveMaximum: 1}
        tilt_rad: {type: number}
      oneOf:
        - {required: [x_m, y_m]}
        - {required: [lat_deg, lon_deg]}
    SiteEdit:
      type: object
      required: [outcome, site]
      properties:
        outcome: {enum: [accepted, stored]}
        id: {type: integer, minimum: 1, description: the robot command's (the robot's site)}
        accepted: {type: boolean}
        message: {type: string}
        sim_time_s: {type: number}
        site: {type: integer, minimum: 1}
        ring: {$ref: "#/components/schemas/SiteRing"}
        retired: {type: string, description: the retired ring's name}
        zones: {type: integer, minimum: 0, description: how many zones the site has now}
    Zones:
      type: object
      required: [type, features]
      properties:
        type: {const: FeatureCollection}
        name: {type: string}
        features:
          type: array
          items:
            type: object
            required: [type, geometry, properties]
            properties:
              type: {const: Feature}
              geometry:
                type: object
                required: [type, coordinates]
                properties:
                  type: {const: Polygon}
                  coordinates:
                    type: array
                    minItems: 1
                    items:
                      type: array
                      minItems: 4
                      items: {type: array, minItems: 2, maxItems: 2, items: {type: number}}
              properties:
                type: object
                required: [name, kind, polygon_m]
                properties:
                  name: {type: string}
                  kind: {enum: [vegetation, pond, collar, boundary, other]}
                  polygon_m: {type: array, items: {type: array, items: {type: number}}}
    ZonesBody:
      type: object
      additionalProperties: false
      required: [type, features]
      description: What GET gives is accepted back (polygon_m is ignored; the coordinates count). One exterior ring per zone, closed, [lon, lat] or [lon, lat, alt].
      properties:
        type: {const: FeatureCollection}
        name: {type: string}
        bbox: {type: array}
        features:
          type: array
          maxItems: 256
          items:
            type: object
            additionalProperties: false
            required: [type, geometry]
            properties:
              type: {const: Feature}
              id: {}
              bbox: {type: array}
              geometry:
                type: object
                required: [type, coordinates]
                properties:
                  type: {const: Polygon}
                  coordinates:
                    type: array
                    minItems: 1
                    maxItems: 1
                    items:
                      type: array
                      minItems: 4
                      items: {type: array, minItems: 2, maxItems: 3, items: {type: number}}
              properties:
                type: object
                additionalProperties: false
                properties:
                  name: {type: string, minLength: 1}
                  kind: {enum: [vegetation, pond, collar, boundary, other]}
                  polygon_m: {type: array}
    Site:
      type: object
      required: [name, time_zone, datum, start_pose, rings, no_go_zones, demo_route_m]
      properties:
        name: {type: string}
        time_zone: {type: string}
        datum:
          type: object
          required: [lat_deg, lon_deg, alt_m]
          properties:
            lat_deg: {type: number}
            lon_deg: {type: number}
            alt_m: {type: number}
        start_pose: {$ref: "#/components/schemas/Pose"}
        rings:
          type: array
          items:
            type: object
            required: [name, x_m, y_m, inner_diameter_m, collar_height_m]
            properties:
              name: {type: string}
              x_m: {type: number}
              y_m: {type: number}
              inner_diameter_m: {type: number}
              collar_height_m: {type: number}
        no_go_zones:
          type: array
          items:
            type: object
            required: [name, kind, polygon_m]
            properties:
              name: {type: string}
              kind: {enum: [vegetation, pond, collar, boundary, other]}
              polygon_m:
                type: array
                items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        demo_route_m:
          type: array
          items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
    Status:
      type: object
      required: [mode, robot_mode, sim_time_s, pose, twist, motors, lift, navigation, mission, storage, version, site, uptime_s]
      properties:
        mode: {enum: [sim, real]}
        robot_mode: {enum: [idle, demo, teleop, sampling, navigating, mission, estop, fault]}
        sim_time_s: {type: number}
        seq: {type: integer}
        pose:
          type: object
          required: [x_m, y_m, z_m, yaw_rad]
          properties:
            x_m: {type: number}
            y_m: {type: number}
            z_m: {type: number}
            yaw_rad: {type: number}
        twist:
          type: object
          required: [vx_mps, wz_rps]
          properties:
            vx_mps: {type: number}
            wz_rps: {type: number}
        motors: {type: object}
        lift:
          type: object
          required: [state]
          properties:
            state: {enum: [unknown, homing, home_locked, lowering, contact, sealed, raising, fault]}
            position_mm: {type: number}
        navigation: {type: object}
        mission: {type: object}
        storage: {type: object}
        version: {type: string}
        site: {type: string}
        uptime_s: {type: number}
        websocket_clients: {type: integer}
    MissionBody:
      type: object
      additionalProperties: false
      required: [rings]
      properties:
        name: {type: string, minLength: 1, maxLength: 64}
        rings: {type: array, items: {type: string}, minItems: 1}
        closure_s: {type: number, exclusiveMinimum: 0, description: "default: the config's sampling.closure_s"}
        dead_band_s: {type: number, minimum: 0}
        retries_per_ring: {type: integer, minimum: 0, maximum: 10}
        on_ring_failure: {enum: [skip, abort]}
        return_to_start: {type: boolean}
        optimise_order: {type: boolean}
    StoredMission:
      type: object
      required: [id, name, site, rings, closure_s, dead_band_s, retries_per_ring, on_ring_failure, return_to_start, optimise_order, created_utc]
      properties:
        id: {type: integer}
        name: {type: string}
        site: {type: string}
        rings: {type: array, items: {type: string}}
        closure_s: {type: number}
        dead_band_s: {type: number}
        retries_per_ring: {type: integer}
        on_ring_failure: {enum: [skip, abort]}
        return_to_start: {type: boolean}
        optimise_order: {type: boolean}
        created_utc: {type: string}
        updated_utc: {type: [string, "null"]}
    ScheduleBody:
      type: object
      additionalProperties: false
      required: [name, mission_id, kind]
      properties:
        name: {type: string, minLength: 1}
        mission_id: {type: integer, minimum: 1}
        kind: {enum: [interval, cron]}
        anchor: {type: string, description: "interval: local to the site (2026-06-01T22:00) or an instant (...Z, ...+02:00)"}
        every_s: {type: number, exclusiveMinimum: 0}
        cron: {type: string, description: "cron: five fields, e.g. 30 2 * * *"}
        window:
          type: object
          additionalProperties: false
          required: [start, end]
          properties:
            start: {type: string, description: HH:MM local}
            end: {type: string, description: HH:MM local}
        catch_up: {enum: [skip, run_once]}
        late_grace_s: {type: number, minimum: 0}
        end: {type: string}
        enabled: {type: boolean}
    Occurrence:
      type: object
      required: [utc, local]
      properties:
        utc: {type: string}
        local: {type: string}
    Schedule:
      type: object
      required: [id, name, kind, mission_id, mission, site, time_zone, enabled, catch_up, next_runs]
      properties:
        id: {type: integer}
        name: {type: string}
        kind: {enum: [interval, cron]}
        mission_id: {type: integer}
        mission: {type: string}
        site: {type: string}
        time_zone: {type: string}
        enabled: {type: boolean}
        catch_up: {enum: [skip, run_once]}
        late_grace_s: {type: number}
        cron: {type: [string, "null"]}
        anchor: {type: [string, "null"]}
        every_s: {type: [number, "null"]}
        window: {type: [object, "null"]}
        end: {type: [string, "null"]}
        last_due_utc: {type: [string, "null"]}
        next_runs:
          type: array
          items: {$ref: "#/components/schemas/Occurrence"}
    Page:
      type: object
      required: [rows, next_after]
      properties:
        rows: {type: array, items: {type: object}}
        next_after: {type: [integer, "null"], description: "pass as ?after= for the next page; null: the last page"}
    StoredEvent:
      type: object
      required: [seq, t_s, wall_utc_s, level, kind, message]
      properties:
        seq: {type: integer, minimum: 1}
        t_s: {type: number}
        wall_utc_s: {type: number}
        level: {enum: [info, warning, error]}
        kind: {type: string}
        message: {type: string}
