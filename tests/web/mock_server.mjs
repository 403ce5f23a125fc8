// A small stand-in for `semvtr serve` implementing the docs/api.md contract (REST, the
// WebSocket stream, MJPEG video), with a fake simulator: for developing the console and for
// fast UI tests. Loopback only.
//   node mock_server.mjs [--port N] [--web DIR]     prints the operator and observer URLs
import http from 'node:http';
import crypto from 'node:crypto';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import jpeg from 'jpeg-js';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const CAM = { width_px: 856, height_px: 480 };
const TICK_MS = 100;
const MIME = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.json': 'application/json', '.png': 'image/png', '.svg': 'image/svg+xml' };

const WORLD = {
  name: 'sfu-arena', description: 'mock arena',
  arena: { min: [-1, -1], max: [9, 7], ceiling_m: 3.0 },
  walls: [{ id: 'w1', from: [-0.5, -0.5], to: [8.5, -0.5], height_m: 2.5 },
    { id: 'w2', from: [8.5, -0.5], to: [8.5, 6.5], height_m: 2.5 },
    { id: 'w3', from: [8.5, 6.5], to: [-0.5, 6.5], height_m: 2.5 },
    { id: 'w4', from: [-0.5, 6.5], to: [-0.5, -0.5], height_m: 2.5 }],
  objects: [
    { id: 'chair-1', class: 'chair', class_id: 56, position: [2, 1, 0], size: [0.5, 0.5, 0.9], yaw_deg: 30 },
    { id: 'plant-1', class: 'potted plant', class_id: 58, position: [5, -0.1, 0], size: [0.4, 0.4, 1.0], yaw_deg: 0 },
    { id: 'tv-1', class: 'tv', class_id: 62, position: [7.2, 2, 1], size: [0.1, 1.0, 0.6], yaw_deg: 90 },
    { id: 'couch-1', class: 'couch', class_id: 57, position: [4.5, 5.5, 0], size: [2.0, 0.8, 0.8], yaw_deg: 0 },
    { id: 'person-1', class: 'person', class_id: 0, position: [1.5, 4.5, 0], size: [0.4, 0.3, 1.7], yaw_deg: 0 }],
  teach: { path: [[0, 0], [6, 0], [6, 4], [2, 4]], altitude_m: 1.5, speed_mps: 0.2, corner_radius_m: 0.5 },
  repeat: { start_radius_m: 0.5, success_radius_m: 0.5 },
};

function pathPoint(pts, s) {  // the point at arc length s along a polyline, and its heading
  for (let i = 1; i < pts.length; i += 1) {
    const [ax, ay] = pts[i - 1], [bx, by] = pts[i];
    const L = Math.hypot(bx - ax, by - ay);
    if (s <= L || i === pts.length - 1) {
      const t = Math.min(1, s / L);
      return { x: ax + (bx - ax) * t, y: ay + (by - ay) * t, yaw: Math.atan2(by - ay, bx - ax), done: i === pts.length - 1 && s >= L };
    }
    s -= L;
  }
  return { x: pts[0][0], y: pts[0][1], yaw: 0, done: true };
}

// Fake detections: each world object in front of the drone becomes a box.
function detect(pose) {
  const out = [];
  for (const o of WORLD.objects) {
    const dx = o.position[0] - pose.x, dy = o.position[1] - pose.y;
    const d = Math.hypot(dx, dy);
    let bearing = Math.atan2(dy, dx) - pose.yaw;
    bearing = Math.atan2(Math.sin(bearing), Math.cos(bearing));
    if (Math.abs(bearing) > 0.9 || d < 0.3) continue;
    const cx = CAM.width_px / 2 - (bearing / 0.9) * (CAM.width_px / 2);
    const size = Math.min(300, 220 / d);
    const cy = CAM.height_px * 0.55;
    out.push({ class_id: o.class_id, class_name: o.class,
      box: [cx - size / 2, cy - size * 0.7, cx + size / 2, cy + size * 0.7].map((v) => Math.round(v)),
      confidence: Math.round((0.95 - Math.min(0.5, d * 0.06)) * 100) / 100, kept: d < 7 });
  }
  return out;
}

function renderFrame(objects, t) {
  const W = 428, H = 240, sx = W / CAM.width_px;  // half size: cheap to encode
  const data = Buffer.alloc(W * H * 4);
  for (let y = 0; y < H; y += 1) {
    for (let x = 0; x < W; x += 1) {
      const i = (y * W + x) * 4;
      const floor = y > H * 0.6;
      data[i] = floor ? 70 + (y - H * 0.6) * 0.6 : 40 + ((x + t * 20) % 80);
      data[i + 1] = floor ? 60 : 55 + y * 0.2;
      data[i + 2] = floor ? 50 : 90 + y * 0.3;
      data[i + 3] = 255;
    }
  }
  for (const o of objects) {
    const c = crypto.createHash('md5').update(o.class_name).digest();
    const [x1, y1, x2, y2] = o.box.map((v) => Math.round(v * sx));
    for (let y = Math.max(0, y1); y < Math.min(H, y2); y += 1) {
      for (let x = Math.max(0, x1); x < Math.min(W, x2); x += 1) {
        const i = (y * W + x) * 4;
        data[i] = c[0]; data[i + 1] = c[1]; data[i + 2] = c[2];
      }
    }
  }
  return jpeg.encode({ data, width: W, height: H }, 60).data;
}

// ---- a minimal WebSocket (RFC 6455) -----------------------------------------------------------
function wsAccept(req, socket, onMessage) {
  const key = req.headers['sec-websocket-key'];
  const accept = crypto.createHash('sha1').update(`${key}258EAFA5-E914-47DA-95CA-C5AB0DC85B11`).digest('base64');
  socket.write(`HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: ${accept}\r\n\r\n`);
  socket.setNoDelay(true);
  let buf = Buffer.alloc(0);
  const ws = {
    open: true,
    send(text) {
      if (!ws.open) return;
      const payload = Buffer.from(text);
      const n = payload.length;
      const head = n < 126 ? Buffer.from([0x81, n]) : n < 65536 ? Buffer.from([0x81, 126, n >> 8, n & 255])
        : Buffer.concat([Buffer.from([0x81, 127, 0, 0, 0, 0]), Buffer.from([n >>> 24, (n >> 16) & 255, (n >> 8) & 255, n & 255])]);
      socket.write(Buffer.concat([head, payload]));
    },
    close() { if (ws.open) { ws.open = false; socket.end(Buffer.from([0x88, 0])); setTimeout(() => socket.destroy(), 50); } },
  };
  socket.on('data', (chunk) => {
    buf = Buffer.concat([buf, chunk]);
    for (;;) {
      if (buf.length < 2) return;
      const op = buf[0] & 15, masked = buf[1] & 128;
      let n = buf[1] & 127, off = 2;
      if (n === 126) { if (buf.length < 4) return; n = buf.readUInt16BE(2); off = 4; }
      else if (n === 127) { if (buf.length < 10) return; n = Number(buf.readBigUInt64BE(2)); off = 10; }
      const mask = masked ? buf.subarray(off, off + 4) : null;
      off += masked ? 4 : 0;
      if (buf.length < off + n) return;
      const payload = Buffer.from(buf.subarray(off, off + n));
      if (mask) for (let i = 0; i < n; i += 1) payload[i] ^= mask[i & 3];
      buf = buf.subarray(off + n);
      if (op === 8) { ws.close(); socket.destroy(); return; }
      if (op === 9) { socket.write(Buffer.concat([Buffer.from([0x8a, payload.length]), payload])); continue; }
      if (op === 1) onMessage(payload.toString('utf8'));
    }
  });
  socket.on('close', () => { ws.open = false; });
  socket.on('error', () => { ws.open = false; });
  return ws;
}

// ---- the mock ----------------------------------------------------------------------------------
export async function startMock({ port = 0, webDir = path.resolve(HERE, '../../web'), tokens } = {}) {
  const tok = tokens || { operator: 'op-' + crypto.randomBytes(8).toString('hex'), observer: 'ob-' + crypto.randomBytes(8).toString('hex') };
  const received = [];  // every control call and stream message, for the tests
  const routes = new Map();
  // Two recorded flights (GET /api/flights), oldest first.
  const flights = [
    { id: '20261222-100000-000-teach', kind: 'teach', route_id: 'mock-loop', route_name: 'Mock loop', started_utc: '2026-12-22T10:00:00.000Z',
      duration_s: 42, ticks: 630, outcome: 'taught', recording: false, bytes: 310000, reason: 'teaching finished', images: 42,
      relocalized: [], lost: [], problems: [] },
    { id: '20261222-101000-000-repeat', kind: 'repeat', route_id: 'mock-loop', route_name: 'Mock loop', started_utc: '2026-12-22T10:10:00.000Z',
      duration_s: 51.5, ticks: 772, outcome: 'finished', recording: false, bytes: 560000, reason: 'reached the end', images: 52,
      relocalized: [{ tick: 31, t_s: 2.1, keyframe: 4 }], lost: [{ tick: 400, t_s: 26.7, keyframe: 88 }], problems: [] },
  ];
  // GET /api/flights/{id}/changes of a mock repeat: 100 keyframes, a chair as taught, a bottle
  // displaced, a cup missing, a new tv; two stretches.
  const MOCK_CHANGES = (f) => ({
    id: f.id, route_id: f.route_id, route_name: f.route_name, outcome: f.outcome, keyframes: 100, ticks: 120, ignored_ticks: 0,
    counts: { as_taught: 1, displaced: 1, missing: 1, not_viewed: 0, new: 1 },
    objects: [
      { id: 0, class: 'chair', class_id: 56, keyframes: [0, 60], seen_in_keyframes: 58, keyframe: 30, box: [10, 10, 50, 60], change: 'as_taught', expected: 70, as_taught: 65, displaced: 1, offset: 0.7, scale: 1 },
      { id: 1, class: 'bottle', class_id: 39, keyframes: [20, 70], seen_in_keyframes: 45, keyframe: 45, box: [100, 10, 120, 60], change: 'displaced', expected: 60, as_taught: 5, displaced: 40, offset: 1.8, scale: 1.1 },
      { id: 2, class: 'cup', class_id: 41, keyframes: [50, 99], seen_in_keyframes: 48, keyframe: 75, box: [200, 10, 230, 40], change: 'missing', expected: 55, as_taught: 1, displaced: 0, offset: 0, scale: 1 },
    ],
    new_objects: [{ class: 'tv', class_id: 62, keyframes: [60, 80], ticks: 22, box: [250, 50, 300, 90] }],
    stretches: [
      { keyframes: [0, 49], ticks: 60, as_taught: 1, displaced: 1, missing: 0, not_viewed: 0, new: 0, objects: [0, 1] },
      { keyframes: [50, 99], ticks: 60, as_taught: 1, displaced: 1, missing: 1, not_viewed: 0, new: 1, objects: [0, 1, 2] },
    ],
    path: Array.from({ length: 100 }, (_, k) => [1 + k * 0.05, 1]), problems: [],
  });
  const sim = {
    mission: { state: 'idle', reason: '', pilot: 'none', starting: null, route: null, keyframe: null, score: null, localized: false, progress: null, elapsed_s: null, experience_to_keep: false },
    drone: { description: 'simulator (mock sfu-arena)', simulator: true, flying_state: 'landed', battery_percent: 97,
      altitude_m: 0, roll_rad: 0, pitch_rad: 0, yaw_rad: 0, speed_x_mps: 0, speed_y_mps: 0, speed_z_mps: 0, link_ok: true, link: 'connected', alerts: [] },
    pose: { x: 0, y: 0, z: 0, yaw: 0 }, s: 0, started: 0, teachRoute: null, repeatRoute: null, k: 0, history: [],
    stick: null, stickAt: 0, frame: null, objects: [],
  };
  const clients = new Set();
  const videoClients = new Set();
  const now = () => Date.now() / 1000;
  // Simulated frames come with their detections: the detector is not in use (null).
  const status = () => ({ mission: { ...sim.mission }, drone: { ...sim.drone }, camera: CAM, detector: null });
  const broadcast = (msg) => { const s = JSON.stringify({ t: now(), ...msg }); for (const c of clients) c.send(s); };
  const logMsg = (level, message) => broadcast({ type: 'log', level, message });
  // GET /api/routes/{id}/audit of a mock route: a diagonal, its first fifth alike to its middle
  // (a severe look-alike), as docs/api.md shapes it.
  const mockAudit = (r) => {
    const n = r.keyframes.length, cells = Math.min(n, 60), bin = Math.max(1, Math.ceil(n / 60));
    const values = [];
    for (let i = 0; i < cells; i++) for (let j = 0; j < cells; j++) values.push(Math.max(0, 255 - 40 * Math.abs(i - j)) || ((i + j) % 7) * 9);
    const a = Math.floor(n / 5), mid = Math.floor(n / 2);
    const findings = n < 10 ? [] : [
      { kind: 'look_alike', severity: 'severe', keyframes: [0, a], like: [mid, mid + a], score: 0.9, reference: 0.8,
        what: `keyframes 0-${a} score like keyframes ${mid}-${mid + a}`, action: 'add a landmark there' },
      { kind: 'few_objects', severity: 'warning', keyframes: [a + 1, a + 3], score: 1, reference: 2,
        what: `keyframes ${a + 1}-${a + 3} see 1.0 objects on average`, action: 'teach past more objects here' }];
    return { route: r.id, readable: true, keyframes: n, worst: findings.length ? 'severe' : null, findings,
      matrix: { keyframes: n, bin, cells, scale: 255, values } };
  };
  const routesChanged = (change, route) => broadcast({ type: 'routes_changed', change, route });
  const manifest = (r) => ({ id: r.id, name: r.name, created_utc: r.created_utc, keyframe_count: r.keyframes.length, camera: CAM, metadata: r.metadata });
  const routeRef = (r) => (r ? { id: r.id, name: r.name, keyframe_count: r.keyframes.length } : null);
  const active = () => ['teaching', 'relocalizing', 'repeating'].includes(sim.mission.state);

  function slug(name) {
    const base = name.toLowerCase().replace(/[^a-z0-9_.-]+/g, '-').replace(/^[-.]+|-+$/g, '').slice(0, 56) || 'route';
    let id = base, i = 2;
    while (routes.has(id)) id = `${base}-${i++}`;
    return id;
  }

  function airborne() {
    if (sim.drone.flying_state === 'landed' || sim.drone.flying_state === 'emergency') {
      sim.drone.flying_state = 'hovering';
      sim.drone.altitude_m = 1.5;
      sim.pose.z = 1.5;
    }
  }

  function endTeach(reason) {
    const r = sim.teachRoute;
    r.metadata.duration_s = Math.round((now() - sim.started) * 10) / 10;
    r.metadata.length_m = Math.round(sim.s * 10) / 10;
    sim.mission = { ...sim.mission, state: 'idle', reason, pilot: 'none', elapsed_s: null };
    sim.drone.flying_state = 'hovering';
    sim.teachRoute = null;
    logMsg('info', `route ${r.id} saved (${r.keyframes.length} keyframes)`);
    routesChanged('saved', r.id);
    return r;
  }

  function stopMission(reason) {
    if (sim.mission.state === 'teaching') endTeach(reason);
    else if (active()) sim.mission = { ...sim.mission, state: 'aborted', reason, keyframe: null, score: null, progress: null };
    sim.repeatRoute = null;
    if (sim.drone.flying_state === 'flying') sim.drone.flying_state = 'hovering';
  }

  function tick() {
    const t = now();
    const m = sim.mission;
    if (m.state === 'teaching') {
      if (m.pilot === 'autopilot') {
        sim.s += 1.2 * TICK_MS / 1000;  // fast, so the tests are quick
        const p = pathPoint(WORLD.teach.path, sim.s);
        Object.assign(sim.pose, { x: p.x, y: p.y, yaw: p.yaw });
        sim.drone.flying_state = 'flying';
        if (p.done) endTeach('end of the teach path');
      } else if (sim.stick && t - sim.stickAt < 0.5) {
        const st = sim.stick;
        sim.pose.yaw += st.yaw_rate * 0.1;
        sim.pose.x += (Math.cos(sim.pose.yaw) * st.forward - Math.sin(sim.pose.yaw) * st.lateral) * 0.1;
        sim.pose.y += (Math.sin(sim.pose.yaw) * st.forward + Math.cos(sim.pose.yaw) * st.lateral) * 0.1;
        sim.s += Math.hypot(st.forward, st.lateral) * 0.1;
      }
      if (sim.teachRoute) {
        sim.teachRoute.keyframes.push({ index: sim.teachRoute.keyframes.length, timestamp_s: t - sim.started,
          pose: { ...sim.pose }, objects: detect(sim.pose).filter((o) => o.kept).map(({ kept, ...o }) => o), frame: sim.frame });
        m.route = routeRef(sim.teachRoute);
        m.elapsed_s = t - sim.started;
      }
    } else if (m.state === 'relocalizing' || m.state === 'repeating') {
      const r = sim.repeatRoute, n = r.keyframes.length;
      m.elapsed_s = t - sim.started;
      if (m.state === 'relocalizing' && t - sim.started > 2.0) { m.state = 'repeating'; logMsg('info', 'localized at keyframe 0'); }
      if (m.state === 'repeating') sim.k = Math.min(n - 1, sim.k + 1);
      const kf = r.keyframes[sim.k];
      if (kf.pose) Object.assign(sim.pose, { x: kf.pose.x + 0.05 * Math.sin(t), y: kf.pose.y + 0.05 * Math.cos(t), yaw: kf.pose.yaw });
      sim.drone.flying_state = 'flying';
      const localized = m.state === 'repeating';
      Object.assign(m, { keyframe: localized ? sim.k : null, score: localized ? 0.55 + 0.3 * Math.abs(Math.sin(t)) : null,
        localized, progress: localized ? sim.k / Math.max(1, n - 1) : null });
      sim.history.push(sim.k);
      const cols = 10, rows = Math.min(n, 40);
      const first = Math.max(0, Math.min(n - rows, sim.k - Math.floor(rows * 0.7)));
      const values = [];
      for (let rr = 0; rr < rows; rr += 1) {
        for (let c = 0; c < cols; c += 1) {
          const kk = sim.k - (cols - 1 - c), d = first + rr - kk;
          values.push(Math.round(255 * Math.max(0.05 * ((rr * 7 + c * 3) % 5), Math.exp(-(d * d) / 6) * (localized ? 0.9 : 0.4))));
        }
      }
      // The mock's matches are scored by the route's newest experience, when it has one.
      const experience = localized && r.experiences?.length ? r.experiences.at(-1).id : null;
      broadcast({ type: 'heatmap', route_size: n, first_keyframe: first, rows, cols, bin: 1, scale: 255, values,
        best: { keyframe: sim.k, velocity: localized ? 1.0 : 0.0, score: m.score ?? 0.2, localized, experience },
        prior: { active: localized, center: sim.k + 1, sigma: 3 } });
      const current = detect(sim.pose).filter((o) => o.kept).map(({ kept, ...o }) => o);
      const taught = localized ? kf.objects : [];
      const pairs = [];
      current.forEach((o, i) => { const j = taught.findIndex((q) => q.class_id === o.class_id); if (j >= 0) pairs.push({ current: i, taught: j, score: 0.4 + 0.5 * Math.abs(Math.cos(t + i)) }); });
      broadcast({ type: 'match', frame_t: t, route: r.id, route_size: n, localized, keyframe: localized ? sim.k : null,
        score: m.score ?? 0, sequence_score: (m.score ?? 0) * 0.9, margin: 1.9, velocity: 1.0, local: true, prior_applied: localized,
        thumbnail: localized ? `/api/routes/${r.id}/keyframes/${sim.k}/thumbnail.jpg` : null, current, taught, pairs, experience });
      broadcast({ type: 'control', source: 'mission', command: { forward: 0.25, lateral: 0.02 * Math.sin(t), vertical: 0, yaw_rate: 0.1 * Math.sin(t * 0.7) },
        theta_funnel: 0.02 * Math.sin(t), theta_virtual: -0.01 * Math.cos(t), theta_total: 0.01, vertical_error: 0, funnel_keyframes: 12, localized, explanation: [] });
      if (localized && sim.k >= n - 1) {
        Object.assign(m, { state: 'finished', reason: 'reached the end of the route', progress: 1, experience_to_keep: true });
        sim.drone.flying_state = 'hovering';
        logMsg('info', `repeat of ${r.id} finished`);
      }
    }
    if (m.state !== 'relocalizing' && m.state !== 'repeating') {
      const manual = sim.stick && t - sim.stickAt < 0.5;
      broadcast({ type: 'control', source: m.pilot === 'autopilot' ? 'autopilot' : manual ? 'manual' : 'hover',
        command: manual ? sim.stick : { forward: m.pilot === 'autopilot' ? 0.4 : 0, lateral: 0, vertical: 0, yaw_rate: 0 },
        theta_funnel: 0, theta_virtual: 0, theta_total: 0, vertical_error: 0, funnel_keyframes: 0, localized: false, explanation: [] });
    }
    sim.drone.yaw_rad = sim.pose.yaw;
    sim.drone.battery_percent = Math.max(5, sim.drone.battery_percent - (sim.drone.flying_state === 'landed' ? 0 : 0.002));
    sim.objects = detect(sim.pose);
    broadcast({ type: 'telemetry', ...sim.drone, detector: null });
    broadcast({ type: 'pose', frame_t: t, ...sim.pose });
    broadcast({ type: 'detections', frame_t: t, camera: CAM, objects: sim.objects });
    if (Math.round(t * 10) % 2 === 0) broadcast({ type: 'state', ...status() });
  }

  let frameN = 0;
  function videoTick() {
    frameN += 1;
    sim.frame = renderFrame(sim.objects, frameN);
    for (const res of videoClients) {
      res.write(`--semvtrframe\r\nContent-Type: image/jpeg\r\nContent-Length: ${sim.frame.length}\r\n\r\n`);
      res.write(sim.frame);
      res.write('\r\n');
    }
  }

  function roleOf(req) {
    const auth = req.headers.authorization || '';
    const cookie = /(?:^|;\s*)semvtr_token=([^;]+)/.exec(req.headers.cookie || '');
    const token = auth.startsWith('Bearer ') ? auth.slice(7) : cookie ? cookie[1] : '';
    if (token === tok.operator) return 'operator';
    if (token === tok.observer) return 'observer';
    return null;
  }

  function send(res, code, body, type = 'application/json') {
    const data = typeof body === 'string' || Buffer.isBuffer(body) ? body : JSON.stringify(body);
    res.writeHead(code, { 'Content-Type': type, 'Cache-Control': 'no-store' });
    res.end(data);
  }
  const fail = (res, code, c, message) => send(res, code, { error: { code: c, message } });

  // A mock flight's recorded ticks (15 Hz from t 0), timeline and camera images (1 Hz): the
  // repeat relocalizes, repeats, is lost for a while and finishes; the trail a loop.
  const HZ = 15;
  const mockBands = (f) => (f.kind === 'teach' ? [['teaching', 0, f.ticks - 1]]
    : [['relocalizing', 0, 30], ['repeating', 31, 399], ['lost', 400, 449], ['repeating', 450, f.ticks - 2], ['finished', f.ticks - 1, f.ticks - 1]]);
  const stateAt = (f, i) => mockBands(f).find(([, a, b]) => i >= a && i <= b)[0];
  const mockPose = (t) => ({ x: 4 + 2 * Math.cos(t / 8), y: 3 + 2 * Math.sin(t / 8) });
  const mockDetections = (t) => [{ class_id: 56, class: 'chair', confidence: 0.8, box: [200 + 10 * (t % 20), 150, 330 + 10 * (t % 20), 380] }];
  const mockTick = (f, i) => {
    const t = i / HZ, state = stateAt(f, i), k = Math.min(99, Math.floor(i / f.ticks * 100));
    const rep = f.kind === 'repeat' && state !== 'relocalizing';
    return { index: i, t_s: t, state: state === 'lost' ? 'repeating' : state, command: { forward: 0, lateral: 0, vertical: 0, yaw_rate: 0 },
      vehicle: { pose: { ...mockPose(t), z: 1.5, yaw: 0 } }, detections: mockDetections(t),
      ...(f.kind === 'repeat' ? { localized: state === 'repeating', observation: true, keyframe: rep ? k : null,
        match: rep ? { index: k, score: state === 'lost' ? 0.2 : 0.7, velocity: 1, margin: 1.5, localized: state !== 'lost' } : null, explanation: [] } : {}) };
  };
  // A repeat's recorded heatmap after every 2nd tick: a band along the keyframes it passed.
  const mockHeatmap = (f, i) => {
    const tick = mockTick(f, i), k = tick.keyframe ?? Math.floor(i / f.ticks * 100), rows = 40, cols = 10;
    const first = Math.max(0, Math.min(100 - rows, k - 28)), values = [];
    for (let rr = 0; rr < rows; rr += 1) {
      for (let c = 0; c < cols; c += 1) {
        const d = first + rr - (k - (cols - 1 - c));
        values.push(Math.round(255 * Math.max(0.1, Math.exp(-(d * d) / 6) * (tick.localized ? 0.9 : 0.4))));
      }
    }
    return { id: f.id, tick: i, t_s: i / HZ, route_size: 100, first_keyframe: first, rows, cols, bin: 1, scale: 255, values,
      best: { keyframe: k, velocity: 1, score: tick.match?.score ?? 0.2, localized: Boolean(tick.localized), experience: null },
      prior: { active: Boolean(tick.localized), center: k + 1, sigma: 3 } };
  };
  const mockTimeline = (f) => {
    const ticks = Array.from({ length: f.ticks }, (_, i) => mockTick(f, i));
    return { id: f.id, kind: f.kind, route_id: f.route_id, recording: false, camera: CAM, ticks: f.ticks, from_s: 0, to_s: (f.ticks - 1) / HZ,
      bands: mockBands(f).map(([state, a, b]) => ({ state, from_tick: a, to_tick: b, from_s: a / HZ, to_s: b / HZ })),
      samples: { tick: ticks.map((k) => k.index), t_s: ticks.map((k) => k.t_s), keyframe: ticks.map((k) => k.keyframe ?? null),
        score: ticks.map((k) => k.match?.score ?? null), localized: ticks.map((k) => Boolean(k.localized)),
        x: ticks.map((k) => k.vehicle.pose.x), y: ticks.map((k) => k.vehicle.pose.y) },
      images: Array.from({ length: Math.floor((f.ticks - 1) / HZ) + 1 }, (_, i) => i),
      heatmaps: f.kind === 'repeat' ? Array.from({ length: Math.ceil(f.ticks / 2) }, (_, i) => (2 * i) / HZ) : [],
      path: f.kind === 'repeat' ? Array.from({ length: 100 }, (_, i) => [mockPose(i / 2).x, mockPose(i / 2).y]) : [], problems: [] };
  };

  function api(req, res, url, body) {
    const role = roleOf(req);
    if (!role) return fail(res, 401, 'unauthorized', 'no token or an unknown token');
    const p = url.pathname, M = req.method;
    const operatorOnly = () => { if (role !== 'operator') { fail(res, 403, 'forbidden', 'observers cannot control'); return true; } received.push({ via: 'http', method: M, path: p, body, at: Date.now() }); return false; };
    let m;
    if (M === 'GET' && p === '/api/whoami') return send(res, 200, { role });
    if (M === 'GET' && p === '/api/status') return send(res, 200, status());
    if (M === 'GET' && p === '/api/world') return send(res, 200, WORLD);
    if (M === 'GET' && p === '/api/config') return send(res, 200, { matcher: {}, controller: {} });
    if (M === 'GET' && p === '/api/routes') return send(res, 200, { routes: [...routes.values()].map(manifest) });
    if (M === 'GET' && p === '/api/flights') return send(res, 200, { flights: flights.map(({ reason, images, relocalized, lost, problems, ...row }) => row) });
    if (M === 'GET' && (m = /^\/api\/flights\/([A-Za-z0-9_.-]+)\/changes$/.exec(p))) {
      const f = flights.find((x) => x.id === m[1]);
      if (!f) return fail(res, 404, 'not_found', `no flight ${m[1]}`);
      if (f.kind !== 'repeat') return fail(res, 422, 'unreadable', `${m[1]}.flight is a teach: a change report needs a repeat`);
      return send(res, 200, MOCK_CHANGES(f));
    }
    if (M === 'GET' && (m = /^\/api\/routes\/([A-Za-z0-9_.-]+)\/changes$/.exec(p))) {
      const repeats = flights.filter((x) => x.kind === 'repeat' && x.route_id === m[1]);
      if (!repeats.length) return fail(res, 404, 'not_found', `no route ${m[1]} and no repeat of it`);
      const objects = MOCK_CHANGES(repeats[0]).objects.map((o) => ({ id: o.id, class: o.class, keyframes: o.keyframes, viewed: repeats.length,
        missing: o.change === 'missing' ? repeats.length : 0, displaced: o.change === 'displaced' ? repeats.length : 0,
        as_taught: o.change === 'as_taught' ? repeats.length : 0, flagged: o.change === 'missing' && repeats.length >= 2, relied_on_by: [] }));
      return send(res, 200, { route_id: m[1], repeats: repeats.length, flagged: objects.filter((o) => o.flagged).map((o) => o.id), objects,
        repeats_read: repeats.map((x) => ({ id: x.id, ticks: 120, counts: MOCK_CHANGES(x).counts, problems: [] })), skipped: [], path: [] });
    }
    if (M === 'GET' && (m = /^\/api\/flights\/([A-Za-z0-9_.-]+)\/(timeline|ticks|image|heatmap)$/.exec(p))) {
      const f = flights.find((x) => x.id === m[1]);
      if (!f) return fail(res, 404, 'not_found', `no flight ${m[1]}`);
      if (m[2] === 'timeline') return send(res, 200, mockTimeline(f));
      if (m[2] === 'ticks') {
        const from = Number(url.searchParams.get('from') ?? 0), to = Math.min(Number(url.searchParams.get('to') ?? from + 500), from + 500, f.ticks);
        const ticks = [];
        for (let i = from; i < to; i += 1) ticks.push(mockTick(f, i));
        return send(res, 200, { id: f.id, from, to, ticks, next: null });
      }
      const t = Number(url.searchParams.get('t'));
      if (!url.searchParams.get('t') || !Number.isFinite(t)) return fail(res, 400, 'bad_request', 't: expected seconds (a number)');
      if (t < -0.01 || t > (f.ticks - 1) / HZ + 0.01) return fail(res, 400, 'bad_request', `t: ${t} s is outside the flight`);
      if (m[2] === 'heatmap') {
        if (f.kind !== 'repeat') return fail(res, 404, 'not_found', `flight ${f.id} recorded no heatmap`);
        return send(res, 200, mockHeatmap(f, 2 * Math.floor(Math.min(f.ticks - 1, Math.floor(t * HZ + 1e-9)) / 2)));
      }
      const at = Math.round(t);
      res.setHeader('X-Image-Time', String(at));
      return send(res, 200, renderFrame(mockDetections(at).map((d) => ({ ...d, class_name: d.class })), at), 'image/jpeg');
    }
    if ((m = /^\/api\/flights\/([A-Za-z0-9_.-]+)$/.exec(p))) {
      const at = flights.findIndex((f) => f.id === m[1]);
      if (at < 0) return fail(res, 404, 'not_found', `no flight ${m[1]}`);
      if (M === 'GET') return send(res, 200, flights[at]);
      if (operatorOnly()) return;
      if (M !== 'DELETE') return fail(res, 405, 'method_not_allowed', M);
      flights.splice(at, 1);
      return send(res, 200, { deleted: m[1] });
    }
    if ((m = /^\/api\/routes\/([A-Za-z0-9_.-]+)$/.exec(p))) {
      const r = routes.get(m[1]);
      if (!r) return fail(res, 404, 'not_found', `no route ${m[1]}`);
      if (M === 'GET') return send(res, 200, { ...manifest(r), config: {}, keyframes: r.keyframes.map(({ frame, ...k }) => k) });
      if (operatorOnly()) return;
      if (M === 'PATCH') {
        if (typeof body?.name !== 'string' || !body.name.length) return fail(res, 400, 'bad_request', 'body.name: expected a string');
        r.name = body.name;
        routesChanged('renamed', r.id);
        return send(res, 200, manifest(r));
      }
      if (M === 'DELETE') {
        if (active() && sim.mission.route?.id === r.id) return fail(res, 409, 'conflict', 'the route is in use');
        routes.delete(r.id);
        routesChanged('deleted', r.id);
        return send(res, 200, { deleted: r.id });
      }
      return fail(res, 405, 'method_not_allowed', M);
    }
    if ((m = /^\/api\/routes\/([A-Za-z0-9_.-]+)\/experiences$/.exec(p))) {
      const r = routes.get(m[1]);
      if (!r) return fail(res, 404, 'not_found', `no route ${m[1]}`);
      r.experiences ??= [];
      if (M === 'GET') return send(res, 200, { experiences: r.experiences, problems: [] });
      if (operatorOnly()) return;
      if (M !== 'POST') return fail(res, 405, 'method_not_allowed', M);
      if (sim.mission.state !== 'finished' || !sim.mission.experience_to_keep || sim.mission.route?.id !== r.id)
        return fail(res, 409, 'conflict', `no finished repeat of route ${r.id} to keep (or it was kept already)`);
      const created = new Date().toISOString();
      const e = { id: `exp-${created.replace(/[-:]/g, '').replace('T', '-').replace(/\.(\d+)Z$/, '-$1')}`, created_utc: created,
        conditions: { source: 'repeat', vehicle: 'mock' }, keyframe_count: r.keyframes.length, matched_keyframes: r.keyframes.length - 1, repeats: 0, wins: 0 };
      r.experiences.push(e);
      sim.mission.experience_to_keep = false;
      logMsg('info', `kept the repeat as experience ${e.id} of route ${r.id}`);
      return send(res, 201, e);
    }
    if (M === 'GET' && (m = /^\/api\/routes\/([A-Za-z0-9_.-]+)\/audit$/.exec(p))) {
      const r = routes.get(m[1]);
      if (!r) return fail(res, 404, 'not_found', `no route ${m[1]}`);
      return send(res, 200, mockAudit(r));
    }
    if ((m = /^\/api\/routes\/([A-Za-z0-9_.-]+)\/keyframes\/(\d+)(\/thumbnail\.jpg)?$/.exec(p))) {
      const kf = routes.get(m[1])?.keyframes[Number(m[2])];
      if (!kf) return fail(res, 404, 'not_found', 'no such keyframe');
      if (!m[3]) { const { frame, ...k } = kf; return send(res, 200, k); }
      if (!kf.frame) return fail(res, 404, 'not_found', 'no thumbnail');
      return send(res, 200, kf.frame, 'image/jpeg');
    }
    if (M !== 'POST') return fail(res, 404, 'not_found', p);
    if (operatorOnly()) return;
    switch (p) {
      case '/api/teach': {
        if (active()) return fail(res, 409, 'conflict', `cannot teach while ${sim.mission.state}`);
        const pilot = body?.pilot ?? 'manual';
        if (typeof body?.name !== 'string' || !body.name) return fail(res, 400, 'bad_request', 'body.name: expected a string');
        airborne();
        const r = { id: slug(body.name), name: body.name, created_utc: new Date().toISOString().replace(/\.\d+Z$/, 'Z'),
          metadata: { world: WORLD.name, pilot }, keyframes: [] };
        routes.set(r.id, r);
        sim.teachRoute = r; sim.started = now(); sim.s = 0;
        if (pilot === 'autopilot') Object.assign(sim.pose, { x: 0, y: 0 });
        sim.mission = { state: 'teaching', reason: '', pilot, route: routeRef(r), keyframe: null, score: null, localized: false, progress: null, elapsed_s: 0, experience_to_keep: false };
        logMsg('info', `teaching ${r.id} (${pilot})`);
        routesChanged('created', r.id);
        broadcast({ type: 'state', ...status() });
        return send(res, 201, { route: manifest(r), status: status() });
      }
      case '/api/teach/stop': {
        if (sim.mission.state !== 'teaching') return fail(res, 409, 'conflict', 'not teaching');
        const r = endTeach('stopped by the operator');
        return send(res, 200, { route: manifest(r), status: status() });
      }
      case '/api/repeat': {
        if (active()) return fail(res, 409, 'conflict', `cannot repeat while ${sim.mission.state}`);
        const r = routes.get(body?.route);
        if (!r) return fail(res, 404, 'not_found', `no route ${body?.route}`);
        if (!r.keyframes.length) return fail(res, 409, 'conflict', 'the route has no keyframes');
        if (body?.confirm_audit === false && mockAudit(r).worst === 'severe') {
          const { matrix, ...audit } = mockAudit(r);
          return send(res, 409, { error: { code: 'audit_unconfirmed', message: `route ${r.id} has severe audit findings: repeat with "confirm_audit": true to fly it anyway` }, audit });
        }
        airborne();
        sim.repeatRoute = r; sim.started = now(); sim.k = 0; sim.history = [];
        Object.assign(sim.pose, { x: 0.2, y: -0.1 });
        sim.mission = { state: 'relocalizing', reason: '', pilot: 'none', route: routeRef(r), keyframe: null, score: null, localized: false, progress: null, elapsed_s: 0, experience_to_keep: false };
        broadcast({ type: 'state', ...status() });
        return send(res, 200, status());
      }
      case '/api/stop': stopMission('stopped by the operator'); return send(res, 200, status());
      case '/api/drone/takeoff':
        if (active()) return fail(res, 409, 'conflict', 'stop the mission first');
        if (sim.drone.flying_state === 'emergency') return fail(res, 409, 'conflict', 'in emergency');
        airborne(); return send(res, 200, status());
      case '/api/sim/reset':
        if (active()) return fail(res, 409, 'conflict', `cannot reset while ${sim.mission.state}`);
        airborne();
        Object.assign(sim.pose, { x: WORLD.teach.path[0][0], y: WORLD.teach.path[0][1], yaw: 0 });
        logMsg('info', 'simulator reset: hovering at the start of the teach path');
        return send(res, 200, status());
      case '/api/drone/land':
        stopMission('landing');
        sim.drone.flying_state = 'landed'; sim.drone.altitude_m = 0; sim.pose.z = 0; return send(res, 200, status());
      case '/api/drone/emergency':
        stopMission('emergency');
        sim.drone.flying_state = 'emergency'; sim.drone.altitude_m = 0;
        setTimeout(() => { if (sim.drone.flying_state === 'emergency') sim.drone.flying_state = 'landed'; }, 3000);
        logMsg('error', 'EMERGENCY: motors cut');
        return send(res, 200, status());
      default: return fail(res, 404, 'not_found', p);
    }
  }

  function onStream(role, text, ws) {
    let msg;
    try { msg = JSON.parse(text); } catch { return ws.send(JSON.stringify({ type: 'error', t: now(), code: 'bad_request', message: 'not JSON' })); }
    received.push({ via: 'ws', role, msg, at: Date.now() });
    const err = (code, message) => ws.send(JSON.stringify({ type: 'error', t: now(), code, message }));
    if (msg.type === 'ping') return ws.send(JSON.stringify({ type: 'pong', t: now(), id: msg.id }));
    if (!['stick', 'stop', 'emergency'].includes(msg.type)) return err('bad_request', `unknown type ${msg.type}`);
    if (role !== 'operator') return err('forbidden', 'observers cannot pilot');
    if (msg.type === 'stop') return stopMission('stopped by the operator');
    if (msg.type === 'emergency') {
      stopMission('emergency');
      sim.drone.flying_state = 'emergency';
      setTimeout(() => { if (sim.drone.flying_state === 'emergency') sim.drone.flying_state = 'landed'; }, 3000);
      return undefined;
    }
    const manualOk = ['idle', 'finished', 'aborted'].includes(sim.mission.state) || (sim.mission.state === 'teaching' && sim.mission.pilot === 'manual');
    if (!manualOk || ['landed', 'emergency'].includes(sim.drone.flying_state)) return err('conflict', 'sticks are not honoured now');
    sim.stick = { forward: msg.forward || 0, lateral: msg.lateral || 0, vertical: msg.vertical || 0, yaw_rate: msg.yaw_rate || 0 };
    sim.stickAt = now();
    return undefined;
  }

  const server = http.createServer((req, res) => {
    const url = new URL(req.url, 'http://x');
    const token = url.searchParams.get('token');
    if (token !== null && !url.pathname.startsWith('/api/')) {
      url.searchParams.delete('token');
      res.writeHead(303, { Location: url.pathname + url.search, 'Set-Cookie': `semvtr_token=${token}; Path=/; HttpOnly; SameSite=Strict` });
      return res.end();
    }
    if (url.pathname === '/api/video.mjpg') {
      if (!roleOf(req)) return fail(res, 401, 'unauthorized', 'no token');
      res.writeHead(200, { 'Content-Type': 'multipart/x-mixed-replace; boundary=semvtrframe', 'Cache-Control': 'no-store' });
      videoClients.add(res);
      req.on('close', () => videoClients.delete(res));
      return undefined;
    }
    if (url.pathname.startsWith('/api/')) {
      const chunks = [];
      req.on('data', (c) => chunks.push(c));
      req.on('end', () => {
        let body = null;
        const raw = Buffer.concat(chunks).toString();
        if (raw) { try { body = JSON.parse(raw); } catch { return fail(res, 400, 'invalid_json', 'not JSON'); } }
        return api(req, res, url, body);
      });
      return undefined;
    }
    const rel = path.normalize(decodeURIComponent(url.pathname)).replace(/^(\.\.[/\\])+/, '');
    let file = path.join(webDir, rel);
    if (fs.existsSync(file) && fs.statSync(file).isDirectory()) file = path.join(file, 'index.html');
    if (!file.startsWith(webDir) || !fs.existsSync(file)) return fail(res, 404, 'not_found', url.pathname);
    return send(res, 200, fs.readFileSync(file), MIME[path.extname(file)] || 'application/octet-stream');
  });
  server.on('upgrade', (req, socket) => {
    const role = roleOf(req);
    const origin = req.headers.origin;
    if (!role || (origin && origin !== `http://${req.headers.host}`) || new URL(req.url, 'http://x').pathname !== '/api/stream') {
      socket.end('HTTP/1.1 403 Forbidden\r\nContent-Length: 0\r\n\r\n');
      return;
    }
    const ws = wsAccept(req, socket, (text) => onStream(role, text, ws));
    clients.add(ws);
    socket.on('close', () => clients.delete(ws));
    ws.send(JSON.stringify({ type: 'hello', t: now(), role, version: '0.1.0-mock', drone: sim.drone.description, simulator: true, camera: CAM, deadman_ms: 500 }));
    ws.send(JSON.stringify({ type: 'state', t: now(), ...status() }));
  });

  await new Promise((resolve) => server.listen(port, '127.0.0.1', resolve));
  const actualPort = server.address().port;
  const timers = [setInterval(tick, TICK_MS), setInterval(videoTick, 200)];
  videoTick();
  const base = `http://127.0.0.1:${actualPort}`;
  return {
    base, port: actualPort, tokens: tok, received, sim,
    operatorUrl: `${base}/?token=${tok.operator}`, observerUrl: `${base}/?token=${tok.observer}`,
    // An outage: every connection dropped and the port closed, the fake world kept.
    async stop() {
      for (const c of clients) c.close();
      clients.clear();
      for (const r of videoClients) r.destroy();
      videoClients.clear();
      server.closeAllConnections();
      await new Promise((resolve) => server.close(resolve));
    },
    async start() { await new Promise((resolve) => server.listen(actualPort, '127.0.0.1', resolve)); },
    async close() {
      timers.forEach(clearInterval);
      if (server.listening) await this.stop();
    },
  };
}

if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1])) {
  const arg = (name, dflt) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : dflt; };
  const mock = await startMock({ port: Number(arg('--port', 8090)), webDir: path.resolve(arg('--web', path.resolve(HERE, '../../web'))),
    tokens: { operator: 'operator-token', observer: 'observer-token' } });
  console.log(`mock semvtr serve\n  operator: ${mock.operatorUrl}\n  observer: ${mock.observerUrl}`);
}
