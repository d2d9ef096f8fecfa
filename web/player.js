// The fap player: plays a GLB avatar's animation (as `fap-view IN -o OUT.glb` bakes it) in
// step with its audio, and drives any ARKit-rigged GLB from a live `fap-gen --stream --rig
// arkit` session that `fap-serve --live` relays over a WebSocket.
//
// Query parameters: `glb=URL`, `audio=URL`, `t=SECONDS` (seek there and hold), `live=1`
// (connect to ws://HOST/live) or `live=ws://...`, `bare=1` (no header or controls: for
// screenshots). Without `glb`, the page asks the server for `media.json` (fap-serve's list of
// the files it was given). The page's state is in `<html data-state>`: `loading`, `ready`,
// `empty` or `error`, for scripts that drive it (see tests in crates/fap-tools/tests/cli/web.rs).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const params = new URLSearchParams(location.search);
const stage = document.getElementById('stage');
const statusLine = document.getElementById('status');
const playButton = document.getElementById('play');
const scrub = document.getElementById('scrub');
const timeLabel = document.getElementById('time');
const liveBadge = document.getElementById('live');
const drop = document.getElementById('drop');
const fileInput = document.getElementById('files');

if (params.get('bare') === '1') document.body.classList.add('bare');

const root = document.documentElement;
root.dataset.state = 'loading';

// ---------------------------------------------------------------- scene

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.outputColorSpace = THREE.SRGBColorSpace;
stage.appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color().setRGB(40 / 255, 44 / 255, 52 / 255, THREE.SRGBColorSpace);
// fap-view's lights, seen from the front: an ambient quarter, a key from the upper left front
// and a dimmer fill from the right (a Lambert surface takes π times a light's intensity).
scene.add(new THREE.AmbientLight(0xffffff, 0.25 * Math.PI));
for (const [x, y, z, share] of [[-0.45, 0.55, 0.7, 0.65], [0.6, 0.1, 0.8, 0.3]]) {
  const light = new THREE.DirectionalLight(0xffffff, share * Math.PI);
  light.position.set(x, y, z);
  scene.add(light);
}

// A front view, orthographic like fap-view's renders, fitted to the avatar at rest.
const camera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0.001, 1000);
let fit = { center: new THREE.Vector3(), halfHeight: 1, depth: 10 };

function resize() {
  const w = Math.max(1, stage.clientWidth);
  const h = Math.max(1, stage.clientHeight);
  renderer.setSize(w, h, false);
  const aspect = w / h;
  const half = fit.halfHeight;
  // The fitted square stays whole: a wide window shows more at the sides, a tall one above and below.
  const halfX = aspect >= 1 ? half * aspect : half;
  const halfY = aspect >= 1 ? half : half / aspect;
  camera.left = -halfX;
  camera.right = halfX;
  camera.top = halfY;
  camera.bottom = -halfY;
  camera.position.set(fit.center.x, fit.center.y, fit.center.z + fit.depth);
  camera.near = fit.depth * 0.01;
  camera.far = fit.depth * 4;
  camera.lookAt(fit.center);
  camera.updateProjectionMatrix();
}
new ResizeObserver(() => { resize(); draw(); }).observe(stage);

// ---------------------------------------------------------------- avatar

let avatar = null; // { root, mixer, action, duration, morphMeshes, head, leftEye, rightEye }
let audio = null; // an HTMLAudioElement
let audioUrl = null;
let clock = { playing: false, startedAt: 0, offset: 0 };

function setStatus(text) { statusLine.textContent = text; }

function findNode(object, patterns) {
  let found = null;
  object.traverse((o) => {
    if (!found && patterns.some((p) => p.test(o.name))) found = o;
  });
  return found;
}

async function loadAvatar(url, label) {
  root.dataset.state = 'loading';
  setStatus(`Loading ${label}…`);
  const gltf = await new GLTFLoader().loadAsync(url);
  if (avatar) scene.remove(avatar.root);
  const model = gltf.scene;
  scene.add(model);

  const morphMeshes = [];
  model.traverse((o) => { if (o.isMesh && o.morphTargetDictionary) morphMeshes.push(o); });
  const names = new Set(morphMeshes.flatMap((m) => Object.keys(m.morphTargetDictionary)));

  // Framed as fap-view frames a face: the cube around the drawn vertices at rest (morph
  // targets, and vertices only degenerate triangles use, left out), with 3 % of the smaller side to spare.
  model.updateMatrixWorld(true);
  const box = new THREE.Box3();
  const p = new THREE.Vector3();
  model.traverse((o) => {
    const position = o.isMesh ? o.geometry.attributes.position : null;
    if (!position) return;
    const index = o.geometry.index;
    const corner = (k) => (index ? index.getX(k) : k);
    const count = index ? index.count : position.count;
    for (let k = 0; k + 2 < count; k += 3) {
      const [a, b, c] = [corner(k), corner(k + 1), corner(k + 2)];
      if (a === b || b === c || a === c) continue; // degenerate: nothing is drawn
      for (const i of [a, b, c]) box.expandByPoint(p.fromBufferAttribute(position, i).applyMatrix4(o.matrixWorld));
    }
  });
  const size = box.getSize(new THREE.Vector3());
  const side = Math.max(size.x, size.y, size.z, 1e-6);
  fit = {
    center: box.getCenter(new THREE.Vector3()),
    halfHeight: side / 2 / 0.94,
    depth: side * 3,
  };

  let mixer = null;
  let action = null;
  let duration = 0;
  if (gltf.animations.length > 0) {
    mixer = new THREE.AnimationMixer(model);
    // fap-view names its bake `fap`; a user's head baked with fap-view keeps its own
    // animations before it.
    const clip = gltf.animations.find((a) => a.name === 'fap') ?? gltf.animations[0];
    action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    duration = clip.duration;
  }
  avatar = {
    root: model,
    mixer,
    action,
    duration,
    morphMeshes,
    morphNames: [...names].sort(),
    head: findNode(model, [/^head$/i, /head/i]) || model,
    leftEye: findNode(model, [/^(eye_?left|left_?eye|eyeL|LeftEye)$/i, /left.*eye|eye.*left/i]),
    rightEye: findNode(model, [/^(eye_?right|right_?eye|eyeR|RightEye)$/i, /right.*eye|eye.*right/i]),
  };
  avatar.rest = new Map();
  for (const node of [avatar.head, avatar.leftEye, avatar.rightEye]) {
    if (node) avatar.rest.set(node, node.quaternion.clone());
  }
  resize();
  updateControls();
  setStatus(`${label}: ${names.size} morph targets, ${gltf.animations.length} animation(s)`
    + (duration ? `, ${duration.toFixed(2)} s` : ''));
  return avatar;
}

async function loadAudio(url, label) {
  if (audio) audio.pause();
  if (audioUrl) URL.revokeObjectURL(audioUrl);
  // Fetched whole into a blob: seeking then works whatever the server says about ranges.
  const blob = await (await fetch(url)).blob();
  audioUrl = URL.createObjectURL(blob);
  audio = new Audio(audioUrl);
  audio.preload = 'auto';
  await new Promise((resolve, reject) => {
    audio.addEventListener('loadedmetadata', resolve, { once: true });
    audio.addEventListener('error', () => reject(new Error(`cannot decode ${label}`)), { once: true });
  });
  // Sound shorter than the animation: the page's own clock goes on from the sound's end.
  audio.addEventListener('ended', () => {
    if (clock.playing) {
      clock.offset = audio.duration;
      clock.startedAt = performance.now();
    }
    updateControls();
  });
  updateControls();
}

// ---------------------------------------------------------------- time

function duration() {
  return Math.max(avatar?.duration ?? 0, audio && Number.isFinite(audio.duration) ? audio.duration : 0);
}

// The audio is the clock when there is audio; otherwise the page's own.
function now() {
  if (audio && !audio.paused) return audio.currentTime;
  if (clock.playing) return clock.offset + (performance.now() - clock.startedAt) / 1000;
  return clock.offset;
}

function seek(t) {
  const d = duration();
  const target = Math.min(Math.max(0, t), d);
  clock.offset = target;
  clock.startedAt = performance.now();
  if (audio) {
    audio.currentTime = target;
    // Back inside the sound while playing: it plays again from there.
    if (clock.playing && audio.paused && target < audio.duration) audio.play().catch(() => {});
  }
  draw();
  updateControls();
}

async function play() {
  if (!avatar) return;
  if (now() >= duration()) seek(0);
  clock.offset = now();
  clock.startedAt = performance.now();
  clock.playing = true;
  // Past the sound's end the page's own clock carries on alone.
  if (audio && clock.offset < audio.duration) {
    audio.currentTime = clock.offset;
    try { await audio.play(); } catch (err) { setStatus(`Audio cannot play: ${err.message}`); }
  }
  updateControls();
}

function pause() {
  clock.offset = now();
  clock.playing = false;
  if (audio) audio.pause();
  updateControls();
}

function updateControls() {
  const d = duration();
  playButton.disabled = !avatar || d === 0;
  playButton.textContent = clock.playing ? '❚❚' : '▶';
  playButton.setAttribute('aria-label', clock.playing ? 'Pause' : 'Play');
  scrub.disabled = d === 0;
  scrub.max = String(d);
  scrub.value = String(now());
  timeLabel.textContent = `${now().toFixed(2)} / ${d.toFixed(2)} s`;
}

// ---------------------------------------------------------------- live frames

const live = { frames: [], start: null, lastT: -Infinity, socket: null, applied: 0 };

const QUARTER_TURN = Math.PI / 2;

function applyRotation(node, yawPitchRoll) {
  if (!node || !Array.isArray(yawPitchRoll) || !avatar.rest.has(node)) return;
  const [yaw, pitch, roll] = yawPitchRoll.map((v) => (Number.isFinite(v) ? v * QUARTER_TURN : 0));
  // FAP signs: yaw to the face's left (+Y), pitch down (+X), roll to the face's right (+Z).
  const turn = new THREE.Quaternion().setFromEuler(new THREE.Euler(pitch, yaw, roll, 'YXZ'));
  node.quaternion.copy(avatar.rest.get(node)).multiply(turn);
}

function applyLiveFrame(frame) {
  live.applied += 1;
  const weights = frame.arkit?.weights ?? frame.oculus ?? frame.vrm;
  if (weights) {
    for (const mesh of avatar.morphMeshes) {
      const dict = mesh.morphTargetDictionary;
      for (const [name, w] of Object.entries(weights)) {
        const i = dict[name];
        if (i !== undefined && Number.isFinite(w)) mesh.morphTargetInfluences[i] = w;
      }
    }
  }
  if (frame.arkit) {
    applyRotation(avatar.head, frame.arkit.head);
    applyRotation(avatar.leftEye, frame.arkit.leftEye);
    applyRotation(avatar.rightEye, frame.arkit.rightEye);
  }
}

function onLiveLine(text) {
  let msg;
  try { msg = JSON.parse(text); } catch { return; }
  if (msg?.event === 'end') {
    liveBadge.textContent = '○ live: ended';
    return;
  }
  if (typeof msg?.frame !== 'number' || typeof msg.t !== 'number') return;
  // A session that starts again (time back to the start) restarts the clock.
  if (msg.t < live.lastT) { live.frames.length = 0; live.start = null; }
  live.lastT = msg.t;
  if (live.start === null) live.start = performance.now() / 1000 - msg.t;
  live.frames.push({ t: msg.t, arkit: msg.arkit, oculus: msg.oculus, vrm: msg.vrm });
  // Ten minutes at 50 fps; an unpaced session longer than that loses its oldest frames.
  if (live.frames.length > 30000) live.frames.splice(0, live.frames.length - 30000);
}

function connectLive(url) {
  liveBadge.hidden = false;
  liveBadge.textContent = '○ live: connecting';
  const socket = new WebSocket(url);
  live.socket = socket;
  socket.addEventListener('open', () => { liveBadge.textContent = '● live'; root.dataset.live = 'open'; });
  socket.addEventListener('message', (e) => { if (typeof e.data === 'string') onLiveLine(e.data); });
  socket.addEventListener('close', () => {
    liveBadge.textContent = '○ live: closed';
    root.dataset.live = 'closed';
  });
}

// ---------------------------------------------------------------- drawing

// The clock and the audio as the last frame was drawn.
const drawn = { clock: 0, audio: null };

function draw() {
  drawn.clock = now();
  drawn.audio = audio ? audio.currentTime : null;
  if (avatar?.mixer && live.start === null) {
    // A play-once action that reached its end pauses itself; reset, it follows the clock
    // back (a scrub after the end).
    avatar.action.reset();
    avatar.mixer.setTime(Math.min(drawn.clock, Math.max(0, avatar.duration)));
  }
  if (avatar && live.start !== null) {
    // Frames play at their own times: the last one due is shown.
    const t = performance.now() / 1000 - live.start;
    let due = null;
    while (live.frames.length > 0 && live.frames[0].t <= t) due = live.frames.shift();
    if (due) applyLiveFrame(due);
  }
  renderer.render(scene, camera);
  root.dataset.time = drawn.clock.toFixed(4);
}

function loop() {
  if (clock.playing && now() >= duration()) {
    clock.offset = duration();
    clock.playing = false;
    if (audio) audio.pause();
  }
  draw();
  if (clock.playing) updateControls();
  requestAnimationFrame(loop);
}

// ---------------------------------------------------------------- input

playButton.addEventListener('click', () => (clock.playing ? pause() : play()));
scrub.addEventListener('input', () => seek(Number(scrub.value)));
window.addEventListener('keydown', (e) => {
  if (e.code === 'Space' && e.target === document.body) { e.preventDefault(); playButton.click(); }
});

async function openFiles(files) {
  const glb = [...files].find((f) => /\.(glb|gltf)$/i.test(f.name));
  const sound = [...files].find((f) => /\.(wav|mp3|ogg|flac)$/i.test(f.name));
  try {
    pause();
    if (glb) await loadAvatar(URL.createObjectURL(glb), glb.name);
    if (sound) await loadAudio(URL.createObjectURL(sound), sound.name);
    if (!glb && !sound) setStatus('Nothing to play: drop a .glb, and optionally a .wav.');
    seek(0);
    root.dataset.state = avatar ? 'ready' : 'empty';
  } catch (err) {
    root.dataset.state = 'error';
    setStatus(`Cannot open: ${err.message}`);
  }
}

fileInput.addEventListener('change', () => openFiles(fileInput.files));
let dragDepth = 0;
window.addEventListener('dragenter', (e) => { e.preventDefault(); dragDepth++; drop.hidden = false; });
window.addEventListener('dragleave', () => { if (--dragDepth <= 0) { dragDepth = 0; drop.hidden = true; } });
window.addEventListener('dragover', (e) => e.preventDefault());
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  drop.hidden = true;
  openFiles(e.dataTransfer.files);
});

// ---------------------------------------------------------------- start

async function start() {
  let glb = params.get('glb');
  let sound = params.get('audio');
  let liveUrl = params.get('live');
  if (!glb) {
    // fap-serve lists the files it was given; any other server answers 404.
    try {
      const response = await fetch('media.json');
      if (response.ok) {
        const media = await response.json();
        glb = media.glb ?? null;
        sound = sound ?? media.audio ?? null;
        if (!liveUrl && media.live) liveUrl = '1';
      }
    } catch { /* no list: wait for a drop */ }
  }
  if (glb) await loadAvatar(glb, glb.split('/').pop());
  if (sound) await loadAudio(sound, sound.split('/').pop());
  if (liveUrl) {
    connectLive(liveUrl === '1' ? `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/live` : liveUrl);
  }
  const t = Number(params.get('t'));
  seek(Number.isFinite(t) ? t : 0);
  root.dataset.state = avatar ? 'ready' : 'empty';
}

window.fapPlayer = {
  /** The audio element (for scripts that control the sound's clock). */
  audio: () => audio,
  seek,
  play,
  pause,
  /** What is loaded and where the clock is. */
  state: () => ({
    time: now(),
    duration: duration(),
    playing: clock.playing,
    morphTargets: avatar?.morphNames ?? [],
    animations: avatar?.mixer ? 1 : 0,
    clip: avatar?.duration ?? 0,
    audio: audio ? audio.duration : null,
    liveFrames: live.applied,
    // The last drawn frame: its animation time, the clock it was drawn at and the audio's
    // time then (for tests that the animation keeps to the audio).
    animationTime: avatar?.action ? avatar.action.time : null,
    drawnClock: drawn.clock,
    drawnAudio: drawn.audio,
  }),
  /** The morph-target weights shown now, by target name (the first mesh that has each). */
  weights: () => {
    const out = {};
    for (const mesh of avatar?.morphMeshes ?? []) {
      for (const [name, i] of Object.entries(mesh.morphTargetDictionary)) {
        if (!(name in out)) out[name] = mesh.morphTargetInfluences[i];
      }
    }
    return out;
  },
};

resize();
requestAnimationFrame(loop);
start().catch((err) => {
  root.dataset.state = 'error';
  setStatus(`Cannot load: ${err.message}`);
  console.error(err);
});
