// Reading speed of ROS 1 bags and MCAP files in wasm, under Node, fed 1 MiB at a time as the page's worker feeds
// them: every real recording of ../shared/realdata (skipped where it is absent), the six IMU channels decoded, with
// the messages and time errors found and the wasm memory after. Prints one JSON line.
// Build first: make npm (pkg/node; make bench does).
import { createRequire } from 'node:module';
import { existsSync, readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
const require = createRequire(import.meta.url);
const davar = require(process.argv[2] || '../pkg/node/davar.js');

const realdata = join(dirname(fileURLToPath(import.meta.url)), '..', '..', 'shared', 'realdata');
const FILES = [
  'ros1_robot_localization/test1.bag', 'ros1_robot_localization/test3_2014-10-02.bag',
  'ros1_imu_tools_samples/phidgets_imu_upside_down.bag', 'ros1_imu_tools_samples/ardrone_imu.bag',
  'ros1_imu_tools_samples/ardrone_imu_2012_uncompressed.bag', 'ros1_imu_tools_samples/sparkfun_razor.bag',
  'ros1_imu_tools_samples/sparkfun_razor_2012_uncompressed.bag', 'mcap_husky_test1_derived/test1_lz4.bag',
  'mcap_husky_test1_derived/test1_lz4.mcap', 'mcap_husky_test1_derived/test1_zstd.mcap',
  'mcap_husky_test1_derived/test1_ros2/test1_ros2.mcap',
];
const column = ['gyro_x', 'gyro_y', 'gyro_z', 'accel_x', 'accel_y', 'accel_z'];
const results = [];
for (const name of FILES) {
  const path = join(realdata, name);
  if (!existsSync(path)) continue;
  const bytes = readFileSync(path);
  const chunk = 1 << 20;
  let best = Infinity;
  let report = null;
  // Small files: enough rounds for a second of reading, the best taken.
  const rounds = Math.max(3, Math.ceil(200e6 / bytes.length));
  for (let round = 0; round < rounds; round++) {
    const t = performance.now();
    const reader = new davar.Reader({ column });
    let n = 0;
    for (let at = 0; at < bytes.length; at += chunk) n += reader.push(bytes.subarray(at, at + chunk)).length;
    n += reader.finish().length;
    if (round === 0) report = reader.report();
    reader.free();
    if (n === 0) throw new Error(`${name}: no samples decoded`);
    best = Math.min(best, (performance.now() - t) / 1000);
  }
  const imu = report.topics.find((t) => /Imu$/.test(t.type));
  results.push({
    name, bytes: bytes.length, format: report.format, topic: imu.topic, messages: imu.messages, tau0: report.tau0,
    jitter: report.jitter, dropouts: report.dropouts, inserted: report.inserted, timeErrors: report.timeErrors,
    mbPerSecond: bytes.length / 1e6 / best, wasmMiB: davar.wasmMemoryBytes() / 2 ** 20,
  });
}
console.log(JSON.stringify({ ros: results }));
