// The console's behaviours in a real browser, against a target server (the mock or a real
// `semvtr serve`): each test is one behaviour and can fail.
import { launch, openPage, operatorPage, status, pixelStats, waitFor, assert } from './lib.mjs';

const missionState = (page) => page.textContent('#chip-mission');
const sentOf = (page, type) => page.sent.filter((m) => m.type === type);

// Accepts the confirmation a repeat of a route with severe audit findings asks for (the real
// server's taught route may have none); returns the function that stops accepting.
function acceptAuditConfirmations(page) {
  const accept = (d) => { if (/severe audit findings/.test(d.message())) d.accept(); };
  page.on('dialog', accept);
  return () => page.off('dialog', accept);
}

// A heatmap canvas (views/heatmap.js) read back: a digest of its pixels, and the share of its
// plot (inside the axes' margins, left of the colour scale) drawn in colour (saturated pixels).
async function heatmapPixels(page, selector) {
  return page.$eval(selector, (c) => {
    const dpr = c.width / c.clientWidth;
    const x = Math.round(46 * dpr), y = Math.round(10 * dpr);
    const w = Math.max(1, c.width - Math.round((46 + 58) * dpr)), h = Math.max(1, c.height - Math.round((10 + 24) * dpr));
    const { data } = c.getContext('2d').getImageData(x, y, w, h);
    let coloured = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (Math.max(data[i], data[i + 1], data[i + 2]) - Math.min(data[i], data[i + 1], data[i + 2]) > 60 && data[i + 3] > 0) coloured += 1;
    }
    return { digest: c.toDataURL(), coloured: coloured / (w * h) };
  });
}

// Opens the first finished flight of `kind` ('teach' or 'repeat') listed in the flights panel;
// returns its id.
async function openListed(page, kind) {
  await page.click('#btn-flights-refresh');
  await page.waitForSelector('#flights-body tr[data-flight]', { timeout: 10000 });
  const id = await page.$$eval('#flights-body tr[data-flight]', (trs, k) =>
    trs.filter((tr) => !tr.classList.contains('active') && tr.cells[0].textContent.startsWith(k)).map((tr) => tr.dataset.flight)[0], kind);
  assert(id, `no finished ${kind} listed`);
  await page.click(`#flights-body tr[data-flight="${id}"] button:has-text("open")`);
  return id;
}

async function screenshot(ctx, page, name) {
  if (!ctx.screenshots) return;
  await page.screenshot({ path: `${ctx.screenshots}/${name}.png` });
}

export function defineTests(h, { mock }) {
  h.test('the page loads with no console errors and connects as operator', async (ctx) => {
    const page = await operatorPage(ctx);
    assert(!(await page.isVisible('#banner')), 'the disconnected banner is still shown');
    assert(new URL(page.url()).search === '', `the token stayed in the address bar: ${page.url()}`);
    await page.waitForTimeout(1500);
    assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
    ctx.page = page;
  });

  h.test('the telemetry panel says the detector is not in use when frames bring detections', async (ctx) => {
    const page = ctx.page || await operatorPage(ctx);
    await waitFor('the detector row', async () => (await page.textContent('#t-detector')) === 'not in use');
    const st = await status(ctx);
    assert(st.detector === null, `status.detector is ${JSON.stringify(st.detector)}, expected null`);
  });

  h.test('without a token the page says which URL to open', async (ctx) => {
    const fresh = await launch();
    try {
      const page = await openPage(fresh, `${ctx.target.base}/`);
      await waitFor('the token banner', async () => /token/i.test(await page.textContent('#banner')));
      await page.waitForTimeout(2500);  // a reconnection attempt must not hide the advice
      assert(/token/i.test(await page.textContent('#banner')), 'the advice was replaced');
      assert(await page.isVisible('#banner'), 'no banner');
    } finally {
      await fresh.close();
    }
  });

  h.test('the camera image is not blank and the map shows the world', async (ctx) => {
    const page = ctx.page;
    const cam = await waitFor('a camera frame', async () => {
      const s = await pixelStats(page, '#camera-img');
      return s.width > 0 && s.colours > 8 && s.spread > 30 ? s : null;
    });
    assert(cam.colours > 8, `camera looks blank: ${JSON.stringify(cam)}`);
    assert(!(await page.isVisible('#camera-empty')), '"no video" is still shown over the camera');
    const map = await pixelStats(page, '#map-canvas');
    assert(map.colours > 10, `map looks blank: ${JSON.stringify(map)}`);
  });

  h.test('teaching with the autopilot from the page records a route', async (ctx) => {
    const page = ctx.page;
    await page.fill('#teach-name', 'Browser loop');
    await page.selectOption('#teach-pilot', 'autopilot');
    await page.click('#btn-teach');
    await waitFor('teaching', async () => (await missionState(page)).startsWith('teaching'), { timeout: 30000 });
    await page.waitForTimeout(2000);
    await screenshot(ctx, page, 'teaching');
    await waitFor('the autopilot to finish the path', async () => !(await missionState(page)).startsWith('teaching'), { timeout: 240000, interval: 500 });
    // The library lists the route from the teach's start (0 keyframes) and follows routes_changed
    // when it is saved: wait for the saved one, not the first row.
    let last;
    const row = await waitFor('the taught route in the library with its keyframes', async () => {
      const rows = await page.$$eval('#routes-body tr[data-route]', (trs) => trs.map((tr) => ({ id: tr.dataset.route, name: tr.cells[0].textContent, kf: Number(tr.cells[1].textContent) })));
      last = rows.find((r) => r.name === 'Browser loop');
      return last && last.kf > 5 ? last : null;
    }).catch((e) => { throw new Error(`${e.message}; the library shows ${JSON.stringify(last)}`); });
    assert(row.kf > 5, `the taught route has ${row.kf} keyframes`);
    ctx.routeId = row.id;
  });

  h.test('repeating that route from the page reaches finished, with heatmap and match', async (ctx) => {
    const page = ctx.page;
    await waitFor('the route in the picker', async () => (await page.$$eval('#repeat-route option', (os) => os.map((o) => o.value))).includes(ctx.routeId));
    // An autopilot teach ends at the far end of the path: back to the start for a full repeat.
    await page.click('#btn-sim-reset');
    await waitFor('the repeat button enabled', async () => page.isEnabled('#btn-repeat'), { timeout: 30000 });
    await page.selectOption('#repeat-route', ctx.routeId);
    const stopAccepting = acceptAuditConfirmations(page);
    await page.click('#btn-repeat');
    await waitFor('the repeat to start', async () => /relocalizing|repeating|finished/.test(await missionState(page)), { timeout: 30000 })
      .finally(stopAccepting);
    const shares = new Set();
    const states = [];  // the mission's transitions, for the failure message
    const sampler = setInterval(async () => {
      try {
        const m = (await status(ctx)).mission;
        if (m.progress !== null) shares.add(Math.round(m.progress * 10));
        const s = `${m.state}${m.reason ? ` (${m.reason})` : ''} kf ${m.keyframe}`;
        if (!states.length || states.at(-1).split(' kf ')[0] !== s.split(' kf ')[0]) states.push(s);
      } catch { /* between two polls */ }
    }, 500);
    ctx.states = states;
    ctx.stopSampler = () => clearInterval(sampler);
    await waitFor('relocalizing or repeating', async () => /relocalizing|repeating/.test(await missionState(page)), { timeout: 30000 });
    if (mock) {  // the mock relocalizes for 2 s before its first match
      await waitFor('"no match" before the first match', async () => (await page.textContent('#match-label')) === 'no match', { timeout: 5000, interval: 100 });
    }
    const heat = await waitFor('a heatmap', async () => {
      const s = await pixelStats(page, '#heatmap-canvas');
      return s.colours > 20 ? s : null;
    }, { timeout: 60000 });
    assert(heat.colours > 20, 'heatmap is blank');
    await waitFor('repeating', async () => /repeating|finished/.test(await missionState(page)), { timeout: 120000, interval: 500 });
    await page.waitForTimeout(3000);
    await screenshot(ctx, page, 'repeating');
    const label = await page.textContent('#heatmap-label');
    assert(/keyframe \d+ of \d+/.test(label), `heatmap label: ${label}`);
    await waitFor('a match with its keyframe', async () => /keyframe \d+ · score/.test(await page.textContent('#match-label')), { timeout: 60000 });
    const end = await waitFor('the repeat to end', async () => {
      const m = await missionState(page);
      return /^(finished|aborted|idle)/.test(m) ? m : null;
    }, { timeout: 480000, interval: 500 }).catch((e) => { ctx.stopSampler(); throw new Error(`${e.message}; states: ${states.join(' → ')}`); });
    ctx.stopSampler();
    assert(end.startsWith('finished'), `the repeat ended ${end}; states: ${states.join(' → ')}`);
    const middle = [...shares].filter((d) => d >= 2 && d <= 8);
    assert(middle.length >= 2, `the repeat did not go along the route: progress tenths seen ${[...shares].sort((a, b) => a - b)}`);
    const progress = await page.textContent('#progress-text');
    assert(/finished|100 %|of/.test(progress), `progress says ${progress}`);
    await screenshot(ctx, page, 'finished');
    assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
  });

  h.test('a finished repeat is kept as an experience from the page, once, and later matches name it', async (ctx) => {
    const page = ctx.page;
    const rest = (method, path) => fetch(`${ctx.target.base}${path}`, { method, headers: { Authorization: `Bearer ${ctx.target.tokens.operator}`, 'Content-Type': 'application/json' }, body: method === 'POST' ? '{}' : undefined });
    const experiences = `/api/routes/${ctx.routeId}/experiences`;
    const before = (await (await rest('GET', experiences)).json()).experiences.length;
    await waitFor('the keep button after the finished repeat', async () => page.isVisible('#btn-keep-experience'), { timeout: 10000 });
    await page.click('#btn-keep-experience');
    await waitFor('the log to say it was kept', async () => /kept the repeat as experience exp-/.test(await page.textContent('#log')), { timeout: 10000 });
    await waitFor('the keep button to go', async () => !(await page.isVisible('#btn-keep-experience')), { timeout: 10000 });
    const after = (await (await rest('GET', experiences)).json()).experiences;
    assert(after.length === before + 1, `the route has ${after.length} experiences, expected ${before + 1}`);
    const again = await rest('POST', experiences);
    assert(again.status === 409, `keeping it twice answered ${again.status}`);
    if (mock) {  // the mock's next repeat is matched by the newest experience: both panels say which
      await page.click('#btn-sim-reset');
      await waitFor('the repeat button enabled', async () => page.isEnabled('#btn-repeat'), { timeout: 30000 });
      const stopAccepting = acceptAuditConfirmations(page);
      await page.click('#btn-repeat');
      const id = after.at(-1).id;
      await waitFor('the match panel to name the experience', async () => (await page.textContent('#match-label')).includes(`experience ${id}`), { timeout: 20000 })
        .finally(stopAccepting);
      let heat = '';
      await waitFor('the heatmap to name it', async () => (heat = await page.textContent('#heatmap-label')).includes(`experience ${id}`), { timeout: 5000 })
        .catch((e) => { throw new Error(`${e.message}; heatmap label: ${heat}`); });
      await page.click('#btn-stop');
      await waitFor('the repeat to stop', async () => !/relocalizing|repeating/.test(await missionState(page)), { timeout: 10000 });
    }
    assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
  });

  h.test('the route library opens a route and scrubs its keyframes', async (ctx) => {
    const page = ctx.page;
    await page.click(`#routes-body tr[data-route="${ctx.routeId}"] button:has-text("open")`);
    await waitFor('the keyframe strip', async () => (await page.$$('#rd-strip img')).length > 3);
    const n = await page.getAttribute('#rd-slider', 'max');
    await page.fill('#rd-slider', String(Math.floor(Number(n) / 2)));
    await page.dispatchEvent('#rd-slider', 'input');
    const info = await page.textContent('#rd-info');
    assert(info.includes(`keyframe ${Math.floor(Number(n) / 2)}`), `info: ${info}`);
    await page.waitForTimeout(800);
    const thumb = await pixelStats(page, '#rd-canvas');
    assert(thumb.colours > 8, `keyframe view blank: ${JSON.stringify(thumb)}`);
    await page.locator('#route-detail').scrollIntoViewIfNeeded();
    await screenshot(ctx, page, 'route-library');
    await page.evaluate(() => window.scrollTo(0, 0));
  });

  h.test('an opened route shows its audit: the self-similarity picture and its weak stretches', async (ctx) => {
    const page = ctx.page;
    await waitFor('the audit', async () => /worst|no findings/.test(await page.textContent('#audit-worst')), { timeout: 20000 });
    const picture = await pixelStats(page, '#audit-matrix');
    assert(picture.colours > 8, `the audit picture is blank: ${JSON.stringify(picture)}`);
    const findings = await page.$$eval('#audit-findings li', (lis) => lis.map((li) => li.textContent));
    assert(findings.length >= 1, 'the findings list is empty');
    if (mock) {  // the mock's route has a severe look-alike: listed, and marked on the strip
      assert(findings.some((f) => /severe/.test(f) && /look-alike/.test(f)), `findings: ${findings.join(' | ')}`);
      const marked = await page.$$eval('#rd-strip img', (imgs) => imgs.filter((i) => i.style.outline).length);
      assert(marked > 0, 'no keyframe of the strip is marked');
    }
    await page.locator('#audit').scrollIntoViewIfNeeded();
    await screenshot(ctx, page, 'route-audit');
    await page.evaluate(() => window.scrollTo(0, 0));
    assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
  });

  if (mock) {
    h.test('a repeat of a route with severe audit findings asks to confirm, and is not flown when declined', async (ctx) => {
      const page = ctx.page;
      await waitFor('the repeat button enabled', async () => page.isEnabled('#btn-repeat'), { timeout: 30000 });
      await page.selectOption('#repeat-route', ctx.routeId);
      const repeats = () => ctx.target.received().filter((r) => r.path === '/api/repeat').length;
      const before = repeats();
      let asked = '';
      page.once('dialog', (d) => { asked = d.message(); d.dismiss(); });
      await page.click('#btn-repeat');
      await waitFor('the refusal', async () => /severe audit findings/.test(await page.textContent('#control-msg')));
      assert(/score like/.test(asked) && /landmark/.test(asked), `the question: ${asked}`);
      assert(!/relocalizing|repeating/.test(await missionState(page)), 'the repeat started although declined');
      assert(repeats() === before, 'a repeat was sent although declined');
      assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
    });
  }

  h.test('an opened repeat shows its change report: the counts of the REST answer, the stretches drawn', async (ctx) => {
    const page = ctx.page;
    const repeat = await openListed(page, 'repeat');
    await waitFor('the change report', async () => /localized ticks/.test(await page.textContent('#changes-state')), { timeout: 20000 });
    const answer = await (await fetch(`${ctx.target.base}/api/flights/${repeat}/changes`,
      { headers: { Authorization: `Bearer ${ctx.target.tokens.operator}` } })).json();
    for (const key of ['as_taught', 'displaced', 'missing', 'not_viewed', 'new']) {
      const shown = Number(await page.textContent(`[data-testid="changes-${key}"] b`));
      assert(shown === answer.counts[key], `${key}: the panel shows ${shown}, the server says ${answer.counts[key]}`);
    }
    const thumbs = await page.$$('#changes-strip img[data-k]');
    assert(thumbs.length === answer.stretches.length, `${thumbs.length} strip thumbnails for ${answer.stretches.length} stretches`);
    const bar = await pixelStats(page, '#changes-bar');
    assert(bar.colours >= 2, `the stretch bar is blank: ${JSON.stringify(bar)}`);
    await page.locator('#changes').scrollIntoViewIfNeeded();
    await screenshot(ctx, page, 'change-report');
    assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
  });

  h.test('an opened flight plays back: its state bands drawn, the scrubber moves the camera frame, play advances it', async (ctx) => {
    const page = ctx.page;
    await page.click('#btn-flights-refresh');
    await page.waitForSelector('#flights-body tr[data-flight]', { timeout: 10000 });
    const id = await page.$$eval('#flights-body tr[data-flight]', (trs) => trs.filter((tr) => !tr.classList.contains('active'))
      .sort((a, b) => parseFloat(b.cells[2].textContent) - parseFloat(a.cells[2].textContent)).map((tr) => tr.dataset.flight)[0]);
    assert(id, 'no finished flight listed');
    await page.click(`#flights-body tr[data-flight="${id}"] button:has-text("open")`);
    const frame = async () => {
      const stats = await pixelStats(page, '#fr-image');
      return stats.width > 0 && stats.colours > 8 && stats.spread > 30 ? { src: await page.getAttribute('#fr-image', 'src'), stats } : null;
    };
    const first = await waitFor('the first recorded frame', frame, { timeout: 20000 });
    const overlayClear = await page.$eval('#fr-boxes', (c) => getComputedStyle(c).backgroundColor === 'rgba(0, 0, 0, 0)');
    assert(overlayClear, 'the boxes overlay has a background: it hides the frame');
    const bands = await pixelStats(page, '#fr-bands');
    assert(bands.colours >= 2, `the state bands are blank: ${JSON.stringify(bands)}`);
    const [min, max] = await page.$eval('#fr-scrub', (s) => [Number(s.min), Number(s.max)]);
    assert(max - min >= 1.5, `flight ${id} is too short to scrub: ${min} .. ${max} s`);
    const scrubTo = (t) => page.$eval('#fr-scrub', (s, v) => { s.value = String(v); s.dispatchEvent(new Event('input')); }, t);
    await scrubTo(min + 0.8 * (max - min));
    const moved = await waitFor('another recorded frame', async () => {
      const f = await frame();
      return f && f.src !== first.src ? f : null;
    }, { timeout: 10000 });
    assert(/[?&]t=/.test(moved.src), `the frame is not a flight image: ${moved.src}`);
    await waitFor('the match shown', async () => (await page.textContent('#fr-match')) !== '—', { timeout: 10000 });
    await scrubTo(min);
    await page.selectOption('#fr-speed', '8');
    await page.click('#fr-play');
    const goal = min + Math.min(1, 0.5 * (max - min));
    await waitFor('play to advance the scrubber', async () => Number(await page.inputValue('#fr-scrub')) >= goal, { timeout: 10000 });
    // Paused in the page itself (it may have reached the end and paused meanwhile).
    const label = await page.$eval('#fr-play', (b) => { if (b.textContent === 'pause') b.click(); return b.textContent; });
    assert(label === 'play', `play did not pause: the button says ${label}`);
    const paused = Number(await page.inputValue('#fr-scrub'));
    await page.waitForTimeout(400);
    assert(Number(await page.inputValue('#fr-scrub')) === paused, 'the scrubber moved while paused');
    await page.locator('#flight-replay').scrollIntoViewIfNeeded();
    await screenshot(ctx, page, 'flight-replay');
    assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
  });

  h.test('an opened repeat shows its recorded heatmap at the scrubbed instant: drawn, not blank, changing with the scrubber', async (ctx) => {
    const page = ctx.page;
    const repeat = await openListed(page, 'repeat');
    await waitFor('the repeat opened', async () => (await page.textContent('#fd-info')).includes(`semvtr replay ${repeat}`), { timeout: 10000 });
    const [min, max] = await waitFor('its scrubber', async () => {
      const r = await page.$eval('#fr-scrub', (s) => [Number(s.min), Number(s.max)]);
      return r[1] > r[0] ? r : null;
    }, { timeout: 10000 });
    const scrubTo = (t) => page.$eval('#fr-scrub', (s, v) => { s.value = String(v); s.dispatchEvent(new Event('input')); }, t);
    // What the canvas shows, once its cells are drawn: a digest of its pixels, and how much of
    // the plot (not the colour scale beside it) is in colour.
    const drawn = async () => {
      const shown = await heatmapPixels(page, '#fr-heatmap');
      return shown.coloured > 0.05 ? { ...shown, label: await page.textContent('#fr-heatmap-label') } : null;
    };
    await scrubTo(min + 0.4 * (max - min));
    const early = await waitFor('the heatmap at 40 %', drawn, { timeout: 10000 });
    assert(/keyframe \d+ of \d+/.test(early.label), `heatmap label: ${early.label}`);
    await scrubTo(min + 0.95 * (max - min));
    const late = await waitFor('another heatmap at 95 %', async () => {
      const d = await drawn();
      return d && d.digest !== early.digest ? d : null;
    }, { timeout: 10000 });
    assert(late.coloured > 0.05, `the later heatmap is blank: ${late.coloured}`);
    const answer = await (await fetch(`${ctx.target.base}/api/flights/${repeat}/timeline`,
      { headers: { Authorization: `Bearer ${ctx.target.tokens.operator}` } })).json();
    assert(answer.heatmaps.length >= 2, `the repeat recorded ${answer.heatmaps.length} heatmaps`);
    await page.locator('#fr-heatmap').scrollIntoViewIfNeeded();
    await screenshot(ctx, page, 'flight-heatmap');
    assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
  });

  h.test('an opened teach says it recorded no heatmap instead of drawing one', async (ctx) => {
    const page = ctx.page;
    const teach = await openListed(page, 'teach');
    await waitFor('the teach opened', async () => (await page.textContent('#fd-info')).includes(`semvtr replay ${teach}`), { timeout: 10000 });
    await waitFor('the timeline read', async () => (await page.textContent('#fr-state')) !== 'reading…', { timeout: 10000 });
    const said = await page.getAttribute('#fr-heatmap', 'aria-label');
    assert(/no heatmap/.test(said), `the heatmap says: ${said}`);
    const shown = await heatmapPixels(page, '#fr-heatmap');
    // The message's anti-aliased edges aside (a few in 100 000), nothing in colour.
    assert(shown.coloured < 0.001, `a teach's heatmap is drawn: ${shown.coloured} of the plot in colour`);
    assert((await page.textContent('#fr-heatmap-label')) === '', 'a teach has a heatmap label');
    assert(page.errors.length === 0, `console errors: ${page.errors.join('; ')}`);
  });

  h.test('the flights panel lists the recorded flights, opens one and deletes one', async (ctx) => {
    const page = ctx.page;
    await page.click('#btn-flights-refresh');
    const rows = 'tr[data-flight]';
    await page.waitForSelector(`#flights-body ${rows}`, { timeout: 10000 });
    const listed = await page.$$eval(`#flights-body ${rows}`, (trs) => trs.map((tr) => ({ id: tr.dataset.flight, outcome: tr.cells[1].textContent, recording: tr.classList.contains('active') })));
    assert(listed.length >= 2, `flights listed: ${JSON.stringify(listed)}`);  // the teach and the repeat before
    const done = listed.find((f) => !f.recording);
    await page.click(`#flights-body tr[data-flight="${done.id}"] button:has-text("open")`);
    // The summary names the flight's replay command: until it does, #fd-info may still hold the
    // flight an earlier case opened.
    await waitFor('the flight summary', async () => (await page.textContent('#fd-info')).includes(`semvtr replay ${done.id}`));
    assert(/relocalized at/.test(await page.textContent('#fd-info')), `no relocalization: ${await page.textContent('#fd-info')}`);
    assert((await page.textContent('#fd-title')).includes(done.outcome), `title: ${await page.textContent('#fd-title')}`);
    const accept = (d) => { if (/Delete the flight/.test(d.message())) d.accept(); };
    page.on('dialog', accept);
    try {
      await page.click(`#flights-body tr[data-flight="${done.id}"] button:has-text("delete")`);
      await page.waitForSelector(`#flights-body tr[data-flight="${done.id}"]`, { state: 'detached', timeout: 5000 });
    } finally {
      page.off('dialog', accept);
    }
    assert((await page.$$(`#flights-body ${rows}`)).length === listed.length - 1, 'another flight went too');
  });

  h.test('a route deleted over REST leaves the library without a reload', async (ctx) => {
    const page = ctx.page;
    const headers = { Authorization: `Bearer ${ctx.target.tokens.operator}`, 'Content-Type': 'application/json' };
    const post = (path) => fetch(`${ctx.target.base}${path}`, { method: 'POST', headers, body: JSON.stringify(path === '/api/teach' ? { name: 'Doomed', pilot: 'manual' } : {}) });
    const taught = await post('/api/teach');
    assert(taught.status === 201, `POST /api/teach answered ${taught.status}`);
    const { route } = await taught.json();
    await waitFor('teaching', async () => (await status(ctx)).mission.state === 'teaching', { timeout: 60000 });
    const stopped = await post('/api/teach/stop');
    assert(stopped.ok, `POST /api/teach/stop answered ${stopped.status}`);
    const row = `#routes-body tr[data-route="${route.id}"]`;
    await page.waitForSelector(row, { timeout: 10000 });
    const deleted = await fetch(`${ctx.target.base}/api/routes/${route.id}`, { method: 'DELETE', headers });
    assert(deleted.ok, `DELETE answered ${deleted.status}`);
    await page.waitForSelector(row, { state: 'detached', timeout: 5000 });
    assert(await page.$(`#routes-body tr[data-route="${ctx.routeId}"]`), 'the other route went too');
  });

  h.test('observer mode hides every control and the server refuses an observer', async (ctx) => {
    const obs = await launch();
    try {
      const page = await openPage(obs, ctx.target.observerUrl);
      await waitFor('the observer role', async () => (await page.textContent('#chip-role')) === 'observer');
      await waitFor('the stream', async () => (await page.textContent('#chip-link')) === 'online');
      const visible = await page.$$eval('.ctl', (els) => els.filter((e) => e.offsetParent !== null || e.getClientRects().length).map((e) => e.id || e.textContent));
      assert(visible.length === 0, `controls visible to an observer: ${visible.join(', ')}`);
      const enabled = await page.$$eval('.ctl', (els) => els.filter((e) => 'disabled' in e && !e.disabled).length);
      assert(enabled === 0, `${enabled} controls enabled for an observer`);
      await page.keyboard.press('Space');
      await page.keyboard.press('Escape');
      await page.keyboard.down('KeyW');
      await page.waitForTimeout(300);
      await page.keyboard.up('KeyW');
      assert(sentOf(page, 'emergency').length === 0 && sentOf(page, 'stick').length === 0, 'an observer page sent control messages');
      // The page's own origin and cookie, as a curious observer would try from the console.
      const refused = await page.evaluate(async () => {
        const http = await fetch('/api/drone/takeoff', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: '{}' });
        const ws = new WebSocket(`ws://${location.host}/api/stream`);
        const reply = await new Promise((resolve) => {
          const t = setTimeout(() => resolve('no reply'), 5000);
          ws.onmessage = (ev) => {
            const m = JSON.parse(ev.data);
            if (m.type === 'hello') ws.send(JSON.stringify({ type: 'stick', forward: 0.5 }));
            if (m.type === 'error') { clearTimeout(t); resolve(m.code); }
          };
        });
        ws.close();
        return { http: http.status, ws: reply };
      });
      assert(refused.http === 403, `POST takeoff as observer answered ${refused.http}`);
      assert(refused.ws === 'forbidden', `stick as observer answered ${refused.ws}`);
      await page.evaluate(() => window.scrollTo(0, 0));
      await page.waitForTimeout(500);
      await screenshot(ctx, page, 'observer');
      assert(page.errors.filter((e) => !/403|Forbidden/.test(e)).length === 0, `console errors: ${page.errors.join('; ')}`);
    } finally {
      await obs.close();
    }
  });

  if (mock) {
    h.test('manual keys send deadman sticks and releasing sends hover', async (ctx) => {
      const page = ctx.page;
      await page.keyboard.down('KeyW');
      await page.keyboard.down('KeyQ');
      await waitFor('input shown as keyboard', async () => (await page.textContent('#input-active')) === 'keyboard');
      const before = sentOf(page, 'stick').length;
      await page.waitForTimeout(600);
      const held = sentOf(page, 'stick').slice(before);
      assert(held.length >= 4, `only ${held.length} sticks in 600 ms while held`);
      assert(held.every((s) => s.forward > 0 && s.yaw_rate > 0), `wrong sticks ${JSON.stringify(held[0])}`);
      await page.keyboard.up('KeyW');
      await page.keyboard.up('KeyQ');
      await page.waitForTimeout(300);
      const last = sentOf(page, 'stick').at(-1);
      assert(last.forward === 0 && last.yaw_rate === 0 && last.lateral === 0 && last.vertical === 0, `release sent ${JSON.stringify(last)}`);
      const n = sentOf(page, 'stick').length;
      await page.waitForTimeout(400);
      assert(sentOf(page, 'stick').length === n, 'sticks kept coming after release');
      assert((await page.textContent('#input-active')).startsWith('none'), 'input still shown active');
      // losing focus while a key is held means hover
      await page.keyboard.down('KeyD');
      await page.waitForTimeout(200);
      await page.evaluate(() => window.dispatchEvent(new Event('blur')));
      await page.waitForTimeout(200);
      const afterBlur = sentOf(page, 'stick').at(-1);
      assert(afterBlur.lateral === 0, `blur left the stick at ${JSON.stringify(afterBlur)}`);
      await page.keyboard.up('KeyD');
    });

    h.test('a gamepad flies too and is shown as the active input', async (ctx) => {
      const page = ctx.page;
      await page.evaluate(() => {
        const pad = { index: 0, id: 'Test pad (fake)', connected: true, axes: [0, 0, 0, -0.8], buttons: Array.from({ length: 16 }, () => ({ pressed: false, value: 0 })) };
        window.fakePad = pad;
        navigator.getGamepads = () => [window.fakePad];
        const ev = new Event('gamepadconnected');
        ev.gamepad = pad;
        window.dispatchEvent(ev);
      });
      await waitFor('input shown as gamepad', async () => (await page.textContent('#input-active')) === 'gamepad');
      await page.waitForTimeout(300);
      const last = sentOf(page, 'stick').at(-1);
      assert(Math.abs(last.forward - 0.8) < 1e-6, `right stick up sent ${JSON.stringify(last)}`);
      assert((await page.textContent('#gamepad-name')).includes('Test pad'), 'gamepad name not shown');
      await page.evaluate(() => { window.fakePad.axes = [0, 0.05, 0, 0]; });  // inside the dead zone
      await waitFor('hover on release', async () => (await page.textContent('#input-active')).startsWith('none'));
      await page.waitForTimeout(200);
      const rel = sentOf(page, 'stick').at(-1);
      assert(rel.forward === 0 && rel.vertical === 0, `release sent ${JSON.stringify(rel)}`);
      await page.evaluate(() => { navigator.getGamepads = () => []; window.dispatchEvent(new Event('gamepaddisconnected')); });
    });

    h.test('a route can be renamed, and deleted only after confirming', async (ctx) => {
      const page = ctx.page;
      const sel = `#routes-body tr[data-route="${ctx.routeId}"]`;
      page.once('dialog', (d) => d.accept('Renamed loop'));
      await page.click(`${sel} button:has-text("rename")`);
      await waitFor('the new name', async () => (await page.textContent(`${sel} td`)) === 'Renamed loop');
      page.once('dialog', (d) => d.dismiss());
      await page.click(`${sel} button:has-text("delete")`);
      await page.waitForTimeout(500);
      assert(await page.$(sel), 'deleted although the confirmation was dismissed');
      // a second route to delete, so the first stays for the tests after this one
      const res = await fetch(`${ctx.target.base}/api/teach`, { method: 'POST', headers: { Authorization: `Bearer ${ctx.target.tokens.operator}`, 'Content-Type': 'application/json' }, body: JSON.stringify({ name: 'Scratch', pilot: 'manual' }) });
      const { route } = await res.json();
      await fetch(`${ctx.target.base}/api/teach/stop`, { method: 'POST', headers: { Authorization: `Bearer ${ctx.target.tokens.operator}` } });
      await page.click('#btn-routes-refresh');
      const row = `#routes-body tr[data-route="${route.id}"]`;
      await page.waitForSelector(row);
      page.once('dialog', (d) => d.accept());
      await page.click(`${row} button:has-text("delete")`);
      await page.waitForSelector(row, { state: 'detached', timeout: 5000 });
      assert(await page.$(sel), 'the other route went too');
    });

    h.test('Space typed in the route name is a space, not an emergency', async (ctx) => {
      const page = ctx.page;
      const before = sentOf(page, 'emergency').length;
      await page.click('#teach-name');
      await page.keyboard.type('a b');
      assert((await page.inputValue('#teach-name')) === 'a b', 'the space did not type');
      assert(sentOf(page, 'emergency').length === before, 'typing a space sent an emergency');
      await page.fill('#teach-name', '');
      await page.click('h2 >> text=Controls');
    });

  }

  h.test('the page is usable at tablet width', async (ctx) => {
    const page = ctx.page;
    await page.setViewportSize({ width: 820, height: 1180 });
    await page.waitForTimeout(500);
    const m = await page.evaluate(() => ({ sw: document.documentElement.scrollWidth, w: innerWidth,
      e: document.getElementById('btn-emergency').getBoundingClientRect().toJSON() }));
    assert(m.sw <= m.w, `horizontal overflow: ${m.sw} > ${m.w}`);
    assert(m.e.top >= 0 && m.e.bottom <= 1180 && m.e.width >= 120, `emergency button not visible: ${JSON.stringify(m.e)}`);
    await screenshot(ctx, page, 'tablet');
    await page.evaluate(() => window.scrollTo(0, 2000));
    const e2 = await page.evaluate(() => document.getElementById('btn-emergency').getBoundingClientRect().top);
    assert(e2 >= 0 && e2 < 200, `emergency button scrolled away (top ${e2})`);
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.setViewportSize({ width: 1440, height: 900 });
  });
  h.test('the emergency key sends the emergency command', async (ctx) => {
    const page = ctx.page;
    const st = await status(ctx);
    if (st.drone.flying_state === 'landed') {
      await page.click('#btn-takeoff');
      await waitFor('take-off', async () => ['hovering', 'flying'].includes((await status(ctx)).drone.flying_state), { timeout: 60000 });
    }
    await page.focus('#btn-takeoff');  // Space must not press a focused button instead
    await page.keyboard.press('Space');
    await waitFor('an emergency on the stream', async () => sentOf(page, 'emergency').length >= 1, { timeout: 5000 });
    await waitFor('the drone in emergency', async () => (await status(ctx)).drone.flying_state === 'emergency', { timeout: 10000 });
    await waitFor('the page to show it', async () => (await page.textContent('#chip-flying')) === 'emergency', { timeout: 5000 });
    if (mock) {
      assert(ctx.target.received().some((r) => r.path === '/api/drone/emergency'), 'no POST /api/drone/emergency');
      assert(!ctx.target.received().some((r) => r.path === '/api/drone/takeoff' && r.at > Date.now() - 2000), 'Space pressed the focused take-off button');
      const n = sentOf(page, 'emergency').length;
      await page.keyboard.press('Escape');
      await waitFor('a second emergency (Escape)', async () => sentOf(page, 'emergency').length > n, { timeout: 5000 });
    }
  });

  h.test('the page shows it is disconnected and recovers after a server restart', async (ctx) => {
    const page = ctx.page;
    await ctx.target.stop();
    await waitFor('the disconnected banner', async () => page.isVisible('#banner'), { timeout: 15000 });
    assert((await page.textContent('#chip-link')) === 'offline', 'link chip not offline');
    await screenshot(ctx, page, 'disconnected');
    await ctx.target.start();
    await waitFor('the banner to go', async () => !(await page.isVisible('#banner')), { timeout: 30000 });
    await waitFor('online again', async () => (await page.textContent('#chip-link')) === 'online');
    await waitFor('video again', async () => {
      const s = await pixelStats(page, '#camera-img');
      return s.colours > 8 && !(await page.isVisible('#camera-empty'));
    }, { timeout: 20000 });
    await waitFor('the route library again', async () => (await page.$$('#routes-body tr[data-route]')).length > 0);
    const errors = page.errors.filter((e) => !/ERR_CONNECTION_REFUSED|WebSocket|Failed to load resource|net::/.test(e));
    assert(errors.length === 0, `console errors besides the outage: ${errors.join('; ')}`);
  });
}
