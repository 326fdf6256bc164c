// A roslibjs client driving one `robocoop serve-sim` robot, as any rosbridge user would
// (tests/cli/test_roslibjs.cpp runs it): it subscribes to the robot's odometry, publishes
// velocity commands on its cmd_vel at 20 Hz, v for `--drive` seconds, then zero for `--stop`
// seconds, and prints what it saw as JSON lines on stdout:
//   {"event":"connected", ...}
//   {"event":"first", "x":..,"y":..,"theta":..,"v":..,"w":..,"stamp":..}   first odometry
//   {"event":"driven", ...pose, "elapsed": s}   the last odometry before the zero command
//   {"event":"final", ...pose, "max_v": .., "messages": n}   the last odometry at the end
// It exits 0 once done, 1 with {"event":"error","message":..} on a failure, 2 on a timeout.
//
// Usage: node drive_robot.mjs ws://HOST:PORT [--roslib DIR] [--robot R1] [--v 0.3] [--w 0.5]
//                             [--drive 1.5] [--stop 1.0] [--timeout 15]
// roslib is taken from DIR/node_modules (as scripts/roslibjs-setup.sh DIR installs it), else
// $ROBOCOOP_ROSLIBJS_DIR/node_modules, else resolved from this file's place as usual. (roslib
// 2.x is an ES module, and ES module imports ignore NODE_PATH.)
import fs from "node:fs";
import path from "node:path";
import { pathToFileURL } from "node:url";

function say(event, fields = {}) {
  process.stdout.write(JSON.stringify({ event, ...fields }) + "\n");
}

function fail(message, code = 1) {
  say("error", { message });
  process.exit(code);
}

function parseArgs(argv) {
  const opts = {
    url: null,
    roslib: process.env.ROBOCOOP_ROSLIBJS_DIR || null,
    robot: "R1",
    v: 0.3,
    w: 0.5,
    drive: 1.5,
    stop: 1.0,
    timeout: 15,
  };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (!a.startsWith("--")) {
      if (opts.url !== null) fail(`unexpected argument '${a}'`);
      opts.url = a;
      continue;
    }
    const key = a.slice(2);
    if (!(key in opts) || key === "url" || i + 1 >= argv.length) fail(`bad option '${a}'`);
    const value = argv[++i];
    if (key === "roslib" || key === "robot") {
      opts[key] = value;
    } else {
      const n = Number(value);
      if (!Number.isFinite(n)) fail(`${a} '${value}' is not a number`);
      opts[key] = n;
    }
  }
  if (!opts.url) fail("usage: node drive_robot.mjs ws://HOST:PORT [--roslib DIR] ...");
  return opts;
}

async function loadRoslib(dir) {
  let mod;
  if (!dir) {
    mod = await import("roslib");
  } else {
    const pkgDir = path.resolve(dir, "node_modules", "roslib");
    const pkgFile = path.join(pkgDir, "package.json");
    if (!fs.existsSync(pkgFile)) fail(`no roslib in ${dir} (run scripts/roslibjs-setup.sh ${dir})`);
    const pkg = JSON.parse(fs.readFileSync(pkgFile, "utf8"));
    // The package's ES module entry (2.x: exports["."].import), or its main (1.x, CommonJS).
    let entry = pkg.exports?.["."] ?? pkg.exports ?? pkg.module ?? pkg.main ?? "index.js";
    if (typeof entry === "object") entry = entry.import ?? entry.default ?? entry.require;
    mod = await import(pathToFileURL(path.join(pkgDir, entry)).href);
  }
  const ROSLIB = mod.Ros ? mod : mod.default;
  if (!ROSLIB?.Ros || !ROSLIB?.Topic) fail("the roslib module has no Ros or Topic");
  return ROSLIB;
}

function poseOf(msg) {
  const p = msg.pose.pose.position;
  const q = msg.pose.pose.orientation;
  const theta = Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
  const s = msg.header?.stamp;
  const stamp = s ? (s.sec ?? s.secs ?? 0) + (s.nanosec ?? s.nsecs ?? 0) * 1e-9 : null;
  return { x: p.x, y: p.y, theta, v: msg.twist.twist.linear.x, w: msg.twist.twist.angular.z, stamp };
}

const sleep = (s) => new Promise((resolve) => setTimeout(resolve, s * 1000));

async function main() {
  const opts = parseArgs(process.argv.slice(2));
  setTimeout(() => fail(`timed out after ${opts.timeout} s`, 2), opts.timeout * 1000);
  const ROSLIB = await loadRoslib(opts.roslib);

  const ros = new ROSLIB.Ros({});
  let done = false;
  ros.on("error", (e) => fail(`rosbridge connection error: ${e?.message ?? e?.error ?? e}`));
  ros.on("close", () => {
    if (!done) fail("rosbridge connection closed");
  });
  const connected = new Promise((resolve) => ros.on("connection", resolve));
  ros.connect(opts.url).catch((e) => fail(`cannot connect to ${opts.url}: ${e?.message ?? e}`));
  await connected;
  say("connected", { url: opts.url, roslib: ROSLIB.REVISION ?? null });

  const odom = new ROSLIB.Topic({
    ros,
    name: `/${opts.robot}/odom`,
    messageType: "nav_msgs/msg/Odometry",
  });
  const cmdVel = new ROSLIB.Topic({
    ros,
    name: `/${opts.robot}/cmd_vel`,
    messageType: "geometry_msgs/msg/Twist",
  });

  let latest = null;
  let messages = 0;
  let maxV = -Infinity;
  let firstSeen;
  const first = new Promise((resolve) => (firstSeen = resolve));
  odom.subscribe((msg) => {
    try {
      latest = poseOf(msg);
    } catch (e) {
      fail(`bad odometry message: ${e.message}: ${JSON.stringify(msg).slice(0, 300)}`);
    }
    ++messages;
    maxV = Math.max(maxV, latest.v);
    firstSeen(latest);
  });
  say("first", await first);

  const twist = (v, w) => ({ linear: { x: v, y: 0, z: 0 }, angular: { x: 0, y: 0, z: w } });
  let command = twist(opts.v, opts.w);
  cmdVel.publish(command);
  const start = process.hrtime.bigint();
  const ticker = setInterval(() => cmdVel.publish(command), 50);
  await sleep(opts.drive);
  const driven = latest;
  command = twist(0, 0);
  cmdVel.publish(command);
  say("driven", { ...driven, elapsed: Number(process.hrtime.bigint() - start) * 1e-9 });
  await sleep(opts.stop);
  clearInterval(ticker);
  say("final", { ...latest, max_v: maxV, messages });

  done = true;
  odom.unsubscribe();
  cmdVel.unadvertise();
  ros.close();
  // Let the unsubscribe and the close go out, then leave whatever the socket is doing.
  await sleep(0.05);
  process.exit(0);
}

main().catch((e) => fail(`${e?.stack ?? e}`));
