import type { Point, Site, Telemetry } from "./types";

const TRAIL_MAX = 2000;

// Draws the site and the robot on a canvas, north up, scaled to fit.
export class MapView {
  private site: Site | null = null;
  private trail: Point[] = [];
  private robot: Telemetry | null = null;
  private plan: Point[] = [];
  private followed: Point[] = [];
  private bounds = { minX: -1, minY: -1, maxX: 1, maxY: 1 };
  private readonly ctx: CanvasRenderingContext2D;

  constructor(private readonly canvas: HTMLCanvasElement) {
    const ctx = canvas.getContext("2d");
    if (!ctx) throw new Error("canvas 2D is not available");
    this.ctx = ctx;
    new ResizeObserver(() => this.draw()).observe(canvas);
  }

  setSite(site: Site): void {
    this.site = site;
    const pts: Point[] = [
      ...site.rings.map((r): Point => [r.x_m, r.y_m]),
      ...site.no_go_zones.flatMap((z) => z.polygon_m),
      ...site.demo_route_m,
      [site.start_pose.x_m, site.start_pose.y_m],
    ];
    if (pts.length > 0) {
      const xs = pts.map((p) => p[0]);
      const ys = pts.map((p) => p[1]);
      this.bounds = {
        minX: Math.min(...xs) - 0.5,
        minY: Math.min(...ys) - 0.5,
        maxX: Math.max(...xs) + 0.5,
        maxY: Math.max(...ys) + 0.5,
      };
    }
    this.draw();
  }

  setRobot(t: Telemetry): void {
    this.robot = t;
    const last = this.trail[this.trail.length - 1];
    const p: Point = [t.pose.x_m, t.pose.y_m];
    if (!last || Math.hypot(p[0] - last[0], p[1] - last[1]) > 0.02) {
      this.trail.push(p);
      if (this.trail.length > TRAIL_MAX) this.trail.splice(0, this.trail.length - TRAIL_MAX);
    }
    this.draw();
  }

  setPlan(points: Point[]): void {
    this.plan = points;
    this.draw();
  }

  /** The path the robot is driving (solid), as opposed to a preview (dashed). */
  setFollowed(points: Point[]): void {
    this.followed = points;
    this.draw();
  }

  draw(): void {
    const { canvas, ctx } = this;
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth;
    const h = canvas.clientHeight;
    if (w === 0 || h === 0) return;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#e9efe4";
    ctx.fillRect(0, 0, w, h);

    const b = this.bounds;
    const scale = Math.min(w / (b.maxX - b.minX), h / (b.maxY - b.minY));
    const ox = (w - (b.maxX - b.minX) * scale) / 2;
    const oy = (h - (b.maxY - b.minY) * scale) / 2;
    const px = (x: number) => ox + (x - b.minX) * scale;
    const py = (y: number) => h - oy - (y - b.minY) * scale; // north up

    // 1 m grid.
    ctx.strokeStyle = "rgba(20,49,42,0.08)";
    ctx.lineWidth = 1;
    for (let x = Math.ceil(b.minX); x <= b.maxX; x++) line(ctx, px(x), py(b.minY), px(x), py(b.maxY));
    for (let y = Math.ceil(b.minY); y <= b.maxY; y++) line(ctx, px(b.minX), py(y), px(b.maxX), py(y));

    const site = this.site;
    if (site) {
      for (const z of site.no_go_zones) {
        ctx.beginPath();
        z.polygon_m.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(px(x), py(y)) : ctx.lineTo(px(x), py(y))));
        ctx.closePath();
        if (z.kind === "boundary") {
          ctx.setLineDash([6, 4]);
          ctx.strokeStyle = "#7a6a4f";
          ctx.lineWidth = 1.5;
          ctx.stroke();
          ctx.setLineDash([]);
        } else {
          ctx.fillStyle = z.kind === "pond" ? "rgba(52,120,200,0.55)" : "rgba(70,140,60,0.55)";
          ctx.fill();
        }
      }
      if (site.demo_route_m.length > 1) {
        ctx.beginPath();
        site.demo_route_m.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(px(x), py(y)) : ctx.lineTo(px(x), py(y))));
        ctx.closePath();
        ctx.strokeStyle = "rgba(20,49,42,0.18)";
        ctx.setLineDash([3, 5]);
        ctx.stroke();
        ctx.setLineDash([]);
      }
      ctx.font = "12px system-ui, sans-serif";
      for (const r of site.rings) {
        const rad = Math.max(4, (r.inner_diameter_m / 2) * scale);
        ctx.beginPath();
        ctx.arc(px(r.x_m), py(r.y_m), rad, 0, Math.PI * 2);
        ctx.fillStyle = "#f4f1e8";
        ctx.fill();
        ctx.strokeStyle = "#c0392b";
        ctx.lineWidth = 3;
        ctx.stroke();
        ctx.fillStyle = "#14312a";
        ctx.fillText(r.name, px(r.x_m) + rad + 3, py(r.y_m) - rad);
      }
    }

    if (this.plan.length > 1) {
      ctx.beginPath();
      this.plan.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(px(x), py(y)) : ctx.lineTo(px(x), py(y))));
      ctx.strokeStyle = "rgba(41,98,255,0.9)";
      ctx.lineWidth = 3;
      ctx.setLineDash([8, 4]);
      ctx.stroke();
      ctx.setLineDash([]);
    }

    if (this.followed.length > 1) {
      ctx.beginPath();
      this.followed.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(px(x), py(y)) : ctx.lineTo(px(x), py(y))));
      ctx.strokeStyle = "rgba(22,160,133,0.95)";
      ctx.lineWidth = 3;
      ctx.stroke();
    }

    if (this.trail.length > 1) {
      ctx.beginPath();
      this.trail.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(px(x), py(y)) : ctx.lineTo(px(x), py(y))));
      ctx.strokeStyle = "rgba(230,126,34,0.8)";
      ctx.lineWidth = 2;
      ctx.stroke();
    }

    const t = this.robot;
    if (t) {
      // The tracked base, about 0.9 m x 0.7 m, as a rectangle with a nose.
      const { x_m: x, y_m: y, yaw_rad: yaw } = t.pose;
      ctx.save();
      ctx.translate(px(x), py(y));
      ctx.rotate(-yaw);
      const L = 0.9 * scale;
      const W = 0.7 * scale;
      ctx.fillStyle = t.robot_mode === "estop" ? "#c0392b" : "#14312a";
      ctx.fillRect(-L / 2, -W / 2, L, W);
      ctx.beginPath();
      ctx.moveTo(L / 2 + 0.15 * scale, 0);
      ctx.lineTo(L / 2 - 0.1 * scale, -W / 3);
      ctx.lineTo(L / 2 - 0.1 * scale, W / 3);
      ctx.closePath();
      ctx.fillStyle = "#f1c40f";
      ctx.fill();
      ctx.restore();
    }
  }
}

function line(ctx: CanvasRenderingContext2D, x0: number, y0: number, x1: number, y1: number): void {
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1, y1);
  ctx.stroke();
}
