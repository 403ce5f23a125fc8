// Runs the console's browser tests: against the mock server always, and end to end against a
// real `semvtr serve` (simulator) when its binary is given.
//   node run.mjs [path/to/semvtr] [--only mock|real] [--screenshots DIR]
// Exit 0 when every test passed, 1 when one failed, 77 when there is no browser (skipped).
import fs from 'node:fs';
import { spawnSync } from 'node:child_process';
import { checkPrerequisites } from './preflight.mjs';

checkPrerequisites('web console tests');
const { launch, harness } = await import('./lib.mjs');
const { startMock } = await import('./mock_server.mjs');
const { defineTests } = await import('./console_tests.mjs');
const { WEB, realTarget } = await import('./serve_target.mjs');

const argv = process.argv.slice(2);
const opt = (name) => { const i = argv.indexOf(name); if (i < 0) return null; const v = argv[i + 1]; argv.splice(i, 2); return v; };
const only = opt('--only');
const screenshots = opt('--screenshots');
const binary = argv[0] || null;

if (screenshots) fs.mkdirSync(screenshots, { recursive: true });

async function mockTarget() {
  const mock = await startMock({ webDir: WEB });
  return { name: 'mock', base: mock.base, tokens: mock.tokens, operatorUrl: mock.operatorUrl, observerUrl: mock.observerUrl,
    received: () => mock.received, stop: () => mock.stop(), start: () => mock.start(), close: () => mock.close() };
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
