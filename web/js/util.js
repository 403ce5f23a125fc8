// Small drawing and formatting helpers shared by the views.

export const $ = (id) => document.getElementById(id);

// Sizes the canvas backing store to its displayed size (device pixels) and returns a context
// in CSS pixels, so drawings stay sharp on any screen. `aspect` is width / height.
export function fitCanvas(canvas, aspect) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, canvas.clientWidth || canvas.width);
  const h = aspect ? Math.round(w / aspect) : Math.max(1, canvas.clientHeight || canvas.height);
  if (aspect) canvas.style.height = `${h}px`;
  const bw = Math.round(w * dpr), bh = Math.round(h * dpr);
  if (canvas.width !== bw || canvas.height !== bh) {
    canvas.width = bw;
    canvas.height = bh;
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return { ctx, w, h };
}

// Red (0) -> amber (0.5) -> green (1): how well two objects or a keyframe match.
export function scoreColor(s, alpha = 1) {
  const x = Math.max(0, Math.min(1, Number(s) || 0));
  const a = [255, 93, 93], b = [240, 180, 41], c = [60, 207, 122];
  const [p, q, t] = x < 0.5 ? [a, b, x / 0.5] : [b, c, (x - 0.5) / 0.5];
  const rgb = p.map((v, i) => Math.round(v + (q[i] - v) * t));
  return `rgba(${rgb[0]},${rgb[1]},${rgb[2]},${alpha})`;
}

// A perceptual dark-to-bright scale (viridis-like) for the heatmap, as [r, g, b].
const HEAT = [[13, 8, 135], [84, 2, 163], [139, 10, 165], [185, 50, 137], [219, 92, 104],
  [244, 136, 73], [254, 188, 43], [240, 249, 33]];
export function heatRgb(s) {
  const x = Math.max(0, Math.min(1, Number(s) || 0)) * (HEAT.length - 1);
  const i = Math.min(HEAT.length - 2, Math.floor(x)), t = x - i;
  return HEAT[i].map((v, j) => Math.round(v + (HEAT[i + 1][j] - v) * t));
}

// A stable colour per class name, for boxes and map objects.
export function classColor(name) {
  let h = 0;
  for (const ch of String(name)) h = (h * 31 + ch.charCodeAt(0)) % 360;
  return `hsl(${h}, 80%, 62%)`;
}

export function fmt(v, digits = 2, unit = '') {
  if (v === null || v === undefined || Number.isNaN(v)) return '—';
  return `${Number(v).toFixed(digits)}${unit}`;
}

export function fmtDuration(s) {
  if (s === null || s === undefined || !Number.isFinite(s)) return '—';
  const t = Math.max(0, Math.round(s));
  const m = Math.floor(t / 60), r = t % 60;
  return m ? `${m} min ${String(r).padStart(2, '0')} s` : `${r} s`;
}

export function drawBox(ctx, box, sx, sy, color, label, dashed = false) {
  const [x1, y1, x2, y2] = box;
  ctx.save();
  ctx.strokeStyle = color;
  ctx.lineWidth = 2;
  if (dashed) ctx.setLineDash([5, 4]);
  ctx.strokeRect(x1 * sx, y1 * sy, (x2 - x1) * sx, (y2 - y1) * sy);
  if (label) {
    ctx.font = 'bold 12px "DejaVu Sans", sans-serif';
    const tw = ctx.measureText(label).width + 8;
    const ty = Math.max(0, y1 * sy - 16);
    ctx.fillStyle = color;
    ctx.globalAlpha = dashed ? 0.5 : 0.85;
    ctx.fillRect(x1 * sx, ty, tw, 16);
    ctx.globalAlpha = 1;
    ctx.fillStyle = '#000';
    ctx.fillText(label, x1 * sx + 4, ty + 12);
  }
  ctx.restore();
}

export function objectLabel(o) {
  const c = Number.isFinite(o.confidence) ? ` ${Math.round(o.confidence * 100)}%` : '';
  return `${o.class_name ?? o.class_id}${c}`;
}

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null) e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

// Empties the table body `id`; with no rows to come, puts `emptyText` across its `columns` and
// returns null, else returns the body to fill.
export function tableBody(id, rows, columns, emptyText) {
  const body = $(id);
  body.replaceChildren();
  if (rows.length) return body;
  body.append(el('tr', {}, el('td', { colspan: columns, class: 'muted' }, emptyText)));
  return null;
}

// " · experience ID" when the route's experience ID scored the match (null: the teach's did).
export function experienceNote(id) { return id ? ` · experience ${id}` : ''; }
