// The page of `lama view` (lama.view.page): the cell, its overlays and the run's
// replay, drawn with three.js (vendored, inlined).  Every length is metres in
// the table's frame (z up); text speaks the cell's unit.  The page sets
// window.lama.ready (and <body data-lama-ready="1">) once the first frame is
// drawn; window.lama exposes the camera's view-projection and the poses shown,
// for tests and for scripts.
import * as THREE from 'three';
import { OrbitControls } from 'three/orbit';

const scene0 = JSON.parse(document.getElementById('lama-scene').textContent);
const unitScale = 1.0 / scene0.metres_per_unit;
const u = scene0.unit_symbol;
const fmt = (v, d = 4) => (Math.abs(v) < 1e-12 ? 0 : v).toPrecision(d).replace(/\.?0+$/, '').replace(/\.?0+e/, 'e');
const len = (m) => `${fmt(m * unitScale)} ${u}`;

function decode(b64, Type) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

function geometry(mesh) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(decode(mesh.positions, Float32Array), 3));
  g.setIndex(new THREE.BufferAttribute(decode(mesh.indices, Uint32Array), 1));
  g.computeVertexNormals();
  g.computeBoundingBox();
  g.computeBoundingSphere();
  return g;
}

const canvas = document.getElementById('lama-canvas');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
const background = new THREE.Color(scene0.background);
renderer.setClearColor(background, 1);
const scene = new THREE.Scene();
scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(0.6, -0.4, 1.0);
scene.add(sun);

const camera = new THREE.PerspectiveCamera(35, 1, 1e-4, 100);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, canvas);

// --- the solids --------------------------------------------------------------------
const solids = {};            // name -> Object3D (a mesh, or the hand's group)
const pickables = [];         // meshes a pointer can name
const overlays = { uncertainty: [], grasps: [], paths: [] };

function placed(obj, elements) {
  obj.matrixAutoUpdate = false;
  obj.matrix.fromArray(elements);
  obj.matrixWorldNeedsUpdate = true;
}

for (const s of scene0.solids) {
  const mat = new THREE.MeshStandardMaterial({ color: s.colour, flatShading: true, metalness: 0.15, roughness: 0.6,
                                               side: THREE.DoubleSide });
  const mesh = new THREE.Mesh(geometry(s.mesh), mat);
  mesh.name = s.name;
  mesh.userData = { solid: s, features: s.features || [],
                    tags: s.triangle_features ? decode(s.triangle_features, Int32Array) : null };
  placed(mesh, s.pose);
  scene.add(mesh);
  solids[s.name] = mesh;
  pickables.push(mesh);
  if (s.uncertainty) {
    const ghost = new THREE.Mesh(geometry(s.uncertainty), new THREE.MeshStandardMaterial({
      color: s.colour, transparent: true, opacity: 0.35, depthWrite: false, flatShading: true }));
    ghost.visible = false;
    ghost.name = `${s.name} (interaction volume)`;
    scene.add(ghost);
    overlays.uncertainty.push(ghost);
  }
}

function makeHand(h, colour, opacity) {
  const group = new THREE.Group();
  group.name = 'HAND';
  const mat = new THREE.MeshStandardMaterial({ color: colour, flatShading: true, transparent: opacity < 1,
                                               opacity, depthWrite: opacity >= 1 });
  const wrist = new THREE.Mesh(geometry(h.wrist), mat);
  wrist.position.set(0, 0, h.wrist_z);
  wrist.name = 'HAND WRIST';
  const fg = geometry(h.finger);
  const f1 = new THREE.Mesh(fg, mat); f1.name = 'HAND FINGER-1';
  const f2 = new THREE.Mesh(fg, mat); f2.name = 'HAND FINGER-2';
  group.add(wrist, f1, f2);
  group.userData = { fingers: [f1, f2], h };
  setOpening(group, h.opening);
  placed(group, h.pose);
  return group;
}

function setOpening(group, g) {
  const { fingers, h } = group.userData;
  fingers[0].position.set(-(g + h.finger_x) / 2, 0, h.finger_z);
  fingers[1].position.set((g + h.finger_x) / 2, 0, h.finger_z);
  group.userData.opening = g;
}

if (scene0.hand) {
  const hand = makeHand(scene0.hand, scene0.hand.colour, 1.0);
  scene.add(hand);
  solids.HAND = hand;
  for (const c of hand.children) { c.userData = { solid: { name: 'HAND', kind: 'hand' }, features: [] }; pickables.push(c); }
}

for (const g of scene0.grasps) {
  if (!g.chosen) continue;
  const ghost = makeHand({ ...scene0.hand, pose: g.hand, opening: g.opening }, '#3fd07f', 0.45);
  ghost.name = `grasp ${g.part}`;
  ghost.visible = false;
  scene.add(ghost);
  overlays.grasps.push(ghost);
  for (const loop of g.ranges) {
    const line = new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(loop.map((p) => new THREE.Vector3(...p))),
                                    new THREE.LineBasicMaterial({ color: '#3fd07f', depthTest: false }));
    line.renderOrder = 2;
    line.visible = false;
    scene.add(line);
    overlays.grasps.push(line);
  }
}

const legColour = { approach: '#4fb3ff', transfer: '#ff5fd2' };
for (const p of scene0.paths) {
  for (const leg of p.legs) {
    const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(leg.points.map((q) => new THREE.Vector3(...q))),
                                new THREE.LineBasicMaterial({ color: legColour[leg.label] || '#ffffff', depthTest: false }));
    line.renderOrder = 2;
    line.visible = false;
    scene.add(line);
    overlays.paths.push(line);
  }
}

// --- the camera: looking at the movable parts (else the fixtures) ---------------------
function fitCamera() {
  const box = new THREE.Box3();
  for (const s of scene0.solids) if (s.kind === 'part') box.expandByObject(solids[s.name]);
  if (box.isEmpty()) for (const s of scene0.solids) if (s.kind !== 'table') box.expandByObject(solids[s.name]);
  if (box.isEmpty()) box.expandByObject(scene);
  const centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-3);
  const dir = new THREE.Vector3(0.55, -1.0, 0.75).normalize();
  const dist = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.05;
  camera.position.copy(centre).addScaledVector(dir, dist);
  camera.near = dist / 100; camera.far = dist * 20;
  controls.target.copy(centre);
  camera.updateProjectionMatrix();
  controls.update();
}

function resize() {
  const w = canvas.clientWidth || window.innerWidth, h = canvas.clientHeight || window.innerHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', () => { resize(); render(); });

// --- names on hover, features picked ------------------------------------------------
const tip = document.getElementById('lama-tip');
const info = document.getElementById('lama-picked');
const raycaster = new THREE.Raycaster();
const pointer = new THREE.Vector2();
let highlight = null;

function hit(event) {
  const r = canvas.getBoundingClientRect();
  pointer.set(((event.clientX - r.left) / r.width) * 2 - 1, -((event.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(pointer, camera);
  const hits = raycaster.intersectObjects(pickables.filter((m) => m.visible), false);
  return hits.length ? hits[0] : null;
}

function featureOf(h) {
  const d = h.object.userData;
  if (!d.tags || h.faceIndex == null) return null;
  const k = d.tags[h.faceIndex];
  return k >= 0 ? { index: k, path: d.features[k] } : null;
}

canvas.addEventListener('pointermove', (event) => {
  const h = hit(event);
  if (!h) { tip.style.display = 'none'; return; }
  const f = featureOf(h);
  tip.textContent = h.object.userData.solid.name + (f ? `  ${f.path}` : '');
  tip.style.left = `${event.clientX + 12}px`;
  tip.style.top = `${event.clientY + 12}px`;
  tip.style.display = 'block';
});

function pick(name, featureIndex) {
  if (highlight) { highlight.parent.remove(highlight); highlight.geometry.dispose(); highlight = null; }
  const mesh = solids[name];
  if (!mesh || !mesh.userData.tags) return null;
  const d = mesh.userData;
  const src = mesh.geometry.index.array;
  const tris = [];
  for (let t = 0; t < d.tags.length; t++) if (d.tags[t] === featureIndex) tris.push(src[3 * t], src[3 * t + 1], src[3 * t + 2]);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', mesh.geometry.getAttribute('position'));
  g.setIndex(tris);
  highlight = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: '#ffe04a', side: THREE.DoubleSide,
                                                              polygonOffset: true, polygonOffsetFactor: -2 }));
  mesh.add(highlight);
  const path = d.features[featureIndex];
  info.textContent = `picked ${path} (${tris.length / 3} triangles)`;
  render();
  return path;
}

canvas.addEventListener('click', (event) => {
  const h = hit(event);
  if (!h) return;
  const f = featureOf(h);
  if (f) pick(h.object.name, f.index);
  else info.textContent = `picked ${h.object.userData.solid.name}`;
});

// --- toggles ---------------------------------------------------------------------------
for (const key of Object.keys(overlays)) {
  const box = document.getElementById(`lama-toggle-${key}`);
  if (!box) continue;
  box.disabled = overlays[key].length === 0;
  box.addEventListener('change', () => { for (const o of overlays[key]) o.visible = box.checked; render(); });
}

// --- the trace: a timeline over the motions, poses from the samples ------------------------
const trace = scene0.trace;
const timeline = document.getElementById('lama-time');
const status = document.getElementById('lama-status');
const programLines = document.querySelectorAll('#lama-program .line');
let now = 0, playing = false, lastTick = null;
const duration = trace ? trace.duration : 0;

function motionAt(t) {
  if (!trace || !trace.motions.length) return null;
  let lo = 0;
  for (let i = 0; i < trace.motions.length; i++) if (trace.motions[i].t0 <= t) lo = i;
  return trace.motions[lo];
}

const tmpA = new THREE.Vector3(), tmpB = new THREE.Vector3(), qa = new THREE.Quaternion(), qb = new THREE.Quaternion();
function poseAt(name, t) {
  const s = trace.samples;
  let i = 0;
  while (i + 1 < s.length && s[i + 1].t <= t) i++;
  const a = s[i].poses[name], j = Math.min(i + 1, s.length - 1), b = s[j].poses[name];
  if (!a) return null;
  const w = (j === i || !b || s[j].t === s[i].t) ? 0 : Math.min(Math.max((t - s[i].t) / (s[j].t - s[i].t), 0), 1);
  tmpA.fromArray(a, 0); qa.set(a[3], a[4], a[5], a[6]);
  if (w > 0) { tmpB.fromArray(b, 0); qb.set(b[3], b[4], b[5], b[6]); tmpA.lerp(tmpB, w); qa.slerp(qb, w); }
  return new THREE.Matrix4().compose(tmpA, qa, new THREE.Vector3(1, 1, 1));
}

function setTime(t) {
  now = Math.min(Math.max(t, 0), duration);
  if (timeline) timeline.value = String(now);
  const m = motionAt(now);
  if (trace && trace.samples.length) {
    for (const name of Object.keys(trace.samples[0].poses)) {
      const obj = solids[name];
      const mat = poseAt(name, now);
      if (obj && mat) { obj.matrix.copy(mat); obj.matrixWorldNeedsUpdate = true; }
    }
    if (solids.HAND) {
      let i = 0;
      while (i + 1 < trace.samples.length && trace.samples[i + 1].t <= now) i++;
      const g = trace.samples[i].g;
      if (g != null) setOpening(solids.HAND, g);
    }
  }
  if (status) {
    if (m) {
      const f = m.forces || {};
      status.textContent = `t ${fmt(now, 4)} s / ${fmt(duration, 4)} s   ${m.statement}   (${m.at || 'no position'})\n` +
        `ended on ${m.termination}   forces x ${fmt(f.x ?? 0)} y ${fmt(f.y ?? 0)} z ${fmt(f.z ?? 0)} N, ` +
        `torques rx ${fmt(f.rx ?? 0)} ry ${fmt(f.ry ?? 0)} rz ${fmt(f.rz ?? 0)} N*m`;
    } else status.textContent = '';
  }
  programLines.forEach((el) => el.classList.toggle('current', !!m && m.line === Number(el.dataset.line)));
  render();
}

if (trace) {
  timeline.max = String(duration);
  timeline.step = String(Math.max(duration / 2000, 1e-6));
  timeline.addEventListener('input', () => { playing = false; setTime(Number(timeline.value)); });
  document.getElementById('lama-play').addEventListener('click', () => {
    if (now >= duration) now = 0;
    playing = !playing; lastTick = null;
    if (playing) requestAnimationFrame(tick);
  });
}

function tick(ms) {
  if (!playing) return;
  if (lastTick != null) setTime(now + (ms - lastTick) / 1000);
  lastTick = ms;
  if (now >= duration) { playing = false; return; }
  requestAnimationFrame(tick);
}

// --- drawing, and what a script may ask ----------------------------------------------------
function render() { renderer.render(scene, camera); }
controls.addEventListener('change', render);

function poses() {
  const out = {};
  for (const [name, obj] of Object.entries(solids)) { obj.updateMatrixWorld(true); out[name] = Array.from(obj.matrixWorld.elements); }
  return out;
}

// Flat colours, one per solid, for a test to tell the solids apart in a screenshot.
const idMode = { on: false, saved: new Map() };
function setIdColours(on) {
  const colours = {};
  let k = 0;
  for (const [name, obj] of Object.entries(solids)) {
    k += 1;
    const c = new THREE.Color().setRGB(((k * 67) % 256) / 255, ((k * 151) % 256) / 255, ((k * 29 + 80) % 256) / 255,
                                       THREE.SRGBColorSpace);
    colours[name] = [Math.round(c.r * 255), Math.round(c.g * 255), Math.round(c.b * 255)];
    obj.traverse((m) => {
      if (!m.isMesh || m === highlight) return;
      if (on) { if (!idMode.saved.has(m)) idMode.saved.set(m, m.material); m.material = new THREE.MeshBasicMaterial({ color: c }); }
      else if (idMode.saved.has(m)) m.material = idMode.saved.get(m);
    });
    const rgb = c.getRGB(new THREE.Color(), THREE.SRGBColorSpace);
    colours[name] = [Math.round(rgb.r * 255), Math.round(rgb.g * 255), Math.round(rgb.b * 255)];
  }
  if (!on) idMode.saved.clear();
  renderer.setClearColor(on ? 0x000000 : background, 1);
  idMode.on = on;
  render();
  return colours;
}

window.lama = {
  ready: false,
  scene: scene0,
  duration,
  time: () => now,
  setTime,
  pick,
  poses,
  setIdColours,
  toggle: (key, on) => {
    for (const o of overlays[key] || []) o.visible = on;
    const box = document.getElementById(`lama-toggle-${key}`);
    if (box) box.checked = on;
    render();
    return (overlays[key] || []).length;
  },
  viewProjection: () => { camera.updateMatrixWorld(true); return Array.from(new THREE.Matrix4().multiplyMatrices(
    camera.projectionMatrix, camera.matrixWorldInverse).elements); },
  size: () => [renderer.domElement.width, renderer.domElement.height],
};

resize();
fitCamera();
setTime(0);
render();
requestAnimationFrame(() => {
  render();
  window.lama.ready = true;
  document.body.dataset.lamaReady = '1';
});
