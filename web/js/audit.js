// The route audit (GET /api/routes/{id}/audit, docs/api.md): the self-similarity matrix as a
// picture, the weak stretches listed, marked on the route's keyframe strip and on the map; and
// the repeat that asks the operator to confirm a route with severe findings.
import { el, fitCanvas, heatRgb } from './util.js';

export const SEVERITY_COLOR = { info: '#4cc2ff', warning: '#ffb547', severe: '#ff5c5c' };
const KIND_TEXT = { blind: 'blind', few_objects: 'few objects', look_alike: 'look-alike', unreadable: 'unreadable' };

// A repeat that asks the operator to confirm a route with severe findings (`ask` shows them,
// window.confirm by default). The audit is read first, so that the usual case sends no request
// that fails; the server checks again (confirm_audit false) in case the route changed meanwhile.
export async function repeatWithAudit(conn, id, ask = (text) => window.confirm(text)) {
  const confirmed = (audit) => {
    const severe = (audit?.findings || []).filter((f) => f.severity === 'severe');
    const lines = severe.slice(0, 6).map((f) => `• ${f.what}\n  → ${f.action}`);
    if (severe.length > 6) lines.push(`• … and ${severe.length - 6} more`);
    if (!ask(`Route ${id} has severe audit findings:\n\n${lines.join('\n')}\n\nRepeat it anyway?`)) {
      throw new Error('not repeated: the route has severe audit findings (see its audit)');
    }
    return conn.repeat(id, { confirmAudit: true });
  };
  const audit = await conn.routeAudit(id).catch(() => null);  // none: the server's check decides
  if (audit?.worst === 'severe') return confirmed(audit);
  try {
    return await conn.repeat(id, { confirmAudit: false });
  } catch (e) {
    if (e.status !== 409 || e.code !== 'audit_unconfirmed') throw e;
    return confirmed(e.body?.audit);
  }
}

export class AuditView {
  // map: the MapView whose route gets the weak stretches drawn on it; strip: the element
  // holding the route's keyframe thumbnails (img[data-k]).
  constructor(conn, log, { map, container, strip } = {}) {
    this.conn = conn;
    this.log = log;
    this.map = map;
    this.strip = strip;
    this.audit = null;
    this.route = null;
    this.root = el('div', { class: 'audit', id: 'audit', 'data-testid': 'audit' },
      el('h3', {}, 'Route audit ', this.worst = el('span', { class: 'chip small', id: 'audit-worst' }, '—')),
      el('div', { class: 'audit-view' },
        this.canvas = el('canvas', { id: 'audit-matrix', width: 240, height: 240, 'data-testid': 'audit-matrix',
          title: 'self-similarity: row = taught keyframe, column = keyframe seen as an observation' }),
        el('div', { class: 'audit-side' },
          this.bar = el('canvas', { id: 'audit-bar', width: 300, height: 14, title: 'weak stretches along the route' }),
          this.list = el('ul', { class: 'audit-findings', id: 'audit-findings' }))));
    this.root.hidden = true;
    container?.append(this.root);
    map?.layers?.push((ctx, X, Y) => this.drawOnMap(ctx, X, Y));
    new ResizeObserver(() => this.draw()).observe(this.canvas);
  }

  // Shows the audit of `route` (the detail of GET /api/routes/{id}, with its keyframes).
  async show(route) {
    this.route = route;
    this.audit = null;
    this.root.hidden = false;
    this.worst.textContent = 'auditing…';
    this.worst.className = 'chip small';
    this.list.replaceChildren();
    try {
      const audit = await this.conn.routeAudit(route.id);
      if (this.route !== route) return;  // another route was opened meanwhile
      this.audit = audit;
    } catch (e) {
      this.worst.textContent = 'no audit';
      this.log?.add('warn', `audit of ${route.id}: ${e.message}`);
      return;
    }
    this.render();
  }

  render() {
    const a = this.audit;
    this.worst.textContent = a.worst ? `worst: ${a.worst}` : 'no findings';
    this.worst.className = `chip small ${a.worst === 'severe' ? 'bad' : a.worst === 'warning' ? 'warn' : 'ok'}`;
    this.list.replaceChildren(...(a.findings.length ? a.findings.map((f) => {
      const range = f.keyframes ? `${f.keyframes[0]}–${f.keyframes[1]}` : '';
      return el('li', { 'data-severity': f.severity },
        el('span', { class: 'sev', style: `color:${SEVERITY_COLOR[f.severity]}` }, f.severity), ' ',
        el('b', {}, `${KIND_TEXT[f.kind] ?? f.kind} ${range}`), ': ', f.what, el('div', { class: 'muted' }, f.action));
    }) : [el('li', { class: 'muted' }, 'no weak stretches found')]));
    for (const img of this.strip?.querySelectorAll('img[data-k]') ?? []) {
      const k = Number(img.dataset.k);
      const f = this.worstAt(k);
      img.style.outline = f ? `2px solid ${SEVERITY_COLOR[f.severity]}` : '';
      if (f) img.title = `keyframe ${k}: ${f.severity} ${KIND_TEXT[f.kind] ?? f.kind}`;
    }
    this.draw();
    this.map?.draw();
  }

  // The most severe finding covering keyframe k.
  worstAt(k) {
    const order = { info: 0, warning: 1, severe: 2 };
    let best = null;
    for (const f of this.audit?.findings ?? []) {
      if (!f.keyframes || k < f.keyframes[0] || k > f.keyframes[1]) continue;
      if (!best || order[f.severity] > order[best.severity]) best = f;
    }
    return best;
  }

  draw() {
    const a = this.audit;
    const { ctx, w, h } = fitCanvas(this.canvas, 1);
    ctx.fillStyle = '#0a0e13';
    ctx.fillRect(0, 0, w, h);
    if (!a || !a.matrix || !a.matrix.cells) {
      ctx.fillStyle = '#8b98a8';
      ctx.font = '12px "DejaVu Sans", sans-serif';
      ctx.textAlign = 'center';
      ctx.fillText(a && !a.readable ? 'route unreadable' : 'no audit yet', w / 2, h / 2);
      ctx.textAlign = 'left';
      this.drawBar();
      return;
    }
    const m = a.matrix, n = m.cells;
    const img = new ImageData(n, n);
    for (let i = 0; i < n * n; i++) {
      const [r, g, b] = heatRgb(m.values[i] / (m.scale || 255));  // the heatmap's scale
      img.data.set([r, g, b, 255], 4 * i);
    }
    const off = document.createElement('canvas');
    off.width = n; off.height = n;
    off.getContext('2d').putImageData(img, 0, 0);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(off, 0, 0, w, h);
    // Each look-alike: its keyframes (columns) against the far ones they score like (rows).
    const cell = w / (m.keyframes || 1);
    ctx.lineWidth = 1.5;
    for (const f of a.findings) {
      if (f.kind !== 'look_alike' || !f.like) continue;
      ctx.strokeStyle = SEVERITY_COLOR[f.severity];
      ctx.strokeRect(f.keyframes[0] * cell, f.like[0] * cell, Math.max(2, (f.keyframes[1] - f.keyframes[0] + 1) * cell),
        Math.max(2, (f.like[1] - f.like[0] + 1) * cell));
    }
    this.drawBar();
  }

  // The route as a bar, its weak stretches in their severity's colour.
  drawBar() {
    const { ctx, w, h } = fitCanvas(this.bar, 300 / 14);
    ctx.fillStyle = '#1d2733';
    ctx.fillRect(0, 0, w, h);
    const n = this.audit?.keyframes;
    if (!n) return;
    for (const sev of ['info', 'warning', 'severe']) {
      ctx.fillStyle = SEVERITY_COLOR[sev];
      for (const f of this.audit.findings) {
        if (f.severity !== sev || !f.keyframes) continue;
        ctx.fillRect((f.keyframes[0] / n) * w, 0, Math.max(2, ((f.keyframes[1] - f.keyframes[0] + 1) / n) * w), h);
      }
    }
  }

  // On the map: the weak stretches over the route's taught path, when the map shows this route.
  drawOnMap(ctx, X, Y) {
    const a = this.audit, route = this.route;
    if (!a || !route || this.map?.routeId !== route.id) return;
    ctx.save();
    ctx.lineWidth = 6;
    ctx.lineCap = 'round';
    ctx.globalAlpha = 0.8;
    for (const f of a.findings) {
      if (!f.keyframes) continue;
      const pts = route.keyframes.slice(f.keyframes[0], f.keyframes[1] + 1).filter((k) => k.pose);
      if (!pts.length) continue;
      ctx.strokeStyle = SEVERITY_COLOR[f.severity];
      ctx.beginPath();
      pts.forEach((k, i) => (i ? ctx.lineTo(X(k.pose.x), Y(k.pose.y)) : ctx.moveTo(X(k.pose.x), Y(k.pose.y))));
      if (pts.length === 1) ctx.lineTo(X(pts[0].pose.x) + 0.1, Y(pts[0].pose.y));
      ctx.stroke();
    }
    ctx.restore();
  }
}
