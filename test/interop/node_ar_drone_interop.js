// Interop: node-ar-drone 0.3.3 (npm `ar-drone`) flies the quadtrack fake drone.
//
//   node node_ar_drone_interop.js QUADTRACK_SIM CONFIG
//
// Starts `quadtrack-sim serve` on 127.0.0.1 with ephemeral ports, points
// node-ar-drone at it (never at its default 192.168.1.1: every UDP send in this
// process is checked to go to 127.0.0.1), then: navdata (demo) arrives, take
// off until "hovering", move forward, land until "landed". Then the simulator
// is stopped and its counters are read: every navdata packet must have parsed
// in node-ar-drone (its checksum check included) and the fake drone must have
// rejected no AT command and refused none as out of sequence. Exit 0 on
// success, 1 on failure; everything is bounded by a 45 s deadline.
'use strict';

const dgram = require('dgram');
const { spawn } = require('child_process');

// Network safety first, before node-ar-drone is even loaded.
process.env.DEFAULT_DRONE_IP = '127.0.0.1';
const LOOPBACK = '127.0.0.1';
const originalSend = dgram.Socket.prototype.send;
dgram.Socket.prototype.send = function (...args) {
  // send(msg, offset, length, port, address[, cb]) or send(msg, port, address[, cb])
  const address = args.find((a, i) => i > 0 && typeof a === 'string');
  if (address !== LOOPBACK) throw new Error(`refusing to send UDP to ${address}`);
  return originalSend.apply(this, args);
};

const arDrone = require('ar-drone');

const [simBinary, configFile] = process.argv.slice(2);
if (!simBinary || !configFile) {
  console.error('usage: node node_ar_drone_interop.js QUADTRACK_SIM CONFIG');
  process.exit(2);
}

let sim = null;
let client = null;
let finished = false;
function finish(code, message) {
  if (finished) return;
  finished = true;
  console.log(`${code === 0 ? 'PASS' : 'FAIL'}: ${message}`);
  if (client) {  // stop its timers; the sockets close with the process
    clearInterval(client._interval);
    clearTimeout(client._udpNavdatasStream._timer);
    client._udpNavdatasStream.removeAllListeners();
  }
  if (sim && sim.exitCode === null) sim.kill('SIGTERM');
  setTimeout(() => process.exit(code), 500);
}
setTimeout(() => finish(1, 'deadline (45 s) passed'), 45000).unref();

function step(name, timeoutMs, start) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`${name}: no result within ${timeoutMs} ms`)), timeoutMs);
    start((value) => {
      clearTimeout(timer);
      resolve(value);
    });
  });
}

async function main() {
  sim = spawn(simBinary, ['serve', '--config', configFile,
    '--set', 'drone.host=127.0.0.1', '--set', 'drone.at_port=0', '--set', 'drone.navdata_port=0',
    '--set', 'sim.vrpn.port=0', '--set', 'sim.drone.takeoff_s=1.0', '--duration', '40'],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  let stopping = false;
  let simOutput = '';
  sim.stdout.on('data', (chunk) => { simOutput += chunk.toString(); });
  sim.stderr.on('data', (chunk) => {  // its log, the counters at exit included
    simOutput += chunk.toString();
    process.stderr.write(chunk);
  });
  const simExited = new Promise((resolve) => sim.on('exit', resolve));
  sim.on('exit', (code) => { if (client && !stopping) finish(1, `quadtrack-sim exited early (${code})`); });

  // 20 s: an ASan build of quadtrack-sim on a loaded machine took over 5 s to start.
  const ports = await step('quadtrack-sim serve start-up', 20000, (done) => {
    let text = '';
    sim.stdout.on('data', (chunk) => {
      text += chunk.toString();
      const m = /drone (\S+) at_port=(\d+) navdata_port=(\d+)/.exec(text);
      if (m) done({ host: m[1], at: Number(m[2]), navdata: Number(m[3]) });
    });
  });
  sim.stdout.on('data', (chunk) => process.stdout.write(`sim: ${chunk}`));  // its counters at exit
  if (ports.host !== LOOPBACK) throw new Error(`fake drone is not on loopback: ${ports.host}`);
  console.log(`fake drone on ${ports.host} AT ${ports.at} navdata ${ports.navdata}`);

  // One options object feeds both sockets in node-ar-drone (`port` is shared):
  // build each with its own port.
  const udpControl = new arDrone.UdpControl({ ip: LOOPBACK, port: ports.at });
  const udpNavdataStream = new arDrone.UdpNavdataStream({ ip: LOOPBACK, port: ports.navdata });
  client = arDrone.createClient({ ip: LOOPBACK, udpControl, udpNavdataStream });
  let last = null;
  let packets = 0;
  client.on('navdata', (navdata) => { last = navdata; ++packets; });
  // node-ar-drone reports a packet it cannot parse (a bad checksum included) as
  // an 'error' and drops it: each one fails the test.
  const navdataErrors = [];
  client.on('error', (error) => {
    navdataErrors.push(error.message);
    console.log(`navdata error: ${error.message}`);
  });

  const demo = await step('demo navdata (navdata_demo handshake)', 5000, (done) => {
    client.on('navdata', (n) => { if (n.demo) done(n.demo); });
  });
  console.log(`navdata: ${demo.controlState}, battery ${demo.batteryPercentage} %`);
  if (demo.controlState !== 'CTRL_LANDED') throw new Error(`expected CTRL_LANDED, got ${demo.controlState}`);

  await step('takeoff -> hovering', 10000, (done) => client.takeoff(done));
  console.log(`hovering at ${last.demo.altitudeMeters} m`);
  if (!(last.demo.altitudeMeters > 0.5)) throw new Error(`altitude ${last.demo.altitudeMeters} m`);

  client.front(0.5);
  const moving = await step('front(0.5) -> forward velocity', 5000, (done) => {
    client.on('navdata', (n) => { if (n.demo && n.demo.xVelocity > 100) done(n.demo); });
  });
  console.log(`moving forward at ${moving.xVelocity.toFixed(0)} mm/s (${moving.controlState})`);
  client.stop();

  await step('land -> landed', 10000, (done) => client.land(done));
  console.log(`landed after ${packets} navdata packets, battery ${last.demo.batteryPercentage} %`);
  if (navdataErrors.length > 0) {
    throw new Error(`${navdataErrors.length} navdata packets failed to parse in node-ar-drone ` +
                    `(first: ${navdataErrors[0]})`);
  }

  // The fake drone's own view: its counters, printed when it stops.
  stopping = true;
  sim.kill('SIGTERM');
  const exitCode = await step('quadtrack-sim serve exit', 5000, (done) => simExited.then(done));
  if (exitCode !== 0) throw new Error(`quadtrack-sim serve exited with ${exitCode}`);
  const m = /fake drone: (\d+) AT datagrams, (\d+) commands, (\d+) rejected, (\d+) out of sequence/
    .exec(simOutput);
  if (!m) throw new Error('quadtrack-sim serve printed no fake drone counters');
  const [datagrams, commands, rejected, outOfSequence] = m.slice(1).map(Number);
  if (!(datagrams > 0 && commands > 0)) throw new Error(`the fake drone heard ${commands} commands`);
  if (rejected !== 0) throw new Error(`the fake drone rejected ${rejected} AT commands`);
  if (outOfSequence !== 0) throw new Error(`the fake drone refused ${outOfSequence} commands as out of sequence`);
  if (navdataErrors.length > 0) throw new Error(`${navdataErrors.length} navdata errors`);
  finish(0, `node-ar-drone took off, moved, read ${packets} navdata packets without an error and ` +
            `landed the fake drone (${commands} AT commands, 0 rejected, 0 out of sequence)`);
}

main().catch((error) => finish(1, error.message));
