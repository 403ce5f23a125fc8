// An independent client, hybridgroup's node-bebop (npm, as its users run it, pointed at
// 127.0.0.1), flies `semvtr fake-bebop`: connect, take off, hover, forward, stop, land. It checks
// the flying states, battery and alert events node-bebop decodes, the fake's true pose, and the
// PCMDs the fake counted. node-bebop ignores the handshake reply's c2d_port and sends to 54321,
// and listens on 43210: the fake must be on the drone's fixed ports (run alone: ctest
// RESOURCE_LOCK).
//
// usage: node flight.mjs SEMVTR_BINARY [more fake-bebop options, e.g. --c2d-port 54322]
// Exit 0 when every check holds, 1 with "node-bebop flight FAILED: ..." otherwise, 77 when
// node-bebop is not installed (tests/bebop/node_client/setup.sh installs it).

import { spawn } from "node:child_process";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const [binary, ...fakeArgs] = process.argv.slice(2);
if (!binary) {
  console.error("usage: node flight.mjs SEMVTR_BINARY [fake-bebop options]");
  process.exit(2);
}
let bebop;
try {
  bebop = require("node-bebop");
} catch {
  console.log("skipped: node-bebop is not installed; run bash tests/bebop/node_client/setup.sh");
  process.exit(77);
}

const kBattery = 15;  // pinned: at 20 % or less the drone raises low_battery
const kPcmdHz = 40;   // node-bebop sends PCMD every 25 ms

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
class Failure extends Error {}
const check = (ok, what) => {
  if (!ok) throw new Failure(what);
};

// Resolves when `done()` holds (polled every 10 ms), rejects with `what` after `ms`.
async function until(done, ms, what) {
  const deadline = Date.now() + ms;
  while (!done()) {
    if (Date.now() > deadline) throw new Failure(`${what} (waited ${ms} ms)`);
    await sleep(10);
  }
}

// The fake as a user runs it, printing its true pose every 100 ms.
function startFake() {
  const child = spawn(binary, ["fake-bebop", "--no-video", "--battery", String(kBattery), "--print-pose", "100",
                               ...fakeArgs], { stdio: ["ignore", "pipe", "inherit"] });
  const fake = { child, lines: [], exited: null };
  let partial = "";
  child.stdout.on("data", (chunk) => {
    const text = partial + chunk.toString();
    const lines = text.split("\n");
    partial = lines.pop();
    fake.lines.push(...lines);
  });
  child.on("exit", (code, signal) => { fake.exited = { code, signal }; });
  fake.pose = () => {
    for (let i = fake.lines.length - 1; i >= 0; --i) {
      const m = /^pose x=(\S+) y=(\S+) z=(\S+) yaw=(\S+) state=(\S+)/.exec(fake.lines[i]);
      if (m) return { x: +m[1], y: +m[2], z: +m[3], yaw: +m[4], state: m[5] };
    }
    return null;
  };
  fake.line = (re) => fake.lines.find((l) => re.test(l));
  return fake;
}

// The drone's fixed ports lie in the kernel's ephemeral range, where another test's socket can
// hold one for a moment: a fake that could not bind is started again, for up to 5 s.
async function startFakeBound() {
  for (let attempt = 1; ; ++attempt) {
    const fake = startFake();
    await until(() => fake.line(/on 127\.0\.0\.1:\d+/) || fake.exited, 5000, "the fake did not start");
    if (!fake.exited || attempt >= 10) return fake;
    await sleep(500);
  }
}

// node-bebop's client, kept on loopback: its sockets would otherwise bind every interface.
function connectClient() {
  const drone = bebop.createClient({ ip: "127.0.0.1" });
  const bind = drone._d2cServer.bind.bind(drone._d2cServer);
  drone._d2cServer.bind = (port) => bind(port, "127.0.0.1");
  drone._c2dClient.bind(0, "127.0.0.1");
  const seen = { states: [], batteries: [], alerts: [], allStates: 0, unknown: 0 };
  for (const s of ["landed", "takingOff", "hovering", "flying", "landing", "emergency"])
    drone.on(s, () => seen.states.push(s));
  drone.on("battery", (percent) => seen.batteries.push(percent));
  drone.on("AlertStateChanged", (args) => seen.alerts.push(args.state));
  drone.on("AllStatesChanged", () => ++seen.allStates);
  drone.on("unknown", () => ++seen.unknown);
  return { drone, seen };
}

async function fly(fake) {
  await until(() => fake.line(/on 127\.0\.0\.1:\d+/) || fake.exited, 5000, "the fake did not start");
  check(!fake.exited, `the fake exited at start: ${JSON.stringify(fake.exited)}`);
  const { drone, seen } = connectClient();
  const connected = Date.now();
  await new Promise((resolve) => drone.connect(resolve));
  const last = () => seen.states[seen.states.length - 1];
  await until(() => seen.allStates > 0, 3000, "the fake never answered AllStates with AllStatesChanged");
  check(seen.states.join() === "landed", `AllStates reported the flying states [${seen.states}], not [landed]`);
  await until(() => seen.batteries.includes(kBattery), 2000,
              `no battery event of ${kBattery} % (got [${seen.batteries.slice(-5)}])`);
  await until(() => seen.alerts.includes("low_battery"), 2000,
              `no low_battery alert at ${kBattery} % (got [${seen.alerts}])`);

  drone.takeOff();
  await until(() => last() === "hovering", 5000, `take-off did not reach hovering (states [${seen.states}])`);
  await sleep(500);  // hover
  const hover = fake.pose();
  check(hover && Math.abs(hover.z - 1.0) < 0.1, `hovering at ${JSON.stringify(hover)}, not at 1 m`);
  check(last() === "hovering", `the hover changed the flying state: [${seen.states}]`);

  const forwardAt = Date.now();
  drone.forward(30);
  await until(() => last() === "flying", 2000, `forward(30) did not report flying (states [${seen.states}])`);
  await sleep(1000);
  drone.stop();
  const forwardMs = Date.now() - forwardAt;
  await until(() => last() === "hovering", 3000, `stop() did not return to hovering (states [${seen.states}])`);
  const stopped = fake.pose();
  const moved = Math.hypot(stopped.x - hover.x, stopped.y - hover.y);
  const ahead = (stopped.x - hover.x) * Math.cos(hover.yaw) + (stopped.y - hover.y) * Math.sin(hover.yaw);
  check(moved > 0.1 && ahead > 0.9 * moved, `forward moved ${moved.toFixed(2)} m, ${ahead.toFixed(2)} m of it ahead`);

  drone.land();
  await until(() => last() === "landed", 5000, `landing did not reach landed (states [${seen.states}])`);
  const expected = ["landed", "takingOff", "hovering", "flying", "hovering", "landing", "landed"];
  check(seen.states.join() === expected.join(), `flying states [${seen.states}], expected [${expected}]`);
  await sleep(200);  // the last pose line
  check(fake.pose().z === 0, `landed at ${JSON.stringify(fake.pose())}`);

  // The fake's own count of what arrived.
  const flownMs = Date.now() - connected;
  fake.child.kill("SIGTERM");
  await until(() => fake.exited, 3000, "the fake did not stop on SIGTERM");
  const summary = fake.line(/^fake Bebop stopped:/) ?? "";
  const m = /(\d+) handshakes, (\d+) PCMDs \((\d+) not hover\), (\d+) take-offs, (\d+) landings/.exec(summary);
  check(m, `no summary from the fake: '${summary}'`);
  const [handshakes, pcmds, moving, takeoffs, landings] = m.slice(1).map(Number);
  const sent = (flownMs * kPcmdHz) / 1000;
  check(handshakes === 1 && takeoffs === 1 && landings === 1, `the fake counted: ${summary}`);
  check(pcmds > 0.5 * sent && pcmds < 1.2 * sent, `the fake counted ${pcmds} PCMDs of about ${sent.toFixed(0)} sent`);
  const forward = (forwardMs * kPcmdHz) / 1000;
  check(moving > 0.5 * forward && moving < 1.2 * forward,
        `the fake counted ${moving} moving PCMDs of about ${forward.toFixed(0)} sent`);
  console.log(`node-bebop flight ok in ${flownMs} ms: states [${seen.states}], battery ${kBattery} %, ` +
              `alerts [${seen.alerts}], ${pcmds} PCMDs (${moving} moving), ${seen.unknown} events node-bebop ` +
              `could not decode; ${summary}`);
}

const fake = await startFakeBound();
let code = 0;
try {
  await fly(fake);
} catch (e) {
  if (!(e instanceof Failure)) throw e;
  console.log(`node-bebop flight FAILED: ${e.message}`);
  code = 1;
} finally {
  if (!fake.exited) fake.child.kill("SIGKILL");
}
process.exit(code);
