// A real `semvtr serve` as the target of the browser tests: on a free loopback port, with its own
// data folder; a restart keeps the folder, so the tokens and routes survive it.
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { spawn } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { waitFor } from './lib.mjs';

export const WEB = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../web');

export function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
  });
}

// `droneArgs` choose the vehicle (the simulator by default, e.g. ['--drone', 'bebop', ...]); a
// test may change t.droneArgs for the next start.
export async function realTarget(bin, droneArgs = ['--drone', 'sim']) {
  const data = fs.mkdtempSync(path.join(os.tmpdir(), 'semvtr-web-'));
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  const logFile = path.join(data, 'serve.log');
  let proc = null;
  const t = { name: 'real', base, tokens: null, operatorUrl: null, observerUrl: null, logFile, data, droneArgs };
  t.start = async () => {
    const out = fs.openSync(logFile, 'a');
    proc = spawn(bin, ['serve', ...t.droneArgs, '--bind', '127.0.0.1', '--port', String(port), '--data', data, '--web', WEB],
      { stdio: ['ignore', out, out] });
    const exited = new Promise((resolve) => proc.once('exit', (code, sig) => resolve(`exited (${code ?? sig})`)));
    t.exited = exited;
    const up = waitFor('semvtr serve to answer', async () => {
      const file = path.join(data, 'server', 'tokens.json');
      if (!fs.existsSync(file)) return null;
      const tokens = JSON.parse(fs.readFileSync(file, 'utf8'));
      const res = await fetch(`${base}/api/whoami`, { headers: { Authorization: `Bearer ${tokens.operator}` } });
      return res.ok ? tokens : null;
    }, { timeout: 90000, interval: 300 });
    const tokens = await Promise.race([up, exited.then((why) => { throw new Error(`semvtr serve ${why}; see ${logFile}:\n${fs.readFileSync(logFile, 'utf8').slice(-2000)}`); })]);
    Object.assign(t, { tokens, operatorUrl: `${base}/?token=${tokens.operator}`, observerUrl: `${base}/?token=${tokens.observer}` });
  };
  t.stop = async () => {
    if (!proc || proc.exitCode !== null) return;
    proc.kill('SIGTERM');
    const timer = setTimeout(() => proc.kill('SIGKILL'), 20000);
    await t.exited;
    clearTimeout(timer);
  };
  t.close = async () => { await t.stop(); if (!process.env.SEMVTR_KEEP_DATA) fs.rmSync(data, { recursive: true, force: true }); };
  await t.start();
  return t;
}
