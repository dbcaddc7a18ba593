// Shapes of the server's JSON (server/api/json_codec.cpp). Map frame: ENU metres
// at the site datum, x east, y north; angles in radians.

export type Point = [number, number];

export interface Ring {
  name: string;
  x_m: number;
  y_m: number;
  inner_diameter_m: number;
  collar_height_m: number;
}

export interface NoGoZone {
  name: string;
  kind: "vegetation" | "pond" | "collar" | "boundary" | "other";
  polygon_m: Point[];
}

export interface Site {
  name: string;
  datum: { lat_deg: number; lon_deg: number; alt_m: number };
  start_pose: { x_m: number; y_m: number; yaw_rad: number };
  rings: Ring[];
  no_go_zones: NoGoZone[];
  demo_route_m: Point[];
}

export interface Telemetry {
  type: "telemetry";
  seq: number;
  mode: "sim" | "real";
  robot_mode: "idle" | "demo" | "teleop" | "estop" | "sampling" | "navigating";
  sim_time_s: number;
  pose: { x_m: number; y_m: number; z_m: number; roll_rad: number; pitch_rad: number; yaw_rad: number };
  wgs84: { lat_deg: number; lon_deg: number; alt_m: number };
  twist: { vx_mps: number; wz_rps: number };
  battery: { voltage_v: number; current_a: number; state_of_charge: number };
  odometry_distance_m: number;
  loop_overruns: number;
  records_dropped: number;
  storage: {
    ok: boolean;
    error: string;
    queued: number;
    committed_seq: number;
    dropped: number;
    rows_per_s: number;
    last_commit_ms: number;
    max_commit_ms: number;
    refused: Record<string, number>;
    failed: Record<string, number>;
  };
  lift: { state: string; position_mm: number };
  sampling: { what: string; closure_elapsed_s: number };
  localization: { position_sigma_m: number; yaw_sigma_rad: number; gnss_ok: boolean };
  gnss: { fix_type: number; carr_soln: number; h_acc_m: number; heading_valid: boolean };
  perception: {
    detector: string;
    detected: boolean;
    ring: string;
    registered: boolean;
    survey_offset_m: number;
    overlap: number;
    age_s: number;
    frames: number;
  };
  navigation: Navigation;
  mission: Mission;
}

export interface MissionRing {
  ring: string;
  status: string;
  attempts: number;
  reached: boolean;
  sealed: boolean;
  targeting: string;
  placement_error_m: number | null;
  staging_time_s: number | null;
  fluxes: { co2: number | null; ch4: number | null; n2o: number | null };
  fault: string;
}

export interface Mission {
  state: string;
  run_key: string;
  name: string;
  message: string;
  current: number | null;
  elapsed_s: number;
  rings: MissionRing[];
}

export interface Navigation {
  phase: "idle" | "backing_out" | "planning" | "following" | "targeting" | "aligning";
  outcome: string;
  message: string;
  ring: string;
  goal: { x_m: number; y_m: number; yaw_rad: number } | null;
  distance_left_m: number;
  eta_s: number;
  tracking_error_m: number;
  tcp_error_m: number;
  staging_time_s: number;
  replans: number;
  path_seq: number;
  targeting: string;
  controller: string;
}

export interface NavigationPath {
  seq: number;
  path: [number, number, number, boolean][];
}

export interface RobotEvent {
  type: "event";
  sim_time_s: number;
  level: "info" | "warning" | "error";
  kind: string;
  message: string;
}

export interface Hello {
  type: "hello";
  version: string;
  site: string;
}

export type ServerMessage =
  | Telemetry
  | RobotEvent
  | Hello
  | { type: "pong" | "ack" | "auth_required" | "mission" | "gas" | "costmap" };

export interface PlanReply {
  status: string;
  message: string;
  search_ms: number;
  length_m?: number;
  min_clearance_m?: number;
  path?: [number, number, number, boolean][];
  error?: string;
}
