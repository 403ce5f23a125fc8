// The console's one copy of what the server said: the stream's hello, the newest state (the body
// of GET /api/status or a `state` message), the newest telemetry, whether the stream is up, the
// role, and the route library; and what follows from them (flying, can teach, can repeat, ...).
// app.js writes it from the protocol's events; the views read it and subscribe.

const ACTIVE = new Set(['teaching', 'relocalizing', 'repeating']);
const AIRBORNE = new Set(['takingoff', 'hovering', 'flying']);

export function isActive(state) { return ACTIVE.has(state); }

// The drone link's state in a telemetry message or a state's drone (connecting, connected, lost,
// reconnecting); from link_ok alone when a server sends no `link`.
export function linkOf(t) { return t?.link ?? (t?.link_ok === false ? 'lost' : 'connected'); }
// Whether the drone hears us; when it does not, its last reported state is stale.
export function linkUp(link) { return link === 'connecting' || link === 'connected'; }

export class Store {
  constructor() {
    this.hello = null;
    this.state = null;
    this.telemetry = null;
    this.online = false;
    this.role = null;
    this.routes = [];
    this.flying = null;  // the newest flying state, from a state or a telemetry message
    this.link = null;  // the drone link's state, from the same
    this.linkDownSince = null;  // Date.now() when this page saw the link go down; null while up
    this.listeners = new Set();
  }

  // fn(what, store, detail) after each change; `what` is 'hello', 'state' (detail.before: the
  // mission before), 'telemetry', 'online', 'role' or 'routes'. Returns the unsubscribe.
  subscribe(fn) {
    this.listeners.add(fn);
    return () => this.listeners.delete(fn);
  }

  notify(what, detail = {}) { for (const fn of [...this.listeners]) fn(what, this, detail); }

  setHello(hello) { this.hello = hello; this.notify('hello'); }
  setState(st) {
    if (!st || !st.mission) return;
    const before = this.state?.mission ?? null;
    this.state = st;
    this.observeDrone(st.drone);
    this.notify('state', { before });
  }
  setTelemetry(t) {
    this.telemetry = t;
    this.observeDrone(t);
    this.notify('telemetry');
  }
  // The flying state is unknown while the link is down: the drone may have landed or drifted.
  observeDrone(t) {
    if (t?.flying_state === undefined) return;
    const link = linkOf(t);
    if (!linkUp(link) && (this.link === null || linkUp(this.link))) this.linkDownSince = Date.now();
    if (linkUp(link)) this.linkDownSince = null;
    this.link = link;
    this.flying = linkUp(link) ? t.flying_state : 'unknown';
  }
  setOnline(online) { this.online = online; this.notify('online'); }
  setRole(role) {
    if (role === this.role) return;
    this.role = role;
    this.notify('role');
  }
  setRoutes(routes) { this.routes = routes; this.notify('routes'); }

  get mission() { return this.state?.mission ?? null; }
  get missionState() { return this.mission?.state ?? 'idle'; }
  get active() { return isActive(this.missionState); }
  get starting() { return Boolean(this.mission?.starting); }
  // The route being taught or repeated, while a mission is under way.
  get activeRouteId() { return this.active ? this.mission?.route?.id ?? null : null; }
  get flyingState() { return this.flying ?? 'landed'; }
  // Whole seconds since this page saw the drone link go down; null while it is up.
  get linkDownSeconds() { return this.linkDownSince === null ? null : Math.floor((Date.now() - this.linkDownSince) / 1000); }
  get airborne() { return AIRBORNE.has(this.flyingState); }
  get observer() { return this.role !== 'operator'; }
  // true or false once the server said, null before.
  get simulator() { return this.state ? Boolean(this.state.drone?.simulator) : null; }

  // What the operator may ask for now (the server still judges; these keep the obvious mistakes
  // off the buttons).
  get canTakeoff() { return !this.active && !this.starting && this.flyingState === 'landed'; }
  // Also when the state is unknown (a link coming back): the drone may be in the air.
  get canLand() { return this.airborne || this.flyingState === 'unknown'; }
  get canResetSimulator() { return !this.active && !this.starting && this.simulator !== false; }
  get canTeach() { return !this.active && !this.starting; }
  get canStopTeach() { return this.missionState === 'teaching'; }
  // The last repeat finished and the server still holds it for keeping as an experience.
  get canKeepExperience() { return this.missionState === 'finished' && Boolean(this.mission?.experience_to_keep && this.mission?.route); }
  get canRepeat() { return !this.active && !this.starting && this.routes.length > 0; }
}
