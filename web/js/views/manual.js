// Manual flight: keyboard (WASD / arrows, Q/E yaw, R/F up-down, Shift for full speed) and the
// Gamepad API, through the protocol's deadman sticks. Releasing everything, leaving the page or
// losing focus sends a zero stick (hover). Space and Escape are the emergency.
import { $ } from '../util.js';

const KEYS = {
  KeyW: ['forward', 1], ArrowUp: ['forward', 1], KeyS: ['forward', -1], ArrowDown: ['forward', -1],
  KeyA: ['lateral', 1], ArrowLeft: ['lateral', 1], KeyD: ['lateral', -1], ArrowRight: ['lateral', -1],
  KeyR: ['vertical', 1], KeyF: ['vertical', -1], KeyQ: ['yaw_rate', 1], KeyE: ['yaw_rate', -1],
};
const KEY_SPEED = 0.5, KEY_SPEED_FAST = 1.0, DEADZONE = 0.15;

// Where Space types a space: text fields. (A focused button or select gets no Space: it is the
// emergency there too.)
function typing(target) {
  if (!(target instanceof HTMLElement)) return false;
  if (target.isContentEditable || target.tagName === 'TEXTAREA') return true;
  return target.tagName === 'INPUT' && !['range', 'checkbox', 'radio', 'button', 'submit'].includes(target.type);
}
// Where the arrows and letters belong to the element rather than to flight.
function navigating(target) {
  return typing(target) || (target instanceof HTMLElement && target.tagName === 'SELECT');
}

export class ManualView {
  constructor(conn, onEmergency) {
    this.conn = conn;
    this.onEmergency = onEmergency;
    this.enabled = false;
    this.held = new Set();
    this.shift = false;
    this.pad = { forward: 0, lateral: 0, vertical: 0, yaw_rate: 0 };
    this.padIndex = null;
    this.chip = $('input-active');
    this.last = null;
    window.addEventListener('keydown', (e) => this.keydown(e), true);
    window.addEventListener('keyup', (e) => this.keyup(e), true);
    window.addEventListener('blur', () => this.releaseAll());
    document.addEventListener('visibilitychange', () => { if (document.hidden) this.releaseAll(); });
    window.addEventListener('gamepadconnected', (e) => { this.padIndex = e.gamepad.index; $('gamepad-name').textContent = `gamepad: ${e.gamepad.id}`; });
    window.addEventListener('gamepaddisconnected', () => { this.padIndex = null; $('gamepad-name').textContent = 'no gamepad'; this.pad = zero(); this.apply(); });
    setInterval(() => this.pollPad(), 50);
    this.drawSticks(zero());
  }

  setEnabled(on) {
    this.enabled = on;
    if (!on) this.releaseAll();
  }

  keydown(e) {
    if (!this.enabled) return;
    if (e.code === 'Escape' || (e.code === 'Space' && !typing(e.target))) {
      e.preventDefault();  // never let Space press a focused button instead
      e.stopPropagation();
      if (!e.repeat) this.onEmergency('key');
      return;
    }
    if (navigating(e.target) || e.ctrlKey || e.metaKey || e.altKey) return;
    this.shift = e.shiftKey;
    if (KEYS[e.code]) {
      e.preventDefault();
      this.held.add(e.code);
      this.apply();
    }
  }

  keyup(e) {
    if (this.enabled && e.code === 'Space' && !typing(e.target)) e.preventDefault();  // no button click
    this.shift = e.shiftKey;
    if (this.held.delete(e.code)) this.apply();
  }

  releaseAll() {
    this.held.clear();
    this.pad = zero();
    this.apply();
  }

  pollPad() {
    if (!this.enabled || this.padIndex === null || !navigator.getGamepads) return;
    const gp = navigator.getGamepads()[this.padIndex];
    if (!gp) return;
    const ax = (i) => { const v = gp.axes[i] ?? 0; return Math.abs(v) < DEADZONE ? 0 : v; };
    // Mode 2: left stick vertical / yaw, right stick forward / lateral.
    const next = { forward: -ax(3), lateral: -ax(2), vertical: -ax(1), yaw_rate: -ax(0) };
    if (gp.buttons[1]?.pressed) { this.onEmergency('gamepad'); }
    if (Object.keys(next).some((k) => Math.abs(next[k] - this.pad[k]) > 0.01)) {
      this.pad = next;
      this.apply();
    }
  }

  keyStick() {
    const s = zero();
    const speed = this.shift ? KEY_SPEED_FAST : KEY_SPEED;
    for (const code of this.held) {
      const [axis, sign] = KEYS[code];
      s[axis] += sign * speed;
    }
    for (const k of Object.keys(s)) s[k] = Math.max(-1, Math.min(1, s[k]));
    return s;
  }

  apply() {
    const keys = this.keyStick();
    const padOn = Object.values(this.pad).some((v) => v !== 0);
    const keysOn = this.held.size > 0;
    const stick = zero();
    for (const k of Object.keys(stick)) stick[k] = Math.max(-1, Math.min(1, keys[k] + this.pad[k]));
    const source = keysOn && padOn ? 'keyboard + gamepad' : keysOn ? 'keyboard' : padOn ? 'gamepad' : 'none';
    this.chip.textContent = source === 'none' ? 'none · hover' : source;
    this.chip.classList.toggle('on', source !== 'none');
    this.conn.setStick(stick);
    this.drawSticks(stick);
  }

  drawSticks(s) {
    dot($('stick-left'), -s.yaw_rate, -s.vertical, 'yaw', 'up/down');
    dot($('stick-right'), -s.lateral, -s.forward, 'lateral', 'fwd');
  }
}

function zero() { return { forward: 0, lateral: 0, vertical: 0, yaw_rate: 0 }; }

function dot(canvas, x, y, hl, vl) {
  const ctx = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height, r = w / 2 - 8;
  ctx.clearRect(0, 0, w, h);
  ctx.strokeStyle = '#2a3441';
  ctx.beginPath(); ctx.moveTo(w / 2, 6); ctx.lineTo(w / 2, h - 6); ctx.moveTo(6, h / 2); ctx.lineTo(w - 6, h / 2); ctx.stroke();
  ctx.fillStyle = '#5d6b7b';
  ctx.font = '9px "DejaVu Sans", sans-serif';
  ctx.fillText(vl, w / 2 + 3, 12);
  ctx.fillText(hl, 4, h / 2 - 3);
  const on = x !== 0 || y !== 0;
  ctx.fillStyle = on ? '#3ccf7a' : '#4cc2ff';
  ctx.beginPath(); ctx.arc(w / 2 + x * r, h / 2 + y * r, 7, 0, 2 * Math.PI); ctx.fill();
}
