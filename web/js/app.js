// The console: writes the protocol's events into the store and wires the rest to the views. Only
// protocol.js talks to the server; the mission's state lives in store.js alone.
import { Connection } from './protocol.js';
import { Store, isActive } from './store.js';
import { $ } from './util.js';
import { CameraView } from './views/camera.js';
import { MatchView } from './views/match.js';
import { HeatmapView } from './views/heatmap.js';
import { MapView } from './views/map.js';
import { StatusView } from './views/status.js';
import { ControlsView } from './views/controls.js';
import { ManualView } from './views/manual.js';
import { RoutesView } from './views/routes.js';
import { FlightsView } from './views/flights.js';
import { LogView } from './views/log.js';
import { AuditView } from './audit.js';
import { ChangesView } from './changes.js';
import { FlightReplay } from './replay.js';

const conn = new Connection();
const store = new Store();
const log = new LogView();
const camera = new CameraView(conn);
const match = new MatchView(conn, $('camera-img'));
const heatmap = new HeatmapView();
const map = new MapView();
const audit = new AuditView(conn, log, { map, container: $('route-detail'), strip: $('rd-strip') });
const status = new StatusView(store);
const controls = new ControlsView(conn, store, log);
const manual = new ManualView(conn, (source) => emergency(source));
const routes = new RoutesView(conn, store, log, {
  onRepeat: (id) => { controls.selectRoute(id); $('repeat-form').requestSubmit(); },
  onOpen: (route) => { if (!store.mission?.route || store.missionState === 'idle') map.setRoute(route); audit.show(route); },
});
const changes = new ChangesView(conn, log, { map, container: $('flight-detail') });
const replay = new FlightReplay(conn, log, { map, container: $('flight-detail') });
const flights = new FlightsView(conn, store, log, { changes, replay });

let lastListRefresh = 0;
let noToken = false;  // then the banner keeps saying so instead of "reconnecting"
window.semvtrConsole = { conn, store };  // for debugging from the browser's console

function setRole(r) {
  if (r === store.role) return;
  store.setRole(r);
  const observer = r !== 'operator';
  document.body.classList.toggle('observer', observer);
  $('observer-note').hidden = !observer;
  $('chip-role').textContent = r || '—';
  $('chip-role').className = `chip ${observer ? 'warn' : 'ok'}`;
  for (const e of document.querySelectorAll('.ctl')) if (observer) e.disabled = true;
  manual.setEnabled(!observer);
}

async function emergency(source) {
  const b = $('btn-emergency');
  b.classList.add('flash');
  setTimeout(() => b.classList.remove('flash'), 400);
  log.add('error', `EMERGENCY (${source})`);
  try {
    const st = await conn.emergency();
    onState(st);
  } catch (e) {
    log.add('error', `emergency over HTTP: ${e.message}${conn.connected ? ' (sent on the stream too)' : ''}`);
  }
}
$('btn-emergency').addEventListener('click', () => emergency('button'));

const onState = (st) => store.setState(st);

store.subscribe((what, s, { before }) => {
  if (what !== 'state') return;
  const st = s.state, m = s.mission;
  if (st.camera) { camera.setCamera(st.camera); match.setCamera(st.camera); }
  if (st.drone?.pose && !map.pose) map.onPose(st.drone.pose);  // before the first pose message
  if (m.state !== before?.state || m.route?.id !== before?.route?.id) onMissionChange(before, m);
  // The route being taught grows in the library too, refreshed at most every 3 s.
  if (m.state === 'teaching' && m.route && m.route.keyframe_count !== (before?.route?.keyframe_count ?? null) &&
      Date.now() - lastListRefresh > 3000) {
    lastListRefresh = Date.now();
    routes.refresh();
  }
});

function onMissionChange(before, m) {
  if (isActive(m.state) !== isActive(before?.state)) flights.refresh();  // a flight began or ended
  if (before) log.add('info', `mission ${before.state ?? '—'} → ${m.state}${m.reason ? ` (${m.reason})` : ''}`);
  if (isActive(m.state) && !isActive(before?.state)) map.resetTrail();  // a new mission
  if (m.state === 'teaching') { map.setRoute(null); match.clear(); heatmap.clear(); }
  if (m.state === 'idle') { match.clear(); heatmap.clear(); }
  if ((m.state === 'relocalizing' || m.state === 'repeating') && m.route?.id) {
    conn.route(m.route.id).then((r) => map.setRoute(r)).catch(() => {});
  }
}

async function refreshAll() {
  try {
    const who = await conn.whoami();
    noToken = false;
    setRole(who.role);
  } catch (e) {
    if (e.status === 401) {
      noToken = true;
      showBanner('No or unknown token.', 'Open the URL that `semvtr serve` printed (it ends in ?token=…).');
    }
    return;
  }
  try { onState(await conn.status()); } catch (e) { log.add('warn', `status: ${e.message}`); }
  await routes.refresh();
  flights.refresh();
  try {
    map.setWorld(await conn.world());
  } catch (e) {
    map.setMissing(e.status === 404 ? 'no map: not a simulator' : `no map: ${e.message}`);
  }
}

function showBanner(title, detail) {
  $('banner').hidden = false;
  $('banner').querySelector('strong').textContent = title;
  $('banner-detail').textContent = detail;
}

conn.on('open', () => {
  $('banner').hidden = true;
  document.body.classList.remove('offline');
  $('chip-link').textContent = 'online';
  $('chip-link').className = 'chip ok';
  camera.play();
  store.setOnline(true);
  refreshAll();
});
conn.on('close', () => {
  showBanner('Disconnected from the server.', 'Reconnecting…');
  document.body.classList.add('offline');
  $('chip-link').textContent = 'offline';
  $('chip-link').className = 'chip bad';
  camera.stopVideo();
  manual.releaseAll();
  store.setOnline(false);
  log.add('warn', 'stream closed; reconnecting');
});
conn.on('retry', ({ attempt, delay_ms }) => {
  if (noToken) return;
  if (attempt > 1 || !$('banner').hidden) {
    showBanner('Disconnected from the server.', `Reconnecting in ${(delay_ms / 1000).toFixed(1)} s (attempt ${attempt})…`);
  }
});
conn.on('hello', (h) => {
  store.setHello(h);
  setRole(h.role);
  camera.setCamera(h.camera);
  match.setCamera(h.camera);
  $('t-drone').textContent = h.drone || '—';
  log.add('info', `connected to semvtr ${h.version ?? ''} (${h.drone ?? 'drone'}) as ${h.role}`);
});
conn.on('state', onState);
conn.on('telemetry', (t) => store.setTelemetry(t));
conn.on('control', (c) => status.onControl(c));
conn.on('detections', (d) => camera.onDetections(d));
conn.on('match', (m) => match.onMatch(m));
conn.on('heatmap', (h) => heatmap.onHeatmap(h));
conn.on('pose', (p) => map.onPose(p));
conn.on('log', (l) => log.add(l.level, l.message, l.t));
conn.on('routes_changed', () => routes.refresh());
let lastError = 0;
conn.on('error', (e) => {
  if (Date.now() - lastError < 1000) return;  // a held stick can be refused ten times a second
  lastError = Date.now();
  log.add('warn', `server: ${e.code}: ${e.message}`);
});
$('btn-routes-refresh').addEventListener('click', () => routes.refresh());
$('btn-flights-refresh').addEventListener('click', () => flights.refresh());

showBanner('Connecting to the server…', '');
refreshAll();
conn.connect();
