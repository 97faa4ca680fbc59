// mobman view: draws the scene data of this page with the three.js embedded beside it.
// URL parameters (for links and tests): frame=first|last|<index>, side=1 (plants side by
// side), flat=1 (unlit colours), play=0|1, follow=1.
const status = document.getElementById('status');
function fail(error) {
  const message = (error && (error.message || error.reason)) || String(error);
  status.textContent = 'error: ' + message;
  status.className = 'error';
  document.title = 'mobman view: error';
}
window.addEventListener('error', (ev) => fail(ev.error || ev.message));
window.addEventListener('unhandledrejection', (ev) => fail(ev.reason));

try {
  await main();
} catch (e) {
  fail(e);
}

async function loadThree() {
  // three.js is an ES module that imports its core by a relative path: both are inlined in
  // this page and imported from blob URLs, so the page needs no server and no network.
  const source = (id) => document.getElementById(id).textContent;
  const blob = (text) => URL.createObjectURL(new Blob([text], { type: 'text/javascript' }));
  const core = blob(source('three-core'));
  const module = blob(source('three-module').replaceAll("'./three.core.js'", JSON.stringify(core)));
  return import(module);
}

function floats(b64) {
  const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
  return new Float32Array(bytes.buffer);
}

function uints(b64) {
  const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
  return new Uint32Array(bytes.buffer);
}

async function main() {
  const THREE = await loadThree();
  const scene = JSON.parse(document.getElementById('scene').textContent);
  const params = new URLSearchParams(location.search);
  const flat = params.get('flat') === '1';
  const several = scene.tracks.length > 1;

  const container = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(container.clientWidth, container.clientHeight);
  renderer.setClearColor(0xf4f4f2);
  container.appendChild(renderer.domElement);
  const world = new THREE.Scene();
  world.add(new THREE.AmbientLight(0xffffff, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(3, -4, 6);
  world.add(sun);

  // Z up, as the robot's frames.
  const lo = new THREE.Vector3(...scene.extent.lo);
  const hi = new THREE.Vector3(...scene.extent.hi);
  const size = Math.max(hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 0.5);
  const camera = new THREE.PerspectiveCamera(40, container.clientWidth / container.clientHeight, size / 200, size * 100);
  camera.up.set(0, 0, 1);

  // Everything on the ground lives in `content`, in the ground's frame: on a grade
  // ([terrain]) turned so that the ground rises towards its uphill direction on screen.
  const content = new THREE.Group();
  world.add(content);
  const terrain = scene.terrain;
  if (terrain && terrain.slope) {
    const u = terrain.uphill;
    content.setRotationFromAxisAngle(new THREE.Vector3(-Math.sin(u), Math.cos(u), 0), -terrain.slope);
  }

  // The floor: a grid of 0.1 m (1 m lines stronger) under the whole run.
  const span = Math.ceil(Math.max(hi.x - lo.x, hi.y - lo.y) + 2 * size + 1);
  const grid = new THREE.GridHelper(span, Math.round(span * 10), 0xb0b0b0, 0xdedede);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(Math.round((lo.x + hi.x) / 2), Math.round((lo.y + hi.y) / 2), 0);
  content.add(grid);
  const axes = new THREE.AxesHelper(0.3);
  content.add(axes);
  if (terrain) drawTerrain(THREE, content, terrain);

  const meshes = scene.meshes.map((m) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(floats(m.vertices), 3));
    g.setIndex(new THREE.BufferAttribute(uints(m.triangles), 1));
    g.computeVertexNormals();
    return g;
  });
  function geometry(spec) {
    let g;
    switch (spec.kind) {
      case 'box': return new THREE.BoxGeometry(...spec.size);
      case 'sphere': return new THREE.SphereGeometry(spec.radius, 24, 16);
      case 'cylinder':
        g = new THREE.CylinderGeometry(spec.radius, spec.radius, spec.length, 32);
        g.rotateX(Math.PI / 2); // three's cylinders are along y, URDF's along z
        return g;
      case 'capsule':
        g = new THREE.CapsuleGeometry(spec.radius, spec.length, 8, 16);
        g.rotateX(Math.PI / 2);
        return g;
      case 'mesh': return meshes[spec.mesh];
    }
    throw new Error('unknown shape ' + spec.kind);
  }

  const frames = scene.frames;
  const tracks = scene.tracks.map((t, k) => {
    const colour = new THREE.Color(t.colour);
    // Solid, opaque: plants that coincide are told apart by drawing only the first solid and
    // the others as outlines (`style`), not by blending see-through solids (which z-fight
    // into a patchwork of their colours).
    const material = flat
      ? new THREE.MeshBasicMaterial({ color: colour })
      : new THREE.MeshLambertMaterial({ color: colour });
    const wire = new THREE.MeshBasicMaterial({ color: colour, wireframe: true });
    const edgeMaterial = new THREE.LineBasicMaterial({ color: colour });
    const root = new THREE.Group();
    content.add(root);
    const bodies = [];
    for (let b = 0; b < t.bodies; b++) {
      const g = new THREE.Group();
      g.matrixAutoUpdate = true;
      root.add(g);
      bodies.push(g);
    }
    const place = (object, origin) => {
      object.position.set(origin[0], origin[1], origin[2]);
      object.quaternion.set(origin[3], origin[4], origin[5], origin[6]);
    };
    const visuals = [], outlines = [];
    for (const s of t.visuals) {
      const g = geometry(s.geometry);
      const m = new THREE.Mesh(g, material);
      place(m, s.origin);
      bodies[s.body].add(m);
      visuals.push(m);
      const edges = new THREE.LineSegments(new THREE.EdgesGeometry(g, 25), edgeMaterial);
      place(edges, s.origin);
      edges.visible = false;
      bodies[s.body].add(edges);
      outlines.push(edges);
    }
    const collisions = [];
    for (const s of t.collisions) {
      const m = new THREE.Mesh(geometry(s.geometry), wire);
      place(m, s.origin);
      m.visible = false;
      bodies[s.body].add(m);
      collisions.push(m);
    }
    const poses = floats(t.poses);
    // The arm as a stick figure (joint origins to the end effector): rods and joints.
    const stick = floats(t.stick);
    const rod = new THREE.CylinderGeometry(1, 1, 1, 12);
    const joint = new THREE.SphereGeometry(1, 16, 12);
    const thickness = size / 150;
    const rods = [], joints = [];
    for (let i = 0; i < t.stick_points; i++) {
      const j = new THREE.Mesh(joint, material);
      j.scale.setScalar(1.6 * thickness);
      root.add(j);
      joints.push(j);
      if (i > 0) {
        const r = new THREE.Mesh(rod, material);
        root.add(r);
        rods.push(r);
      }
    }
    const lineMaterial = new THREE.LineBasicMaterial({ color: colour });
    let ee = null;
    if (t.ee) {
      const points = floats(t.ee);
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(points, 3));
      ee = new THREE.Line(g, lineMaterial);
      root.add(ee);
    }
    let desired = null;
    if (t.desired) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(floats(t.desired), 3));
      desired = new THREE.Line(g, new THREE.LineDashedMaterial({ color: 0x444444, dashSize: size / 60, gapSize: size / 90 }));
      desired.computeLineDistances();
      root.add(desired);
    }
    // The support polygon, in the platform frame, drawn on the floor under the platform.
    let polygon = null;
    if (t.polygon.length >= 3) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(t.polygon.length * 3), 3));
      polygon = new THREE.LineLoop(g, new THREE.LineBasicMaterial({ color: colour }));
      root.add(polygon);
    }
    const arrows = t.slip.map((w) => {
      const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xcc0000);
      root.add(arrow);
      return { arrow, points: floats(w.points), vectors: floats(w.vectors) };
    });
    return { t, k, root, bodies, visuals, outlines, material, wire, collisions, poses, stick, rods, joints, thickness, ee, desired, polygon, arrows, visible: true };
  });
  // Overlaid, every plant after the first is drawn as outlines over the first's solid;
  // side by side, all are solid.
  function style(side) {
    for (const tr of tracks) {
      const solid = side || tr.k === 0;
      for (const m of tr.visuals) m.visible = solid;
      for (const m of tr.outlines) m.visible = !solid;
      for (const m of [...tr.rods, ...tr.joints]) m.material = solid ? tr.material : tr.wire;
    }
  }

  // Side by side: each plant moved across by the scene's width plus a margin.
  const across = (hi.y - lo.y) + 0.4 * size;
  function layout(side) {
    for (const tr of tracks) {
      tr.root.position.set(0, side ? (tr.k - (tracks.length - 1) / 2) * across : 0, 0);
    }
  }

  const time = document.getElementById('time');
  const readout = document.getElementById('readout');
  const playButton = document.getElementById('play');
  const speed = document.getElementById('speed');
  const follow = document.getElementById('follow');
  const side = document.getElementById('side');
  const showCollisions = document.getElementById('collisions');
  const showPaths = document.getElementById('paths');
  const showSlip = document.getElementById('slip');
  const showPolygon = document.getElementById('polygon');
  const eventText = document.getElementById('event');
  time.max = String(frames - 1);

  const legend = document.getElementById('legend');
  for (const tr of tracks) {
    const item = document.createElement('span');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = true;
    box.addEventListener('change', () => { tr.visible = box.checked; tr.root.visible = box.checked; draw(); });
    const swatch = document.createElement('i');
    swatch.style.background = tr.t.colour;
    item.append(box, swatch, document.createTextNode(tr.t.label + (tr.t.event ? ` (${tr.t.event.kind} at ${tr.t.event.t.toFixed(2)} s)` : '')));
    legend.appendChild(item);
  }

  for (const r of terrain ? terrain.regions : []) {
    const item = document.createElement('span');
    const swatch = document.createElement('i');
    swatch.style.background = r.colour;
    item.append(swatch, document.createTextNode(`${r.name}: μ = ${r.mu}`));
    legend.appendChild(item);
  }

  const tmp = new THREE.Vector3();
  const quat = new THREE.Quaternion();
  const up = new THREE.Vector3(0, 1, 0); // three's cylinders are along y
  let frame = 0;
  function pose(tr, f) {
    const n = tr.t.bodies;
    const base = f * n * 7;
    for (let b = 0; b < n; b++) {
      const o = base + b * 7;
      const p = tr.poses;
      tr.bodies[b].position.set(p[o], p[o + 1], p[o + 2]);
      tr.bodies[b].quaternion.set(p[o + 3], p[o + 4], p[o + 5], p[o + 6]);
    }
    if (tr.ee) tr.ee.geometry.setDrawRange(0, f + 1);
    const m = tr.t.stick_points, sp = tr.stick;
    for (let i = 0; i < m; i++) {
      const o = (f * m + i) * 3;
      tr.joints[i].position.set(sp[o], sp[o + 1], sp[o + 2]);
      if (i > 0) {
        const a = tr.joints[i - 1].position, b = tr.joints[i].position;
        const r = tr.rods[i - 1];
        const d = tmp.subVectors(b, a);
        const length = d.length();
        r.visible = length > 1e-6;
        if (r.visible) {
          r.position.addVectors(a, b).multiplyScalar(0.5);
          r.quaternion.setFromUnitVectors(up, d.normalize());
          r.scale.set(tr.thickness, length, tr.thickness);
        }
      }
    }
    if (tr.polygon) {
      const o = base + tr.t.root * 7;
      const p = tr.poses;
      quat.set(p[o + 3], p[o + 4], p[o + 5], p[o + 6]);
      const yaw = Math.atan2(2 * (quat.w * quat.z + quat.x * quat.y), 1 - 2 * (quat.y * quat.y + quat.z * quat.z));
      const c = Math.cos(yaw), s = Math.sin(yaw);
      const positions = tr.polygon.geometry.attributes.position;
      tr.t.polygon.forEach(([x, y], i) => positions.setXYZ(i, p[o] + c * x - s * y, p[o + 1] + s * x + c * y, 0.002));
      positions.needsUpdate = true;
    }
    for (const a of tr.arrows) {
      const v = tmp.set(a.vectors[3 * f], a.vectors[3 * f + 1], a.vectors[3 * f + 2]);
      const length = v.length();
      a.arrow.visible = showSlip.checked && length > size * 1e-3;
      if (a.arrow.visible) {
        a.arrow.position.set(a.points[3 * f], a.points[3 * f + 1], 0.004);
        a.arrow.setDirection(v.normalize());
        a.arrow.setLength(length, Math.min(0.3 * length, size / 40), Math.min(0.2 * length, size / 60));
      }
    }
  }

  // Orbit: drag to turn about the target, shift-drag or right-drag to pan, wheel to zoom.
  const target = new THREE.Vector3();
  let radius = 1, azimuth = -Math.PI / 2 - 0.6, elevation = 0.5;
  // The whole run in view: its extent, widened by the side-by-side offsets.
  function frameScene(side) {
    const wide = side ? (tracks.length - 1) * across : 0;
    target.set((lo.x + hi.x) / 2, (lo.y + hi.y) / 2, Math.max(0, (lo.z + hi.z) / 2));
    radius = 1.4 * Math.max(size, hi.x - lo.x, hi.y - lo.y + wide) + 0.5;
  }
  function placeCamera() {
    const at = content.localToWorld(tmp.copy(target));
    camera.position.set(
      at.x + radius * Math.cos(elevation) * Math.cos(azimuth),
      at.y + radius * Math.cos(elevation) * Math.sin(azimuth),
      at.z + radius * Math.sin(elevation));
    camera.lookAt(at);
  }
  let drag = null;
  renderer.domElement.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    renderer.domElement.setPointerCapture(e.pointerId);
  });
  renderer.domElement.addEventListener('pointerup', () => { drag = null; });
  renderer.domElement.addEventListener('contextmenu', (e) => e.preventDefault());
  renderer.domElement.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const right = new THREE.Vector3().subVectors(camera.position, target).cross(camera.up).normalize();
      const scale = radius / container.clientHeight;
      target.addScaledVector(right, dx * scale);
      target.z += dy * scale;
    } else {
      azimuth -= dx * 0.008;
      elevation = Math.min(1.55, Math.max(-0.2, elevation + dy * 0.008));
    }
    draw();
  });
  renderer.domElement.addEventListener('wheel', (e) => {
    e.preventDefault();
    radius *= Math.exp(e.deltaY * 0.001);
    draw();
  }, { passive: false });

  function followTarget() {
    const mean = new THREE.Vector3();
    let n = 0;
    for (const tr of tracks) {
      if (!tr.visible) continue;
      tr.bodies[tr.t.root].getWorldPosition(tmp);
      content.worldToLocal(tmp);
      mean.add(tmp);
      n++;
    }
    if (n > 0) target.copy(mean.multiplyScalar(1 / n));
  }

  function draw() {
    for (const tr of tracks) {
      pose(tr, frame);
      for (const m of tr.collisions) m.visible = showCollisions.checked;
      if (tr.ee) tr.ee.visible = showPaths.checked;
      if (tr.desired) tr.desired.visible = showPaths.checked;
      if (tr.polygon) tr.polygon.visible = showPolygon.checked;
    }
    world.updateMatrixWorld(true);
    if (follow.checked) followTarget();
    placeCamera();
    renderer.render(world, camera);
    const t = frame / scene.fps;
    readout.textContent = `t = ${t.toFixed(3)} s / ${scene.duration.toFixed(3)} s`;
    const events = tracks.filter((tr) => tr.t.event && tr.t.event.t <= t + 1e-9).map((tr) => `${tr.t.label}: ${tr.t.event.kind} at ${tr.t.event.t.toFixed(2)} s`);
    eventText.textContent = events.join('; ');
    time.value = String(frame);
  }

  let playing = false, last = null, clock = 0;
  function tick(now) {
    if (!playing) return;
    if (last !== null) clock += (now - last) / 1000 * Number(speed.value);
    last = now;
    frame = Math.min(frames - 1, Math.floor(clock * scene.fps));
    draw();
    if (frame >= frames - 1) { setPlaying(false); return; }
    requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    playing = on;
    playButton.textContent = on ? '❚❚' : '▶';
    if (on) {
      if (frame >= frames - 1) frame = 0;
      clock = frame / scene.fps;
      last = null;
      requestAnimationFrame(tick);
    }
  }
  playButton.addEventListener('click', () => setPlaying(!playing));
  window.addEventListener('keydown', (e) => { if (e.code === 'Space') { e.preventDefault(); setPlaying(!playing); } });
  time.addEventListener('input', () => { frame = Number(time.value); clock = frame / scene.fps; draw(); });
  for (const box of [follow, showCollisions, showPaths, showSlip, showPolygon]) box.addEventListener('change', draw);
  side.addEventListener('change', () => { layout(side.checked); style(side.checked); frameScene(side.checked); draw(); });
  window.addEventListener('resize', () => {
    renderer.setSize(container.clientWidth, container.clientHeight);
    camera.aspect = container.clientWidth / container.clientHeight;
    camera.updateProjectionMatrix();
    draw();
  });

  const requested = params.get('frame');
  frame = requested === 'last' ? frames - 1 : requested && requested !== 'first' ? Math.max(0, Math.min(frames - 1, Number(requested) || 0)) : 0;
  side.checked = params.get('side') === '1';
  follow.checked = params.get('follow') === '1';
  layout(side.checked);
  style(side.checked);
  frameScene(side.checked);
  draw();
  status.textContent = `ready: ${frames} frames at ${scene.fps.toFixed(0)} per second, ${tracks.length} run${tracks.length > 1 ? 's' : ''}`;
  status.dataset.ready = '1';
  if (params.get('play') !== '0' && requested === null) setPlaying(true);
}

// The ground of a [terrain]: its friction regions coloured by μ (and named), its obstacles and
// its heightfield, in the ground's frame.
function drawTerrain(THREE, content, terrain) {
  for (const r of terrain.regions) {
    const shape = new THREE.Shape(r.polygon.map(([x, y]) => new THREE.Vector2(x, y)));
    const g = new THREE.ShapeGeometry(shape);
    const m = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: new THREE.Color(r.colour), transparent: true, opacity: 0.45, depthWrite: false, side: THREE.DoubleSide }));
    m.position.z = 0.001;
    content.add(m);
    const outline = new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(r.polygon.map(([x, y]) => new THREE.Vector3(x, y, 0.0012))), new THREE.LineBasicMaterial({ color: new THREE.Color(r.colour) }));
    content.add(outline);
  }
  const ground = new THREE.MeshLambertMaterial({ color: 0x9c8f7a });
  for (const o of terrain.obstacles) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(o.vertices), 3));
    g.setIndex(o.triangles);
    g.computeVertexNormals();
    content.add(new THREE.Mesh(g, ground));
    content.add(new THREE.LineSegments(new THREE.EdgesGeometry(g, 25), new THREE.LineBasicMaterial({ color: 0x5a5040 })));
  }
  const h = terrain.heightfield;
  if (h) {
    const bytes = Uint8Array.from(atob(h.heights), (c) => c.charCodeAt(0));
    const heights = new Float32Array(bytes.buffer);
    const positions = new Float32Array(h.rows * h.cols * 3);
    const index = [];
    for (let i = 0; i < h.rows; i++) {
      for (let j = 0; j < h.cols; j++) {
        const o = 3 * (i * h.cols + j);
        positions[o] = h.x0 + j * h.dx;
        positions[o + 1] = h.y0 - i * h.dy;
        positions[o + 2] = heights[i * h.cols + j];
        if (i + 1 < h.rows && j + 1 < h.cols) {
          const a = i * h.cols + j, b = a + h.cols, c = a + 1, d = b + 1;
          index.push(a, b, c, b, d, c);
        }
      }
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    g.setIndex(index);
    g.computeVertexNormals();
    content.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: 0xb8ab92, side: THREE.DoubleSide })));
  }
}
