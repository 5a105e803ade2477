// The real clients keypose's outputs are checked in (tests/gltf_clients_test.cpp runs this once
// with a job list): the Khronos glTF Validator, three.js GLTFLoader + AnimationMixer (joint world
// positions at given times) and three.js BVHLoader (joints, frames, frame time), all under Node.
// Usage: node check.mjs JOBS.json OUT.json
//   JOBS: {"validate": [FILE...],
//          "gltf": [{"file", "animation", "times": [s...], "joints": count, "head": joint,
//                    "expected": FILE}...],
//          "bvh": [FILE...]}
//   OUT:  {"validate": [{"file", "errors", "warnings", "messages": [...]}],
//          "gltf": [{"file", "samples", "worst_m", "worst_ratio", "worst_time", "worst_joint",
//                    "head_above_lowest_m", "extent_m"}]
//                   where expected is float64 x, y, z per joint per time (metres,
//                   little-endian), worst_m the largest distance between it and three.js's joint
//                   world positions and worst_ratio the largest distance / float32_tolerance;
//                   at the first time, head_above_lowest_m is the head joint's world Y minus
//                   the lowest joint's and extent_m the joints' largest extent along any axis,
//                   the root joint left out],
//          "bvh": [{"file", "joints": [name...], "frames", "frame_time"}]}
import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import validator from 'gltf-validator';

// GLTFLoader reads a .gltf's data: URI buffer with fetch and reports progress with ProgressEvent,
// which Node (unlike a browser) does not define.
if (typeof globalThis.ProgressEvent === 'undefined') {
  globalThis.ProgressEvent = class ProgressEvent extends Event {
    constructor(type, init = {}) {
      super(type);
      Object.assign(this, init);
    }
  };
}

const [jobsPath, outPath] = process.argv.slice(2);
const jobs = JSON.parse(fs.readFileSync(jobsPath, 'utf8'));
const out = { validate: [], gltf: [], bvh: [] };

function arrayBufferOf(file) {
  const b = fs.readFileSync(file);
  return b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
}

for (const file of jobs.validate ?? []) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file), maxIssues: 100,
  });
  out.validate.push({
    file,
    errors: report.issues.numErrors,
    warnings: report.issues.numWarnings,
    messages: report.issues.messages.filter((m) => m.severity <= 1).map((m) => `${m.code}: ${m.message} (${m.pointer ?? ''})`),
  });
}

// What float32 storage allows (docs/formats.md): 0.01 mm, plus the joint's distance travelled in
// one float32 step of the time t (key times are float32: 3.8e-6 s at t = 40 s), plus a float32
// step of its distance from the origin (node translations are float32).
function float32Tolerance(t, f, j, at, times) {
  const ulp = (x) => (x > 0 ? 2 ** (Math.floor(Math.log2(x)) - 23) : 2 ** -149);
  let speed = 0;
  for (const g of [f - 1, f + 1]) {
    if (g < 0 || g >= times.length) continue;
    const d = Math.hypot(at(g, j, 0) - at(f, j, 0), at(g, j, 1) - at(f, j, 1), at(g, j, 2) - at(f, j, 2));
    speed = Math.max(speed, d / Math.abs(times[g] - times[f]));
  }
  const r = Math.hypot(at(f, j, 0), at(f, j, 1), at(f, j, 2));
  return 1e-5 + speed * ulp(t) + 2 * ulp(r);
}

function parseGltf(file) {
  return new Promise((resolve, reject) => {
    new GLTFLoader().parse(arrayBufferOf(file), path.dirname(file) + '/', resolve, reject);
  });
}

for (const job of jobs.gltf ?? []) {
  const gltf = await parseGltf(job.file);
  const scene = gltf.scene;
  const clip = gltf.animations.find((a) => a.name === job.animation);
  if (!clip) throw new Error(`${job.file}: no animation ${job.animation}`);
  const mixer = new THREE.AnimationMixer(scene);
  // Played once and held at the end: a looping action wraps t = duration (the last key) to 0.
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  // GLTFLoader renames nodes to unique, sanitised names; the glTF node index is in userData.
  const byIndex = new Map();
  scene.traverse((o) => {
    const assoc = gltf.parser.associations.get(o);
    if (assoc && assoc.nodes !== undefined && !o.isSkinnedMesh) byIndex.set(assoc.nodes, o);
  });
  const nodes = [];
  for (let i = 0; i < job.joints; ++i) {
    const o = byIndex.get(i);
    if (!o) throw new Error(`${job.file}: joint node ${i} not found`);
    nodes.push(o);
  }
  const e = fs.readFileSync(job.expected);
  const expected = new Float64Array(e.buffer, e.byteOffset, e.byteLength / 8);
  if (expected.length !== job.times.length * job.joints * 3) throw new Error(`${job.expected}: wrong size`);
  let worst = 0, worstRatio = 0, worstTime = 0, worstJoint = 0;
  let headAboveLowest = NaN, extent = NaN;
  const v = new THREE.Vector3();
  const n = job.joints;
  const at = (f, j, a) => expected[(f * n + j) * 3 + a];
  job.times.forEach((t, f) => {
    mixer.setTime(t);
    scene.updateMatrixWorld(true);
    if (f === 0 && job.head !== undefined) {
      const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
      let headY = NaN;
      nodes.forEach((o, j) => {
        if (j === 0 && nodes.length > 2) return;  // a static root far from the body (the Bandai files)
        o.getWorldPosition(v);
        [v.x, v.y, v.z].forEach((c, a) => { lo[a] = Math.min(lo[a], c); hi[a] = Math.max(hi[a], c); });
        if (j === job.head) headY = v.y;
      });
      headAboveLowest = headY - lo[1];
      extent = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    }
    nodes.forEach((o, j) => {
      o.getWorldPosition(v);
      const d = Math.hypot(v.x - at(f, j, 0), v.y - at(f, j, 1), v.z - at(f, j, 2));
      const tol = float32Tolerance(t, f, j, at, job.times);
      if (d > worst) { worst = d; worstTime = t; worstJoint = j; }
      worstRatio = Math.max(worstRatio, d / tol);
    });
  });
  out.gltf.push({
    file: job.file, samples: job.times.length, worst_m: worst, worst_ratio: worstRatio, worst_time: worstTime,
    worst_joint: worstJoint, head_above_lowest_m: headAboveLowest, extent_m: extent,
  });
}

for (const file of jobs.bvh ?? []) {
  const result = new BVHLoader().parse(fs.readFileSync(file, 'utf8'));
  const joints = result.skeleton.bones.map((b) => b.name).filter((n) => n !== 'ENDSITE');
  const clip = result.clip;
  // Every bone's track holds one key per frame; frame time = duration / (frames - 1).
  const track = clip.tracks[0];
  const frames = track ? track.times.length : 0;
  const frameTime = frames > 1 ? track.times[1] - track.times[0] : 0;
  out.bvh.push({ file, joints, frames, frame_time: frameTime, duration: clip.duration });
}

fs.writeFileSync(outPath, JSON.stringify(out));
console.log(`checked ${out.validate.length} glTF with the validator, ${out.gltf.length} in three.js, ${out.bvh.length} BVH`);
