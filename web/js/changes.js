// The change report of a repeat (GET /api/flights/{id}/changes, docs/api.md): the route's taught
// objects seen as taught, displaced, missing, and the new ones, per stretch; the stretches as a
// bar and over the route's keyframe strip, the objects on the map; and, over the route's
// recorded repeats (GET /api/routes/{id}/changes), the objects missing again and again.
import { el, fitCanvas } from './util.js';

export const CHANGE_COLOR = { as_taught: '#3ccf7a', displaced: '#ffb547', missing: '#ff5c5c', new: '#4cc2ff', not_viewed: '#3a4654' };
const COUNTS = [['as_taught', 'as taught'], ['displaced', 'displaced'], ['missing', 'missing'], ['new', 'new'], ['not_viewed', 'not viewed']];

// A stretch's colour: its worst change, grey where the repeat never flew.
export function stretchChange(s) {
  if (!s.ticks) return 'not_viewed';
  if (s.missing) return 'missing';
  if (s.displaced) return 'displaced';
  if (s.new) return 'new';
  return 'as_taught';
}

export class ChangesView {
  // map: the MapView the missing and displaced objects are drawn on; container: where the panel goes.
  constructor(conn, log, { map, container } = {}) {
    this.conn = conn;
    this.log = log;
    this.map = map;
    this.report = null;
    this.history = null;
    this.root = el('div', { class: 'changes', id: 'changes', 'data-testid': 'changes' },
      el('h3', {}, 'Change report ', this.state = el('span', { class: 'chip small', id: 'changes-state' }, '—')),
      this.counts = el('div', { class: 'change-counts', id: 'changes-counts' }),
      this.strip = el('div', { class: 'strip', id: 'changes-strip' }),
      this.bar = el('canvas', { id: 'changes-bar', width: 300, height: 14, title: 'stretches of the route: the worst change seen there' }),
      this.list = el('ul', { class: 'audit-findings', id: 'changes-list' }),
      this.flagged = el('div', { class: 'muted', id: 'changes-history' }));
    this.root.hidden = true;
    container?.append(this.root);
    map?.layers?.push((ctx, X, Y) => this.drawOnMap(ctx, X, Y));
    new ResizeObserver(() => this.drawBar()).observe(this.bar);
  }

  hide() { this.root.hidden = true; this.report = null; this.map?.draw(); }

  // Shows the change report of flight `f` (a row of GET /api/flights): repeats only.
  async show(f) {
    this.flight = f;
    this.report = null;
    this.history = null;
    this.root.hidden = false;
    this.state.textContent = 'reading…';
    this.counts.replaceChildren();
    this.list.replaceChildren();
    this.strip.replaceChildren();
    this.flagged.textContent = '';
    try {
      const report = await this.conn.flightChanges(f.id);
      if (this.flight !== f) return;  // another flight was opened meanwhile
      this.report = report;
    } catch (e) {
      this.state.textContent = e.status === 422 ? 'unreadable' : 'no report';
      this.log?.add('warn', `change report of ${f.id}: ${e.message}`);
      this.drawBar();
      return;
    }
    // The strip's thumbnails only while the route is in the library (a deleted one has none).
    try {
      this.routeKnown = Boolean(this.report.route_id) && (await this.conn.routes()).some((r) => r.id === this.report.route_id);
    } catch {
      this.routeKnown = false;
    }
    if (this.flight !== f) return;
    this.render();
    if (!this.report.route_id) return;
    try {
      const history = await this.conn.routeChanges(this.report.route_id);
      if (this.flight !== f) return;
      this.history = history;
      this.renderHistory();
    } catch (e) {
      this.log?.add('warn', `changes of route ${this.report.route_id}: ${e.message}`);
    }
  }

  render() {
    const r = this.report;
    this.state.textContent = `${r.ticks} localized ticks`;
    this.counts.replaceChildren(...COUNTS.map(([key, text]) => el('span', { class: 'chip small', 'data-change': key,
      'data-testid': `changes-${key}`, style: `border-color:${CHANGE_COLOR[key]}` }, `${text} `, el('b', {}, String(r.counts[key] ?? 0)))));
    const items = [];
    for (const o of r.objects) {
      if (o.change !== 'missing' && o.change !== 'displaced') continue;
      const seen = o.as_taught + o.displaced;
      items.push(el('li', { 'data-change': o.change },
        el('span', { class: 'sev', style: `color:${CHANGE_COLOR[o.change]}` }, o.change), ' ',
        el('b', {}, `${o.class} ${o.keyframes[0]}–${o.keyframes[1]}`),
        `: seen ${seen} of ${o.expected} ticks` + (o.change === 'displaced' ? `, ${o.offset.toFixed(1)} box sizes off, size ×${o.scale.toFixed(2)}` : '')));
    }
    for (const o of r.new_objects) {
      items.push(el('li', { 'data-change': 'new' }, el('span', { class: 'sev', style: `color:${CHANGE_COLOR.new}` }, 'new'), ' ',
        el('b', {}, `${o.class} ${o.keyframes[0]}–${o.keyframes[1]}`), `: seen in ${o.ticks} ticks`));
    }
    this.list.replaceChildren(...(items.length ? items : [el('li', { class: 'muted' }, 'every object it flew past was where taught')]));
    this.renderStrip();
    this.drawBar();
    this.map?.draw();
  }

  renderHistory() {
    const h = this.history;
    if (!h.flagged.length) {
      this.flagged.textContent = `over ${h.repeats} recorded repeats of the route: no object missing again and again`;
      return;
    }
    const lines = h.flagged.map((id) => {
      const o = h.objects[id];
      const on = o.relied_on_by.map((s) => `${s.keyframes[0]}–${s.keyframes[1]} (${Math.round(s.share * 100)} %)`).join(', ');
      return `${o.class} ${o.keyframes[0]}–${o.keyframes[1]}: missing in ${o.missing} of ${o.viewed}` + (on ? `; stretches relying on it: ${on}` : '');
    });
    this.flagged.replaceChildren(el('b', { 'data-testid': 'changes-flagged' }, `flagged over ${h.repeats} repeats: ${h.flagged.length}`),
      el('ul', {}, ...lines.map((t) => el('li', {}, t))));
  }

  // The route's keyframe strip, one thumbnail a stretch (its first keyframe), outlined with the
  // stretch's worst change.
  renderStrip() {
    const r = this.report;
    this.strip.replaceChildren(...r.stretches.map((s, i) => {
      const c = stretchChange(s);
      const title = `keyframes ${s.keyframes[0]}–${s.keyframes[1]}: ${s.ticks} ticks; ${s.as_taught} as taught, ` +
        `${s.displaced} displaced, ${s.missing} missing, ${s.new} new`;
      const img = el('img', { loading: 'lazy', alt: `stretch ${i}`, title, 'data-k': s.keyframes[0], 'data-change': c,
        style: `outline:2px solid ${CHANGE_COLOR[c]}` });
      if (this.routeKnown) img.src = this.conn.thumbnailUrl(r.route_id, s.keyframes[0]);
      img.addEventListener('error', () => { img.style.opacity = '0.2'; }, { once: true });
      return img;
    }));
  }

  drawBar() {
    const { ctx, w, h } = fitCanvas(this.bar, 300 / 14);
    ctx.fillStyle = '#1d2733';
    ctx.fillRect(0, 0, w, h);
    const r = this.report;
    if (!r?.keyframes) return;
    for (const s of r.stretches) {
      ctx.fillStyle = CHANGE_COLOR[stretchChange(s)];
      const x = (s.keyframes[0] / r.keyframes) * w;
      ctx.fillRect(x, 0, Math.max(1, ((s.keyframes[1] - s.keyframes[0] + 1) / r.keyframes) * w - 1), h);
    }
  }

  // On the map: each missing or displaced object where the drone was when it was taught.
  drawOnMap(ctx, X, Y) {
    const r = this.report;
    if (!r || this.root.hidden || !r.path?.length) return;
    ctx.save();
    ctx.lineWidth = 2;
    for (const o of r.objects) {
      if (o.change !== 'missing' && o.change !== 'displaced') continue;
      const p = r.path[o.keyframe];
      if (!p) continue;
      ctx.strokeStyle = CHANGE_COLOR[o.change];
      const x = X(p[0]), y = Y(p[1]);
      ctx.beginPath();
      if (o.change === 'missing') {
        ctx.moveTo(x - 5, y - 5); ctx.lineTo(x + 5, y + 5); ctx.moveTo(x + 5, y - 5); ctx.lineTo(x - 5, y + 5);
      } else {
        ctx.arc(x, y, 5, 0, 2 * Math.PI);
      }
      ctx.stroke();
    }
    ctx.restore();
  }
}
