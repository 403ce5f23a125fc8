// The recorded flights (GET /api/flights): each teach and repeat with its outcome, duration and
// size; open one for where it relocalized and where it lost itself, its timeline with scrubber
// and play (replay.js), and a repeat's change report (changes.js); delete (confirmed). The
// one being recorded cannot be deleted (the server answers 409).
import { $, el, fmt, tableBody } from '../util.js';

const kB = (bytes) => (bytes >= 1e6 ? fmt(bytes / 1e6, 1, ' MB') : fmt(bytes / 1e3, 0, ' kB'));
const events = (list) => (list.length ? list.map((e) => `${fmt(e.t_s, 1, ' s')} (keyframe ${e.keyframe ?? '—'})`).join(', ') : 'none');

export class FlightsView {
  // changes: the ChangesView that shows a repeat's change report when it is opened; replay: the
  // FlightReplay that plays an opened flight back.
  constructor(conn, store, log, { changes, replay } = {}) {
    this.conn = conn;
    this.changes = changes;
    this.replay = replay;
    this.store = store;
    this.log = log;
    this.flights = [];
    store.subscribe((what) => { if (what === 'role') this.render(); });
  }

  async refresh() {
    try {
      this.flights = (await this.conn.flights()).reverse();  // newest first
    } catch (e) {
      this.log.add('error', `flights: ${e.message}`);
    }
    this.render();
  }

  render() {
    const body = tableBody('flights-body', this.flights, 6, 'no flights yet — every teach and repeat is recorded');
    if (!body) return;
    for (const f of this.flights) {
      const tr = el('tr', { 'data-flight': f.id, class: f.recording ? 'active' : '' },
        el('td', { title: f.id }, `${f.kind} ${f.route_name || f.route_id || ''}`),
        el('td', {}, f.outcome),
        el('td', { class: 'num' }, fmt(f.duration_s ?? 0, 0, ' s')),
        el('td', { class: 'num' }, kB(f.bytes ?? 0)),
        el('td', {}, (f.started_utc || '').replace('T', ' ').slice(0, 16)),
        el('td', { class: 'actions' },
          el('button', { type: 'button', onclick: () => this.open(f.id) }, 'open'),
          ' ',
          el('button', { type: 'button', class: 'ctl', onclick: () => this.remove(f) }, 'delete')));
      if (this.store.observer || f.recording) for (const b of tr.querySelectorAll('.ctl')) b.disabled = true;
      body.append(tr);
    }
  }

  async open(id) {
    try {
      const f = await this.conn.flight(id);
      $('flight-detail').hidden = false;
      $('fd-title').textContent = `${f.kind} ${f.route_name || f.route_id || ''} — ${f.outcome}${f.reason ? `: ${f.reason}` : ''}`;
      $('fd-info').textContent = `${f.ticks} ticks, ${fmt(f.duration_s, 1, ' s')}, ${f.images} images; relocalized at ${events(f.relocalized)}; lost at ${events(f.lost)}` +
        (f.problems.length ? `; ${f.problems.length} damaged records` : '') + ` — replay: semvtr replay ${f.id}`;
      this.replay?.show(f);
      if (f.kind === 'repeat' && !f.recording) this.changes?.show(f);
      else this.changes?.hide();
    } catch (e) {
      this.log.add('error', `open flight ${id}: ${e.message}`);
    }
  }

  async remove(f) {
    if (!window.confirm(`Delete the flight ${f.id} (${kB(f.bytes)})? This cannot be undone.`)) return;
    try {
      await this.conn.deleteFlight(f.id);
      this.log.add('info', `deleted flight ${f.id}`);
      $('flight-detail').hidden = true;
      this.replay?.hide();
    } catch (e) {
      this.log.add('error', `delete flight ${f.id}: ${e.message}`);
    }
    this.refresh();
  }
}
