// The only module that talks to the server (docs/api.md): REST with the token, the WebSocket
// stream with reconnect and backoff, and manual sticks with the deadman keep-alive.

const STICK_PERIOD_MS = 100;          // 10 Hz while any input is held; the deadman is 500 ms
const BACKOFF_MS = [250, 500, 1000, 2000, 4000, 8000];

export class ApiError extends Error {
  constructor(status, code, message, body = null) {
    super(message || code);
    this.status = status;
    this.code = code;
    this.body = body;  // the whole answer, e.g. the audit of a refused repeat
  }
}

// The token from `?token=` when the server did not already move it into the cookie.
function tokenFromUrl() {
  const params = new URLSearchParams(location.search);
  return params.get('token') || '';
}

export class Connection extends EventTarget {
  constructor({ base = '' } = {}) {
    super();
    this.base = base;
    this.token = tokenFromUrl();
    this.ws = null;
    this.connected = false;
    this.attempt = 0;
    this.hello = null;
    this.stick = { forward: 0, lateral: 0, vertical: 0, yaw_rate: 0 };
    this.stickTimer = null;
    this.reconnectTimer = null;
  }

  // ---- REST ---------------------------------------------------------------------------
  async request(method, path, body) {
    const headers = {};
    if (this.token) headers.Authorization = `Bearer ${this.token}`;
    const init = { method, headers, credentials: 'same-origin', cache: 'no-store' };
    if (body !== undefined) {
      headers['Content-Type'] = 'application/json';
      init.body = JSON.stringify(body);
    }
    let res;
    try {
      res = await fetch(this.base + path, init);
    } catch (e) {
      throw new ApiError(0, 'network', `server unreachable (${method} ${path})`);
    }
    const text = await res.text();
    let json;
    try { json = text ? JSON.parse(text) : null; } catch { json = null; }
    if (!res.ok) {
      const err = json && json.error ? json.error : { code: String(res.status), message: text };
      throw new ApiError(res.status, err.code, err.message, json);
    }
    return json;
  }

  whoami() { return this.request('GET', '/api/whoami'); }
  status() { return this.request('GET', '/api/status'); }
  world() { return this.request('GET', '/api/world'); }
  routes() { return this.request('GET', '/api/routes').then((r) => r.routes); }
  route(id) { return this.request('GET', `/api/routes/${encodeURIComponent(id)}`); }
  renameRoute(id, name) { return this.request('PATCH', `/api/routes/${encodeURIComponent(id)}`, { name }); }
  deleteRoute(id) { return this.request('DELETE', `/api/routes/${encodeURIComponent(id)}`); }
  teach(name, pilot) { return this.request('POST', '/api/teach', { name, pilot }); }
  teachStop() { return this.request('POST', '/api/teach/stop', {}); }
  // confirmAudit false: refused (409 audit_unconfirmed, with the audit) when the route has a
  // severe finding; true: flown anyway; undefined: not asked (the server does not audit).
  repeat(route, { confirmAudit } = {}) {
    return this.request('POST', '/api/repeat', confirmAudit === undefined ? { route } : { route, confirm_audit: confirmAudit });
  }
  // Keeps the route's last repeat, finished and not kept yet, as an experience (409 when none).
  keepExperience(id) { return this.request('POST', `/api/routes/${encodeURIComponent(id)}/experiences`, {}); }
  routeAudit(id) { return this.request('GET', `/api/routes/${encodeURIComponent(id)}/audit`); }
  flights() { return this.request('GET', '/api/flights').then((r) => r.flights); }
  flight(id) { return this.request('GET', `/api/flights/${encodeURIComponent(id)}`); }
  flightTimeline(id) { return this.request('GET', `/api/flights/${encodeURIComponent(id)}/timeline`); }
  flightTicks(id, from, to) { return this.request('GET', `/api/flights/${encodeURIComponent(id)}/ticks?from=${from}&to=${to}`); }
  // The heatmap recorded last at or before t (seconds on the flight's ticks' clock).
  flightHeatmap(id, t) { return this.request('GET', `/api/flights/${encodeURIComponent(id)}/heatmap?t=${t}`); }
  flightChanges(id) { return this.request('GET', `/api/flights/${encodeURIComponent(id)}/changes`); }
  routeChanges(id) { return this.request('GET', `/api/routes/${encodeURIComponent(id)}/changes`); }
  deleteFlight(id) { return this.request('DELETE', `/api/flights/${encodeURIComponent(id)}`); }
  stop() { return this.request('POST', '/api/stop', {}); }
  takeoff() { return this.request('POST', '/api/drone/takeoff', {}); }
  land() { return this.request('POST', '/api/drone/land', {}); }
  resetSimulator() { return this.request('POST', '/api/sim/reset', {}); }

  // Emergency goes out on every path at once: it must get through even if one is down.
  emergency() {
    this.send({ type: 'emergency' });
    return this.request('POST', '/api/drone/emergency', {});
  }

  // Media URLs: the cookie authenticates them (the console was opened with ?token=).
  // boxes=0: the console draws the detections itself (see docs/api.md, requested by the console);
  // c= makes every reconnection a new request.
  videoUrl() { return `${this.base}/api/video.mjpg?boxes=0&c=${Date.now()}`; }
  thumbnailUrl(id, k) {
    return `${this.base}/api/routes/${encodeURIComponent(id)}/keyframes/${k}/thumbnail.jpg`;
  }
  // The flight's camera JPEG recorded nearest t (seconds on its ticks' clock).
  flightImageUrl(id, t) { return `${this.base}/api/flights/${encodeURIComponent(id)}/image?t=${t}`; }
  resolve(path) { return this.base + path; }

  // ---- WebSocket stream -----------------------------------------------------------------
  // Events: 'open', 'close', and one per message type ('hello', 'state', 'heatmap', ...).
  connect() {
    clearTimeout(this.reconnectTimer);
    const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
    const host = this.base ? new URL(this.base).host : location.host;
    let ws;
    try {
      ws = new WebSocket(`${proto}//${host}/api/stream`);
    } catch {
      this.scheduleReconnect();
      return;
    }
    this.ws = ws;
    ws.onopen = () => {
      this.attempt = 0;
      this.connected = true;
      this.emit('open', {});
    };
    ws.onmessage = (ev) => {
      let msg;
      try { msg = JSON.parse(ev.data); } catch { return; }
      if (!msg || typeof msg.type !== 'string') return;
      if (msg.type === 'hello') this.hello = msg;
      this.emit(msg.type, msg);
    };
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.ws = null;
      const was = this.connected;
      this.connected = false;
      if (was) this.emit('close', {});
      this.scheduleReconnect();
    };
    ws.onerror = () => { /* onclose follows and reconnects */ };
  }

  scheduleReconnect() {
    const base = BACKOFF_MS[Math.min(this.attempt, BACKOFF_MS.length - 1)];
    this.attempt += 1;
    const delay = base * (0.75 + Math.random() * 0.5);
    this.emit('retry', { attempt: this.attempt, delay_ms: delay });
    this.reconnectTimer = setTimeout(() => this.connect(), delay);
  }

  send(msg) {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return false;
    this.ws.send(JSON.stringify(msg));
    return true;
  }

  emit(type, detail) { this.dispatchEvent(new CustomEvent(type, { detail })); }
  on(type, fn) { this.addEventListener(type, (ev) => fn(ev.detail)); }

  // ---- Manual sticks with the deadman -------------------------------------------------------
  // Call whenever the inputs change; while anything is non-zero the stick is repeated at
  // 10 Hz (the server hovers after deadman_ms without one), and one all-zero stick on release.
  setStick(stick) {
    const s = {
      forward: clampAxis(stick.forward), lateral: clampAxis(stick.lateral),
      vertical: clampAxis(stick.vertical), yaw_rate: clampAxis(stick.yaw_rate),
    };
    const active = Object.values(s).some((v) => v !== 0);
    const wasActive = this.stickTimer !== null;
    const changed = Object.keys(s).some((k) => s[k] !== this.stick[k]);
    this.stick = s;
    if (active) {
      if (changed || !wasActive) this.send({ type: 'stick', ...s });
      if (!wasActive) {
        this.stickTimer = setInterval(() => this.send({ type: 'stick', ...this.stick }), STICK_PERIOD_MS);
      }
    } else if (wasActive) {
      clearInterval(this.stickTimer);
      this.stickTimer = null;
      this.send({ type: 'stick', forward: 0, lateral: 0, vertical: 0, yaw_rate: 0 });
    }
  }
}

function clampAxis(v) {
  const x = Number(v) || 0;
  return Math.round(Math.max(-1, Math.min(1, x)) * 1000) / 1000;
}
