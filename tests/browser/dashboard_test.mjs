// Browser test: starts `wetexplorer serve` on a free port with a temporary
// database, opens the dashboard in Debian's headless Chromium at phone size
// (driven by playwright-core), and checks that the robot marker moves, the
// link is live, a planned path is reported, Go drives the robot to a ring
// along a drawn path and Cancel stops it, and the STOP button e-stops the
// robot. Logs in first (users made with `wetexplorer user add`), checks a
// viewer sees no operator controls, and that STOP works logged out.
// Writes screenshots.
import { spawn, spawnSync } from "node:child_process";
import { mkdtempSync, mkdirSync, readFileSync, rmSync } from "node:fs";
import { createRequire } from "node:module";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const webDir = path.resolve(here, "../../web");
// playwright-core is a dev dependency of the dashboard (web/package-lock.json).
const { chromium } = createRequire(path.join(webDir, "package.json"))("playwright-core");

function arg(name) {
  const i = process.argv.indexOf(`--${name}`);
  if (i < 0 || i + 1 >= process.argv.length) throw new Error(`missing --${name}`);
  return process.argv[i + 1];
}

const binary = arg("binary");
const config = arg("config");
const chromiumPath = arg("chromium");
const outDir = arg("out");
mkdirSync(outDir, { recursive: true });
const tmp = mkdtempSync(path.join(tmpdir(), "we-browser-"));

function fail(msg) {
  throw new Error(msg);
}

// Users in the database before the server starts, as a field team would
// make them from the robot's console; returns a script token of the last.
function addUser(name, role, password) {
  const db = path.join(tmp, "b.db");
  const add = spawnSync(binary, ["user", "add", name, "--role", role, "--db", db, "--password-stdin"],
                        { input: `${password}\n`, encoding: "utf8" });
  if (add.status !== 0) fail(`user add ${name} failed: ${add.stderr}`);
  const token = spawnSync(binary, ["token", "create", "--db", db, "--user", name], { encoding: "utf8" });
  if (token.status !== 0) fail(`token create failed: ${token.stderr}`);
  return token.stdout.trim();
}

async function logIn(page, user, password) {
  await page.waitForSelector("#login-form", { state: "visible", timeout: 15000 });
  await page.fill("#login-user", user);
  await page.fill("#login-password", password);
  await page.tap("#login-submit");
  await page.waitForSelector("#app", { state: "visible", timeout: 15000 });
}

async function startServer() {
  const proc = spawn(
    binary,
    ["serve", "--config", config, "--port", "0", "--db", path.join(tmp, "b.db"), "--sim-speed", "3",
     "--set", "server.address=127.0.0.1", "--log-level", "warn"],
    { stdio: ["ignore", "pipe", "inherit"] },
  );
  const url = await new Promise((resolve, reject) => {
    let out = "";
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}`)), 20000);
    proc.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/listening on (http:\/\/\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    proc.on("exit", (code) => reject(new Error(`server exited with ${code}: ${out}`)));
  });
  return { proc, url };
}

async function poseOf(page) {
  return page.$eval("#pose", (el) => ({
    x: Number(el.dataset.x),
    y: Number(el.dataset.y),
    seq: Number(el.dataset.seq),
  }));
}

addUser("vera", "viewer", "viewer password");
const operatorToken = addUser("otto", "operator", "operator password");
const { proc, url } = await startServer();
const browser = await chromium.launch({
  executablePath: chromiumPath,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"],
});
let exitCode = 1;
try {
  const context = await browser.newContext({
    viewport: { width: 390, height: 844 },
    deviceScaleFactor: 2,
    isMobile: true,
    hasTouch: true,
  });
  const page = await context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(url, { waitUntil: "load" });
  // Logged out: the login form and STOP, nothing else.
  await page.waitForSelector("#login-form", { state: "visible", timeout: 15000 });
  if (await page.isVisible("#app")) fail("the robot's page shows before a login");
  await page.screenshot({ path: path.join(outDir, "login.png") });
  await page.fill("#login-user", "otto");
  await page.fill("#login-password", "wrong password");
  await page.tap("#login-submit");
  await page.waitForFunction(() => document.querySelector("#login-error")?.textContent !== "", null,
                             { timeout: 15000 });
  console.log(`wrong password: ${await page.textContent("#login-error")}`);
  await page.waitForTimeout(1100);  // the account's wait after a failure
  await logIn(page, "otto", "operator password");

  await page.waitForFunction(() => Number(document.querySelector("#pose")?.dataset.seq) > 0, null, { timeout: 15000 });
  await page.waitForFunction(() => document.querySelector("#site-name")?.textContent === "demo", null, { timeout: 15000 });
  const first = await poseOf(page);
  await page.waitForTimeout(3000);
  const second = await poseOf(page);
  const moved = Math.hypot(second.x - first.x, second.y - first.y);
  console.log(`robot marker: (${first.x.toFixed(2)}, ${first.y.toFixed(2)}) -> (${second.x.toFixed(2)}, ` +
              `${second.y.toFixed(2)}), moved ${moved.toFixed(2)} m, telemetry seq ${first.seq} -> ${second.seq}`);
  if (!(second.seq > first.seq)) fail("telemetry did not advance in the page");
  if (!(moved > 0.3)) fail(`robot marker moved only ${moved} m in 3 s`);
  const link = await page.textContent("#link");
  if (link !== "live") fail(`link badge says '${link}', expected 'live'`);
  // The twin's RTK is fixed on the demo site and the position UKF uses it.
  await page.waitForFunction(() => document.querySelector("#localization")?.dataset.gnssOk === "true",
                             null, { timeout: 15000 });
  const loc = await page.textContent("#localization");
  console.log(`localization: ${loc}`);
  if (!loc.startsWith("RTK fixed")) fail(`localization card says '${loc}', expected 'RTK fixed ...'`);
  // The canvas drew something besides the background.
  const painted = await page.$eval("#map", (c) => {
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let colours = new Set();
    for (let i = 0; i < d.length; i += 4 * 97) colours.add(`${d[i]},${d[i + 1]},${d[i + 2]}`);
    return colours.size;
  });
  if (painted < 5) fail(`map canvas looks empty (${painted} colours)`);
  // Plan a path to ring R6 and see it reported (and drawn).
  await page.selectOption("#ring-select", "R6");
  await page.tap("#plan");
  await page.waitForFunction(() => document.querySelector("#plan-status")?.dataset.status === "found", null,
                             { timeout: 15000 });
  console.log(`plan: ${await page.textContent("#plan-status")}`);
  await page.screenshot({ path: path.join(outDir, "dashboard.png"), fullPage: true });

  // Go: the robot drives itself there and the page draws the path it follows.
  const before = await poseOf(page);
  await page.tap("#go");
  await page.waitForFunction(() => {
    const el = document.querySelector("#nav-status");
    return el?.dataset.phase === "following" && Number(el?.dataset.pathPoints) > 10;
  }, null, { timeout: 15000 });
  await page.waitForTimeout(2000);
  const driving = await poseOf(page);
  console.log(`navigation: ${await page.textContent("#nav-status")}; moved ` +
              `${Math.hypot(driving.x - before.x, driving.y - before.y).toFixed(2)} m`);
  if (!((await page.textContent("#mode")).startsWith("navigating"))) fail("mode is not navigating after Go");
  await page.screenshot({ path: path.join(outDir, "dashboard_navigating.png"), fullPage: true });
  await page.tap("#cancel");
  await page.waitForFunction(() => document.querySelector("#nav-status")?.dataset.outcome === "cancelled", null,
                             { timeout: 10000 });
  console.log(`after Cancel: ${await page.textContent("#nav-status")}`);

  // A mission over every ring starts from the Mission card, shows its rings
  // and ends on Abort.
  await page.tap("#mission-run");
  await page.waitForFunction(() => {
    const s = document.querySelector("#mission-status")?.dataset.state;
    return s === "navigating" || s === "targeting";
  }, null, { timeout: 15000 });
  const rings = await page.$$eval("#mission-rings li", (li) => li.length);
  if (rings !== 6) fail(`the Mission card lists ${rings} rings, expected the demo site's 6`);
  console.log(`mission: ${await page.textContent("#mission-status")}`);
  await page.tap("#mission-abort");
  await page.waitForFunction(() => document.querySelector("#mission-status")?.dataset.state === "aborted",
                             null, { timeout: 10000 });

  // Lift maintenance: lowered and raised again while the robot stands; a
  // refusal (nothing to raise) is shown with the loop's reason.
  await page.waitForFunction(() => document.querySelector("#lift")?.dataset.state === "home_locked" &&
                             (document.querySelector("#mode")?.textContent ?? "").startsWith("idle"), null,
                             { timeout: 20000 });
  await page.waitForTimeout(500);  // standing still
  await page.tap("#lift-lower");
  await page.waitForFunction(() => ["lowering", "contact", "sealed"].includes(
    document.querySelector("#lift")?.dataset.state ?? ""), null, { timeout: 10000 });
  await page.tap("#lift-raise");
  await page.waitForFunction(() => document.querySelector("#lift")?.dataset.state === "home_locked", null,
                             { timeout: 20000 });
  await page.tap("#lift-raise");
  await page.waitForFunction(() => [...document.querySelectorAll("#events li")].some(
    (li) => li.textContent.includes("lift raise refused")), null, { timeout: 10000 });
  console.log(`lift: lowered and raised; ${await page.textContent("#lift")}`);

  // A ring put on the robot's site from the phone, then retired: the Plan
  // card's list (the robot's own site) follows each.
  const hasRing = (name) => [...document.querySelectorAll("#ring-select option")].some((o) => o.value === name);
  await page.tap("#ring-edit-open");
  await page.fill("#ring-name", "N7");
  await page.fill("#ring-x", "6.5");
  await page.fill("#ring-y", "6.5");
  // A click event on the button itself: with the form open and an input
  // focused, a pointer tap at the foot of the long phone page landed on the
  // Data card above it.
  await page.dispatchEvent("#ring-put", "click");
  await page.waitForFunction(hasRing, "N7", { timeout: 10000 });
  await page.dispatchEvent("#ring-retire", "click");
  await page.waitForFunction((name) => document.querySelector("#ring-edit-status")?.dataset.result === "ok" &&
    ![...document.querySelectorAll("#ring-select option")].some((o) => o.value === name), "N7", { timeout: 10000 });
  console.log(`ring edit: ${await page.textContent("#ring-edit-status")}`);
  // Fold the form again and drop the input's focus, as a phone user would:
  // with it open and focused the later taps at the page's foot missed.
  await page.evaluate(() => {
    document.activeElement?.blur();
    document.querySelector(".site-edit").open = false;
  });

  // The storage card and a download from the Data card: the flux table's
  // header, as `wetexplorer export --format fluxes-csv` writes it.
  const storage = await page.textContent("#storage");
  if (!storage.startsWith("ok")) fail(`storage card says '${storage}', expected 'ok ...'`);
  const [download] = await Promise.all([page.waitForEvent("download", { timeout: 15000 }),
                                        page.tap("text=Fluxes CSV")]);
  const saved = await download.path();
  const table = readFileSync(saved, "utf8");
  if (!table.startsWith("visit,run,site,ring,")) fail(`the flux download starts '${table.slice(0, 40)}'`);
  if (!download.suggestedFilename().endsWith("fluxes.csv"))
    fail(`the flux download is named '${download.suggestedFilename()}'`);
  console.log(`download: ${download.suggestedFilename()} (${table.length} bytes)`);

  await page.tap("#estop");
  await page.waitForFunction(() => document.querySelector("#mode")?.textContent?.startsWith("estop"), null,
                             { timeout: 10000 });
  await page.screenshot({ path: path.join(outDir, "dashboard_estop.png") });
  await page.tap("#release");
  await page.waitForFunction(() => !document.querySelector("#mode")?.textContent?.startsWith("estop"), null,
                             { timeout: 10000 });

  // A viewer sees the robot but no control it cannot use; STOP stays.
  const viewer = await context.browser().newContext({ viewport: { width: 390, height: 844 }, isMobile: true,
                                                      hasTouch: true });
  const vpage = await viewer.newPage();
  vpage.on("pageerror", (e) => errors.push(String(e)));
  await vpage.goto(url, { waitUntil: "load" });
  await logIn(vpage, "vera", "viewer password");
  await vpage.waitForFunction(() => Number(document.querySelector("#pose")?.dataset.seq) > 0, null,
                              { timeout: 15000 });
  for (const id of ["#go", "#mission-run", "#demo-on", "#release"])
    if (await vpage.isVisible(id)) fail(`a viewer sees ${id}`);
  if (!(await vpage.isVisible("#estop"))) fail("a viewer does not see STOP");
  await vpage.screenshot({ path: path.join(outDir, "dashboard_viewer.png"), fullPage: true });
  await viewer.close();

  // Logged out, STOP still stops the robot (checked in the robot's own
  // status, read with the operator's script token).
  await page.tap("#who");
  await page.waitForSelector("#login-form", { state: "visible", timeout: 15000 });
  await page.tap("#estop");
  let mode = "";
  for (let i = 0; i < 50 && mode !== "estop"; i++) {
    const res = await fetch(`${url}api/v1/status`, { headers: { Authorization: `Bearer ${operatorToken}` } });
    mode = (await res.json()).robot_mode;
    if (mode !== "estop") await new Promise((r) => setTimeout(r, 100));
  }
  if (mode !== "estop") fail(`STOP while logged out left the robot in '${mode}'`);
  console.log("STOP while logged out: robot_mode estop");
  if (errors.length) fail(`page errors: ${errors.join("; ")}`);
  console.log(`screenshots in ${outDir}`);
  console.log("1 passed, 0 failed");
  exitCode = 0;
} catch (e) {
  console.error(`browser test failed: ${e.message}`);
  console.log("0 passed, 1 failed");
} finally {
  await browser.close();
  proc.kill("SIGINT");
  const code = await new Promise((r) => proc.on("exit", r));
  if (code !== 0) {
    console.error(`server exited with ${code} after SIGINT`);
    exitCode = 1;
  }
  rmSync(tmp, { recursive: true, force: true });
}
process.exit(exitCode);
