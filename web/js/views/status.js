// Mission state, telemetry, the controller's command and the progress along the route.
import { $, fmt, fmtDuration } from '../util.js';
import { isActive, linkOf, linkUp } from '../store.js';

// The detector's own rate and latency; null when frames come with their detections (the
// simulator without --model).
function showDetector(d) {
  if (d === undefined) return;
  const el = $('t-detector');
  if (d === null) {
    el.textContent = 'not in use';
    el.className = '';
    return;
  }
  el.textContent = `${fmt(d.rate_hz, 1, ' fps')} · ${fmt(d.latency_ms, 0, ' ms')} ` +
    `(last ${fmt(d.last_latency_ms, 0, ' ms')}) · ${d.skipped} skipped` +
    (d.failed ? ` · ${d.failed} failed: ${d.last_error}` : '');
  el.className = d.failed ? 'warn' : '';
}

export class StatusView {
  constructor(store) {
    this.lengths = new Map();  // route id -> length in metres, from the library
    this.store = store;
    store.subscribe((what) => {
      if (what === 'state') this.onState(store.state);
      else if (what === 'online') this.onOnline(store.online);
      else if (what === 'telemetry') this.onTelemetry(store.telemetry);
      else if (what === 'routes') this.setRoutes(store.routes);
    });
  }

  setRoutes(routes) {
    this.lengths = new Map(routes.filter((r) => r.metadata?.length_m).map((r) => [r.id, r.metadata.length_m]));
  }

  onState(st) {
    const m = st.mission || {}, d = st.drone || {};
    const chip = $('chip-mission');
    chip.textContent = m.state + (m.pilot && m.pilot !== 'none' ? ` · ${m.pilot}` : '') +
      (m.starting ? ` · starting ${m.starting}` : '');
    chip.className = `chip state-${m.state}`;
    $('t-mission').textContent = m.state + (m.reason ? ` — ${m.reason}` : '');
    $('t-route').textContent = m.route ? `${m.route.name} (${m.route.keyframe_count} kf)` : '—';
    // The link's state next to the drone while it is not connected (a Bebop coming back).
    const link = d.link && d.link !== 'connected' ? ` · link ${d.link}` : '';
    $('t-drone').textContent = (d.description || '—') + link;
    $('t-drone').className = link ? (d.link === 'connecting' ? 'warn' : 'bad') : '';
    setLocalized(m);
    this.onTelemetry(d);
    showDetector(st.detector);
    this.progress(m);
  }

  // While the link is down the drone's last report is stale: its state shows as unknown.
  onTelemetry(t) {
    if (!t || t.flying_state === undefined) return;
    const fresh = linkUp(linkOf(t));
    const fs = fresh ? t.flying_state : 'unknown';
    $('t-flying').textContent = fs;
    // unknown: the drone has not reported it yet (a Bebop before its first state report).
    const tone = fs === 'emergency' ? 'bad' : fs === 'unknown' ? 'warn' : fs === 'landed' ? '' : 'good';
    $('t-flying').className = tone;
    const chip = $('chip-flying');
    chip.textContent = fs;
    chip.className = `chip ${tone === 'good' ? 'ok' : tone}`;
    const b = fresh ? t.battery_percent : null;
    const known = typeof b === 'number';
    $('t-battery').textContent = known ? fmt(b, 0, ' %') : 'unknown';
    $('t-battery').className = !known ? 'warn' : b < 20 ? 'bad' : b < 40 ? 'warn' : '';
    $('t-altitude').textContent = fresh ? fmt(t.altitude_m, 2, ' m') : 'unknown';
    showLink(linkOf(t), this.store.linkDownSeconds, (t.alerts || []).filter((a) => a !== 'link_lost'));
    if ('detector' in t) showDetector(t.detector);
  }

  // The stream is down: nothing is known of the drone's link.
  onOnline(online) {
    if (online) return;
    $('chip-drone-link').textContent = 'drone —';
    $('chip-drone-link').className = 'chip';
  }

  onControl(c) {
    $('c-source').textContent = c.source;
    $('c-source').className = `chip small ${c.source === 'mission' ? 'ok' : c.source === 'hover' ? '' : 'warn'}`;
    const cmd = c.command || {};
    bar('c-forward', cmd.forward); bar('c-lateral', cmd.lateral);
    bar('c-vertical', cmd.vertical); bar('c-yaw', cmd.yaw_rate);
    const mission = c.source === 'mission';
    $('c-funnel').textContent = mission ? fmt(c.theta_funnel, 3) : '—';
    $('c-virtual').textContent = mission ? fmt(c.theta_virtual, 3) : '—';
    $('c-total').textContent = mission ? fmt(c.theta_total, 3) : '—';
    $('c-fkf').textContent = mission ? String(c.funnel_keyframes ?? '—') : '—';
  }

  progress(m) {
    const n = m.route?.keyframe_count ?? 0;
    const k = m.keyframe;
    const p = m.progress;
    const fill = $('progress-fill');
    if (m.state === 'teaching') {
      fill.style.width = '100%';
      fill.style.opacity = '0.25';
      $('progress-text').textContent = `teaching · ${n} keyframes recorded`;
      $('p-keyframe').textContent = String(n);
      $('p-share').textContent = '—';
      $('p-eta').textContent = '—';
    } else {
      fill.style.opacity = '1';
      const share = p ?? (m.state === 'finished' ? 1 : 0);
      fill.style.width = `${Math.round(share * 1000) / 10}%`;
      $('progress-text').textContent = k !== null && k !== undefined
        ? `keyframe ${k + 1} of ${n} · ${Math.round(share * 100)} %`
        : (m.state === 'relocalizing' ? 'relocalizing…' : m.state === 'finished' ? `finished · ${n} keyframes` : '—');
      $('p-keyframe').textContent = k !== null && k !== undefined ? `${k + 1} / ${n}` : '—';
      const len = this.lengths.get(m.route?.id);
      $('p-share').textContent = p !== null && p !== undefined
        ? `${Math.round(p * 100)} %${len ? ` · ${(p * len).toFixed(1)} of ${len.toFixed(1)} m` : ''}` : '—';
      const eta = m.state === 'repeating' && p > 0.02 && m.elapsed_s ? (m.elapsed_s * (1 - p)) / p : null;
      $('p-eta').textContent = m.state === 'finished' ? '0 s' : fmtDuration(eta);
    }
    $('p-elapsed').textContent = isActive(m.state) || m.elapsed_s ? fmtDuration(m.elapsed_s) : '—';
  }
}

// The drone link in the telemetry panel and as a chip in the top bar: green connected, amber on
// its way (connecting, reconnecting), red lost; with how long this page has seen it down.
function showLink(link, downSeconds, alerts) {
  const tone = link === 'connected' ? 'good' : link === 'lost' ? 'bad' : 'warn';
  const word = link === 'connected' ? 'ok' : link === 'lost' ? 'LOST' : link;
  const text = word + (downSeconds === null ? '' : ` for ${downSeconds} s`);
  $('t-link').textContent = text + (alerts.length ? ` · ${alerts.join(', ')}` : '');
  $('t-link').className = tone;
  $('chip-drone-link').textContent = `drone ${link === 'connected' ? 'connected' : text}`;
  $('chip-drone-link').className = `chip ${tone === 'good' ? 'ok' : tone}`;
}

function setLocalized(m) {
  const e = $('t-localized');
  if (m.state === 'relocalizing' || m.state === 'repeating') {
    e.textContent = m.localized ? `yes · kf ${m.keyframe} · ${fmt(m.score, 2)}` : 'no';
    e.className = m.localized ? 'good' : 'warn';
  } else {
    e.textContent = '—';
    e.className = '';
  }
}

function bar(id, v) {
  const x = Math.max(-1, Math.min(1, Number(v) || 0));
  const i = $(id);
  i.style.left = x >= 0 ? '50%' : `${50 + x * 50}%`;
  i.style.width = `${Math.abs(x) * 50}%`;
  $(`${id}-v`).textContent = x.toFixed(2);
}

