// Interop: node-ar-drone 0.3.3 (npm `ar-drone`) flies the quadtrack fake drone.
//
//   node node_ar_drone_interop.js AT_PORT NAVDATA_PORT
//
// The client half of test/interop/interop.py, which runs `quadtrack-sim serve`
// on 127.0.0.1 with ephemeral ports and judges its counters afterwards. This
// points node-ar-drone at the fake drone (never at its default 192.168.1.1:
// every UDP send in this process is checked to go to 127.0.0.1), then: navdata
// (demo) arrives, take off until "hovering", move forward, land until "landed";
// every navdata packet must have parsed in node-ar-drone (its checksum check
// included). Prints one line, `PASS: ...` or `FAIL: ...`, exit 0 or 1;
// everything is bounded by a 35 s deadline.
'use strict';

const dgram = require('dgram');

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

const [atPort, navdataPort] = process.argv.slice(2).map(Number);
if (!(atPort > 0 && navdataPort > 0)) {
  console.error('usage: node node_ar_drone_interop.js AT_PORT NAVDATA_PORT');
  process.exit(2);
}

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
  setTimeout(() => process.exit(code), 500);
}
setTimeout(() => finish(1, 'deadline (35 s) passed'), 35000).unref();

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
  const ports = { at: atPort, navdata: navdataPort };
  console.log(`fake drone on ${LOOPBACK} AT ${ports.at} navdata ${ports.navdata}`);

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

  finish(0, `node-ar-drone took off, moved, read ${packets} navdata packets without an error and ` +
            'landed the fake drone');
}

main().catch((error) => finish(1, error.message));
