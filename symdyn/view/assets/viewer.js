// symdyn viewer: the scene of symdyn/view/scene.py in three.js (bundled, offline).
// Body k's pose is body_{k-1} * K_k * X_k(q[c_k]) (a rotation about, or translation along,
// the unit axis a_k); every shape, frame and centre of mass is a constant pose in a body.
// window.symdynView is what the tests read: the scene graph, setCoordinates, toolPose.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/OrbitControls.js';
import { STLLoader } from 'three/addons/STLLoader.js';
import { ColladaLoader } from 'three/addons/ColladaLoader.js';
import { OBJLoader } from 'three/addons/OBJLoader.js';

const data = JSON.parse(document.getElementById('symdyn-scene').textContent);
const view = { scene: null, errors: [], data };
window.symdynView = view;
const status = document.getElementById('status');

function rowMajor(m) { return new THREE.Matrix4().set(...m); }
function bytes(base64) {
  const text = atob(base64);
  const out = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) out[i] = text.charCodeAt(i);
  return out;
}
function colourOf(rgb, fallback) {
  if (!rgb) return fallback;
  return new THREE.Color(rgb[0], rgb[1], rgb[2]);
}

// --- renderer, camera, lights --------------------------------------------------------------
const container = document.getElementById('viewport');
let renderer;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
} catch (error) {
  status.textContent = 'WebGL is not available in this browser: ' + error.message;
  view.errors.push(String(error));
  view.ready = 'failed';
  throw error;
}
renderer.setPixelRatio(window.devicePixelRatio);
container.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f2);
view.scene = scene;
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const camera = new THREE.PerspectiveCamera(40, 1, data.scale * 0.01, data.scale * 200);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8890a0, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(2, -3, 4);
scene.add(sun);
const grid = new THREE.GridHelper(data.scale * 4, 20, 0xb0b0b0, 0xd8d8d8);
grid.rotation.x = Math.PI / 2;
grid.name = 'grid';
scene.add(grid);

// --- the chain of bodies -------------------------------------------------------------------
const bodies = data.bodies.map((name, k) => {
  const group = new THREE.Group();
  group.name = 'body:' + k;
  group.userData = { kind: 'link', label: name, index: k };
  group.matrixAutoUpdate = false;
  return group;
});
scene.add(bodies[0]);
data.joints.forEach((joint, i) => {
  bodies[i].add(bodies[i + 1]);
  joint.K = rowMajor(joint.constant);
  joint.a = new THREE.Vector3(...joint.axis);
});
const coordinates = data.coordinates.map(c => c.value);
const motion = new THREE.Matrix4();

function place() {
  data.joints.forEach((joint, i) => {
    const value = coordinates[joint.coordinate];
    if (joint.prismatic) {
      motion.makeTranslation(joint.a.x * value, joint.a.y * value, joint.a.z * value);
    } else {
      motion.makeRotationAxis(joint.a, value);
    }
    bodies[i + 1].matrix.multiplyMatrices(joint.K, motion);
  });
  scene.updateMatrixWorld(true);
}

// --- shapes: simple solids and meshes ------------------------------------------------------
const pickable = [];
function material(rgb) {
  return new THREE.MeshStandardMaterial({ color: colourOf(rgb, new THREE.Color(0.7, 0.7, 0.7)),
                                          metalness: 0.1, roughness: 0.6,
                                          transparent: !!(rgb && rgb.length > 3 && rgb[3] < 1),
                                          opacity: rgb && rgb.length > 3 ? rgb[3] : 1 });
}
function primitive(shape) {
  let geometry;
  if (shape.kind === 'box') {
    geometry = new THREE.BoxGeometry(...shape.size);
  } else if (shape.kind === 'cylinder') {
    geometry = new THREE.CylinderGeometry(shape.size[0], shape.size[0], shape.size[1], 32);
    geometry.rotateX(Math.PI / 2);                     // three's cylinders are along y
  } else {
    geometry = new THREE.SphereGeometry(shape.size[0], 24, 16);
  }
  return new THREE.Mesh(geometry, material(shape.colour));
}
function labelled(object, label) {
  object.traverse(child => {
    if (child.isMesh) { child.userData.label = label; pickable.push(child); }
  });
}
// nothing a mesh refers to (a texture) is fetched: unknown URLs become an empty image
const blank = 'data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAQAAAC1HAwCAAAAC0lEQVR42mNkYAAAAAYAAjCB0C8AAAAASUVORK5CYII=';
const manager = new THREE.LoadingManager();
manager.setURLModifier(url => (url.startsWith('data:') ? url : blank));
function meshObject(shape) {
  const mesh = data.meshes[shape.mesh];
  if (mesh.format === 'stl') {
    const geometry = new STLLoader(manager).parse(bytes(mesh.data).buffer);
    const colour = shape.colour || (geometry.hasColors ? null : [0.7, 0.7, 0.72]);
    const object = new THREE.Mesh(geometry, geometry.hasColors && !shape.colour
      ? new THREE.MeshStandardMaterial({ vertexColors: true }) : material(colour));
    return object;
  }
  const text = new TextDecoder().decode(bytes(mesh.data));
  if (mesh.format === 'obj') {
    const object = new OBJLoader(manager).parse(text);
    if (shape.colour) object.traverse(c => { if (c.isMesh) c.material = material(shape.colour); });
    return object;
  }
  const collada = new ColladaLoader(manager).parse(text, '');
  const object = collada.scene;
  // the loader turns Z_UP files to y-up; this world is z-up (as URDF): undo it, or turn
  // a Y_UP file to z-up
  if (Math.abs(object.rotation.x + Math.PI / 2) < 1e-9) object.rotation.set(0, 0, 0);
  else object.rotation.set(Math.PI / 2, 0, 0);
  if (shape.colour) object.traverse(c => { if (c.isMesh) c.material = material(shape.colour); });
  const holder = new THREE.Group();
  holder.add(object);
  return holder;
}
let meshCount = 0;
for (const shape of data.shapes) {
  let object;
  try {
    object = shape.kind === 'mesh' ? meshObject(shape) : primitive(shape);
  } catch (error) {
    view.errors.push(`${shape.label}: ${error}`);
    continue;
  }
  if (shape.kind === 'mesh') {
    meshCount += 1;
    object.scale.set(...shape.size);
    const holder = new THREE.Group();
    holder.add(object);
    object = holder;
  }
  object.name = 'shape:' + shape.kind;
  object.userData.kind = 'shape';
  object.matrixAutoUpdate = false;
  object.matrix.copy(rowMajor(shape.pose));
  object.children.forEach(child => child.updateMatrix());
  labelled(object, shape.label);
  bodies[shape.body].add(object);
}
view.meshCount = meshCount;

// --- overlays: joint axes, frames, centres of mass, DH frames ------------------------------
const overlays = {};
for (const name of ['axes', 'named', 'dh', 'tool', 'com']) {
  overlays[name] = [];
}
const size = data.scale;
function triad(length, label) {
  const group = new THREE.Group();
  const colours = [0xd03030, 0x30a030, 0x3050d0];
  const directions = [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 1, 0), new THREE.Vector3(0, 0, 1)];
  directions.forEach((d, i) => {
    const arrow = new THREE.ArrowHelper(d, new THREE.Vector3(), length, colours[i], length * 0.25,
                                        length * 0.12);
    group.add(arrow);
  });
  const handle = new THREE.Mesh(new THREE.SphereGeometry(length * 0.08, 12, 8),
                                new THREE.MeshBasicMaterial({ color: 0x222222 }));
  group.add(handle);
  handle.userData.label = label;
  pickable.push(handle);
  return group;
}
data.joints.forEach((joint, i) => {
  if (!joint.visible) return;
  const arrow = new THREE.ArrowHelper(joint.a.clone().normalize(),
                                      joint.a.clone().multiplyScalar(-size * 0.12),
                                      size * 0.3, 0xe0a000, size * 0.05, size * 0.025);
  arrow.name = 'axis:' + joint.name;
  arrow.traverse(c => { c.userData.label = `${joint.name}: ${joint.prismatic ? 'prismatic along' : 'revolute about'} (${joint.axis.map(v => v.toFixed(3)).join(', ')})`; if (c.isMesh) pickable.push(c); });
  bodies[i + 1].add(arrow);
  overlays.axes.push(arrow);
});
for (const marker of data.markers) {
  let object;
  if (marker.group === 'com') {
    object = new THREE.Mesh(new THREE.SphereGeometry(size * 0.014, 16, 12),
                            new THREE.MeshStandardMaterial({ color: 0x111111 }));
    object.userData.label = marker.label;
    pickable.push(object);
  } else {
    object = triad(size * (marker.group === 'named' ? 0.08 : 0.14), marker.label);
  }
  object.name = marker.group === 'tool' ? 'tool' : marker.group + ':' + marker.name;
  object.matrixAutoUpdate = false;
  object.matrix.copy(rowMajor(marker.pose));
  bodies[marker.body].add(object);
  overlays[marker.group].push(object);
}

// --- controls panel: toggles, sliders, timeline ---------------------------------------------
const panel = document.getElementById('panel');
function toggle(name, text, initial) {
  if (!overlays[name].length) return;
  const label = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = initial;
  box.id = 'toggle-' + name;
  const apply = () => overlays[name].forEach(o => { o.visible = box.checked; });
  box.addEventListener('change', () => { apply(); render(); });
  apply();
  label.append(box, ' ' + text);
  document.getElementById('toggles').append(label);
}
toggle('axes', 'joint axes', true);
toggle('tool', 'tool frame', true);
toggle('named', 'named frames', data.markers.filter(m => m.group === 'named').length <= 8);
toggle('dh', 'DH frames', true);
toggle('com', 'centres of mass', true);

const sliders = [];
data.coordinates.forEach((c, i) => {
  const row = document.createElement('div');
  row.className = 'slider';
  const name = document.createElement('span');
  name.textContent = c.name;
  const slider = document.createElement('input');
  slider.type = 'range';
  slider.min = c.lower; slider.max = c.upper; slider.step = 'any';
  slider.value = c.value;
  slider.id = 'q' + i;
  const value = document.createElement('span');
  value.className = 'value';
  const show = () => { value.textContent = coordinates[i].toFixed(3) + (c.prismatic ? ' m' : ' rad'); };
  slider.addEventListener('input', () => {
    coordinates[i] = parseFloat(slider.value);
    show(); place(); render();
  });
  show();
  row.append(name, slider, value);
  document.getElementById('sliders').append(row);
  sliders.push({ slider, show });
});
function setCoordinates(q) {
  q.forEach((v, i) => { coordinates[i] = v; sliders[i].slider.value = v; sliders[i].show(); });
  place(); render();
}

let frame = 0, playing = false, speed = 1, clock = 0, last = null;
const timeline = data.motion ? document.getElementById('timeline') : null;
function showFrame(k) {
  frame = Math.max(0, Math.min(data.motion.t.length - 1, k));
  clock = data.motion.t[frame] - data.motion.t[0];
  timeline.value = frame;
  document.getElementById('time').textContent = `t = ${data.motion.t[frame].toFixed(3)} s`;
  setCoordinates(data.motion.q[frame]);
}
if (data.motion) {
  document.getElementById('motion').style.display = 'block';
  timeline.max = data.motion.t.length - 1;
  timeline.addEventListener('input', () => { playing = false; updatePlay(); showFrame(parseInt(timeline.value, 10)); });
  const play = document.getElementById('play');
  const updatePlay = () => { play.textContent = playing ? 'pause' : 'play'; };
  play.addEventListener('click', () => {
    if (!playing && frame >= data.motion.t.length - 1) showFrame(0);
    playing = !playing; last = null; updatePlay();
  });
  document.getElementById('speed').addEventListener('change', e => { speed = parseFloat(e.target.value); });
  // a path of the tool through the motion
  const points = [];
  const toolObject = scene.getObjectByName('tool');
  for (let k = 0; k < data.motion.t.length; k += Math.max(1, Math.floor(data.motion.t.length / 400))) {
    data.motion.q[k].forEach((v, i) => { coordinates[i] = v; });
    place();
    points.push(new THREE.Vector3().setFromMatrixPosition(toolObject.matrixWorld));
  }
  const path = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
                              new THREE.LineBasicMaterial({ color: 0x7040a0 }));
  path.name = 'path';
  scene.add(path);
  view.showFrame = showFrame;
  view.play = () => { playing = true; last = null; updatePlay(); };
  view.playing = () => playing;
  showFrame(0);
}

// --- hover labels --------------------------------------------------------------------------
const tip = document.getElementById('tip');
const raycaster = new THREE.Raycaster();
const pointer = new THREE.Vector2();
renderer.domElement.addEventListener('pointermove', event => {
  const box = renderer.domElement.getBoundingClientRect();
  pointer.set(((event.clientX - box.left) / box.width) * 2 - 1,
              -((event.clientY - box.top) / box.height) * 2 + 1);
  raycaster.setFromCamera(pointer, camera);
  const hit = raycaster.intersectObjects(pickable.filter(o => visibleInScene(o)), false)[0];
  if (hit && hit.object.userData.label) {
    tip.textContent = hit.object.userData.label;
    tip.style.left = (event.clientX + 12) + 'px';
    tip.style.top = (event.clientY + 12) + 'px';
    tip.style.display = 'block';
  } else {
    tip.style.display = 'none';
  }
});
function visibleInScene(object) {
  for (let o = object; o; o = o.parent) if (!o.visible) return false;
  return true;
}

// --- camera fit, render loop ----------------------------------------------------------------
function resize() {
  const width = container.clientWidth, height = Math.max(1, container.clientHeight);
  renderer.setSize(width, height, false);
  // the robot in the middle of what the panel leaves free: a view of a wider frame
  const side = panel.offsetWidth + 16;
  if (width > 2 * side) {
    camera.aspect = (width + side) / height;
    camera.setViewOffset(width + side, height, 0, 0, width, height);
  } else {
    camera.aspect = width / height;
    camera.clearViewOffset();
  }
  camera.updateProjectionMatrix();
  render();
}
function render() { renderer.render(scene, camera); }
window.addEventListener('resize', resize);
place();
const bounds = new THREE.Box3();
bodies.forEach(b => b.children.forEach(c => { if (c.userData.kind === 'shape') bounds.expandByObject(c); }));
if (scene.getObjectByName('path')) bounds.expandByObject(scene.getObjectByName('path'));
grid.scale.setScalar(Math.max(1, bounds.getSize(new THREE.Vector3()).length() * 1.5 / (size * 4)));
if (bounds.isEmpty()) bounds.set(new THREE.Vector3(-size, -size, 0), new THREE.Vector3(size, size, size));
const centre = bounds.getCenter(new THREE.Vector3());
const extent = Math.max(bounds.getSize(new THREE.Vector3()).length(), size * 0.2);
// farther back when the panel takes part of the width (see resize)
const free = Math.max(0.4, 1 - (panel.offsetWidth + 16) / Math.max(1, container.clientWidth));
camera.position.copy(centre).add(new THREE.Vector3(1.1, -1.5, 0.8).normalize()
  .multiplyScalar(extent * 1.5 / Math.min(1, free + 0.25)));
camera.near = extent * 0.005; camera.far = extent * 50;
controls.target.copy(centre);
controls.update();
controls.addEventListener('change', render);
resize();
function loop(now) {
  if (playing && data.motion) {
    if (last !== null) clock += (now - last) / 1000 * speed;
    last = now;
    const t = data.motion.t, t0 = t[0];
    let k = frame;
    while (k < t.length - 1 && t[k + 1] - t0 <= clock) k += 1;
    if (k !== frame) { const keep = clock; showFrame(k); clock = keep; }
    if (k >= t.length - 1) { playing = false; document.getElementById('play').textContent = 'play'; }
  }
  requestAnimationFrame(loop);
}
requestAnimationFrame(loop);

view.setCoordinates = setCoordinates;
view.coordinates = () => coordinates.slice();
view.linkCount = () => bodies.length;
// the tool frame's world pose, row-major 4x4 (three's elements are column-major doubles)
view.toolPose = () => {
  const e = scene.getObjectByName('tool').matrixWorld.elements;
  return [0, 1, 2, 3].map(r => [0, 1, 2, 3].map(c => e[c * 4 + r]));
};
view.render = render;
view.camera = camera;
// where a world point is on the page, in CSS pixels
view.onScreen = point => {
  const p = new THREE.Vector3(...point).project(camera);
  const box = renderer.domElement.getBoundingClientRect();
  return [box.left + (p.x + 1) / 2 * box.width, box.top + (1 - p.y) / 2 * box.height];
};
view.ready = true;
status.textContent = view.errors.length ? view.errors.join('; ') : '';
document.title = data.title;
