// Mission and drone controls. The server is the judge of what is allowed; the buttons only
// reflect the store's predicates so the obvious mistakes are not offered.
import { $, el } from '../util.js';
import { repeatWithAudit } from '../audit.js';

export class ControlsView {
  constructor(conn, store, log) {
    this.conn = conn;
    this.store = store;
    this.log = log;
    this.msg = $('control-msg');
    store.subscribe((what) => { if (what === 'routes') this.setRoutes(store.routes); else this.update(); });
    this.bind('btn-takeoff', () => conn.takeoff(), 'take off');
    this.bind('btn-land', () => conn.land(), 'land');
    this.bind('btn-stop', () => conn.stop(), 'stop');
    this.bind('btn-teach-stop', () => conn.teachStop(), 'stop teaching');
    this.bind('btn-sim-reset', () => conn.resetSimulator(), 'back to start');
    this.bind('btn-keep-experience', () => this.keepExperience(), 'keep as experience');
    $('teach-form').addEventListener('submit', (ev) => {
      ev.preventDefault();
      const name = $('teach-name').value.trim();
      const pilot = $('teach-pilot').value;
      if (!name) { this.say('error', 'name the route first'); return; }
      this.run('teach', () => conn.teach(name, pilot), () => { $('teach-name').value = ''; });
    });
    $('repeat-form').addEventListener('submit', (ev) => {
      ev.preventDefault();
      const id = $('repeat-route').value;
      if (!id) { this.say('error', 'pick a route to repeat'); return; }
      this.run('repeat', () => repeatWithAudit(conn, id));
    });
  }

  async keepExperience() {
    const route = this.store.mission?.route?.id;
    const kept = await this.conn.keepExperience(route);
    this.log.add('info', `kept the repeat as experience ${kept.id} of ${route} (${kept.matched_keyframes} of ${kept.keyframe_count} keyframes matched)`);
    this.store.setState(await this.conn.status());  // the button goes: there is nothing left to keep
  }

  bind(id, action, what) { $(id).addEventListener('click', () => this.run(what, action)); }

  async run(what, action, onOk) {
    this.say('', `${what}…`);
    try {
      const res = await action();
      this.say('', `${what}: ok`);
      if (onOk) onOk(res);
      const st = res && res.mission ? res : res && res.status;
      if (st) this.dispatchState(st);
    } catch (e) {
      this.say('error', `${what}: ${e.message}`);
      this.log.add('error', `${what} refused: ${e.message}`);
    }
  }

  dispatchState(st) { if (this.onStatus) this.onStatus(st); }

  say(kind, text) {
    this.msg.textContent = text;
    this.msg.className = `msg ${kind}`;
  }

  setRoutes(routes) {
    const sel = $('repeat-route');
    const keep = sel.value;
    sel.replaceChildren();
    if (!routes.length) sel.append(el('option', { value: '' }, '— no routes —'));
    for (const r of [...routes].reverse()) sel.append(el('option', { value: r.id }, `${r.name} (${r.keyframe_count} kf)`));
    if (routes.some((r) => r.id === keep)) sel.value = keep;
    this.update();
  }

  selectRoute(id) { $('repeat-route').value = id; this.update(); }

  update() {
    const s = this.store;
    const set = (id, on) => { $(id).disabled = s.observer || !(s.online && on); };
    set('btn-takeoff', s.canTakeoff);
    set('btn-land', s.canLand);
    set('btn-sim-reset', s.canResetSimulator);
    $('btn-sim-reset').hidden = s.simulator === false;
    set('btn-stop', true);
    set('btn-teach', s.canTeach);
    set('btn-teach-stop', s.canStopTeach);
    set('btn-repeat', s.canRepeat);
    set('btn-keep-experience', s.canKeepExperience);
    $('btn-keep-experience').hidden = !s.canKeepExperience;
    for (const id of ['teach-name', 'teach-pilot', 'repeat-route', 'btn-emergency']) $(id).disabled = s.observer;
    $('teach-pilot').querySelector('option[value=autopilot]').disabled = s.simulator === false;
  }
}
