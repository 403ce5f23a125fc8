// A recorded flight played back (GET /api/flights/{id}/timeline, /ticks, /image; docs/api.md):
// the state bands over time, a scrubber, and at the scrubbed instant the camera frame with that
// tick's boxes, the match (keyframe and score, and their trace over time), the repeat's heatmap
// as recorded then (GET /heatmap, drawn as the live panel draws it), the matched keyframe's
// thumbnail and the map trail up to there; play at 1x-8x.
import { el, fitCanvas, drawBox, classColor, scoreColor, fmt } from './util.js';
import { HeatmapView } from './views/heatmap.js';

export const BAND_COLOR = {
  teaching: '#4cc2ff', relocalizing: '#ffb547', repeating: '#3ccf7a', lost: '#ff5c5c',
  finished: '#9b8cff', aborted: '#8a94a3', idle: '#3a4654',
};
const PAGE = 500;        // ticks per GET /ticks (the server's page)
const PLAY_STEP_MS = 100; // how often play moves the scrubber
const HEATMAPS_KEPT = 200; // recorded heatmaps kept fetched (about 5 KB each)

// The index of the element of the sorted `xs` nearest `x` (-1 when empty).
export function nearestIndex(xs, x) {
  if (!xs.length) return -1;
  let lo = 0, hi = xs.length - 1;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (xs[mid] < x) lo = mid + 1; else hi = mid;
  }
  return lo > 0 && x - xs[lo - 1] <= xs[lo] - x ? lo - 1 : lo;
}

// The index of the last element of the sorted `xs` at or before `x` (-1 when none is).
export function lastAtOrBefore(xs, x) {
  let lo = 0, hi = xs.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (xs[mid] <= x) lo = mid + 1; else hi = mid;
  }
  return lo - 1;
}

export class FlightReplay {
  // map: the MapView the trail is drawn on; container: where the panel goes.
  constructor(conn, log, { map, container } = {}) {
    this.conn = conn;
    this.log = log;
    this.map = map;
    this.timeline = null;
    this.pages = new Map();  // page number -> Promise of its ticks
    this.tick = null;
    this.t = 0;
    this.timer = null;
    this.routeKnown = false;
    this.root = el('div', { class: 'replay', id: 'flight-replay', 'data-testid': 'flight-replay' },
      el('h3', {}, 'Replay ', this.stateChip = el('span', { class: 'chip small', id: 'fr-state' }, '—')),
      this.bands = el('canvas', { id: 'fr-bands', class: 'fr-bands', width: 600, height: 22, title: 'the mission state over time; click to go there' }),
      el('div', { class: 'fr-controls' },
        this.playBtn = el('button', { type: 'button', id: 'fr-play', onclick: () => this.togglePlay() }, 'play'),
        ' ',
        this.speed = el('select', { id: 'fr-speed', title: 'playback speed' },
          ...[1, 2, 4, 8].map((x) => el('option', { value: x }, `${x}x`))),
        ' ',
        this.scrub = el('input', { type: 'range', id: 'fr-scrub', min: 0, max: 1, step: 0.01, value: 0 }),
        ' ',
        this.time = el('span', { id: 'fr-time', class: 'mono' }, '—')),
      el('div', { class: 'fr-views' },
        el('div', { class: 'fr-frame' },
          this.image = el('img', { id: 'fr-image', alt: 'the recorded camera frame' }),
          this.boxes = el('canvas', { id: 'fr-boxes', class: 'fr-boxes' }),
          this.noImage = el('div', { class: 'muted', id: 'fr-no-image' }, 'no camera image recorded')),
        el('div', { class: 'fr-match' },
          this.keyframe = el('img', { id: 'fr-keyframe', alt: 'the matched keyframe' }),
          this.matchText = el('div', { id: 'fr-match', class: 'muted' }, '—'))),
      el('div', { class: 'fr-heat' },
        el('div', {}, 'Relocalization then ', this.heatLabel = el('span', { id: 'fr-heatmap-label', class: 'muted' })),
        this.heatCanvas = el('canvas', { id: 'fr-heatmap', class: 'fr-heatmap', width: 520, height: 220 })),
      el('div', { class: 'muted' }, 'match score (line) and keyframe (dots) over time'),
      this.trace = el('canvas', { id: 'fr-trace', class: 'fr-trace', width: 600, height: 80 }));
    this.heatmap = new HeatmapView({ canvas: this.heatCanvas, label: this.heatLabel, empty: 'no heatmap recorded' });
    this.heatmaps = new Map();  // t_s of a recorded heatmap -> Promise of it
    this.heatmapAt = null;
    this.root.hidden = true;
    container?.append(this.root);
    this.scrub.addEventListener('input', () => this.seek(Number(this.scrub.value)));
    this.bands.addEventListener('click', (e) => this.seekAtX(e));
    this.trace.addEventListener('click', (e) => this.seekAtX(e));
    this.image.addEventListener('load', () => this.drawBoxes());
    map?.layers?.push((ctx, X, Y) => this.drawOnMap(ctx, X, Y));
    new ResizeObserver(() => { this.drawBands(); this.drawTrace(); this.drawBoxes(); }).observe(this.root);
  }

  hide() {
    this.pause();
    this.root.hidden = true;
    this.timeline = null;
    this.map?.draw();
  }

  // Shows the timeline of flight `f` (a row of GET /api/flights) at its first tick.
  async show(f) {
    this.pause();
    this.flight = f;
    this.timeline = null;
    this.tick = null;
    this.pages = new Map();
    this.root.hidden = false;
    this.stateChip.textContent = 'reading…';
    try {
      const tl = await this.conn.flightTimeline(f.id);
      if (this.flight !== f) return;  // another flight was opened meanwhile
      this.timeline = tl;
    } catch (e) {
      if (this.flight !== f) return;
      this.stateChip.textContent = e.status === 422 ? 'unreadable' : 'no timeline';
      this.log?.add('warn', `timeline of ${f.id}: ${e.message}`);
      return;
    }
    try {
      this.routeKnown = Boolean(this.timeline.route_id) && this.timeline.kind === 'repeat' &&
        (await this.conn.routes()).some((r) => r.id === this.timeline.route_id);
    } catch {
      this.routeKnown = false;
    }
    const tl = this.timeline;
    this.scrub.min = tl.from_s;
    this.scrub.max = tl.to_s;
    this.noImage.hidden = tl.images.length > 0;
    this.image.hidden = !tl.images.length;
    this.image.removeAttribute('src');
    this.wanted = null;
    this.keyframe.removeAttribute('src');
    this.heatmaps = new Map();
    this.heatmapAt = null;
    this.heatmap.clear(tl.kind === 'teach' ? 'a teach: no heatmap' : 'no heatmap recorded');
    await this.seek(tl.from_s);
  }

  seekAtX(e) {
    if (!this.timeline) return;
    const r = e.currentTarget.getBoundingClientRect();
    const tl = this.timeline;
    this.seek(tl.from_s + (tl.to_s - tl.from_s) * Math.max(0, Math.min(1, (e.clientX - r.left) / r.width)));
  }

  // The tick nearest t: its page of ticks is fetched once.
  async tickAt(t) {
    const s = this.timeline.samples;
    const i = nearestIndex(s.t_s, t);
    if (i < 0) return null;
    // Samples may be a spread of the ticks: interpolate the index between the two around t.
    const j = s.t_s[i] <= t ? Math.min(i + 1, s.t_s.length - 1) : Math.max(i - 1, 0);
    const [a, b] = i <= j ? [i, j] : [j, i];
    const span = s.t_s[b] - s.t_s[a];
    const guess = span > 0 ? Math.round(s.tick[a] + (s.tick[b] - s.tick[a]) * (t - s.t_s[a]) / span) : s.tick[i];
    const page = Math.floor(Math.max(0, guess) / PAGE);
    if (!this.pages.has(page)) {
      const id = this.timeline.id;
      this.pages.set(page, this.conn.flightTicks(id, page * PAGE, (page + 1) * PAGE).then((r) => r.ticks)
        .catch((e) => { this.pages.delete(page); throw e; }));
    }
    const ticks = await this.pages.get(page);
    if (!ticks.length) return null;
    return ticks[nearestIndex(ticks.map((k) => k.t_s), t)];
  }

  async seek(t) {
    const tl = this.timeline;
    if (!tl) return;
    this.t = Math.max(tl.from_s, Math.min(tl.to_s, t));
    this.scrub.value = this.t;
    this.time.textContent = `${fmt(this.t - tl.from_s, 1)} / ${fmt(tl.to_s - tl.from_s, 1)} s`;
    const band = tl.bands.find((b) => this.t <= b.to_s) ?? tl.bands[tl.bands.length - 1];
    this.stateChip.textContent = band ? band.state : '—';
    if (tl.images.length) {
      const at = tl.images[nearestIndex(tl.images, this.t)];
      this.showImage(this.conn.flightImageUrl(tl.id, at), at);
    }
    this.showHeatmap(this.t);
    this.drawBands();
    this.drawTrace();
    this.map?.draw();
    const asked = this.t;
    let tick = null;
    try {
      tick = await this.tickAt(asked);
    } catch (e) {
      this.log?.add('warn', `ticks of ${tl.id}: ${e.message}`);
    }
    if (this.timeline !== tl || this.t !== asked) return;  // moved on meanwhile
    this.tick = tick;
    this.showMatch();
    this.drawBoxes();
  }

  // Loads the frame aside and shows it once whole, so that playing never flashes an empty frame.
  showImage(src, at) {
    if (this.wanted === src) return;
    this.wanted = src;
    const next = new Image();
    next.onload = () => {
      if (this.wanted !== src) return;
      this.image.src = src;
      this.image.dataset.t = at;
    };
    next.onerror = () => { if (this.wanted === src) this.log?.add('warn', `the camera image at ${at} s could not be loaded`); };
    next.src = src;
  }

  // The heatmap recorded last at or before t; each one is fetched once.
  showHeatmap(t) {
    const tl = this.timeline;
    const times = tl.heatmaps ?? [];
    const i = lastAtOrBefore(times, t);
    const at = i < 0 ? null : times[i];
    if (at === this.heatmapAt && at !== null) return;
    this.heatmapAt = at;
    if (at === null) {
      this.heatmap.clear(times.length ? 'no heatmap yet at this instant' : (tl.kind === 'teach' ? 'a teach: no heatmap' : 'no heatmap recorded'));
      return;
    }
    if (!this.heatmaps.has(at)) {
      if (this.heatmaps.size >= HEATMAPS_KEPT) this.heatmaps.delete(this.heatmaps.keys().next().value);
      this.heatmaps.set(at, this.conn.flightHeatmap(tl.id, at).catch((e) => { this.heatmaps.delete(at); throw e; }));
    }
    this.heatmaps.get(at).then((msg) => {
      if (this.timeline === tl && this.heatmapAt === at) this.heatmap.onHeatmap(msg);
    }).catch((e) => {
      if (this.timeline !== tl || this.heatmapAt !== at) return;
      this.heatmap.clear('the heatmap could not be read');
      this.log?.add('warn', `heatmap of ${tl.id} at ${at} s: ${e.message}`);
    });
  }

  showMatch() {
    const k = this.tick?.keyframe ?? this.tick?.match?.index ?? null;
    const m = this.tick?.match;
    this.matchText.textContent = k === null
      ? (this.timeline.kind === 'teach' ? 'a teach: nothing to match' : 'no keyframe matched yet')
      : `keyframe ${k}${m ? ` — score ${fmt(m.score, 2)}, ${m.localized ? 'localized' : 'not localized'}` : ''}`;
    if (k === null || !this.routeKnown) {
      this.keyframe.hidden = true;
      return;
    }
    const src = this.conn.thumbnailUrl(this.timeline.route_id, k);
    if (this.keyframe.getAttribute('src') !== src) this.keyframe.setAttribute('src', src);
    this.keyframe.hidden = false;
  }

  togglePlay() {
    if (this.timer) this.pause();
    else this.play();
  }

  play() {
    const tl = this.timeline;
    if (!tl || this.timer) return;
    if (this.t >= tl.to_s) this.seek(tl.from_s);
    this.playBtn.textContent = 'pause';
    this.timer = setInterval(() => {
      const next = this.t + Number(this.speed.value) * PLAY_STEP_MS / 1000;
      this.seek(next);
      if (next >= tl.to_s) this.pause();
    }, PLAY_STEP_MS);
  }

  pause() {
    clearInterval(this.timer);
    this.timer = null;
    this.playBtn.textContent = 'play';
  }

  // x of time t on a canvas w wide.
  xOf(t, w) {
    const tl = this.timeline;
    return tl.to_s > tl.from_s ? (t - tl.from_s) / (tl.to_s - tl.from_s) * w : 0;
  }

  drawBands() {
    if (this.root.hidden) return;
    const { ctx, w, h } = fitCanvas(this.bands);
    ctx.clearRect(0, 0, w, h);
    const tl = this.timeline;
    if (!tl) return;
    for (const b of tl.bands) {
      ctx.fillStyle = BAND_COLOR[b.state] ?? '#666';
      const x1 = this.xOf(b.from_s, w), x2 = this.xOf(b.to_s, w);
      ctx.fillRect(x1, 0, Math.max(1, x2 - x1), h);
    }
    this.cursor(ctx, w, h);
  }

  cursor(ctx, w, h) {
    ctx.fillStyle = '#fff';
    ctx.fillRect(this.xOf(this.t, w) - 1, 0, 2, h);
  }

  drawTrace() {
    if (this.root.hidden) return;
    const { ctx, w, h } = fitCanvas(this.trace);
    ctx.fillStyle = '#11161d';
    ctx.fillRect(0, 0, w, h);
    const tl = this.timeline;
    if (!tl) return;
    const s = tl.samples;
    const keyframes = Math.max(1, tl.path.length - 1, ...s.keyframe.filter((k) => k !== null));
    ctx.fillStyle = '#4cc2ff';
    s.keyframe.forEach((k, i) => { if (k !== null) ctx.fillRect(this.xOf(s.t_s[i], w) - 1, h - 2 - (h - 4) * k / keyframes, 2, 2); });
    ctx.lineWidth = 1.5;
    let open = false;
    s.score.forEach((v, i) => {
      if (v === null) { open = false; return; }
      const x = this.xOf(s.t_s[i], w), y = h - 2 - (h - 4) * v;
      ctx.strokeStyle = scoreColor(v);
      if (open) { ctx.lineTo(x, y); ctx.stroke(); }
      ctx.beginPath();
      ctx.moveTo(x, y);
      open = true;
    });
    this.cursor(ctx, w, h);
  }

  // The scrubbed tick's detections over the recorded frame (boxes in camera pixels).
  drawBoxes() {
    if (this.root.hidden || !this.timeline) return;
    const img = this.image;
    const w = img.clientWidth, h = img.clientHeight;
    this.boxes.style.width = `${w}px`;
    this.boxes.style.height = `${h}px`;
    const { ctx } = fitCanvas(this.boxes);
    ctx.clearRect(0, 0, w, h);
    const cam = this.timeline.camera;
    if (!this.tick || !w || !cam?.width_px) return;
    const sx = w / cam.width_px, sy = h / cam.height_px;
    for (const d of this.tick.detections ?? []) drawBox(ctx, d.box, sx, sy, classColor(d.class), `${d.class} ${Math.round(d.confidence * 100)}%`);
  }

  // The trail up to the scrubbed instant, and where the drone was then.
  drawOnMap(ctx, X, Y) {
    const tl = this.timeline;
    if (!tl || this.root.hidden) return;
    const s = tl.samples;
    ctx.save();
    ctx.strokeStyle = '#ff7bd5';
    ctx.lineWidth = 2;
    ctx.beginPath();
    let last = null;
    for (let i = 0; i < s.t_s.length && s.t_s[i] <= this.t; ++i) {
      if (s.x[i] === null) continue;
      if (last) ctx.lineTo(X(s.x[i]), Y(s.y[i])); else ctx.moveTo(X(s.x[i]), Y(s.y[i]));
      last = [s.x[i], s.y[i]];
    }
    ctx.stroke();
    if (last) {
      ctx.fillStyle = '#ff7bd5';
      ctx.beginPath();
      ctx.arc(X(last[0]), Y(last[1]), 5, 0, 2 * Math.PI);
      ctx.fill();
    }
    ctx.restore();
  }
}
