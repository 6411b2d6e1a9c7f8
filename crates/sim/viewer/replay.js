// The replay viewer of cbf-stack: draws one run of `cbf run` from the JSON embedded in the page
// (element #cbf-data, written by crates/sim/src/replay.rs). No framework, no network: a canvas
// 2-D renderer with its own perspective camera, a painter's sort of the 3-D primitives, and
// plots of h and u with a cursor at the current time.
//
// The data are decimated frames of trace.csv (t, q, u, h, delta: the same numbers), and per
// frame the geometry the Rust kinematics computed: the origin of every link frame of the chain,
// the tip's axes, each task's controlled point, target, camera pose, image point.
//
// URL fragment: `#t=15` seeks to 15 s (paused); `#probe=x,y,z` also reports where the point
// (x, y, z) of the base frame lands on the screen, and rings it in pure cyan. `window.cbfReplay` gives the same to scripts,
// and #cbf-probe (a hidden <pre>) holds a JSON report of the current frame, for tests.
(function () {
  'use strict';
  const errors = [];
  window.addEventListener('error', (e) => errors.push(String(e.message)));

  const D = JSON.parse(document.getElementById('cbf-data').textContent);
  const F = D.frames;
  const N = F.t.length;
  const view = document.getElementById('view');
  const plots = document.getElementById('plots');
  const slider = document.getElementById('slider');
  const playButton = document.getElementById('play');
  const timeLabel = document.getElementById('time');

  // Colours: one per task (plots and geometry), one per joint (u plot). The tip marker's
  // magenta and the probe's cyan are used nowhere else: tests find them in screenshots.
  const TIP_COLOR = '#ff00ff';
  const PROBE_COLOR = '#00ffff';
  const TASK_COLORS = ['#1f77b4', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#17becf', '#bcbd22'];
  const JOINT_COLORS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b',
    '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];
  const taskColor = (k) => TASK_COLORS[k % TASK_COLORS.length];

  // ---- Time ---------------------------------------------------------------------------------
  const state = { i: 0, t: 0, playing: false, speed: 1, wall: null, probe: null };

  /** Index of the frame nearest to time t (frames are in time order). */
  function frameAt(t) {
    let lo = 0, hi = N - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (F.t[mid] <= t) lo = mid; else hi = mid;
    }
    return Math.abs(F.t[hi] - t) < Math.abs(t - F.t[lo]) ? hi : lo;
  }

  function seek(t) {
    state.t = Math.min(Math.max(t, F.t[0]), F.t[N - 1]);
    state.i = frameAt(state.t);
    slider.value = String(state.i);
    draw();
  }

  // ---- Camera: orbit about a target point, z up ---------------------------------------------
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
  const axpy = (p, s, v) => [p[0] + s * v[0], p[1] + s * v[1], p[2] + s * v[2]];

  const cam = { target: [0, 0, 0], az: -0.65, el: 0.42, dist: 2, fov: 0.75 };
  (function frameTheScene() {
    // Centre on the box of every link origin over the run (and the task geometry).
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    const add = (p) => { for (let c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], p[c]); hi[c] = Math.max(hi[c], p[c]); } };
    for (let k = 0; k < N; k += Math.max(1, Math.floor(N / 50))) {
      const L = F.links[k];
      for (let j = 0; j < L.length; j += 3) add([L[j], L[j + 1], L[j + 2]]);
    }
    for (const task of D.tasks) {
      if (task.world) add(task.world);
      if (task.center) { add(axpy(task.center, task.radius, [1, 1, 1])); add(axpy(task.center, -task.radius, [1, 1, 1])); }
      if (task.ghost && task.ghost.length) { const G = task.ghost[0]; for (let j = 0; j < G.length; j += 3) add([G[j], G[j + 1], G[j + 2]]); }
      if (task.target && task.target.length && task.target[0].length === 3) add(task.target[0]);
    }
    add([0, 0, 0]);
    cam.target = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.45 * (lo[2] + hi[2])];
    // Far enough that the box's diagonal about fills the view's height.
    const diag = Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]), 0.4);
    cam.dist = 0.9 * 0.5 * diag / Math.tan(0.5 * cam.fov);
  })();

  /** The camera's eye and orthonormal basis (right, up, forward), and the focal length in px. */
  function basis() {
    const ce = Math.cos(cam.el);
    const eye = axpy(cam.target, cam.dist, [ce * Math.cos(cam.az), ce * Math.sin(cam.az), Math.sin(cam.el)]);
    const fwd = norm(sub(cam.target, eye));
    const right = norm(cross(fwd, [0, 0, 1]));
    const up = cross(right, fwd);
    const h = view.clientHeight || 1;
    return { eye, fwd, right, up, focal: 0.5 * h / Math.tan(0.5 * cam.fov) };
  }
  let B = null;

  /** Projection of a base-frame point to canvas pixels (CSS px) and its depth (m). */
  function toScreen(p) {
    const d = sub(p, B.eye);
    const z = dot(d, B.fwd);
    const s = B.focal / Math.max(z, 1e-3);
    return { x: 0.5 * view.clientWidth + s * dot(d, B.right), y: 0.5 * view.clientHeight - s * dot(d, B.up), z };
  }

  // ---- 3-D primitives, drawn far to near -------------------------------------------------------
  let prims = [];
  const line = (a, b, color, width, dash) => prims.push({ kind: 'line', a, b, color, width, dash, z: 0.5 * (toScreen(a).z + toScreen(b).z) });
  const dotAt = (p, r, color, stroke) => prims.push({ kind: 'dot', p, r, color, stroke, z: toScreen(p).z });
  const ball = (c, r, color) => prims.push({ kind: 'ball', p: c, r, color, z: toScreen(c).z + r });
  const label = (p, text, color) => prims.push({ kind: 'label', p, text, color, z: -1e9 });

  function flush(g) {
    prims.sort((a, b) => b.z - a.z);
    for (const q of prims) {
      if (q.kind === 'line') {
        const a = toScreen(q.a), b = toScreen(q.b);
        if (a.z < 0.02 || b.z < 0.02) continue;
        g.strokeStyle = q.color; g.lineWidth = q.width; g.setLineDash(q.dash || []);
        g.beginPath(); g.moveTo(a.x, a.y); g.lineTo(b.x, b.y); g.stroke();
      } else if (q.kind === 'dot' || q.kind === 'ball') {
        const p = toScreen(q.p);
        if (p.z < 0.02) continue;
        const r = q.kind === 'ball' ? B.focal * q.r / p.z : q.r;
        g.setLineDash([]);
        g.beginPath(); g.arc(p.x, p.y, r, 0, 2 * Math.PI);
        g.fillStyle = q.color; g.fill();
        if (q.stroke) { g.strokeStyle = q.stroke; g.lineWidth = 1.5; g.stroke(); }
      } else {
        const p = toScreen(q.p);
        if (p.z < 0.02) continue;
        g.fillStyle = q.color; g.font = '12px system-ui, sans-serif';
        g.fillText(q.text, p.x + 8, p.y - 6);
      }
    }
    g.setLineDash([]);
    prims = [];
  }

  /** The link origins of frame i as points. */
  function linkPoints(flat) {
    const pts = [];
    for (let j = 0; j < flat.length; j += 3) pts.push([flat[j], flat[j + 1], flat[j + 2]]);
    return pts;
  }

  function drawScene(g) {
    const i = state.i;
    // Floor grid, 1 m x 1 m cells of 10 cm around the base, and the base frame's axes.
    const ext = Math.max(1, Math.ceil(cam.dist * 0.6 * 10) / 10);
    for (let k = -ext * 10; k <= ext * 10; k++) {
      const c = k / 10, major = k % 5 === 0;
      const color = major ? '#c4c8d0' : '#e3e6ea';
      line([c, -ext, 0], [c, ext, 0], color, 1);
      line([-ext, c, 0], [ext, c, 0], color, 1);
    }
    flush(g); // the floor stays behind everything
    const axes = [[1, 0, 0, '#e33', 'x'], [0, 1, 0, '#2a2', 'y'], [0, 0, 1, '#33e', 'z']];
    for (const [x, y, z, color, name] of axes) {
      line([0, 0, 0], [0.2 * x, 0.2 * y, 0.2 * z], color, 3);
      label([0.21 * x, 0.21 * y, 0.21 * z], name, color);
    }

    // The obstacles (spheres; a plane is named only).
    for (const o of D.obstacles || []) {
      if (o.kind === 'sphere') {
        ball(o.center, o.radius, '#7a808c33');
        label(axpy(o.center, o.radius, [0, 0, 1]), o.name, '#5b6270');
      }
    }

    // The tasks' geometry.
    D.tasks.forEach((task, k) => {
      const color = taskColor(k);
      if (task.kind === 'ee_position') {
        const target = task.target[i], point = task.point[i];
        dotAt(target, 7, color + '55', color);
        for (let c = 0; c < 3; c++) {
          const e = [0, 0, 0]; e[c] = 0.04;
          line(axpy(target, -1, e), axpy(target, 1, e), color, 1.5);
        }
        line(point, target, color, 1, [4, 4]);
        label(target, task.name + ' target', color);
      } else if (task.kind === 'keep_set') {
        ball(task.center, task.radius, color + '22');
        dotAt(task.center, 3, color);
        line(task.point[i], task.center, color, 1, [2, 4]);
        label(axpy(task.center, task.radius, [0, 0, 1]), task.name + ' (keep inside)', color);
      } else if (task.kind === 'visual_point') {
        const c = task.camera[i];
        const o = [c[0], c[1], c[2]], ax = [c[3], c[4], c[5]], ay = [c[6], c[7], c[8]], az = [c[9], c[10], c[11]];
        // Frustum: the image rectangle |s| <= task.extent at 12 cm along the optical axis.
        const depth = 0.12, e = task.extent * depth;
        const corner = (sx, sy) => axpy(axpy(axpy(o, depth, az), sx * e, ax), sy * e, ay);
        const cs = [corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)];
        for (let q = 0; q < 4; q++) { line(o, cs[q], color, 1.2); line(cs[q], cs[(q + 1) % 4], color, 1.2); }
        line(o, task.world, color, 1.5, [6, 4]);
        dotAt(task.world, 6, color, '#000');
        label(task.world, task.name + ' point', color);
      } else if (task.kind === 'ee_pose') {
        const target = task.target[i], f = task.frame[i], o = [f[0], f[1], f[2]];
        dotAt(target, 7, color + '55', color);
        line(o, target, color, 1, [4, 4]);
        for (let c = 0; c < 3; c++) {
          const a = [f[3 + 3 * c], f[4 + 3 * c], f[5 + 3 * c]];
          line(o, axpy(o, 0.08, a), ['#e33', '#2a2', '#33e'][c], 2);
        }
        label(target, task.name + ' target', color);
      } else if (task.kind === 'ee_orientation') {
        const f = task.frame[i], o = [f[0], f[1], f[2]];
        for (let c = 0; c < 3; c++) {
          const a = [f[3 + 3 * c], f[4 + 3 * c], f[5 + 3 * c]];
          line(o, axpy(o, 0.08, a), ['#e33', '#2a2', '#33e'][c], 2);
        }
        label(o, task.name, color);
      } else if (task.kind === 'field_of_view') {
        const c = task.camera[i], o = [c[0], c[1], c[2]], az = [c[9], c[10], c[11]];
        line(o, axpy(o, 0.15, az), color, 1.5);
        line(o, task.world, color, 1.5, [6, 4]);
        dotAt(task.world, 6, color, '#000');
        label(task.world, task.name + ' point', color);
      } else if (task.kind === 'joint_posture') {
        const pts = linkPoints(task.ghost[i]);
        for (let j = 1; j < pts.length; j++) line(pts[j - 1], pts[j], color + '66', 4);
        label(pts[pts.length - 1], task.name + ' target', color);
      }
    });

    // The arm: a segment between consecutive link origins, a marker at each.
    const pts = linkPoints(F.links[i]);
    for (let j = 1; j < pts.length; j++) line(pts[j - 1], pts[j], '#5b6270', 9);
    pts.forEach((p, j) => dotAt(p, j === 0 ? 7 : 5, '#f2f2f2', '#333'));
    // The tip's axes (x red, y green, z blue).
    const tip = pts[pts.length - 1], R = F.tip_rot[i];
    [['#e33', 0], ['#2a2', 3], ['#33e', 6]].forEach(([color, c]) =>
      line(tip, axpy(tip, 0.08, [R[c], R[c + 1], R[c + 2]]), color, 2.5));
    // The tip's path over the last 3 s.
    const back = frameAt(F.t[i] - 3);
    for (let k = back + 1; k <= i; k++) {
      const a = F.links[k - 1], b = F.links[k], n = a.length;
      line([a[n - 3], a[n - 2], a[n - 1]], [b[n - 3], b[n - 2], b[n - 1]], '#f0a030', 2);
    }
    label(tip, D.robot.tip, '#333');
    flush(g);
    // The tip marker last, opaque, on top of everything.
    const s = toScreen(tip);
    g.beginPath(); g.arc(s.x, s.y, 6, 0, 2 * Math.PI); g.fillStyle = TIP_COLOR; g.fill();
    // With `#probe=x,y,z`, a pure cyan ring where this camera projects that point: a test puts
    // the tip of its own kinematics there and finds both in a screenshot.
    if (state.probe) {
      const p = toScreen(state.probe);
      g.beginPath(); g.arc(p.x, p.y, 11, 0, 2 * Math.PI); g.strokeStyle = PROBE_COLOR; g.lineWidth = 3; g.stroke();
    }
  }

  /** The image of each visual task: the point's normalised coordinates s and the target s_d. */
  function drawImageInsets(g) {
    let y = 10;
    D.tasks.forEach((task, k) => {
      if (task.kind !== 'visual_point') return;
      const size = 120, x = view.clientWidth - size - 10, half = 0.5 * size;
      g.fillStyle = 'rgba(255,255,255,0.9)'; g.fillRect(x, y, size, size);
      g.strokeStyle = taskColor(k); g.lineWidth = 1.5; g.strokeRect(x, y, size, size);
      g.strokeStyle = '#ccd'; g.lineWidth = 1;
      g.beginPath(); g.moveTo(x + half, y); g.lineTo(x + half, y + size); g.moveTo(x, y + half); g.lineTo(x + size, y + half); g.stroke();
      const px = (s) => [x + half + half * s[0] / task.extent, y + half + half * s[1] / task.extent];
      const [tx, ty] = px(task.s_target[state.i]);
      g.strokeStyle = '#000'; g.beginPath(); g.moveTo(tx - 6, ty); g.lineTo(tx + 6, ty); g.moveTo(tx, ty - 6); g.lineTo(tx, ty + 6); g.stroke();
      const s = task.s[state.i];
      if (s) { const [sx, sy] = px(s); g.beginPath(); g.arc(sx, sy, 4, 0, 2 * Math.PI); g.fillStyle = taskColor(k); g.fill(); }
      g.fillStyle = '#333'; g.font = '11px system-ui, sans-serif'; g.textAlign = 'right';
      g.fillText(`${task.name} camera: point \u25cf, target +`, x + size, y + size + 12);
      g.textAlign = 'left';
      y += size + 22;
    });
  }

  // ---- Plots: h of every task, u, and the joints against their limits ------------------------
  function strip(g, x, y, w, h, title, series, colors, t) {
    let lo = Infinity, hi = -Infinity;
    for (const s of series) for (const v of s) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!(hi > lo)) { lo -= 1; hi += 1; }
    const pad = 0.06 * (hi - lo); lo -= pad; hi += pad;
    const T0 = F.t[0], T1 = F.t[N - 1] > T0 ? F.t[N - 1] : T0 + 1;
    const X = (tt) => x + w * (tt - T0) / (T1 - T0), Y = (v) => y + h * (hi - v) / (hi - lo);
    g.fillStyle = '#fafbfc'; g.fillRect(x, y, w, h);
    g.strokeStyle = '#ccd'; g.lineWidth = 1; g.strokeRect(x, y, w, h);
    if (lo < 0 && hi > 0) { g.strokeStyle = '#bbb'; g.setLineDash([3, 3]); g.beginPath(); g.moveTo(x, Y(0)); g.lineTo(x + w, Y(0)); g.stroke(); g.setLineDash([]); }
    for (const e of D.events) { g.strokeStyle = '#e0a060'; g.beginPath(); g.moveTo(X(e.t), y); g.lineTo(X(e.t), y + h); g.stroke(); }
    series.forEach((s, k) => {
      g.strokeStyle = colors[k]; g.lineWidth = 1.3; g.beginPath();
      s.forEach((v, j) => { if (j === 0) g.moveTo(X(F.t[j]), Y(v)); else g.lineTo(X(F.t[j]), Y(v)); });
      g.stroke();
    });
    g.strokeStyle = '#d00'; g.lineWidth = 1.5; g.beginPath(); g.moveTo(X(t), y); g.lineTo(X(t), y + h); g.stroke();
    g.fillStyle = '#222'; g.font = 'bold 12px system-ui, sans-serif'; g.fillText(title, x, y - 5);
    g.font = '10px system-ui, sans-serif'; g.fillStyle = '#666';
    g.fillText(fmt(hi), x + 3, y + 11); g.fillText(fmt(lo), x + 3, y + h - 3);
  }
  const fmt = (v) => (Math.abs(v) >= 1e-2 && Math.abs(v) < 1e3) || v === 0 ? v.toFixed(3) : v.toExponential(2);
  const column = (rows, c) => rows.map((r) => r[c]);
  const hColumns = D.tasks.map((_, k) => column(F.h, k));
  const uColumns = D.robot.joints.map((_, j) => column(F.u, j));

  function drawPlots(g, W, H) {
    const i = state.i, t = F.t[i];
    const x = 14, w = W - 28, nTasks = D.tasks.length;
    const barsH = 18 * D.robot.joints.length + 30;
    const stripH = Math.max(40, (H - barsH - 30 - 26 * (nTasks + 1)) / (nTasks + 1.6));
    let y = 24;
    D.tasks.forEach((task, k) => {
      const v = F.h[i][k], d = F.delta[i][k];
      const title = `h ${task.name} (${task.unit}) = ${fmt(v)}` + (task.safety ? '  [safety]' : `   delta = ${fmt(d)}`);
      strip(g, x, y, w, stripH, title, [hColumns[k]], [taskColor(k)], t);
      y += stripH + 26;
    });
    strip(g, x, y, w, 1.6 * stripH, 'u (rad/s): joint velocity commands', uColumns, JOINT_COLORS, t);
    g.font = '10px system-ui, sans-serif';
    D.robot.joints.forEach((_, j) => { g.fillStyle = JOINT_COLORS[j % JOINT_COLORS.length]; g.fillText('u' + j, x + w - 28 * (D.robot.joints.length - j), y - 5); });
    y += 1.6 * stripH + 26;
    // Joint limits: a bar per joint from its lower to its upper limit, q marked, red near a limit.
    g.fillStyle = '#222'; g.font = 'bold 12px system-ui, sans-serif';
    g.fillText('q within the joint limits (lower ... upper)', x, y - 5);
    D.robot.joints.forEach((name, j) => {
      const lo = D.robot.lower[j], hi = D.robot.upper[j], q = F.q[i][j];
      const by = y + 18 * j, bx = x + 40, bw = w - 110;
      g.fillStyle = '#444'; g.font = '11px system-ui, sans-serif'; g.fillText('q' + j, x, by + 10);
      g.fillStyle = '#e6e8ec'; g.fillRect(bx, by, bw, 12);
      if (Number.isFinite(lo) && Number.isFinite(hi) && hi > lo) {
        const f = Math.min(Math.max((q - lo) / (hi - lo), 0), 1), near = Math.min(f, 1 - f) < 0.1;
        g.fillStyle = near ? '#e04040' : '#7aa6d8'; g.fillRect(bx, by, bw * f, 12);
        g.fillStyle = '#000'; g.fillRect(bx + bw * f - 1, by - 2, 2, 16);
      }
      g.fillStyle = '#444'; g.fillText(q.toFixed(3), bx + bw + 6, by + 10);
    });
  }

  // ---- Drawing and the page's report -----------------------------------------------------------
  function fit(canvas) {
    const dpr = window.devicePixelRatio || 1, w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
    }
    const g = canvas.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    return g;
  }

  function draw() {
    B = basis();
    const g = fit(view);
    drawScene(g);
    drawImageInsets(g);
    drawPlots(fit(plots), plots.clientWidth, plots.clientHeight);
    timeLabel.textContent = `t = ${F.t[state.i].toFixed(3)} s`;
    report();
  }

  /** Where a base-frame point is drawn, in page pixels (CSS px from the page's top left). */
  function project(p) {
    if (!B) B = basis();
    const s = toScreen(p), r = view.getBoundingClientRect();
    return [r.left + s.x + window.scrollX, r.top + s.y + window.scrollY];
  }

  function report() {
    const L = F.links[state.i], n = L.length;
    const tip = [L[n - 3], L[n - 2], L[n - 1]];
    document.getElementById('cbf-probe').textContent = JSON.stringify({
      t: F.t[state.i], frame: state.i, frames: N, tip, tip_px: project(tip),
      probe: state.probe, probe_px: state.probe ? project(state.probe) : null,
      viewport: [window.innerWidth, window.innerHeight], errors,
    });
  }

  // ---- Controls: slider with the events, play, pause, speed, mouse ---------------------------
  slider.max = String(N - 1);
  slider.addEventListener('input', () => { state.i = Number(slider.value); state.t = F.t[state.i]; draw(); });
  const marks = document.getElementById('marks');
  const T0 = F.t[0], T1 = Math.max(F.t[N - 1], T0 + 1e-9);
  const byTime = new Map(); // events at the same time share one mark
  for (const e of D.events) byTime.set(e.t, (byTime.has(e.t) ? byTime.get(e.t) + ', ' : '') + e.label);
  for (const [t, text] of byTime) {
    const m = document.createElement('div');
    m.className = 'mark';
    m.style.left = `calc(8px + (100% - 16px) * ${(t - T0) / (T1 - T0)})`;
    m.textContent = `${text} @ ${t} s`;
    marks.appendChild(m);
  }
  function setPlaying(on) {
    state.playing = on; state.wall = null;
    playButton.innerHTML = on ? '&#10074;&#10074; pause' : '&#9654; play';
    if (on) { if (state.i >= N - 1) seek(F.t[0]); requestAnimationFrame(tick); }
  }
  function tick(now) {
    if (!state.playing) return;
    if (state.wall !== null) {
      state.t += state.speed * (now - state.wall) / 1000;
      if (state.t >= F.t[N - 1]) { seek(F.t[N - 1]); setPlaying(false); return; }
      seek(state.t);
    }
    state.wall = now;
    requestAnimationFrame(tick);
  }
  playButton.addEventListener('click', () => setPlaying(!state.playing));
  document.getElementById('speed').addEventListener('change', (e) => { state.speed = Number(e.target.value); });
  window.addEventListener('keydown', (e) => { if (e.code === 'Space') { e.preventDefault(); setPlaying(!state.playing); } });

  let drag = null;
  view.addEventListener('contextmenu', (e) => e.preventDefault());
  view.addEventListener('mousedown', (e) => { drag = { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey }; });
  window.addEventListener('mouseup', () => { drag = null; });
  window.addEventListener('mousemove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const s = cam.dist / B.focal; // metres per pixel at the target
      cam.target = axpy(axpy(cam.target, -s * dx, B.right), s * dy, B.up);
    } else {
      cam.az -= 0.008 * dx;
      cam.el = Math.min(1.5, Math.max(-1.5, cam.el + 0.008 * dy));
    }
    draw();
  });
  view.addEventListener('wheel', (e) => { e.preventDefault(); cam.dist *= Math.exp(0.001 * e.deltaY); draw(); }, { passive: false });
  window.addEventListener('resize', draw);

  // ---- Start: the fragment's time (paused) or play from the start ------------------------------
  const legend = document.getElementById('legend');
  legend.innerHTML = `<div class="title"></div>`;
  legend.firstChild.textContent = D.title;
  // (The swatch of the tip is a shade off TIP_COLOR: the drawn tip stays the only pure magenta.)
  const rows = [['#5b6270', `arm (${D.robot.links.length} link frames)`], ['#f010f0', `tip ${D.robot.tip}`], ['#f0a030', 'tip path, last 3 s']]
    .concat(D.tasks.filter((t) => t.kind !== 'joint_limits').map((t) => [taskColor(D.tasks.indexOf(t)), `${t.name} (${t.kind})`]));
  for (const [color, text] of rows) {
    const r = document.createElement('div'); r.className = 'row';
    r.innerHTML = `<span class="sw" style="background:${color}"></span>`;
    r.appendChild(document.createTextNode(text));
    legend.appendChild(r);
  }

  const frag = new URLSearchParams(location.hash.slice(1));
  if (frag.has('probe')) state.probe = frag.get('probe').split(',').map(Number);
  window.cbfReplay = { project, seek, time: () => F.t[state.i], frame: () => state.i, play: () => setPlaying(true), pause: () => setPlaying(false), errors };
  if (frag.has('t')) seek(Number(frag.get('t')));
  else { seek(F.t[0]); setPlaying(true); }
})();
