// ikeer view: plays curated samples of a run in the browser (see curation/view/view_page.h).
// Everything it shows was computed by ikeer (link poses by the project's FK, the scaled human
// targets, the series and cuts); this script only decodes, draws and plays it. World frame W:
// Z up, X forward, Y left, metres (the shards' frame).
//
// Why one file of ~700 lines: the page's one script (compiled into ikeer as a string and
// inlined as one <script>), a single closure over one state: decode, draw, play.
(function () {
  'use strict';
  const errors = [];
  window.addEventListener('error', (e) => errors.push(String(e.message || e)));
  window.addEventListener('unhandledrejection', (e) => errors.push(String(e.reason)));
  const api = (window.ikeerView = { ready: false, errors: errors, frame: 0, sample: -1 });

  const run = JSON.parse(document.getElementById('ikeer-run').textContent);
  const $ = (id) => document.getElementById(id);

  // ---- decoding -------------------------------------------------------------------------
  function bytes(b64) {
    const bin = atob(b64);
    const u8 = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) u8[i] = bin.charCodeAt(i);
    return u8.buffer;
  }
  const f32 = (b64) => new Float32Array(bytes(b64));
  const u32 = (b64) => new Uint32Array(bytes(b64));

  // ---- URL hash: #sample=KEY&frame=N&markers=1&human=off&layout=render -------------------
  const hash = {};
  for (const kv of location.hash.replace(/^#/, '').split('&')) {
    if (!kv) continue;
    const i = kv.indexOf('=');
    hash[decodeURIComponent(i < 0 ? kv : kv.slice(0, i))] = i < 0 ? '1' : decodeURIComponent(kv.slice(i + 1));
  }
  // The render layout (ikeer render): robot, human and a short timeline for slides and videos.
  const rendering = hash.layout === 'render';
  if (rendering) document.body.classList.add('render');

  // ---- scene ----------------------------------------------------------------------------
  const stage = $('stage');
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    stage.textContent = 'WebGL is not available in this browser: ' + e.message;
    throw e;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  stage.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  const background = new THREE.Color(0xf2f3f5);
  scene.background = background;
  const camera = new THREE.PerspectiveCamera(35, 1, 0.05, 60);
  camera.up.set(0, 0, 1);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 0.75));
  const sun = new THREE.DirectionalLight(0xffffff, 0.65);
  sun.position.set(3, 2, 5);
  scene.add(sun);
  const grid = new THREE.GridHelper(10, 20, 0xb0b0b0, 0xd6d6d6);
  grid.rotation.x = Math.PI / 2;  // GridHelper lies in XZ; the floor is XY (Z up)
  scene.add(grid);

  // The robot: one group per drawn link, posed per frame from the embedded FK.
  const robotInfo = run.robot;
  const robotMaterial = new THREE.MeshStandardMaterial({ color: 0xb9bec7, metalness: 0.15, roughness: 0.65 });
  const markerGrey = new THREE.MeshBasicMaterial({ color: 0x808080 });
  const robot = new THREE.Group();
  const links = robotInfo.links.map(() => {
    const g = new THREE.Group();
    robot.add(g);
    return g;
  });
  const geometries = robotInfo.meshes.map((m) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(f32(m.positions), 3));
    g.setIndex(new THREE.BufferAttribute(u32(m.indices), 1));
    g.computeVertexNormals();
    return g;
  });
  const robotMeshes = [];
  for (const part of robotInfo.parts) {
    const parent = links[part.link];
    if (part.mesh !== undefined) {
      const mesh = new THREE.Mesh(geometries[part.mesh], robotMaterial);
      parent.add(mesh);
      robotMeshes.push(mesh);
      continue;
    }
    // Capsule: a cylinder from a to b and a sphere at each end.
    const a = new THREE.Vector3().fromArray(part.a);
    const b = new THREE.Vector3().fromArray(part.b);
    const axis = new THREE.Vector3().subVectors(b, a);
    const length = axis.length();
    for (const end of [a, b]) {
      const s = new THREE.Mesh(new THREE.SphereBufferGeometry(part.r, 20, 14), robotMaterial);
      s.position.copy(end);
      parent.add(s);
      robotMeshes.push(s);
    }
    if (length > 1e-6) {
      const c = new THREE.Mesh(new THREE.CylinderBufferGeometry(part.r, part.r, length, 20, 1, true), robotMaterial);
      c.position.addVectors(a, b).multiplyScalar(0.5);
      c.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.normalize());
      parent.add(c);
      robotMeshes.push(c);
    }
  }
  scene.add(robot);

  // Marker spheres at the points the keypoint map tracks the human pelvis and wrists with (a
  // drawn link and the point in its frame): pure colours, drawn on top.
  const markerColours = { pelvis: 0xff0000, left_hand: 0x00ff00, right_hand: 0x0000ff };
  const markers = new THREE.Group();
  // World position of marker `info` ({link, p}) at the current pose.
  function markerPosition(info, out) {
    const l = links[info.link];
    return out.set(info.p[0], info.p[1], info.p[2]).applyQuaternion(l.quaternion).add(l.position);
  }
  for (const [name, colour] of Object.entries(markerColours)) {
    const info = robotInfo.markers[name];
    if (info === undefined || info.link < 0) continue;
    const m = new THREE.Mesh(
      new THREE.SphereBufferGeometry(0.035, 24, 16),
      new THREE.MeshBasicMaterial({ color: colour, depthTest: false, depthWrite: false })
    );
    m.renderOrder = 1000;
    m.userData.info = info;
    m.userData.name = name;
    markers.add(m);
  }
  markers.visible = false;
  scene.add(markers);

  // The human: a sphere per keypoint and a segment to its parent (rebuilt per sample).
  const human = new THREE.Group();
  scene.add(human);
  const humanMaterial = new THREE.MeshStandardMaterial({ color: 0xe8833a, roughness: 0.6 });
  const humanLineMaterial = new THREE.LineBasicMaterial({ color: 0xc25a12 });
  const humanOffset = new THREE.Vector3(0, 0.9, 0);  // "beside": 0.9 m to the robot's left
  let humanMode = 'beside';
  let humanJoints = [];
  let humanLines = null;

  // ---- state ----------------------------------------------------------------------------
  let sample = null;  // decoded data of the shown sample
  let frame = 0;
  let playing = false;
  let clockStart = 0;
  let clockFrame = 0;
  let speed = 1;
  const audio = $('audio');
  const target = new THREE.Vector3();
  const lastPelvis = new THREE.Vector3();
  const playStats = { rafTicks: 0, framesShown: 0, seconds: 0, lastShown: -1, start: 0 };

  function resize() {
    const w = Math.max(200, stage.clientWidth);
    const h = Math.max(200, stage.clientHeight);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    drawTimeline();
    render();
  }

  function render() {
    controls.update();
    renderer.render(scene, camera);
  }

  function poseAt(t) {
    const L = robotInfo.links.length;
    const p = sample.poses;
    for (let l = 0; l < L; ++l) {
      const o = (t * L + l) * 7;
      links[l].position.set(p[o], p[o + 1], p[o + 2]);
      links[l].quaternion.set(p[o + 3], p[o + 4], p[o + 5], p[o + 6]);
    }
    for (const m of markers.children) markerPosition(m.userData.info, m.position);
    if (sample.human) {
      const K = sample.human.names.length;
      const h = sample.human.positions;
      const offset = humanMode === 'beside' ? humanOffset : new THREE.Vector3();
      for (let k = 0; k < K; ++k) {
        const o = (t * K + k) * 3;
        humanJoints[k].position.set(h[o], h[o + 1], h[o + 2]).add(offset);
      }
      const seg = humanLines.geometry.attributes.position;
      let n = 0;
      for (let k = 0; k < K; ++k) {
        const parent = sample.human.parents[k];
        if (parent < 0) continue;
        seg.setXYZ(n++, humanJoints[k].position.x, humanJoints[k].position.y, humanJoints[k].position.z);
        seg.setXYZ(n++, humanJoints[parent].position.x, humanJoints[parent].position.y, humanJoints[parent].position.z);
      }
      seg.needsUpdate = true;
    }
    human.visible = !!sample.human && humanMode !== 'off' && !markers.visible;
    const pelvis = markerPosition(robotInfo.markers.pelvis, new THREE.Vector3());
    if ($('follow').checked) {
      const d = new THREE.Vector3(pelvis.x - lastPelvis.x, pelvis.y - lastPelvis.y, 0);
      camera.position.add(d);
      controls.target.add(d);
    }
    lastPelvis.copy(pelvis);
  }

  function setFrame(t, fromAudio) {
    if (!sample) return;
    frame = Math.max(0, Math.min(sample.frames - 1, Math.round(t)));
    api.frame = frame;
    poseAt(frame);
    $('scrub').value = String(frame);
    $('time').textContent = (frame / sample.fps).toFixed(2) + ' s · frame ' + frame + ' / ' + (sample.frames - 1);
    if (!fromAudio && sample.audio && Math.abs(audio.currentTime - frame / sample.fps) > 0.5 / sample.fps) {
      try {
        audio.currentTime = frame / sample.fps;
      } catch (e) {
        /* metadata not loaded yet: the clock catches up on play */
      }
    }
    render();
    drawTimeline();
  }

  function resetCamera() {
    const pelvis = markerPosition(robotInfo.markers.pelvis, new THREE.Vector3());
    target.set(pelvis.x, pelvis.y + (humanMode === 'beside' ? 0.45 : 0), 0.75);
    controls.target.copy(target);
    camera.position.set(target.x + 2.6, target.y + 1.7, target.z + 0.55);
    lastPelvis.copy(pelvis);
    controls.update();
  }

  function buildHuman() {
    while (human.children.length) human.remove(human.children[0]);
    humanJoints = [];
    humanLines = null;
    if (!sample.human) return;
    const K = sample.human.names.length;
    for (let k = 0; k < K; ++k) {
      const s = new THREE.Mesh(new THREE.SphereBufferGeometry(0.025, 12, 8), humanMaterial);
      humanJoints.push(s);
      human.add(s);
    }
    const segments = sample.human.parents.filter((p) => p >= 0).length;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(segments * 6), 3));
    humanLines = new THREE.LineSegments(g, humanLineMaterial);
    humanLines.frustumCulled = false;
    human.add(humanLines);
  }

  function decodeSample(index) {
    const listing = run.samples[index];
    const raw = JSON.parse(document.getElementById(listing.data).textContent);
    const s = {
      key: raw.key,
      frames: raw.frames,
      fps: raw.fps,
      poses: f32(raw.poses),
      contacts: f32(raw.contacts),
      series: raw.series.map((v) => ({
        id: v.id,
        label: v.label,
        unit: v.unit,
        group: v.group,
        values: f32(v.values),
        notes: v.notes ? f32(v.notes) : null,
        noteTable: v.note_table || null,
      })),
      human: raw.human ? { names: raw.human.names, parents: raw.human.parents, positions: f32(raw.human.positions) } : null,
      humanMissing: raw.human_missing,
      cuts: raw.cuts,
      pieces: raw.pieces,
      frameOffset: raw.frame_offset,
      sourceFrames: raw.source_frames,
      audio: raw.audio,
      audioDuration: raw.audio_duration_s,
      listing: listing,
    };
    return s;
  }

  function selectSample(which) {
    let index = typeof which === 'number' ? which : run.samples.findIndex((s) => s.key === which);
    if (index < 0 || index >= run.samples.length || !run.samples[index].data) return false;
    pause();
    sample = decodeSample(index);
    api.sample = index;
    api.key = sample.key;
    buildHuman();
    $('scrub').max = String(sample.frames - 1);
    const l = sample.listing;
    $('sample-key').textContent = l.key;
    $('sample-info').textContent =
      [l.split, l.speaker, sample.frames + ' frames', (sample.frames / sample.fps).toFixed(2) + ' s',
       l.frame_offset ? 'from frame ' + l.frame_offset + ' of ' + l.id : '',
       sample.human ? '' : 'no human: ' + sample.humanMissing, robotInfo.geometry].filter(Boolean).join(' · ');
    for (const tr of document.querySelectorAll('#samples tbody tr')) tr.classList.toggle('sel', Number(tr.dataset.index) === index);
    audioReady = !sample.audio;
    if (sample.audio) {
      audio.src = sample.audio;
      audio.load();
    } else {
      audio.removeAttribute('src');
    }
    poseAt(0);
    resetCamera();
    setFrame(0);
    return true;
  }

  let audioReady = false;
  audio.addEventListener('loadedmetadata', () => {
    audioReady = true;
    api.ready = sample !== null;
  });

  // ---- playback -------------------------------------------------------------------------
  function play() {
    if (!sample || playing) return;
    if (frame >= sample.frames - 1) setFrame(0);
    playing = true;
    $('play').innerHTML = '&#10074;&#10074;';
    clockStart = performance.now();
    clockFrame = frame;
    Object.assign(playStats, { rafTicks: 0, framesShown: 0, seconds: 0, lastShown: frame, start: clockStart });
    if (sample.audio) {
      audio.playbackRate = speed;
      audio.currentTime = frame / sample.fps;
      audio.play().catch(() => {
        /* autoplay refused: the wall clock drives the motion */
      });
    }
  }
  function pause() {
    playing = false;
    $('play').innerHTML = '&#9654;';
    if (!audio.paused) audio.pause();
  }
  function tick(now) {
    if (playing && sample) {
      let seconds;
      if (sample.audio && !audio.paused && audio.readyState >= 2) {
        seconds = audio.currentTime;  // the speech is the clock: motion follows it
      } else {
        seconds = clockFrame / sample.fps + ((now - clockStart) / 1000) * speed;
      }
      const t = Math.floor(seconds * sample.fps + 1e-6);
      if (t >= sample.frames) {
        setFrame(sample.frames - 1, true);
        pause();
      } else if (t !== frame) {
        setFrame(t, true);
      }
      ++playStats.rafTicks;
      if (frame !== playStats.lastShown) {
        ++playStats.framesShown;
        playStats.lastShown = frame;
      }
      playStats.seconds = (now - playStats.start) / 1000;
    }
    requestAnimationFrame(tick);
  }

  // ---- timeline -------------------------------------------------------------------------
  const tl = $('timeline');
  const mainCtx = tl.getContext('2d');
  let ctx = mainCtx;  // where the lanes are drawn (the cache while it is built)
  const LEFT = 150;
  let lanes = [];

  function series(id) {
    return sample ? sample.series.find((s) => s.id === id) : undefined;
  }
  function zNormalise(v) {
    let n = 0, mean = 0, sq = 0;
    for (const x of v) if (Number.isFinite(x)) { ++n; mean += x; }
    mean /= Math.max(1, n);
    for (const x of v) if (Number.isFinite(x)) sq += (x - mean) * (x - mean);
    const sd = Math.sqrt(sq / Math.max(1, n)) || 1;
    return Array.from(v, (x) => (x - mean) / sd);
  }

  // The timeline's lanes depend only on the sample and the size: they are drawn once into an
  // offscreen canvas, and each frame only copies it and draws the playheads (a long sample's
  // lanes hold thousands of points).
  const cache = document.createElement('canvas');
  let cacheKey = '';
  let sourceLane = null;  // {y0, y1, xs}: where the source strip is, for its playhead

  function drawTimeline() {
    const dpr = window.devicePixelRatio || 1;
    const w = tl.clientWidth, h = tl.clientHeight;
    if (tl.width !== Math.round(w * dpr) || tl.height !== Math.round(h * dpr)) {
      tl.width = Math.round(w * dpr);
      tl.height = Math.round(h * dpr);
    }
    mainCtx.setTransform(1, 0, 0, 1, 0, 0);
    mainCtx.clearRect(0, 0, tl.width, tl.height);
    if (!sample) return;
    const key = [sample.key, tl.width, tl.height].join('|');
    if (key !== cacheKey) {
      cache.width = tl.width;
      cache.height = tl.height;
      ctx = cache.getContext('2d');
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      drawLanes(w, h);
      ctx = mainCtx;
      cacheKey = key;
    }
    mainCtx.drawImage(cache, 0, 0);
    mainCtx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const T = sample.frames;
    const x = (t) => LEFT + ((w - LEFT - 8) * t) / Math.max(1, T - 1);
    mainCtx.strokeStyle = '#d62728';
    mainCtx.lineWidth = 1.5;
    mainCtx.beginPath();
    mainCtx.moveTo(x(frame), 0);
    mainCtx.lineTo(x(frame), lanes[lanes.length - 1].y0);
    if (sourceLane) {
      const xs = sourceLane.xs(sample.frameOffset + frame);
      mainCtx.moveTo(xs, sourceLane.y0);
      mainCtx.lineTo(xs, sourceLane.y1);
    }
    mainCtx.stroke();
    mainCtx.lineWidth = 1;
  }

  function drawLanes(w, h) {
    ctx.font = '11px sans-serif';
    const T = sample.frames;
    const plotW = w - LEFT - 8;
    const x = (t) => LEFT + (plotW * t) / Math.max(1, T - 1);
    const rows = [
      { id: 'energy', label: 'E_m  vs  E_a', weight: 2 },
      { id: 'contacts', label: 'foot contact L / R', weight: 0.8 },
      { id: 'feet', label: 'sole height (m)', weight: 1.2 },
      { id: 'limits', label: 'joint-limit proximity', weight: 1 },
      { id: 'collision', label: 'self-collision depth (m)', weight: 1 },
      { id: 'zmp', label: 'ZMP margin (m)', weight: 1 },
      { id: 'source', label: 'source and cuts', weight: 1 },
    ].filter((r) => !rendering || ['energy', 'contacts', 'source'].includes(r.id));
    const total = rows.reduce((a, r) => a + r.weight, 0);
    let y = 2;
    lanes = [];
    for (const row of rows) {
      const rh = ((h - 4) * row.weight) / total;
      lanes.push({ id: row.id, y0: y, y1: y + rh });
      ctx.fillStyle = '#555';
      ctx.fillText(row.label, 4, y + rh / 2 + 4);
      ctx.strokeStyle = '#eee';
      ctx.beginPath();
      ctx.moveTo(LEFT, y + rh);
      ctx.lineTo(w, y + rh);
      ctx.stroke();
      drawLane(row.id, y + 2, y + rh - 2, x, T);
      y += rh;
    }
  }

  function line(values, y0, y1, x, lo, hi, colour) {
    ctx.strokeStyle = colour;
    ctx.beginPath();
    let pen = false;
    for (let t = 0; t < values.length; ++t) {
      const v = values[t];
      if (!Number.isFinite(v)) { pen = false; continue; }
      const yy = y1 - ((Math.min(hi, Math.max(lo, v)) - lo) / (hi - lo || 1)) * (y1 - y0);
      if (pen) ctx.lineTo(x(t), yy); else ctx.moveTo(x(t), yy);
      pen = true;
    }
    ctx.stroke();
  }
  function range(values) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!(hi > lo)) { lo -= 1; hi += 1; }
    return [lo, hi];
  }
  function absent(text, y0, y1) {
    ctx.fillStyle = '#999';
    ctx.fillText(text, LEFT + 4, (y0 + y1) / 2 + 4);
  }

  function drawLane(id, y0, y1, x, T) {
    if (id === 'energy') {
      const em = series('energy_motion'), ea = series('energy_audio');
      if (ea) line(zNormalise(ea.values), y0, y1, x, -3, 3, '#e8833a');
      if (em) line(zNormalise(em.values), y0, y1, x, -3, 3, '#1f5fa8');
      ctx.fillStyle = '#1f5fa8'; ctx.fillText('E_m', x(0) + 2, y0 + 10);
      ctx.fillStyle = '#e8833a'; ctx.fillText(ea ? 'E_a' : 'no audio', x(0) + 30, y0 + 10);
    } else if (id === 'contacts') {
      const hh = (y1 - y0) / 2;
      for (let f = 0; f < 2; ++f) {
        ctx.fillStyle = f === 0 ? '#4c9a2a' : '#2a7a9a';
        let begin = -1;  // runs of contact frames, one rectangle each
        for (let t = 0; t <= T; ++t) {
          const on = t < T && sample.contacts[2 * t + f];
          if (on && begin < 0) begin = t;
          if (!on && begin >= 0) {
            ctx.fillRect(x(begin), y0 + f * hh + 1, Math.max(1, x(t - 1) - x(begin) + 1), hh - 2);
            begin = -1;
          }
        }
      }
    } else if (id === 'feet') {
      const feet = sample.series.filter((s) => s.group === 'feet');
      let lo = Infinity, hi = -Infinity;
      for (const f of feet) { const [a, b] = range(f.values); lo = Math.min(lo, a); hi = Math.max(hi, b); }
      feet.forEach((f, i) => line(f.values, y0, y1, x, lo, hi, i === 0 ? '#4c9a2a' : '#2a7a9a'));
      if (feet.length) { ctx.fillStyle = '#777'; ctx.fillText(hi.toFixed(3), x(0) + 2, y0 + 9); ctx.fillText(lo.toFixed(3), x(0) + 2, y1); }
    } else if (id === 'limits') {
      const p = series('limit_proximity');
      if (!p) return absent('not computed', y0, y1);
      ctx.fillStyle = 'rgba(214,39,40,0.12)';
      ctx.fillRect(LEFT, y0, x(T - 1) - LEFT, (y1 - y0) * 0.05);
      line(p.values, y0, y1, x, 0, 1, '#8c2d04');
    } else if (id === 'collision') {
      const c = series('self_collision_depth');
      if (!c) return absent('not in this run (no capsules)', y0, y1);
      const [lo, hi] = range(c.values);
      const top = Math.max(hi, 0.01);
      line(c.values, y0, y1, x, lo, top, '#6a3d9a');
      const zero = y1 - ((0 - lo) / (top - lo)) * (y1 - y0);
      ctx.strokeStyle = '#bbb'; ctx.beginPath(); ctx.moveTo(LEFT, zero); ctx.lineTo(x(T - 1), zero); ctx.stroke();
    } else if (id === 'zmp') {
      const z = series('zmp_margin');
      if (!z) return absent("not in this run's reports", y0, y1);
      const [lo, hi] = range(z.values);
      line(z.values, y0, y1, x, lo, hi, '#17becf');
    } else if (id === 'source') {
      const S = Math.max(1, sample.sourceFrames);
      const xs = (t) => LEFT + ((x(T - 1) - LEFT) * t) / S;
      ctx.fillStyle = '#eee';
      ctx.fillRect(LEFT, y0, xs(S) - LEFT, y1 - y0);
      for (const [b, e] of sample.pieces) {
        ctx.fillStyle = '#b7dca7';
        ctx.fillRect(xs(b), y0, xs(e) - xs(b), y1 - y0);
      }
      ctx.fillStyle = '#4c9a2a';
      ctx.fillRect(xs(sample.frameOffset), y0, xs(sample.frameOffset + T) - xs(sample.frameOffset), y1 - y0);
      for (const c of sample.cuts) {
        ctx.fillStyle = 'rgba(214,39,40,0.8)';
        ctx.fillRect(xs(c.begin), y0, Math.max(2, xs(c.end) - xs(c.begin)), y1 - y0);
        ctx.fillStyle = '#fff';
        ctx.fillText(c.reason, xs(c.begin) + 2, (y0 + y1) / 2 + 4);
      }
      sourceLane = { y0: y0, y1: y1, xs: xs };
      if (!sample.cuts.length) { ctx.fillStyle = '#555'; ctx.fillText('no cuts', LEFT + 4, (y0 + y1) / 2 + 4); }
    }
  }

  function timelineAt(ev) {
    const r = tl.getBoundingClientRect();
    const px = ev.clientX - r.left, py = ev.clientY - r.top;
    const T = sample ? sample.frames : 1;
    const plotW = r.width - LEFT - 8;
    const t = Math.round(((px - LEFT) / plotW) * (T - 1));
    const lane = lanes.find((l) => py >= l.y0 && py < l.y1);
    return { t: t, lane: lane ? lane.id : null, px: px };
  }
  let dragging = false;
  tl.addEventListener('mousedown', (ev) => {
    const a = timelineAt(ev);
    if (a.lane !== 'source' && a.px >= LEFT) { dragging = true; setFrame(a.t); }
  });
  window.addEventListener('mouseup', () => (dragging = false));
  tl.addEventListener('mousemove', (ev) => {
    if (!sample) return;
    const a = timelineAt(ev);
    if (dragging) setFrame(a.t);
    const t = Math.max(0, Math.min(sample.frames - 1, a.t));
    let text = 'frame ' + t + ' (' + (t / sample.fps).toFixed(2) + ' s)';
    if (a.lane === 'source') {
      const S = sample.sourceFrames;
      const s = Math.round(((a.px - LEFT) / (tl.clientWidth - LEFT - 8)) * S);
      const cut = sample.cuts.find((c) => s >= c.begin && s < c.end);
      text = 'source frame ' + s + (cut ? ' — cut by ' + cut.stage + '/' + cut.reason + ': ' + cut.details : '');
    } else {
      for (const v of sample.series) {
        const value = v.values[t];
        text += ' · ' + v.id + ' ' + (Number.isFinite(value) ? value.toFixed(3) : 'n/a');
        if (v.notes && v.noteTable) text += ' (' + v.noteTable[v.notes[t]] + ')';
      }
      text += ' · contact ' + (sample.contacts[2 * t] ? 'L' : '-') + (sample.contacts[2 * t + 1] ? 'R' : '-');
    }
    $('hover').textContent = text;
  });

  // ---- picker ---------------------------------------------------------------------------
  function metric(m, name) {
    for (const stage of Object.values(m || {})) {
      if (stage && typeof stage === 'object' && name in stage) return stage[name];
    }
    return null;
  }
  function fmt(v, d) {
    return v === null || v === undefined ? '–' : Number(v).toFixed(d);
  }
  function buildPicker() {
    $('title').textContent = 'ikeer view: ' + run.title;
    $('note').textContent = run.note || '';
    const body = document.querySelector('#samples tbody');
    const rows = [];
    run.samples.forEach((s, i) => {
      const m = s.metrics;
      rows.push('<tr data-index="' + i + '" class="' + (s.data ? '' : 'nodata') + '" title="' +
        (s.data ? s.id : 'not embedded: ikeer view RUN --sample ' + s.key) + '"><td>' + s.key.replace(/&/g, '&amp;').replace(/</g, '&lt;') +
        '</td><td>' + fmt(s.duration_s, 1) + '</td><td>' + fmt(metric(m, 'g_mpjpe_m'), 3) + '</td><td>' +
        fmt(metric(m, 'ncc_robot'), 2) + '</td><td>' + fmt(metric(m, 'align_robot'), 2) + '</td><td>' +
        fmt(metric(m, 'skating_mps'), 3) + '</td></tr>');
    });
    body.innerHTML = rows.join('');
    body.addEventListener('click', (ev) => {
      const tr = ev.target.closest('tr');
      if (tr) selectSample(Number(tr.dataset.index));
    });
    $('filter').addEventListener('input', () => {
      const q = $('filter').value.toLowerCase();
      for (const tr of body.children) tr.style.display = tr.textContent.toLowerCase().includes(q) ? '' : 'none';
    });
  }

  // ---- controls -------------------------------------------------------------------------
  $('play').addEventListener('click', () => (playing ? pause() : play()));
  $('prev').addEventListener('click', () => { pause(); setFrame(frame - 1); });
  $('next').addEventListener('click', () => { pause(); setFrame(frame + 1); });
  $('scrub').addEventListener('input', () => { pause(); setFrame(Number($('scrub').value)); });
  $('speed').addEventListener('change', () => {
    speed = Number($('speed').value);
    audio.playbackRate = speed;
    clockStart = performance.now();
    clockFrame = frame;
  });
  $('human').addEventListener('change', () => setHuman($('human').value));
  $('follow').addEventListener('change', () => render());
  $('markers').addEventListener('change', () => setMarkers($('markers').checked));
  window.addEventListener('keydown', (ev) => {
    if (ev.target.tagName === 'INPUT' && ev.target.type === 'search') return;
    if (ev.key === ' ') { ev.preventDefault(); playing ? pause() : play(); }
    if (ev.key === ',') { pause(); setFrame(frame - 1); }
    if (ev.key === '.') { pause(); setFrame(frame + 1); }
  });
  window.addEventListener('resize', resize);
  if (window.ResizeObserver) new ResizeObserver(() => resize()).observe(stage);

  // Markers on (all, or only the one called `only`) or off; on, the robot turns flat grey on
  // white and the human is hidden, so the markers' colours are unambiguous in a screenshot.
  function setMarkers(on, only) {
    markers.visible = on;
    for (const m of markers.children) m.visible = !only || m.userData.name === only;
    $('markers').checked = on;
    for (const m of robotMeshes) m.material = on ? markerGrey : robotMaterial;
    scene.background = on ? new THREE.Color(0xffffff) : background;
    grid.visible = !on;
    if (sample) poseAt(frame);
    render();
  }
  function setHuman(mode) {
    humanMode = mode;
    $('human').value = mode;
    if (sample) poseAt(frame);
    render();
  }

  // ---- scripted use (tests, ikeer render) ------------------------------------------------
  api.setFrame = (t) => { pause(); setFrame(t); return frame; };
  api.selectSample = selectSample;
  api.setMarkers = setMarkers;
  api.setHuman = setHuman;
  api.play = play;
  api.pause = pause;
  api.playStats = () => Object.assign({}, playStats, { playing: playing });
  api.audioDuration = () => audio.duration;
  api.sampleInfo = () => sample && { key: sample.key, frames: sample.frames, fps: sample.fps, audioDuration: sample.audioDuration };
  api.camera = () => {
    render();
    const r = renderer.domElement.getBoundingClientRect();
    return {
      view: Array.from(camera.matrixWorldInverse.elements),
      projection: Array.from(camera.projectionMatrix.elements),
      canvas: { x: r.left, y: r.top, width: r.width, height: r.height },
      dpr: window.devicePixelRatio || 1,
    };
  };
  // {name: {link: <URDF link name>, p: [x, y, z] in that link's frame}} of every marker.
  api.markerLinks = () =>
    Object.fromEntries(Object.entries(robotInfo.markers).map(([n, m]) => [n, { link: robotInfo.links[m.link], p: m.p }]));

  buildPicker();
  resize();
  let first = run.samples.findIndex((s) => s.key === hash.sample && s.data);
  if (first < 0) first = run.initial;
  if (hash.human) setHuman(hash.human);
  if (!selectSample(first)) {
    const i = run.samples.findIndex((s) => s.data);
    if (i >= 0) selectSample(i);
  }
  if (hash.markers === '1') setMarkers(true);
  if (hash.frame) setFrame(Number(hash.frame));
  api.ready = sample !== null && audioReady;
  if (!sample) $('sample-info').textContent = 'no sample of this run is embedded in the page';
  requestAnimationFrame(tick);
})();
