// The event log: the server's `log` messages and the console's own notes, newest first.
import { $, el } from '../util.js';

const MAX = 200;

export class LogView {
  constructor() { this.list = $('log'); }

  add(level, message, t = Date.now() / 1000) {
    const time = new Date(t * 1000).toLocaleTimeString([], { hour12: false });
    this.list.prepend(el('li', { class: level }, el('time', {}, time), message));
    while (this.list.children.length > MAX) this.list.lastChild.remove();
  }
}
