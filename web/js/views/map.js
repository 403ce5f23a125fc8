// Top-down map of the simulated world: arena, walls, objects, the taught path, the start, the
// live pose and its trail. x east (right), y north (up), metres.
import { $, fitCanvas, classColor } from '../util.js';

const TRAIL_MAX = 1500;

export class MapView {
  constructor() {
    this.canvas = $('map-canvas');
    this.label = $('map-label');
    this.world = null;
    this.missing = '';
    this.routePath = null;  // [[x, y], ...] keyframe poses of the active route
    this.routeId = null;
    this.layers = [];  // (ctx, X, Y) => void, drawn over the taught path (the audit's weak stretches)
    this.pose = null;
    this.trail = [];
    this.pending = false;
    new ResizeObserver(() => this.draw()).observe(this.canvas);
    this.draw();
  }

  setWorld(world) { this.world = world; this.missing = ''; this.label.textContent = world.name || ''; this.draw(); }
  setMissing(text) { this.world = null; this.missing = text; this.label.textContent = ''; this.draw(); }
  setRoute(route) {
    const pts = (route?.keyframes || []).filter((k) => k.pose).map((k) => [k.pose.x, k.pose.y]);
    this.routePath = pts.length > 1 ? pts : null;
    this.routeId = route?.id ?? null;
    this.draw();
  }
  resetTrail() { this.trail = []; this.draw(); }

  onPose(msg) {
    this.pose = msg;
    const last = this.trail[this.trail.length - 1];
    if (!last || Math.hypot(last[0] - msg.x, last[1] - msg.y) > 0.03) {
      this.trail.push([msg.x, msg.y]);
      if (this.trail.length > TRAIL_MAX) this.trail.splice(0, this.trail.length - TRAIL_MAX);
    }
    if (!this.pending) {  // at most one draw per animation frame
      this.pending = true;
      requestAnimationFrame(() => { this.pending = false; this.draw(); });
    }
  }

  draw() {
    const wd = this.world;
    const aspect = wd ? Math.max(0.8, Math.min(2.2, (wd.arena.max[0] - wd.arena.min[0]) / (wd.arena.max[1] - wd.arena.min[1]))) : 1.4;
    const { ctx, w, h } = fitCanvas(this.canvas, aspect);
    ctx.clearRect(0, 0, w, h);
    if (!wd) {
      ctx.fillStyle = '#8b98a8';
      ctx.font = '14px "DejaVu Sans", sans-serif';
      ctx.textAlign = 'center';
      ctx.fillText(this.missing || 'loading the world…', w / 2, h / 2);
      ctx.textAlign = 'left';
      return;
    }
    const [x0, y0] = wd.arena.min, [x1, y1] = wd.arena.max;
    const pad = 18;
    const s = Math.min((w - 2 * pad) / (x1 - x0), (h - 2 * pad) / (y1 - y0));
    const ox = (w - s * (x1 - x0)) / 2, oy = (h - s * (y1 - y0)) / 2;
    const X = (x) => ox + (x - x0) * s, Y = (y) => h - oy - (y - y0) * s;
    // arena + 1 m grid
    ctx.fillStyle = '#111821';
    ctx.fillRect(X(x0), Y(y1), (x1 - x0) * s, (y1 - y0) * s);
    ctx.strokeStyle = '#1d2733';
    ctx.lineWidth = 1;
    for (let x = Math.ceil(x0); x <= x1; x += 1) line(ctx, X(x), Y(y0), X(x), Y(y1));
    for (let y = Math.ceil(y0); y <= y1; y += 1) line(ctx, X(x0), Y(y), X(x1), Y(y));
    ctx.strokeStyle = '#3a4756';
    ctx.strokeRect(X(x0), Y(y1), (x1 - x0) * s, (y1 - y0) * s);
    ctx.fillStyle = '#5d6b7b';
    ctx.font = '10px "DejaVu Sans", sans-serif';
    ctx.fillText('1 m grid', X(x0) + 3, Y(y0) - 4);
    // walls
    ctx.strokeStyle = '#9aa7b6';
    ctx.lineWidth = 4;
    ctx.lineCap = 'round';
    for (const wall of wd.walls || []) line(ctx, X(wall.from[0]), Y(wall.from[1]), X(wall.to[0]), Y(wall.to[1]));
    ctx.lineCap = 'butt';
    // objects
    for (const o of wd.objects || []) {
      const [px, py] = o.position, [sx, sy] = o.size || [0.4, 0.4];
      ctx.save();
      ctx.translate(X(px), Y(py));
      ctx.rotate(-((o.yaw_deg || 0) * Math.PI) / 180);
      ctx.fillStyle = classColor(o.class);
      ctx.globalAlpha = 0.75;
      ctx.fillRect((-sx / 2) * s, (-sy / 2) * s, Math.max(3, sx * s), Math.max(3, sy * s));
      ctx.restore();
      ctx.fillStyle = '#dde5ee';
      ctx.font = '11px "DejaVu Sans", sans-serif';
      const tw = ctx.measureText(o.class).width, right = X(px) + (sx / 2) * s + 3;
      ctx.fillText(o.class, right + tw > w - 2 ? X(px) - (sx / 2) * s - 3 - tw : right, Y(py) + 4);
    }
    // taught path: the route's keyframe poses, else the world's teach path
    const planned = wd.teach?.path || [];
    if (planned.length > 1) {
      ctx.strokeStyle = 'rgba(199,146,234,0.55)';
      ctx.setLineDash([6, 5]);
      ctx.lineWidth = 2;
      polyline(ctx, planned, X, Y);
      ctx.setLineDash([]);
    }
    if (this.routePath) {
      ctx.strokeStyle = '#c792ea';
      ctx.lineWidth = 2.5;
      polyline(ctx, this.routePath, X, Y);
    }
    for (const layer of this.layers) layer(ctx, X, Y);
    // start: the taught path's first point; the faint circle is where a repeat may start
    if (planned.length) {
      const [sx0, sy0] = planned[0];
      const r = (wd.repeat?.start_radius_m ?? 0.5) * s;
      ctx.save();
      ctx.beginPath();
      ctx.rect(X(x0), Y(y1), (x1 - x0) * s, (y1 - y0) * s);
      ctx.clip();
      ctx.strokeStyle = 'rgba(60,207,122,0.35)';
      ctx.setLineDash([3, 5]);
      ctx.lineWidth = 1;
      ctx.beginPath(); ctx.arc(X(sx0), Y(sy0), r, 0, 2 * Math.PI); ctx.stroke();
      ctx.restore();
      ctx.fillStyle = '#3ccf7a';
      ctx.strokeStyle = '#0a0e13';
      ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(X(sx0), Y(sy0), 6, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      ctx.font = 'bold 11px "DejaVu Sans", sans-serif';
      ctx.fillText('START', X(sx0) + 9, Y(sy0) - 7);
    }
    // trail + pose
    if (this.trail.length > 1) {
      ctx.strokeStyle = 'rgba(76,194,255,0.7)';
      ctx.lineWidth = 2;
      polyline(ctx, this.trail, X, Y);
    }
    if (this.pose) {
      const p = this.pose;
      ctx.save();
      ctx.translate(X(p.x), Y(p.y));
      ctx.rotate(-p.yaw);
      ctx.fillStyle = '#4cc2ff';
      ctx.strokeStyle = '#fff';
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.moveTo(12, 0); ctx.lineTo(-8, 7); ctx.lineTo(-4, 0); ctx.lineTo(-8, -7); ctx.closePath();
      ctx.fill(); ctx.stroke();
      ctx.restore();
      this.label.textContent = `${wd.name || ''} · x ${p.x.toFixed(2)} y ${p.y.toFixed(2)} z ${p.z.toFixed(2)} m`;
    }
  }
}

function line(ctx, ax, ay, bx, by) { ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by); ctx.stroke(); }
function polyline(ctx, pts, X, Y) {
  ctx.beginPath();
  pts.forEach(([x, y], i) => (i ? ctx.lineTo(X(x), Y(y)) : ctx.moveTo(X(x), Y(y))));
  ctx.stroke();
}
