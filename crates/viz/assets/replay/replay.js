// The replay of a ur5cell run: draws the recording embedded in the page (see src/record.rs
// for its format) on a 2D canvas with a small perspective projection and the painter's
// algorithm (faces sorted far to near, back faces culled). No library, no network. Beside
// the view, the latest camera capture at or before the current time (the recording's
// `capture` events: PNG data URIs; the panel stays hidden in a recording without them).
//
// URL hash: `#t=SECONDS` opens paused at that time, `#selftest` runs the self-test and
// writes its verdict into a <pre> element with id "selftest" (read by tests/replay_browser.rs).
// Test hook: window.replay = { frameCount, duration, captureCount, setTime(t), time(),
// frameIndex(), captureIndex(), cubeScreenPositions(), nonBackgroundFraction(), selftest() }.
'use strict';
(function () {
  const BACKGROUND = [238, 241, 245];
  const LIGHT = normalize([0.35, 0.55, 0.75]);
  const NEAR_M = 0.05;
  const TILE_M = 0.1; // big faces are cut in tiles so that the painter's sort works
  const CYLINDER_SIDES = 18;
  const DEFAULT_CAMERA = { target: [0.0, 0.15, 0.7], yaw: 1.1, pitch: 0.62, dist: 2.7 };
  // Faces of fixed bodies (tables) sort this much farther, so that a table tile under a cube
  // is drawn before the cube's faces (the tiles are bigger than the cubes).
  const FIXED_DEPTH_BIAS_M = 0.1;

  const rec = JSON.parse(document.getElementById('recording').textContent);
  const header = rec.header;
  const frames = rec.frames || [];
  const events = rec.events || [];
  const $ = (id) => document.getElementById(id);
  const canvas = $('view');
  const ctx = canvas.getContext('2d');
  const slider = $('slider');
  const playButton = $('play');

  // ---------------------------------------------------------------- vector maths
  function normalize(v) {
    const n = Math.hypot(v[0], v[1], v[2]) || 1;
    return [v[0] / n, v[1] / n, v[2] / n];
  }
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
    a[0] * b[1] - a[1] * b[0]];

  // A rigid transform {r: row-major 3x3, t: [3]} from [x, y, z, qx, qy, qz, qw].
  function transform(p) {
    const n = Math.hypot(p[3], p[4], p[5], p[6]) || 1;
    const x = p[3] / n, y = p[4] / n, z = p[5] / n, w = p[6] / n;
    return {
      r: [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
        2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
        2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
      t: [p[0], p[1], p[2]],
    };
  }
  const rotate = (m, v) => [m.r[0] * v[0] + m.r[1] * v[1] + m.r[2] * v[2],
    m.r[3] * v[0] + m.r[4] * v[1] + m.r[5] * v[2],
    m.r[6] * v[0] + m.r[7] * v[1] + m.r[8] * v[2]];
  function apply(m, v) {
    const r = rotate(m, v);
    return [r[0] + m.t[0], r[1] + m.t[1], r[2] + m.t[2]];
  }
  function compose(a, b) {
    const r = [];
    for (let i = 0; i < 3; i++) {
      for (let j = 0; j < 3; j++) {
        r.push(a.r[3 * i] * b.r[j] + a.r[3 * i + 1] * b.r[3 + j] + a.r[3 * i + 2] * b.r[6 + j]);
      }
    }
    return { r, t: apply(a, b.t) };
  }
  // A frame whose z is the direction from a to b, at their midpoint.
  function segmentFrame(a, b) {
    const z = normalize(sub(b, a));
    const x = normalize(cross(Math.abs(z[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0], z));
    const y = cross(z, x);
    return { r: [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]],
      t: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2] };
  }

  // ---------------------------------------------------------------- meshes (shape frame)
  // A face: {p: [points], n: outward normal, c: centroid}.
  function face(p, n) {
    const c = [0, 0, 0];
    for (const q of p) { c[0] += q[0] / p.length; c[1] += q[1] / p.length; c[2] += q[2] / p.length; }
    return { p, n, c };
  }
  function cuboid(h) {
    const faces = [];
    for (let axis = 0; axis < 3; axis++) {
      const u = (axis + 1) % 3, v = (axis + 2) % 3;
      const nu = Math.max(1, Math.ceil(2 * h[u] / TILE_M)), nv = Math.max(1, Math.ceil(2 * h[v] / TILE_M));
      for (const sign of [-1, 1]) {
        const n = [0, 0, 0];
        n[axis] = sign;
        for (let i = 0; i < nu; i++) {
          for (let j = 0; j < nv; j++) {
            const corner = (a, b) => {
              const q = [0, 0, 0];
              q[axis] = sign * h[axis];
              q[u] = -h[u] + 2 * h[u] * a / nu;
              q[v] = -h[v] + 2 * h[v] * b / nv;
              return q;
            };
            const quad = [corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1)];
            faces.push(face(sign > 0 ? quad : quad.reverse(), n));
          }
        }
      }
    }
    return faces;
  }
  function cylinder(r, hh) {
    const faces = [], top = [], bottom = [];
    for (let i = 0; i < CYLINDER_SIDES; i++) {
      const a0 = 2 * Math.PI * i / CYLINDER_SIDES, a1 = 2 * Math.PI * (i + 1) / CYLINDER_SIDES;
      const p0 = [r * Math.cos(a0), r * Math.sin(a0)], p1 = [r * Math.cos(a1), r * Math.sin(a1)];
      const am = (a0 + a1) / 2;
      faces.push(face([[p0[0], p0[1], -hh], [p1[0], p1[1], -hh], [p1[0], p1[1], hh], [p0[0], p0[1], hh]],
        [Math.cos(am), Math.sin(am), 0]));
      top.push([p0[0], p0[1], hh]);
      bottom.unshift([p0[0], p0[1], -hh]);
    }
    faces.push(face(top, [0, 0, 1]), face(bottom, [0, 0, -1]));
    return faces;
  }
  function ball(r, center) {
    const faces = [], lat = 6, lon = 10;
    const at = (i, j) => {
      const th = Math.PI * i / lat, ph = 2 * Math.PI * j / lon;
      return [center[0] + r * Math.sin(th) * Math.cos(ph), center[1] + r * Math.sin(th) * Math.sin(ph),
        center[2] + r * Math.cos(th)];
    };
    for (let i = 0; i < lat; i++) {
      for (let j = 0; j < lon; j++) {
        const q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
        const f = face(q, [0, 0, 0]);
        f.n = normalize(sub(f.c, center));
        faces.push(f);
      }
    }
    return faces;
  }
  function capsule(a, b, r) {
    const frame = segmentFrame(a, b);
    const hh = Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]) / 2;
    const moved = cylinder(r, hh).map((f) => face(f.p.map((q) => apply(frame, q)), rotate(frame, f.n)));
    return moved.concat(ball(r, a), ball(r, b));
  }
  function meshOf(shape) {
    switch (shape.kind) {
      case 'cuboid': return cuboid(shape.half_extents_m);
      case 'cylinder': return cylinder(shape.radius_m, shape.half_height_m);
      case 'ball': return ball(shape.radius_m, [0, 0, 0]);
      case 'capsule': return capsule(shape.a_m, shape.b_m, shape.radius_m);
      default: return [];
    }
  }

  // ---------------------------------------------------------------- scene and camera
  const shapes = header ? header.shapes.filter((s) => s.name !== 'floor').map((s) => ({
    body: s.body, color: s.color_rgb, local: transform(s.pose), faces: meshOf(s),
    bias: header.bodies[s.body] && header.bodies[s.body].fixed ? FIXED_DEPTH_BIAS_M : 0,
    // Tables are named on their top, near the front edge.
    label: s.name.startsWith('table ') && s.kind === 'cuboid'
      ? { text: s.name.slice(6), at: [0, s.half_extents_m[1] * 0.8, s.half_extents_m[2]] } : null,
  })) : [];
  const fixedPoses = header ? header.bodies.map((b) => transform(b.pose)) : [];
  const camera = Object.assign({}, DEFAULT_CAMERA);
  let view = null; // {eye, right, up, fwd, f, cx, cy}

  function updateView() {
    const c = camera, cp = Math.cos(c.pitch);
    const eye = [c.target[0] + c.dist * cp * Math.cos(c.yaw), c.target[1] + c.dist * cp * Math.sin(c.yaw),
      c.target[2] + c.dist * Math.sin(c.pitch)];
    const fwd = normalize(sub(c.target, eye));
    const right = normalize(cross(fwd, [0, 0, 1]));
    const up = cross(right, fwd);
    const w = canvas.width, h = canvas.height;
    view = { eye, fwd, right, up, f: 0.95 * Math.min(w, 1.5 * h), cx: w / 2, cy: h / 2 };
  }
  // World point -> [x, y, depth] in canvas pixels, or null behind the near plane.
  function project(p) {
    const d = sub(p, view.eye);
    const z = dot(d, view.fwd);
    if (z < NEAR_M) return null;
    return [view.cx + view.f * dot(d, view.right) / z, view.cy - view.f * dot(d, view.up) / z, z];
  }

  function bodyPoses(frame) {
    return fixedPoses.map((fixed, i) => (frame.poses[i] ? transform(frame.poses[i]) : fixed));
  }

  function css(rgb, shade) {
    const c = rgb.map((x) => Math.round(255 * Math.min(1, Math.max(0, x * shade))));
    return `rgb(${c[0]},${c[1]},${c[2]})`;
  }

  function drawFloor() {
    const half = 1.6, step = 0.2;
    ctx.lineWidth = 1;
    for (let x = -half; x < half - 1e-9; x += step) {
      for (let y = -half; y < half - 1e-9; y += step) {
        const q = [[x, y, 0], [x + step, y, 0], [x + step, y + step, 0], [x, y + step, 0]].map(project);
        if (q.some((p) => !p)) continue;
        const odd = (Math.round((x + half) / step) + Math.round((y + half) / step)) % 2;
        ctx.fillStyle = odd ? '#d9dcdf' : '#e2e5e8';
        ctx.beginPath();
        q.forEach((p, k) => (k ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])));
        ctx.closePath();
        ctx.fill();
      }
    }
  }

  function draw(frame) {
    ctx.fillStyle = `rgb(${BACKGROUND.join(',')})`;
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (!frame) return;
    drawFloor();
    const poses = bodyPoses(frame);
    const absent = new Set(frame.absent || []);
    const polys = [];
    for (const s of shapes) {
      if (absent.has(s.body)) continue; // a piece not sent yet
      const m = compose(poses[s.body], s.local);
      for (const f of s.faces) {
        const c = apply(m, f.c);
        const n = rotate(m, f.n);
        const toFace = sub(c, view.eye);
        if (dot(n, toFace) >= 0) continue; // back face
        const p = [];
        let visible = true;
        for (const q of f.p) {
          const s2 = project(apply(m, q));
          if (!s2) { visible = false; break; }
          p.push(s2);
        }
        if (!visible) continue;
        const shade = 0.5 + 0.5 * Math.max(0, dot(n, LIGHT)) + 0.1 * Math.max(0, -dot(n, view.fwd));
        polys.push({ depth: Math.sqrt(dot(toFace, toFace)) + s.bias, p, color: css(s.color, shade) });
      }
    }
    polys.sort((a, b) => b.depth - a.depth);
    const labels = [];
    for (const s of shapes) {
      if (!s.label || absent.has(s.body)) continue;
      const p = project(apply(compose(poses[s.body], s.local), s.label.at));
      if (p) labels.push([s.label.text, p]);
    }
    ctx.lineWidth = 0.8;
    ctx.lineJoin = 'round';
    for (const poly of polys) {
      ctx.beginPath();
      poly.p.forEach((q, k) => (k ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1])));
      ctx.closePath();
      ctx.fillStyle = poly.color;
      ctx.strokeStyle = poly.color;
      ctx.fill();
      ctx.stroke();
    }
    ctx.font = `${Math.round(13 * (window.devicePixelRatio || 1))}px system-ui, sans-serif`;
    ctx.textAlign = 'center';
    ctx.fillStyle = 'rgba(40, 40, 40, 0.75)';
    for (const [text, p] of labels) ctx.fillText(text, p[0], p[1]);
  }

  // ---------------------------------------------------------------- time and controls
  const duration = frames.length ? frames[frames.length - 1].t_s : 0;
  const failures = events.filter((e) => e.type === 'failure');
  let index = 0;
  let time = 0;
  let playing = false;
  let lastTick = null;

  function frameAt(t) { // the last frame at or before t
    let lo = 0, hi = frames.length - 1;
    if (hi < 0) return 0;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (frames[mid].t_s <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function fmt(x, digits) { return Number(x).toFixed(digits); }
  function escapeHtml(s) {
    return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
  }

  // ---------------------------------------------------------------- camera captures
  // Only images inside the page: anything but a PNG data URI is not shown.
  const captures = events.filter((e) => e.type === 'capture'
    && typeof e.rgb_png === 'string' && e.rgb_png.startsWith('data:image/png;base64,'));
  const captureImage = $('capture');
  let shownCapture = null; // the index in `captures` on show (-1: none yet), null: not drawn

  function captureAt(t) { // the last capture at or before t, -1 before the first
    let lo = 0, hi = captures.length; // the first capture after t is in [lo, hi]
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (captures[mid].t_s <= t) lo = mid + 1; else hi = mid;
    }
    return lo - 1;
  }

  function updateCapture() {
    if (!captures.length) return;
    const i = captureAt(time);
    if (i === shownCapture) return; // the image is decoded once per change, not per frame
    shownCapture = i;
    const caption = $('capture-caption');
    if (i < 0) {
      captureImage.hidden = true;
      captureImage.removeAttribute('src');
      caption.textContent = `no capture yet (the first at ${fmt(captures[0].t_s, 2)} s)`;
      return;
    }
    const c = captures[i];
    captureImage.src = c.rgb_png;
    captureImage.alt = `camera ${c.camera} at ${fmt(c.t_s, 2)} s`;
    captureImage.hidden = false;
    caption.innerHTML = `camera <b>${escapeHtml(c.camera)}</b> &middot; t = ${fmt(c.t_s, 2)} s`
      + ` (mission ${fmt(c.mission_t_s, 2)} s) &middot; ${c.width_px} &times; ${c.height_px} px`
      + ` &middot; capture ${i + 1}/${captures.length}`;
  }

  function updateHud(frame) {
    if (!frame || !header) { $('hud').textContent = 'empty recording'; return; }
    const mission = header.missions[frame.mission] || { name: '?', tasks: [] };
    const task = mission.tasks[frame.task - 1];
    const taskText = task ? `task ${frame.task}/${mission.tasks.length}: ${escapeHtml(task.cube)} &rarr; ${escapeHtml(task.place)}` : 'before the first task';
    const forces = frame.pad_forces_n.map((f) => fmt(f, 1)).join(' / ');
    let html = `mission <b>${escapeHtml(mission.name)}</b> (${frame.mission + 1}/${header.missions.length})`
      + ` &middot; ${taskText} &middot; phase <span class="phase">${escapeHtml(frame.phase || '-')}</span><br>`
      + `t = ${fmt(frame.t_s, 2)} s (mission ${fmt(frame.mission_t_s, 2)} s) &middot; gripper ${fmt(frame.gripper_width_m * 1000, 1)} mm`
      + ` &middot; pad forces ${forces} N`;
    for (const f of failures) {
      if (f.t_s <= frame.t_s && frame.t_s - f.t_s < 3) {
        html += `<br><span class="failure">${escapeHtml(f.kind)}${f.cube ? ' (' + escapeHtml(f.cube) + ')' : ''}`
          + ` at ${fmt(f.t_s, 2)} s: ${escapeHtml(f.detail)}</span>`;
      }
    }
    $('hud').innerHTML = html;
  }

  function render() {
    const frame = frames[index];
    draw(frame);
    updateHud(frame);
    updateCapture();
    slider.value = String(index);
    $('clock').textContent = `${fmt(time, 2)} / ${fmt(duration, 2)} s`;
    const cursor = $('cursor');
    if (cursor) cursor.style.left = pct(frame ? frame.t_s : 0);
  }

  function setTime(t) {
    time = Math.min(Math.max(0, Number(t) || 0), duration);
    index = frameAt(time);
    render();
  }

  function setPlaying(on) {
    playing = on && frames.length > 0;
    playButton.textContent = playing ? 'Pause' : 'Play';
    if (playing) {
      if (time >= duration) setTime(0);
      lastTick = null;
      requestAnimationFrame(tick);
    }
  }

  function tick(now) {
    if (!playing) return;
    if (lastTick !== null) {
      const speed = Number($('speed').value) || 1;
      setTime(time + speed * (now - lastTick) / 1000);
      if (time >= duration) { setPlaying(false); return; }
    }
    lastTick = now;
    requestAnimationFrame(tick);
  }

  const pct = (t) => `${duration > 0 ? (100 * t / duration) : 0}%`;

  function buildTimeline() {
    const line = $('timeline');
    let html = '';
    for (const e of events) {
      if (e.type === 'mission') {
        html += `<div class="mission ${escapeHtml(e.verdict)}" style="left:${pct(e.t_s)};width:${pct(e.end_t_s - e.t_s)}"`
          + ` title="mission ${escapeHtml(e.name)}: ${escapeHtml(e.verdict)}"></div>`;
      }
    }
    let last = null;
    for (const e of events) {
      if (e.type !== 'phase') continue;
      const key = `${e.mission}/${e.task}`;
      if (key !== last) html += `<div class="task" style="left:${pct(e.t_s)}" title="task ${e.task}: ${escapeHtml(e.cube)}"></div>`;
      last = key;
    }
    failures.forEach((f, i) => {
      html += `<div class="failure" data-failure="${i}" style="left:${pct(f.t_s)}"`
        + ` title="${escapeHtml(f.kind)} at ${fmt(f.t_s, 2)} s: ${escapeHtml(f.detail)}"></div>`;
    });
    html += '<div class="cursor" id="cursor"></div>';
    line.innerHTML = html;
    line.addEventListener('click', (ev) => {
      const marker = ev.target.dataset && ev.target.dataset.failure;
      if (marker !== undefined) { seekFailure(Number(marker)); return; }
      const box = line.getBoundingClientRect();
      setTime(duration * (ev.clientX - box.left) / box.width);
    });
    $('failures').innerHTML = failures.map((f, i) => `<li data-failure="${i}">${fmt(f.t_s, 2)} s `
      + `${escapeHtml((header.missions[f.mission] || {}).name || '')}: ${escapeHtml(f.kind)}`
      + `${f.cube ? ' (' + escapeHtml(f.cube) + ')' : ''}: ${escapeHtml(f.detail)}</li>`).join('');
    $('failures').addEventListener('click', (ev) => {
      const i = ev.target.dataset && ev.target.dataset.failure;
      if (i !== undefined) seekFailure(Number(i));
    });
  }
  function seekFailure(i) { setPlaying(false); setTime(Math.max(0, failures[i].t_s - 1)); }

  function resize() {
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(canvas.clientWidth * dpr));
    canvas.height = Math.max(1, Math.round(canvas.clientHeight * dpr));
    updateView();
    render();
  }

  // Orbit with the mouse, zoom with the wheel.
  let drag = null;
  canvas.addEventListener('mousedown', (e) => { drag = { x: e.clientX, y: e.clientY }; });
  window.addEventListener('mouseup', () => { drag = null; });
  window.addEventListener('mousemove', (e) => {
    if (!drag) return;
    camera.yaw -= 0.008 * (e.clientX - drag.x);
    camera.pitch = Math.min(1.5, Math.max(-0.2, camera.pitch + 0.008 * (e.clientY - drag.y)));
    drag = { x: e.clientX, y: e.clientY };
    updateView();
    render();
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    camera.dist = Math.min(8, Math.max(0.4, camera.dist * Math.exp(0.001 * e.deltaY)));
    updateView();
    render();
  }, { passive: false });
  canvas.addEventListener('dblclick', () => { Object.assign(camera, DEFAULT_CAMERA); updateView(); render(); });
  window.addEventListener('keydown', (e) => {
    // A focused button or menu handles space itself.
    if (e.code !== 'Space' || ['BUTTON', 'SELECT'].includes(e.target.tagName)) return;
    e.preventDefault();
    setPlaying(!playing);
  });
  playButton.addEventListener('click', () => setPlaying(!playing));
  slider.addEventListener('input', () => {
    const i = Number(slider.value);
    setTime(frames[i] ? frames[i].t_s : 0);
  });
  window.addEventListener('resize', resize);

  // ---------------------------------------------------------------- test hook and self-test
  function cubeScreenPositions() {
    const out = {};
    if (!header || !frames[index]) return out;
    const poses = bodyPoses(frames[index]);
    const absent = new Set(frames[index].absent || []);
    for (const cube of header.cubes) {
      const p = absent.has(cube.body) ? null : project(poses[cube.body].t);
      out[cube.name] = p ? [p[0] / (window.devicePixelRatio || 1), p[1] / (window.devicePixelRatio || 1)] : null;
    }
    return out;
  }
  function nonBackgroundFraction() {
    const data = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
    let n = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (Math.abs(data[i] - BACKGROUND[0]) + Math.abs(data[i + 1] - BACKGROUND[1])
        + Math.abs(data[i + 2] - BACKGROUND[2]) > 12) n++;
    }
    return n / (data.length / 4);
  }
  // Pixels whose colour is that of a cube (some shade of it), as a fraction of the canvas.
  function cubeColourFraction() {
    if (!header) return 0;
    const data = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
    const dirs = header.cubes.map((c) => normalize(c.color_rgb));
    let n = 0;
    for (let i = 0; i < data.length; i += 4) {
      const px = normalize([data[i], data[i + 1], data[i + 2]]);
      if (dirs.some((d) => dot(d, px) > 0.99)) n++;
    }
    return n / (data.length / 4);
  }

  // The frame where a cube is farthest from its first pose, and that distance (m).
  function farthestCubeFrame() {
    const best = { index: Math.max(0, frames.length - 1), distance_m: 0 };
    if (!header || !frames.length) return best;
    frames.forEach((frame, i) => {
      for (const cube of header.cubes) {
        const p = frame.poses[cube.body], p0 = frames[0].poses[cube.body];
        if (!p || !p0) continue;
        const d = Math.hypot(p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]);
        if (d > best.distance_m) { best.index = i; best.distance_m = d; }
      }
    });
    return best;
  }

  // The capture panel: shown only with captures, each image the latest at or before the time.
  function capturesSelftest(problems, notes) {
    const panel = $('capture-panel');
    notes.push(`captures=${captures.length}`);
    if (!captures.length) {
      if (!panel.hidden) problems.push('the capture panel is shown without any capture');
      return;
    }
    if (panel.hidden) problems.push(`${captures.length} captures but the capture panel is hidden`);
    for (const k of [0, captures.length >> 1, captures.length - 1]) {
      if (captures[k].t_s > duration) continue; // after the last frame: never on show
      setTime(captures[k].t_s);
      const i = captureIndex();
      if (i < k || captures[i].t_s > time) {
        problems.push(`at ${fmt(time, 3)} s the panel shows capture ${i}, not the latest (${k} or after)`);
        continue;
      }
      if (captureImage.hidden || captureImage.getAttribute('src') !== captures[i].rgb_png) {
        problems.push(`at ${fmt(time, 3)} s the image is not capture ${i}'s`);
      }
      if (!$('capture-caption').textContent.includes(captures[i].camera)) {
        problems.push(`the caption does not name camera ${captures[i].camera}`);
      }
    }
    if (captures[0].t_s > 0) {
      setTime(captures[0].t_s / 2);
      if (!captureImage.hidden) problems.push('an image is shown before the first capture');
    }
  }
  function captureIndex() { return shownCapture === null ? -1 : shownCapture; }

  function selftest() {
    const problems = [];
    const notes = [];
    try {
      if (!header || frames.length < 2) problems.push(`no frames to replay (${frames.length})`);
      setPlaying(false);
      setTime(0);
      const filled = nonBackgroundFraction();
      const cubes = cubeColourFraction();
      notes.push(`frames=${frames.length}`, `drawn=${(100 * filled).toFixed(1)}%`, `cube-pixels=${(100 * cubes).toFixed(2)}%`);
      if (filled < 0.05) problems.push(`the first frame is almost empty (${(100 * filled).toFixed(2)}% drawn)`);
      if (cubes < 0.0005) problems.push('no cube-coloured pixel in the first frame');
      // The slider must move the cubes on screen: go to the frame where some cube is
      // farthest from where it started (a recording in which no cube moves 1 cm is noted).
      const before = cubeScreenPositions();
      const target = farthestCubeFrame();
      slider.value = String(target.index);
      slider.dispatchEvent(new Event('input'));
      if (index !== target.index) problems.push(`the slider did not move the replay (frame ${index}, not ${target.index})`);
      const after = cubeScreenPositions();
      let moved = 0, which = '';
      for (const name of Object.keys(before)) {
        if (!before[name] || !after[name]) continue;
        const d = Math.hypot(after[name][0] - before[name][0], after[name][1] - before[name][1]);
        if (d > moved) { moved = d; which = name; }
      }
      if (target.distance_m < 0.01) {
        notes.push('moved=none');
      } else {
        notes.push(`moved=${which}:${moved.toFixed(0)}px`);
        if (moved < 5) problems.push(`the slider did not move any cube on screen (${moved.toFixed(1)} px)`);
      }
      const markers = document.querySelectorAll('#timeline .failure').length;
      notes.push(`failures=${markers}`);
      if (markers !== failures.length) problems.push(`${markers} failure markers for ${failures.length} failures`);
      capturesSelftest(problems, notes);
      playButton.click();
      if (!playing) problems.push('the play button did not start playing');
      playButton.click();
      if (playing) problems.push('the play button did not pause');
    } catch (e) {
      problems.push(`exception: ${e && e.stack ? e.stack : e}`);
    }
    for (const e of window.replayErrors) problems.push(e);
    const verdict = problems.length ? `FAIL ${notes.join(' ')}\n${problems.join('\n')}` : `PASS ${notes.join(' ')}`;
    let pre = $('selftest');
    if (!pre) {
      pre = document.createElement('pre');
      pre.id = 'selftest';
      document.body.appendChild(pre);
    }
    pre.textContent = verdict;
    return verdict;
  }

  window.replay = {
    frameCount: frames.length, duration, captureCount: captures.length, setTime, time: () => time,
    frameIndex: () => index, captureIndex, cubeScreenPositions, nonBackgroundFraction, selftest,
  };

  slider.max = String(Math.max(0, frames.length - 1));
  // Before the first resize, so that the canvas takes the width the panel leaves.
  $('capture-panel').hidden = captures.length === 0;
  $('main').classList.toggle('with-captures', captures.length > 0);
  buildTimeline();
  resize();
  const hash = new URLSearchParams(location.hash.slice(1));
  if (hash.has('selftest')) {
    selftest();
  } else if (hash.has('t')) {
    setTime(Number(hash.get('t')));
  } else {
    setPlaying(true);
  }
})();
