// The route library: list, rename, delete (confirmed), and open one to scrub its keyframes as
// a strip of thumbnails with their objects.
import { $, el, fitCanvas, drawBox, classColor, objectLabel, fmt, tableBody } from '../util.js';

export class RoutesView {
  constructor(conn, store, log, { onRepeat, onOpen } = {}) {
    this.conn = conn;
    this.store = store;
    this.log = log;
    this.onRepeat = onRepeat;
    this.onOpen = onOpen;
    this.routes = [];
    this.detail = null;
    this.k = 0;
    this.activeId = null;
    store.subscribe((what) => {
      if (what === 'routes') this.setRoutes(store.routes);
      else if (what === 'state') this.setActive(store.activeRouteId);
      else if (what === 'role') this.render();
    });
    this.thumb = new Image();
    this.thumb.onload = () => this.drawKeyframe();
    this.thumb.onerror = () => this.drawKeyframe();
    $('rd-slider').addEventListener('input', (e) => this.select(Number(e.target.value)));
    $('rd-canvas').addEventListener('wheel', (e) => { e.preventDefault(); this.select(this.k + Math.sign(e.deltaY)); }, { passive: false });
    new ResizeObserver(() => this.drawKeyframe()).observe($('rd-canvas'));
  }

  setActive(id) {
    if (id === this.activeId) return;
    this.activeId = id;
    this.render();
  }

  setRoutes(routes) {
    this.routes = routes;
    this.render();
    if (this.detail && !routes.some((r) => r.id === this.detail.id)) this.close();
  }

  render() {
    const body = tableBody('routes-body', this.routes, 5, 'no routes yet — teach one');
    if (!body) return;
    for (const r of [...this.routes].reverse()) {
      const len = r.metadata?.length_m;
      const date = r.created_utc ? new Date(r.created_utc) : null;
      const when = date && !Number.isNaN(date.getTime())
        ? date.toLocaleString([], { year: 'numeric', month: 'short', day: 'numeric', hour: '2-digit', minute: '2-digit', hour12: false })
        : (r.created_utc || '—');
      const tr = el('tr', { 'data-route': r.id, class: r.id === this.activeId ? 'active' : '' },
        el('td', { title: r.id }, r.name),
        el('td', { class: 'num' }, r.keyframe_count),
        el('td', { class: 'num' }, len !== undefined ? fmt(len, 1, ' m') : '—'),
        el('td', {}, when),
        el('td', { class: 'actions' },
          el('button', { type: 'button', onclick: () => this.open(r.id) }, 'open'),
          ' ',
          el('button', { type: 'button', class: 'ctl', onclick: () => this.onRepeat?.(r.id) }, 'repeat'),
          ' ',
          el('button', { type: 'button', class: 'ctl', onclick: () => this.rename(r) }, 'rename'),
          ' ',
          el('button', { type: 'button', class: 'ctl', onclick: () => this.remove(r) }, 'delete')));
      if (this.store.observer) for (const b of tr.querySelectorAll('.ctl')) b.disabled = true;
      body.append(tr);
    }
  }

  async refresh() {
    try {
      const routes = await this.conn.routes();
      this.store.setRoutes(routes);
      return routes;
    } catch (e) {
      this.log.add('error', `routes: ${e.message}`);
      return null;
    }
  }

  async rename(r) {
    const name = window.prompt(`New name for “${r.name}” (id ${r.id} stays):`, r.name);
    if (name === null || !name.trim() || name.trim() === r.name) return;
    try {
      await this.conn.renameRoute(r.id, name.trim());
      this.log.add('info', `renamed ${r.id} to “${name.trim()}”`);
    } catch (e) {
      this.log.add('error', `rename ${r.id}: ${e.message}`);
    }
    this.refresh();
  }

  async remove(r) {
    if (!window.confirm(`Delete the route “${r.name}” (${r.keyframe_count} keyframes)? This cannot be undone.`)) return;
    try {
      await this.conn.deleteRoute(r.id);
      this.log.add('info', `deleted ${r.id}`);
    } catch (e) {
      this.log.add('error', `delete ${r.id}: ${e.message}`);
    }
    this.refresh();
  }

  async open(id) {
    try {
      this.detail = await this.conn.route(id);
    } catch (e) {
      this.log.add('error', `open ${id}: ${e.message}`);
      return;
    }
    const d = this.detail;
    this.onOpen?.(d);
    $('route-detail').hidden = false;
    $('rd-title').textContent = `${d.name} — ${d.keyframe_count} keyframes` +
      (d.metadata?.pilot ? ` · ${d.metadata.pilot}` : '') + (d.metadata?.world ? ` · ${d.metadata.world}` : '');
    $('rd-slider').max = String(Math.max(0, d.keyframes.length - 1));
    const strip = $('rd-strip');
    strip.replaceChildren();
    const every = Math.max(1, Math.ceil(d.keyframes.length / 120));  // at most ~120 thumbnails
    for (const kf of d.keyframes) {
      if (kf.index % every !== 0) continue;
      const img = el('img', { loading: 'lazy', alt: `keyframe ${kf.index}`, title: `keyframe ${kf.index}`,
        'data-k': kf.index, src: this.conn.thumbnailUrl(d.id, kf.index) });
      img.addEventListener('click', () => this.select(kf.index));
      img.addEventListener('error', () => { img.style.opacity = '0.2'; }, { once: true });
      strip.append(img);
    }
    this.select(0);
  }

  close() { this.detail = null; $('route-detail').hidden = true; }

  select(k) {
    const d = this.detail;
    if (!d || !d.keyframes.length) return;
    this.k = Math.max(0, Math.min(d.keyframes.length - 1, k));
    $('rd-slider').value = String(this.k);
    for (const img of $('rd-strip').children) img.classList.toggle('sel', Number(img.dataset.k) === this.k);
    const kf = d.keyframes[this.k];
    const pose = kf.pose ? ` · pose ${fmt(kf.pose.x)}, ${fmt(kf.pose.y)}, ${fmt(kf.pose.z)} m` : '';
    $('rd-info').textContent = `keyframe ${kf.index} · t ${fmt(kf.timestamp_s, 2, ' s')}${pose}`;
    const list = $('rd-objects');
    list.replaceChildren(...(kf.objects.length
      ? kf.objects.map((o) => el('li', { style: `color:${classColor(o.class_name)}` }, objectLabel(o)))
      : [el('li', { class: 'muted' }, 'no objects')]));
    this.thumb.src = this.conn.thumbnailUrl(d.id, kf.index);
    this.drawKeyframe();
  }

  drawKeyframe() {
    const d = this.detail;
    if (!d) return;
    const cam = d.camera || { width_px: 856, height_px: 480 };
    const { ctx, w, h } = fitCanvas($('rd-canvas'), cam.width_px / cam.height_px);
    ctx.fillStyle = '#000';
    ctx.fillRect(0, 0, w, h);
    if (this.thumb.complete && this.thumb.naturalWidth) ctx.drawImage(this.thumb, 0, 0, w, h);
    else {
      ctx.fillStyle = '#8b98a8';
      ctx.font = '13px "DejaVu Sans", sans-serif';
      ctx.textAlign = 'center';
      ctx.fillText('no thumbnail', w / 2, h / 2);
      ctx.textAlign = 'left';
    }
    const kf = d.keyframes[this.k];
    if (!kf) return;
    const sx = w / cam.width_px, sy = h / cam.height_px;
    for (const o of kf.objects) drawBox(ctx, o.box, sx, sy, classColor(o.class_name), objectLabel(o));
  }
}
