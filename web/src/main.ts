import "./style.css";
import { fetchSession, logIn, logOut, problemText, setUp, type Session } from "./auth";
import { MapView } from "./map_view";
import type { Mission, Navigation, NavigationPath, PlanReply, RobotEvent, ServerMessage, Site, Telemetry } from "./types";

const $ = <T extends HTMLElement = HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`missing #${id}`);
  return el as T;
};

const map = new MapView($<HTMLCanvasElement>("map"));
const link = $("link");
const STALE_MS = 2000;
let lastMessage = 0;

function setLink(state: "live" | "stale" | "offline"): void {
  link.textContent = state;
  link.className = `badge badge-${state === "live" ? "on" : state === "stale" ? "warn" : "off"}`;
}

function fmt(v: number, digits = 2): string {
  return Number.isFinite(v) ? v.toFixed(digits) : "-";
}

function showTelemetry(t: Telemetry): void {
  $("mode").textContent = `${t.robot_mode} (${t.mode})`;
  $("sim-time").textContent = `${fmt(t.sim_time_s, 1)} s`;
  const pose = $("pose");
  const yawDeg = (t.pose.yaw_rad * 180) / Math.PI;
  pose.textContent = `x ${fmt(t.pose.x_m)} m  y ${fmt(t.pose.y_m)} m  yaw ${fmt(yawDeg, 1)}°`;
  pose.dataset.x = String(t.pose.x_m);
  pose.dataset.y = String(t.pose.y_m);
  pose.dataset.yaw = String(t.pose.yaw_rad);
  pose.dataset.seq = String(t.seq);
  $("wgs84").textContent = `${fmt(t.wgs84.lat_deg, 7)}, ${fmt(t.wgs84.lon_deg, 7)}`;
  $("speed").textContent = `${fmt(t.twist.vx_mps)} m/s`;
  $("battery").textContent = `${fmt(t.battery.state_of_charge * 100, 0)} % · ${fmt(t.battery.voltage_v, 1)} V`;
  $("distance").textContent = `${fmt(t.odometry_distance_m, 1)} m`;
  $("overruns").textContent = String(t.loop_overruns);
  // The database: a fault holds science records in memory and pauses the pose log.
  const storage = $("storage");
  storage.dataset.ok = String(t.storage.ok);
  storage.textContent = t.storage.ok
    ? `ok · ${t.storage.queued} queued`
    : `NOT WRITING · ${t.storage.queued} held: ${t.storage.error}`;
  $("lift").textContent = `${t.lift.state} · ${fmt(t.lift.position_mm, 0)} mm`;
  $("lift").dataset.state = t.lift.state;
  // What the position UKF fuses: RTK fixed / float / none, and its 1-sigma.
  const rtk = ["no RTK", "RTK float", "RTK fixed"][t.gnss.carr_soln] ?? "no RTK";
  const fix = t.gnss.fix_type >= 3 ? rtk : "no fix";
  const loc = $("localization");
  loc.textContent = `${fix} · ±${fmt(t.localization.position_sigma_m * 100, 1)} cm`;
  loc.dataset.gnssOk = String(t.localization.gnss_ok);
  // The last collar the target camera registered (or its centroid fallback).
  const seen = $("perception");
  const p = t.perception;
  if (!p.detector) seen.textContent = "perception off";
  else if (p.age_s < 0 || !p.detected) seen.textContent = `none yet (${p.detector})`;
  else
    seen.textContent =
      `${p.ring || "unsurveyed collar"} · ${p.registered ? "registered" : "centroid fallback"}` +
      ` · ${fmt(p.survey_offset_m * 100, 1)} cm from survey · ${fmt(p.age_s, 0)} s ago`;
  seen.dataset.ring = p.detected ? p.ring : "";
  $("sampling").textContent = t.sampling.what ? `${t.sampling.what} · ${fmt(t.sampling.closure_elapsed_s, 0)} s` : "-";
  document.body.classList.toggle("estopped", t.robot_mode === "estop");
  if (t.navigation) showNavigation(t.navigation);
  if (t.mission) showMission(t.mission);
  map.setRobot(t);
}

// The mission under way (or the last one) and each ring's progress.
function showMission(m: Mission): void {
  const el = $("mission-status");
  el.dataset.state = m.state;
  el.textContent = m.state === "idle" ? "-" : `${m.state} · ${m.message} · ${fmt(m.elapsed_s / 60, 1)} min`;
  const items = m.rings.map((r, i) => {
    const li = document.createElement("li");
    li.dataset.status = r.status;
    const co2 = r.fluxes.co2 === null ? "" : ` · CO2 ${fmt(r.fluxes.co2, 2)}`;
    const place = r.placement_error_m === null ? "" : ` · ${fmt(r.placement_error_m * 1000, 1)} mm`;
    li.textContent = `${i === m.current ? "> " : ""}${r.ring}: ${r.status}${place}${co2}${r.fault ? ` (${r.fault})` : ""}`;
    return li;
  });
  $("mission-rings").replaceChildren(...items);
}

let followedSeq = 0;

// The navigator's state, and the path it follows when that changes.
function showNavigation(n: Navigation): void {
  const el = $("nav-status");
  el.dataset.phase = n.phase;
  el.dataset.outcome = n.outcome;
  const target = n.ring || "pose";
  if (n.phase === "idle") {
    el.textContent = n.outcome === "none" ? "-" : `last: ${target} ${n.outcome}${n.message ? ` (${n.message})` : ""}`;
  } else if (n.phase === "aligning") {
    el.textContent = `${target}: aligning the chamber · ${fmt(n.tcp_error_m * 1000, 1)} mm to go (${n.targeting})`;
  } else {
    el.textContent = `${target}: ${n.phase} · ${fmt(n.distance_left_m, 1)} m left · ETA ${fmt(n.eta_s, 0)} s` +
      (n.replans ? ` · ${n.replans} replans` : "");
  }
  if (n.path_seq !== followedSeq) {
    followedSeq = n.path_seq;
    void loadFollowedPath();
  }
}

async function loadFollowedPath(): Promise<void> {
  try {
    const res = await fetch("/api/v1/robot/navigation/path");
    if (!res.ok) return;
    const reply = (await res.json()) as NavigationPath;
    const points = Array.isArray(reply.path) ? reply.path.map(([x, y]) => [x, y] as [number, number]) : [];
    map.setFollowed(points);
    $("nav-status").dataset.pathPoints = String(points.length);
  } catch {
    // The next path_seq change retries.
  }
}

function showEvent(e: RobotEvent): void {
  const li = document.createElement("li");
  li.className = `ev-${e.level}`;
  li.textContent = `${fmt(e.sim_time_s, 1)} s · ${e.message}`;
  const list = $("events");
  list.prepend(li);
  while (list.children.length > 30) list.lastElementChild?.remove();
}

// A change request; a refusal shows as an event with the server's reason.
// Resolves to whether it was accepted.
async function send(method: string, path: string, body?: unknown): Promise<boolean> {
  try {
    const res = await fetch(path, {
      method,
      headers: body === undefined ? {} : { "Content-Type": "application/json" },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    if (res.status === 401 && path !== "/api/v1/robot/estop") {
      void showLogin();
      return false;
    }
    if (!res.ok) {
      showEvent({ type: "event", sim_time_s: NaN, level: "error", kind: "ui", message: await problemText(res) });
    }
    return res.ok;
  } catch (e) {
    showEvent({ type: "event", sim_time_s: NaN, level: "error", kind: "ui", message: `request failed: ${e}` });
    return false;
  }
}

async function post(path: string, body?: unknown): Promise<void> {
  await send("POST", path, body);
}

$("estop").addEventListener("click", () => void post("/api/v1/robot/estop"));
$("release").addEventListener("click", () => void post("/api/v1/robot/estop/release"));
$("sample").addEventListener("click", () => void post("/api/v1/robot/sample", {}));
$("demo-on").addEventListener("click", () => void post("/api/v1/robot/demo", { enabled: true }));
$("demo-off").addEventListener("click", () => void post("/api/v1/robot/demo", { enabled: false }));
for (const action of ["home", "lower", "raise"])
  $(`lift-${action}`).addEventListener("click", () => void post(`/api/v1/robot/lift/${action}`));

async function planToRing(): Promise<void> {
  const ring = $<HTMLSelectElement>("ring-select").value;
  const status = $("plan-status");
  status.textContent = `planning to ${ring}...`;
  try {
    const res = await fetch("/api/v1/plan", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ ring }),
    });
    const reply = (await res.json()) as PlanReply;
    status.dataset.status = reply.status ?? "error";
    if (res.ok && reply.path) {
      map.setPlan(reply.path.map(([x, y]) => [x, y]));
      status.textContent = `${ring}: ${fmt(reply.length_m ?? NaN)} m, clearance ${fmt(reply.min_clearance_m ?? NaN)} m, ` +
        `search ${fmt(reply.search_ms, 1)} ms`;
    } else {
      map.setPlan([]);
      status.textContent = `${ring}: ${reply.error ?? reply.message ?? reply.status}`;
    }
  } catch (e) {
    status.dataset.status = "error";
    status.textContent = `request failed: ${e}`;
  }
}

$("plan").addEventListener("click", () => void planToRing());
$("go").addEventListener("click", () => {
  const ring = $<HTMLSelectElement>("ring-select").value;
  map.setPlan([]);
  void post("/api/v1/robot/navigate", { ring });
});
$("cancel").addEventListener("click", () => void post("/api/v1/robot/navigate/cancel"));
$("mission-run").addEventListener("click", () => {
  const rings = Array.from($<HTMLSelectElement>("ring-select").options).map((o) => o.value);
  void post("/api/v1/missions/run", { rings });
});
$("mission-pause").addEventListener("click", () => void post("/api/v1/missions/pause"));
$("mission-resume").addEventListener("click", () => void post("/api/v1/missions/resume"));
$("mission-abort").addEventListener("click", () => void post("/api/v1/missions/abort"));

// The robot's own site's id in the store (the site routes take it).
async function robotSiteId(): Promise<number | null> {
  try {
    const res = await fetch("/api/v1/sites");
    if (!res.ok) return null;
    const reply = (await res.json()) as { sites?: { id: number; robot: boolean }[] };
    return reply.sites?.find((s) => s.robot)?.id ?? null;
  } catch {
    return null;
  }
}

// Put (add or move) or retire a ring of the robot's site; the robot
// refuses while a mission drives or it navigates, with the reason.
async function editRing(retire: boolean): Promise<void> {
  const status = $("ring-edit-status");
  const name = $<HTMLInputElement>("ring-name").value.trim();
  const x = Number($<HTMLInputElement>("ring-x").value);
  const y = Number($<HTMLInputElement>("ring-y").value);
  status.dataset.result = "";
  if (!name) {
    status.textContent = "give the ring's name";
    return;
  }
  if (!retire && ($<HTMLInputElement>("ring-x").value === "" || !Number.isFinite(x) ||
                  $<HTMLInputElement>("ring-y").value === "" || !Number.isFinite(y))) {
    status.textContent = "give x and y in metres";
    return;
  }
  const id = await robotSiteId();
  if (id === null) {
    status.textContent = "the robot's site is not in the store";
    return;
  }
  const path = `/api/v1/sites/${id}/rings/${encodeURIComponent(name)}`;
  const ok = retire ? await send("DELETE", path) : await send("PUT", path, { x_m: x, y_m: y });
  status.dataset.result = ok ? "ok" : "refused";
  status.textContent = ok ? `${name} ${retire ? "retired" : `at (${fmt(x)}, ${fmt(y)}) m`}` : `${name}: refused (see events)`;
  if (ok) void loadSite();
}
$("ring-put").addEventListener("click", () => void editRing(false));
$("ring-retire").addEventListener("click", () => void editRing(true));

async function loadSite(): Promise<void> {
  for (let attempt = 0; ; attempt++) {
    try {
      const res = await fetch("/api/v1/site");
      if (res.ok) {
        const site = (await res.json()) as Site;
        $("site-name").textContent = site.name;
        map.setSite(site);
        const select = $<HTMLSelectElement>("ring-select");
        select.replaceChildren(...site.rings.map((r) => new Option(r.name, r.name)));
        return;
      }
    } catch {
      // Retried below: the robot may still be starting.
    }
    await new Promise((r) => setTimeout(r, Math.min(5000, 500 * 2 ** attempt)));
  }
}

function connect(attempt = 0): void {
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  const url = new URL("/api/v1/ws", location.href);
  url.protocol = proto;
  // Protocol v1 (docs/websocket.md); the cookie authenticates the upgrade.
  const ws = new WebSocket(url, "wetexplorer.v1");
  ws.onopen = () => {
    attempt = 0;
    setLink("live");
  };
  ws.onmessage = (ev) => {
    lastMessage = Date.now();
    let msg: ServerMessage;
    try {
      msg = JSON.parse(String(ev.data)) as ServerMessage;
    } catch {
      return;  // not JSON: nothing this page can show
    }
    if (msg.type === "telemetry") showTelemetry(msg);
    else if (msg.type === "event") showEvent(msg);
    else if (msg.type === "hello") $("footer").textContent = `server ${msg.version}`;
  };
  ws.onclose = (ev) => {
    setLink("offline");
    // 1008: the login expired or was revoked; ask again instead of retrying.
    // 4001 (too slow) and the rest: reconnect.
    if (ev.code === 1008) {
      void showLogin();
      return;
    }
    setTimeout(() => connect(attempt + 1), Math.min(5000, 300 * 2 ** attempt));
  };
}

setInterval(() => {
  if (link.textContent !== "offline" && Date.now() - lastMessage > STALE_MS) setLink("stale");
  else if (link.textContent === "stale" && Date.now() - lastMessage <= STALE_MS) setLink("live");
}, 500);

let started = false;

function startApp(session: Session): void {
  $("login").hidden = true;
  $("app").hidden = false;
  document.body.classList.toggle("role-viewer", session.role === "viewer");
  const who = $("who");
  who.hidden = false;
  who.textContent = `${session.user} · ${session.role}`;
  if (started) {
    connect();
    return;
  }
  started = true;
  void loadSite();
  connect();
}

async function showLogin(): Promise<void> {
  let session: Session;
  try {
    session = await fetchSession();
  } catch (e) {
    $("login-error").textContent = `the robot does not answer: ${e}`;
    setTimeout(() => void showLogin(), 2000);
    return;
  }
  if (session.authenticated) return startApp(session);
  $("app").hidden = true;
  $("who").hidden = true;
  $("login").hidden = false;
  $("secret-row").hidden = !session.setup_required;
  $("login-title").textContent = session.setup_required ? "Create the first admin" : "Log in";
  $("login-submit").textContent = session.setup_required ? "Create and log in" : "Log in";
  $<HTMLInputElement>("login-password").autocomplete = session.setup_required ? "new-password" : "current-password";
  $("login-hint").textContent = session.estop_requires_login
    ? "Log in to use the robot (the STOP button too)."
    : "The STOP button works without a login.";
}

$("login-form").addEventListener("submit", (ev) => {
  ev.preventDefault();
  const user = $<HTMLInputElement>("login-user").value.trim();
  const password = $<HTMLInputElement>("login-password").value;
  const secretRow = $("secret-row");
  const done = secretRow.hidden
    ? logIn(user, password)
    : setUp($<HTMLInputElement>("login-secret").value, user, password);
  void done.then((why) => {
    $("login-error").textContent = why;
    $<HTMLInputElement>("login-password").value = "";
    if (!why) void showLogin();
  });
});

$("who").addEventListener("click", () => {
  void logOut().then(() => {
    document.body.classList.remove("role-viewer");
    void showLogin();
  });
});

void showLogin();
