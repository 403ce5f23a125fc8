// Shared helpers of the browser tests: Debian's chromium through playwright-core, a page that
// records console errors, canvas pixel checks, and a tiny test harness.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { CHROMIUM } from './preflight.mjs';

const ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

export async function launch({ width = 1440, height = 900 } = {}) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'semvtr-chromium-'));
  const context = await chromium.launchPersistentContext(dir, {
    executablePath: CHROMIUM, headless: true, args: ARGS, viewport: { width, height },
  });
  const close = context.close.bind(context);
  context.close = async () => {
    await close();
    try { fs.rmSync(dir, { recursive: true, force: true, maxRetries: 5, retryDelay: 200 }); } catch { /* a temp dir */ }
  };
  return context;
}

// A page whose console errors and uncaught exceptions are collected in page.errors.
export async function openPage(context, url) {
  const page = await context.newPage();
  page.errors = [];
  page.on('console', (m) => { if (m.type() === 'error') page.errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => page.errors.push(`exception: ${e.message}`));
  page.sent = [];
  page.on('websocket', (ws) => ws.on('framesent', (f) => {
    try { page.sent.push(JSON.parse(f.payload)); } catch { /* not JSON */ }
  }));
  if (url) await page.goto(url);
  return page;
}

// The target's console as its operator, once the stream is up.
export async function operatorPage(ctx) {
  const page = await openPage(ctx.browser, ctx.target.operatorUrl);
  await waitFor('the stream to connect', async () => (await page.textContent('#chip-link')) === 'online');
  await waitFor('the operator role', async () => (await page.textContent('#chip-role')) === 'operator');
  return page;
}

// GET /api/status of the target, as its operator.
export async function status(ctx) {
  const res = await fetch(`${ctx.target.base}/api/status`, { headers: { Authorization: `Bearer ${ctx.target.tokens.operator}` } });
  return res.json();
}

// Distinct colours and the brightness spread of a canvas, or of an <img> drawn into one.
export async function pixelStats(page, selector) {
  return page.evaluate((sel) => {
    const src = document.querySelector(sel);
    if (!src) return { error: `no ${sel}` };
    let canvas = src;
    if (src.tagName === 'IMG') {
      if (!src.naturalWidth) return { colours: 0, spread: 0, width: 0 };
      canvas = document.createElement('canvas');
      canvas.width = src.naturalWidth; canvas.height = src.naturalHeight;
      canvas.getContext('2d').drawImage(src, 0, 0);
    }
    const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    const seen = new Set();
    let lo = 255, hi = 0;
    for (let i = 0; i < data.length; i += 16) {
      seen.add((data[i] >> 3) << 10 | (data[i + 1] >> 3) << 5 | data[i + 2] >> 3);
      const v = (data[i] + data[i + 1] + data[i + 2]) / 3;
      lo = Math.min(lo, v); hi = Math.max(hi, v);
    }
    return { colours: seen.size, spread: hi - lo, width: canvas.width };
  }, selector);
}

export async function waitFor(what, fn, { timeout = 30000, interval = 200 } = {}) {
  const end = Date.now() + timeout;
  let last;
  for (;;) {
    try { last = await fn(); if (last) return last; } catch (e) { last = e.message; }
    if (Date.now() > end) throw new Error(`timed out waiting for ${what} (last: ${JSON.stringify(last)})`);
    await new Promise((r) => setTimeout(r, interval));
  }
}

export function assert(cond, message) { if (!cond) throw new Error(message); }

// The harness: test(name, fn) registers, run() runs in order and prints one line each and the
// closing "N passed, N failed" line.
export function harness(suite) {
  const tests = [];
  return {
    test(name, fn) { tests.push({ name, fn }); },
    async run(ctx) {
      let passed = 0, failed = 0;
      for (const t of tests) {
        const t0 = Date.now();
        try {
          await t.fn(ctx);
          passed += 1;
          console.log(`ok   ${suite}: ${t.name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
        } catch (e) {
          failed += 1;
          console.log(`FAIL ${suite}: ${t.name}\n     ${String(e.stack || e).split('\n').slice(0, 4).join('\n     ')}`);
        }
      }
      return { passed, failed };
    },
  };
}
