// The console while the link to a Bebop goes and comes back (issue 19): `semvtr serve --drone
// bebop` against `semvtr fake-bebop` on 127.0.0.1; the fake is killed, then another one starts on
// the same handshake port with another battery level, so fresh telemetry differs from stale.
//   node link.mjs path/to/semvtr
// Exit 0 when every test passed, 1 when one failed, 77 when there is no browser (skipped).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawn } from 'node:child_process';
import { checkPrerequisites } from './preflight.mjs';

checkPrerequisites('web link tests');
const { launch, harness, operatorPage, status, waitFor, assert } = await import('./lib.mjs');
const { freePort, realTarget } = await import('./serve_target.mjs');

const BATTERY_BEFORE = 87, BATTERY_AFTER = 64;  // percent, pinned by each fake

const text = (page, id) => page.textContent(`#${id}`);
const chipClass = (page, id) => page.getAttribute(`#${id}`, 'class');
const linkChip = (page) => text(page, 'chip-drone-link');

// `semvtr fake-bebop` with its handshake on `port` and the battery at `battery` %, once it listens.
async function startFake(bin, port, battery) {
  const proc = spawn(bin, ['fake-bebop', '--port', String(port), '--c2d-port', '0', '--video-port', '0', '--no-video',
    '--battery', String(battery)], { stdio: ['ignore', 'pipe', 'inherit'] });
  let out = '';
  proc.stdout.on('data', (chunk) => { out += chunk; });
  const exited = new Promise((resolve) => proc.once('exit', resolve));
  await waitFor(`the fake on 127.0.0.1:${port}`, async () => {
    if (proc.exitCode !== null) throw new Error(`the fake exited (${proc.exitCode}): ${out}`);
    return out.includes(`on 127.0.0.1:${port}`);
  }, { timeout: 10000, interval: 100 });
  // A lost drone says nothing on its way out.
  return { kill: async () => { if (proc.exitCode === null && proc.signalCode === null) proc.kill('SIGKILL'); await exited; } };
}

async function post(ctx, what, body = {}) {
  const res = await fetch(`${ctx.target.base}${what}`, { method: 'POST', body: JSON.stringify(body),
    headers: { Authorization: `Bearer ${ctx.target.tokens.operator}`, 'Content-Type': 'application/json' } });
  if (!res.ok) throw new Error(`POST ${what} answered ${res.status}: ${await res.text()}`);
  return res.json();
}

// A route to repeat: a short manual teach in the simulator (the fake's Bebop has no detector
// here, so it records no keyframes); returns its id.
async function teachInSimulator(ctx) {
  await post(ctx, '/api/teach', { name: 'Hover', pilot: 'manual' });
  await waitFor('a keyframe', async () => (await status(ctx)).mission.route?.keyframe_count > 0, { timeout: 30000 });
  return (await post(ctx, '/api/teach/stop')).route.id;
}

// The seconds the link chip says the link has been down, once it says `state` (LOST, reconnecting).
async function waitForDown(page, state) {
  const re = new RegExp(`^drone ${state} for (\\d+) s$`);
  const m = await waitFor(`the link chip ${state}`, async () => re.exec(await linkChip(page)), { timeout: 10000, interval: 100 });
  return Number(m[1]);
}

function defineLinkTests(h) {
  // The setup first, so that a failed check here leaves the next tests their repeat under way.
  h.test('the console shows the drone link connected, with the drone\'s telemetry', async (ctx) => {
    const page = ctx.page = await operatorPage(ctx);
    await post(ctx, '/api/repeat', { route: ctx.routeId, confirm_audit: true });
    await waitFor('the repeat under way', async () => /relocalizing|repeating/.test(await text(page, 'chip-mission')), { timeout: 20000 });
    await waitFor('hovering', async () => (await text(page, 'chip-flying')) === 'hovering', { timeout: 20000 });
    await waitFor('the link chip connected', async () => (await linkChip(page)) === 'drone connected');
    assert(/\bok\b/.test(await chipClass(page, 'chip-drone-link')), 'the link chip is not green');
    assert((await text(page, 't-link')) === 'ok', `the link row says ${await text(page, 't-link')}`);
    await waitFor('the battery', async () => (await text(page, 't-battery')) === `${BATTERY_BEFORE} %`);
  });

  h.test('the fake killed: the link lost, the mission aborted, the drone\'s state unknown', async (ctx) => {
    const { page } = ctx;
    await ctx.fake.kill();
    ctx.lostSeconds = await waitForDown(page, 'LOST');
    assert(/\bbad\b/.test(await chipClass(page, 'chip-drone-link')), 'the lost link chip is not red');
    assert(/^LOST for \d+ s$/.test(await text(page, 't-link')), `the link row says ${await text(page, 't-link')}`);
    await waitFor('the mission aborted', async () => (await text(page, 'chip-mission')).startsWith('aborted'), { timeout: 5000 });
    assert(/lost the link/.test(await text(page, 't-mission')), `the mission row says ${await text(page, 't-mission')}`);
    const stale = { 'chip-flying': await text(page, 'chip-flying'), 't-battery': await text(page, 't-battery'), 't-altitude': await text(page, 't-altitude') };
    assert(Object.values(stale).every((v) => v === 'unknown'), `stale values shown: ${JSON.stringify(stale)}`);
  });

  h.test('without a drone the link shakes hands again: reconnecting, still counting', async (ctx) => {
    const { page } = ctx;
    try {
      const s = await waitForDown(page, 'reconnecting');
      // Lost after 2 s of silence, a new handshake after 5 s (BebopConfig's defaults).
      assert(s >= ctx.lostSeconds + 2, `down ${s} s when reconnecting, ${ctx.lostSeconds} s when lost`);
      assert(/\bwarn\b/.test(await chipClass(page, 'chip-drone-link')), 'the reconnecting link chip is not amber');
      assert((await text(page, 'chip-flying')) === 'unknown', `flying shows ${await text(page, 'chip-flying')}`);
    } finally {
      ctx.fake = await startFake(ctx.bin, ctx.fakePort, BATTERY_AFTER);  // the next tests need it
    }
  });

  h.test('the drone back: connected, its telemetry fresh, the mission still aborted', async (ctx) => {
    const { page } = ctx;
    await waitFor('the link chip connected', async () => (await linkChip(page)) === 'drone connected', { timeout: 15000 });
    assert((await text(page, 't-link')) === 'ok', `the link row says ${await text(page, 't-link')}`);
    await waitFor('the new drone\'s battery', async () => (await text(page, 't-battery')) === `${BATTERY_AFTER} %`, { timeout: 5000 });
    await waitFor('the new drone on the ground', async () => (await text(page, 'chip-flying')) === 'landed', { timeout: 5000 });
    await page.waitForTimeout(2000);  // the runner sees the link up for a while: no mission resumes
    assert((await text(page, 'chip-mission')).startsWith('aborted'), `the mission shows ${await text(page, 'chip-mission')}`);
    assert((await status(ctx)).mission.state === 'aborted', 'the server says the mission is not aborted');
  });

  h.test('the operator acts: a new teach from the console flies the drone that came back', async (ctx) => {
    const { page } = ctx;
    await page.fill('#teach-name', 'After the loss');
    await page.selectOption('#teach-pilot', 'manual');
    await page.click('#btn-teach');
    await waitFor('teaching', async () => (await text(page, 'chip-mission')).startsWith('teaching'), { timeout: 20000 });
    assert(['hovering', 'flying'].includes(await text(page, 'chip-flying')), `flying shows ${await text(page, 'chip-flying')}`);
    const errors = page.errors.filter((e) => !/Failed to load resource/.test(e));
    assert(errors.length === 0, `console errors: ${errors.join('; ')}`);
  });
}

async function main(bin) {
  const h = harness('console (bebop link)');
  defineLinkTests(h);
  const ctx = { bin, fakePort: await freePort() };
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'semvtr-link-'));
  try {
    ctx.target = await realTarget(bin, ['--drone', 'sim']);
    ctx.routeId = await teachInSimulator(ctx);
    await ctx.target.stop();
    ctx.fake = await startFake(bin, ctx.fakePort, BATTERY_BEFORE);
    ctx.target.droneArgs = ['--drone', 'bebop', '--bebop-address', '127.0.0.1', '--bebop-config', bebopConfig(dir, ctx.fakePort)];
    await ctx.target.start();
    ctx.browser = await launch();
    return await h.run(ctx);
  } catch (e) {
    console.log(`FAIL console (bebop link): could not start: ${e.message}`);
    return { passed: 0, failed: 1 };
  } finally {
    if (ctx.browser) await ctx.browser.close().catch(() => {});
    if (ctx.target) await ctx.target.close().catch(() => {});
    if (ctx.fake) await ctx.fake.kill();
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

// The link's ports: the fake's handshake, and any free ones of ours.
function bebopConfig(dir, port) {
  const file = path.join(dir, 'bebop.json');
  fs.writeFileSync(file, JSON.stringify({ discovery_port: port, d2c_port: 0, video_port: 0 }));
  return file;
}

if (!process.argv[2]) {
  console.log('usage: node link.mjs path/to/semvtr');
  process.exit(1);
}
const { passed, failed } = await main(process.argv[2]);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
