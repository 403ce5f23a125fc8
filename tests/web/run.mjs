// Runs the console's browser tests: against the mock server always, and end to end against a
// real `semvtr serve` (simulator) when its binary is given.
//   node run.mjs [path/to/semvtr] [--only mock|real] [--screenshots DIR]
// Exit 0 when every test passed, 1 when one failed, 77 when there is no browser (skipped).
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { spawn, spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const HERE = path.dirname(fileURLToPath(import.meta.url));
if (!fs.existsSync(path.join(HERE, 'node_modules', 'playwright-core'))) {
  console.log('web console tests: npm packages missing; run `bash tests/web/setup.sh` first');
  process.exit(1);
}
const { CHROMIUM, launch, harness, waitFor } = await import('./lib.mjs');
const { startMock } = await import('./mock_server.mjs');
const { defineTests } = await import('./console_tests.mjs');

const WEB = path.resolve(HERE, '../../web');
const argv = process.argv.slice(2);
const opt = (name) => { const i = argv.indexOf(name); if (i < 0) return null; const v = argv[i + 1]; argv.splice(i, 2); return v; };
const only = opt('--only');
const screenshots = opt('--screenshots');
const binary = argv[0] || null;

if (!fs.existsSync(CHROMIUM)) {
  console.log(`web console tests skipped: no browser at ${CHROMIUM} (install chromium)`);
  process.exit(77);
}
if (screenshots) fs.mkdirSync(screenshots, { recursive: true });

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
  });
}

async function mockTarget() {
  const mock = await startMock({ webDir: WEB });
  return { name: 'mock', base: mock.base, tokens: mock.tokens, operatorUrl: mock.operatorUrl, observerUrl: mock.observerUrl,
    received: () => mock.received, stop: () => mock.stop(), start: () => mock.start(), close: () => mock.close() };
}

// A real `semvtr serve` in the simulator on a free loopback port, with its own data folder; a
// restart keeps the folder, so the tokens and routes survive it.
async function realTarget(bin) {
  const data = fs.mkdtempSync(path.join(os.tmpdir(), 'semvtr-web-'));
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  const logFile = path.join(data, 'serve.log');
  let proc = null;
  const t = { name: 'real', base, tokens: null, operatorUrl: null, observerUrl: null, logFile };
  t.start = async () => {
    const out = fs.openSync(logFile, 'a');
    proc = spawn(bin, ['serve', '--drone', 'sim', '--bind', '127.0.0.1', '--port', String(port), '--data', data, '--web', WEB],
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

async function suite(name, makeTarget, options) {
  const h = harness(name);
  defineTests(h, options);
  let target = null, browser = null;
  try {
    target = await makeTarget();
    browser = await launch();
    return await h.run({ target, browser, screenshots: options.screenshots ? screenshots : null });
  } catch (e) {
    console.log(`FAIL ${name}: could not start: ${e.message}`);
    return { passed: 0, failed: 1 };
  } finally {
    if (browser) await browser.close().catch(() => {});
    if (target) await target.close().catch(() => {});
  }
}

let passed = 0, failed = 0;
const add = (r) => { passed += r.passed; failed += r.failed; };
if (only !== 'real') add(await suite('console (mock server)', mockTarget, { mock: true, screenshots: Boolean(screenshots) && (only === 'mock' || !binary) }));
if (only !== 'mock') {
  // Until the binary has `serve`, only the mock suite can run; say so rather than fail.
  const hasServe = binary && spawnSync(binary, ['serve', '--help'], { timeout: 20000 }).status === 0;
  if (binary && !hasServe) console.log(`end-to-end suite skipped: ${binary} has no working \`serve --help\``);
  if (hasServe) add(await suite('console (semvtr serve)', () => realTarget(binary), { mock: false, screenshots: Boolean(screenshots) }));
  else if (only === 'real') { console.log('FAIL: --only real needs the semvtr binary'); failed += 1; }
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
