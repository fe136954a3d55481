// armc view: the page's program (viewer/README.md). Reads the run's data (#armc-data, the
// "armc-view 1" format written by `armc view`) and builds the scene with the global THREE
// (viewer/vendor/three.bundle.js). World frame: z up, millimetres, degrees, seconds.
// Renders only when something changed or while playing (weak laptops, software GL).
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("armc-data").textContent);
  const T = window.THREE;
  const hook = { ready: false, data };
  window.armcView = hook;
  const $ = (id) => document.getElementById(id);

  // ---- Poses {p: [x, y, z] mm, q: [x, y, z, w]}: the same math as cell::arm (parry's Pose).
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  function qmul(a, b) {
    return [
      a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
      a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
      a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
      a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
    ];
  }
  function qrot(q, v) {
    const u = [q[0], q[1], q[2]];
    const t = cross(u, v).map((x) => 2 * x);
    return add(add(v, t.map((x) => q[3] * x)), cross(u, t));
  }
  const I = [0, 0, 0, 1];
  const pose = (p, q) => ({ p, q: q || I });
  const mul = (A, B) => ({ p: add(qrot(A.q, B.p), A.p), q: qmul(A.q, B.q) });
  const apply = (A, v) => add(qrot(A.q, v), A.p);
  const rotZ = (a) => [0, 0, Math.sin(a / 2), Math.cos(a / 2)];
  const aboutMinusY = (a) => [0, Math.sin(-a / 2), 0, Math.cos(-a / 2)];
  const rad = (d) => (d * Math.PI) / 180;

  const arm = data.arm;
  const [d1, d2, d3] = arm.d_mm;
  // ArmShapes::link_poses: turntable, upper arm, forearm and tool frames at joints q (degrees).
  function linkPoses(q) {
    const j1 = rad(q[0]);
    const j2 = rad(q[1]);
    const phi = rad(q[1] + q[2]);
    const base = pose([0, 0, 0], rotZ(j1));
    const elbow = [d2 * Math.cos(j2), 0, d1 + d2 * Math.sin(j2)];
    const wrist = add(elbow, [d3 * Math.cos(phi), 0, d3 * Math.sin(phi)]);
    return [
      base,
      mul(base, pose([0, 0, d1], aboutMinusY(j2 - Math.PI / 2))),
      mul(base, pose(elbow, aboutMinusY(phi))),
      mul(base, pose(wrist)),
    ];
  }
  // The link a piece moves with: an index into linkPoses (the magnet rides on the tool).
  const frameOf = (piece) => Math.min(piece.link, 3);
  // ArmShapes::pose_of.
  function poseOf(piece, links) {
    const link = links[frameOf(piece)];
    const local = pose(piece.local.p, piece.local.q);
    const level = pose(link.p, links[0].q);
    const m = piece.motion;
    if (m === "level") return mul(level, local);
    if (m && m.parallel) {
      const at = apply(level, m.parallel);
      return mul(mul(pose(at, link.q), pose(m.parallel.map((x) => -x))), local);
    }
    return mul(link, local);
  }
  const tcpOf = (links) => apply(links[3], arm.tcp_local_mm);

  // ---- Tracks: samples every dt_s from t0_s (0 unless given), read at any time (linear between
  // samples); a track that starts later (a real trace) has nothing before its start.
  function at(track, t) {
    const n = track ? track.n : 0;
    if (!n) return null;
    const t0 = track.t0_s || 0;
    if (t0 > 0 && t < t0 - 1e-9) return null;
    const x = Math.max(0, (t - t0) / track.dt_s);
    const i = Math.min(Math.floor(x), n - 1);
    return { i, j: Math.min(i + 1, n - 1), f: i + 1 < n ? Math.min(x - i, 1) : 0 };
  }
  function lerp(arr, w, s) {
    const out = new Array(w);
    for (let k = 0; k < w; k++) out[k] = arr[s.i * w + k] * (1 - s.f) + arr[s.j * w + k] * s.f;
    return out;
  }
  function slerpish(arr, s) {
    const a = arr.slice(s.i * 4, s.i * 4 + 4);
    const b = arr.slice(s.j * 4, s.j * 4 + 4);
    const sign = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0 ? -1 : 1;
    const q = a.map((x, k) => x * (1 - s.f) + sign * b[k] * s.f);
    const len = Math.hypot(q[0], q[1], q[2], q[3]) || 1;
    return q.map((x) => x / len);
  }

  // ---- The scene.
  const query = new URLSearchParams(location.search);
  const view = $("view");
  // Antialiasing costs a software renderer (no GPU: SwiftShader, llvmpipe) about a third of its
  // frames: off there unless asked for (`?aa=1`), on with a GPU unless `?aa=0`.
  function softwareGL() {
    const gl = document.createElement("canvas").getContext("webgl");
    const info = gl && gl.getExtension("WEBGL_debug_renderer_info");
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : "";
    return /swiftshader|llvmpipe|software/i.test(name);
  }
  const aa = query.has("aa") ? query.get("aa") !== "0" : !softwareGL();
  const renderer = new T.WebGLRenderer({ antialias: aa });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  view.appendChild(renderer.domElement);
  const scene = new T.Scene();
  scene.background = new T.Color(0xeef0f3);
  const camera = new T.PerspectiveCamera(40, 1, 5, 20000);
  camera.up.set(0, 0, 1);
  const sky = new T.HemisphereLight(0xffffff, 0x9aa0a8, 2.2);
  sky.position.set(0, 0, 1);
  scene.add(sky);
  const sun = new T.DirectionalLight(0xffffff, 1.6);
  sun.position.set(400, -600, 1000);
  scene.add(sun);

  const lambert = (color, extra) => new T.MeshLambertMaterial(Object.assign({ color }, extra || {}));
  const boxGeom = (h) => new T.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]);
  function place(obj, p, q) {
    obj.position.set(p[0], p[1], p[2]);
    if (q) obj.quaternion.set(q[0], q[1], q[2], q[3]);
  }
  function withEdges(mesh, color) {
    const lines = new T.LineSegments(new T.EdgesGeometry(mesh.geometry), new T.LineBasicMaterial({ color }));
    mesh.add(lines);
    return mesh;
  }

  const cell = data.cell || { solids: [], parts: [], goals: [] };
  const floor = cell.floor_mm || 0;
  const grid = new T.GridHelper(1200, 24, 0xb8bec6, 0xd4d8de);
  grid.rotation.x = Math.PI / 2;
  grid.position.z = floor - 0.5;
  scene.add(grid);
  for (const s of cell.solids || []) {
    const color = s.kind === "table" ? 0xd9cbb0 : 0x8d99ae;
    const m = withEdges(new T.Mesh(boxGeom(s.half_mm), lambert(color)), 0x5c6470);
    m.name = s.name;
    place(m, s.p, s.q);
    scene.add(m);
  }
  function partGeom(p) {
    if (p.half_mm) return boxGeom(p.half_mm);
    const g = new T.CylinderGeometry(p.radius_mm, p.radius_mm, p.height_mm || 1, 20);
    g.rotateX(Math.PI / 2); // three's cylinders stand on y, the scene's on z
    return g;
  }
  const twin = data.twin || { n: 0 };
  const twinParts = new Map((twin.parts || []).map((p) => [p.name, p]));
  const partMeshes = [];
  for (const p of cell.parts || []) {
    const m = withEdges(new T.Mesh(partGeom(p), lambert(0x4f6d8f)), 0x22364d);
    m.name = p.name;
    scene.add(m);
    partMeshes.push({ mesh: m, track: twinParts.get(p.name), part: p });
  }
  const partsByName = new Map((cell.parts || []).map((p) => [p.name, p]));
  for (const g of cell.goals || []) {
    const part = partsByName.get(g.part);
    const geom = part ? partGeom(part) : new T.SphereGeometry(g.tolerance_mm || 5, 12, 8);
    const outline = new T.LineSegments(new T.EdgesGeometry(geom), new T.LineBasicMaterial({ color: 0x2a9d4b }));
    outline.name = "goal " + (g.name || g.part);
    place(outline, g.p);
    scene.add(outline);
  }

  // The arm: one mesh per piece; a second translucent arm for a real trace.
  const linkColors = [0xf2a541, 0xe07a2f, 0xe07a2f, 0x6c757d, 0x555555];
  const magnetOff = new T.Color(0x555555);
  const magnetOn = new T.Color(0xd62828);
  function buildArm(translucent) {
    const group = new T.Group();
    const meshes = [];
    const shared = new Map();
    for (const piece of arm.pieces) {
      const isMagnet = piece.name === "magnet" || piece.link === 4;
      const key = isMagnet ? "magnet" : piece.link;
      if (!shared.has(key)) {
        const opts = translucent ? { transparent: true, opacity: 0.3, depthWrite: false } : {};
        shared.set(key, lambert(translucent ? 0x3a86ff : linkColors[Math.min(piece.link, 4)], opts));
      }
      const m = new T.Mesh(boxGeom(piece.half_mm), shared.get(key));
      if (!translucent) withEdges(m, 0x3b2a1a);
      m.name = piece.name;
      group.add(m);
      meshes.push({ mesh: m, piece });
    }
    scene.add(group);
    return { group, meshes, magnet: shared.get("magnet") };
  }
  function poseArm(a, q) {
    const links = linkPoses(q);
    for (const { mesh, piece } of a.meshes) {
      const w = poseOf(piece, links);
      place(mesh, w.p, w.q);
    }
    return tcpOf(links);
  }
  const twinArm = buildArm(false);
  const realArm = data.real ? buildArm(true) : null;

  // Paths: the plan's TCP coloured by speed (blue slow → red fast), zones, the twin's followed path.
  const plan = data.plan || { n: 0 };
  const maxSpeed = Math.max(1, ...(plan.speed_mm_s || [0]));
  // The samples a path is drawn through: a point is left out where the line from the last one
  // kept to the next passes within 0.2 mm of every point between. A software renderer pays per
  // line segment: a ten-minute run's 18,000 samples a path cost it a third of its frames.
  function keptSamples(tcp) {
    const n = tcp.length / 3;
    const kept = n ? [0] : [];
    const off = (a, b, k) => {
      const d = [0, 1, 2].map((c) => tcp[3 * b + c] - tcp[3 * a + c]);
      const v = [0, 1, 2].map((c) => tcp[3 * k + c] - tcp[3 * a + c]);
      const dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      const f = dd > 0 ? Math.min(Math.max((v[0] * d[0] + v[1] * d[1] + v[2] * d[2]) / dd, 0), 1) : 0;
      return Math.hypot(v[0] - f * d[0], v[1] - f * d[1], v[2] - f * d[2]);
    };
    let a = 0;
    for (let e = 2; e < n; e++) {
      let fits = e - a <= 256;
      for (let k = a + 1; fits && k < e; k++) fits = off(a, e, k) <= 0.2;
      if (!fits) {
        a = e - 1;
        kept.push(a);
      }
    }
    if (n > 1) kept.push(n - 1);
    return kept;
  }
  function pathLine(tcp, colors, color) {
    const kept = keptSamples(tcp);
    const pick = (arr) => kept.flatMap((i) => [arr[3 * i], arr[3 * i + 1], arr[3 * i + 2]]);
    const g = new T.BufferGeometry();
    g.setAttribute("position", new T.Float32BufferAttribute(pick(tcp), 3));
    if (colors) g.setAttribute("color", new T.Float32BufferAttribute(pick(colors), 3));
    const line = new T.Line(g, new T.LineBasicMaterial(colors ? { vertexColors: true } : { color }));
    scene.add(line);
    return line;
  }
  if (plan.n) {
    const c = new T.Color();
    const colors = [];
    for (let i = 0; i < plan.n; i++) {
      c.setHSL(0.66 * (1 - Math.min(plan.speed_mm_s[i] / maxSpeed, 1)), 0.9, 0.45);
      colors.push(c.r, c.g, c.b);
    }
    pathLine(plan.tcp_mm, colors).name = "planned path";
  }
  if (twin.n) pathLine(twin.tcp_mm, null, 0x222222).name = "twin path";
  const zoneMat = new T.MeshBasicMaterial({ color: 0xff9f1c, wireframe: true, transparent: true, opacity: 0.5 });
  for (const z of plan.zones || []) {
    const s = new T.Mesh(new T.SphereGeometry(Math.max(z.r_mm, 0.5), 10, 6), zoneMat);
    place(s, z.p);
    scene.add(s);
  }
  const ghost = new T.Mesh(new T.SphereGeometry(4, 12, 8), new T.MeshBasicMaterial({ color: 0x1d4ed8 }));
  ghost.name = "planned TCP";
  scene.add(ghost);
  const incidents = data.incidents || [];
  const incidentMat = new T.MeshBasicMaterial({ color: 0xe00000, transparent: true, opacity: 0.7 });
  const incidentMeshes = [];
  for (const inc of incidents) {
    if (!inc.p) continue;
    const s = new T.Mesh(new T.SphereGeometry(9, 14, 10), incidentMat);
    s.name = "incident " + inc.kind;
    place(s, inc.p);
    scene.add(s);
    incidentMeshes.push(s);
  }

  // ---- Camera: orbit, pan, zoom; presets (z up).
  const controls = new T.OrbitControls(camera, renderer.domElement);
  const tbl = (cell.solids || []).find((s) => s.kind === "table");
  const centre = tbl ? [tbl.p[0] - 40, tbl.p[1], floor + 110] : [110, 0, floor + 110];
  const presets = {
    home: [600, -820, 430],
    top: [0, -1, 1200],
    side: [0, -1100, 100],
    front: [1100, 0, 100],
  };
  function preset(name) {
    const o = presets[name] || presets.home;
    controls.target.set(centre[0], centre[1], centre[2]);
    camera.position.set(centre[0] + o[0], centre[1] + o[1], centre[2] + o[2]);
    controls.update();
    requestRender();
  }
  controls.addEventListener("change", () => requestRender());

  // ---- The source, the timeline, the readout.
  const duration = Math.max(data.duration_s || 0, 0);
  const firstMotion = new Map();
  for (const l of data.lines || []) if (!firstMotion.has(l.line)) firstMotion.set(l.line, l.t);
  const source = $("source");
  const lineEls = [];
  (data.source || "").split("\n").forEach((text, k) => {
    const n = k + 1;
    const div = document.createElement("div");
    div.className = "ln" + (firstMotion.has(n) ? " motion" : "");
    div.dataset.line = n;
    const no = document.createElement("span");
    no.className = "no";
    no.textContent = n;
    div.append(no, document.createTextNode(text || " "));
    source.appendChild(div);
    lineEls[n] = div;
  });
  // A click on a line with a motion: the cursor to its first motion (the hook's clickLine too).
  function onLine(n) {
    if (!firstMotion.has(n)) return false;
    update(firstMotion.get(n), n);
    return true;
  }
  source.addEventListener("click", (e) => {
    const div = e.target.closest(".ln");
    if (div) onLine(Number(div.dataset.line));
  });
  const moves = (plan.moves || []).slice().sort((a, b) => a.t - b.t);
  function lineAt(t) {
    let lo = 0;
    let hi = moves.length - 1;
    let found = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (moves[mid].t <= t + 1e-9) {
        found = mid;
        lo = mid + 1;
      } else hi = mid - 1;
    }
    return found < 0 ? null : moves[found].line;
  }

  const slider = $("scrub");
  slider.max = duration;
  slider.addEventListener("input", () => seek(Number(slider.value)));
  const markers = $("markers");
  for (const inc of incidents) {
    const mk = document.createElement("div");
    mk.className = "marker " + inc.kind;
    mk.style.left = (duration > 0 ? (100 * inc.t) / duration : 0) + "%";
    mk.title = `${inc.t.toFixed(2)} s ${inc.kind}: ${inc.message || ""}`;
    mk.addEventListener("click", () => seek(inc.t));
    markers.appendChild(mk);
  }
  const playBtn = $("play");
  playBtn.addEventListener("click", () => (playing ? pause() : play()));
  const speedSel = $("speed");
  speedSel.addEventListener("change", () => setSpeed(Number(speedSel.value)));
  for (const b of document.querySelectorAll("[data-view]")) b.addEventListener("click", () => preset(b.dataset.view));
  document.addEventListener("keydown", (e) => {
    if (e.key === " " && e.target === document.body) {
      e.preventDefault();
      playing ? pause() : play();
    }
  });
  $("title").textContent = `${data.title || "armc"} — ${duration.toFixed(2)} s` +
    (data.exit_status ? ` (exit ${data.exit_status})` : "");

  const fmt = (v, d) => v.map((x) => x.toFixed(d)).join(", ");
  const readout = $("readout");
  function showReadout(s) {
    const rows = [`<b>t</b> ${s.t.toFixed(2)} s${s.line ? ` · line ${s.line}` : ""}`];
    if (s.plannedQ) rows.push(`<b>planned</b> j ${fmt(s.plannedQ, 2)}°`);
    if (s.twinQ) rows.push(`<b>twin</b> j ${fmt(s.twinQ, 2)}°`);
    if (s.twinTcp) rows.push(`<b>TCP</b> ${fmt(s.twinTcp, 1)} mm`);
    if (s.speed != null) rows.push(`<b>speed</b> ${s.speed.toFixed(1)} mm/s (path: blue slow → red ${maxSpeed.toFixed(0)})`);
    if (s.plannedTcp && s.twinTcp) {
      const dq = s.plannedQ && s.twinQ ? ` (j ${fmt(sub(s.plannedQ, s.twinQ), 2)}°)` : "";
      rows.push(`<b>tracking error</b> ${dist(s.plannedTcp, s.twinTcp).toFixed(2)} mm${dq}`);
    }
    if (s.realTcp) rows.push(`<b>real</b> j ${fmt(s.realQ, 2)}°, gap ${fmt(s.gap, 2)}°`);
    rows.push(`<b>magnet</b> ${s.magnet ? "on" : "off"}`);
    readout.innerHTML = rows.join("<br>");
  }

  // ---- The cursor: everything posed for time t.
  let t = 0;
  let playing = false;
  let speed = 1;
  let cur = null;
  let shownLine = null;
  let textAt = -1e9;
  const timeEl = $("time");
  // `line`: the line to show as executing (a clicked one: another move may start at the same time).
  function update(time, line) {
    t = Math.min(Math.max(Number(time) || 0, 0), duration);
    const s = { t, line: line || lineAt(t), plannedTcp: null, twinTcp: null, realTcp: null, magnet: false, speed: null };
    const ps = at(plan, t);
    if (ps) {
      s.plannedQ = lerp(plan.joints_deg, 3, ps);
      s.plannedTcp = tcpOf(linkPoses(s.plannedQ));
      s.speed = lerp(plan.speed_mm_s, 1, ps)[0];
      place(ghost, s.plannedTcp);
    }
    const ts = at(twin, t);
    const qTwin = ts ? lerp(twin.joints_deg, 3, ts) : s.plannedQ || [0, 90, -90];
    s.twinQ = ts ? qTwin : null;
    const tcp = poseArm(twinArm, qTwin);
    if (ts) s.twinTcp = tcp;
    s.magnet = ts ? twin.magnet[ts.i] === 1 : ps ? plan.magnet[ps.i] === 1 : false;
    if (twinArm.magnet) twinArm.magnet.color.copy(s.magnet ? magnetOn : magnetOff);
    for (const { mesh, track, part } of partMeshes) {
      const k = track && track.p.length && ts ? ts : null;
      if (k) place(mesh, lerp(track.p, 3, k), slerpish(track.q, k));
      else if (part.p) place(mesh, part.p, I); // no twin: where the scene puts it
      mesh.visible = !!k || !!part.p;
    }
    const rs = realArm ? at(data.real, t) : null;
    if (rs) {
      s.realQ = lerp(data.real.joints_deg, 3, rs);
      s.realTcp = poseArm(realArm, s.realQ);
      s.gap = lerp(data.real.gap_deg, 3, rs);
    }
    if (realArm) realArm.group.visible = !!rs;
    if (s.line !== shownLine) {
      if (lineEls[shownLine]) lineEls[shownLine].classList.remove("now");
      if (lineEls[s.line]) {
        lineEls[s.line].classList.add("now");
        lineEls[s.line].scrollIntoView({ block: "nearest" });
      }
      shownLine = s.line;
    }
    cur = s;
    // The text at most 10 times a second while playing: no one reads it faster.
    const now = performance.now();
    if (!playing || now - textAt > 100) {
      textAt = now;
      slider.value = t;
      timeEl.textContent = `${t.toFixed(2)} / ${duration.toFixed(2)} s`;
      showReadout(s);
    }
    requestRender();
  }
  function seek(time) {
    update(time);
    return t;
  }

  // ---- Rendering: on demand, or every frame while playing; fps measured over played frames.
  let pending = false;
  let last = null;
  let frames = [];
  function requestRender() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(frame);
    }
  }
  function frame(now) {
    pending = false;
    if (playing) {
      if (last != null) update(t + ((now - last) / 1000) * speed);
      last = now;
      frames.push(now);
      if (frames.length > 240) frames.shift();
      if (t >= duration) pause();
    }
    renderer.render(scene, camera);
    if (playing) requestRender();
  }
  function play() {
    if (t >= duration) update(0);
    playing = true;
    last = null;
    frames = [];
    playBtn.textContent = "❚❚";
    requestRender();
  }
  function pause() {
    playing = false;
    textAt = -1e9;
    if (cur) update(t, cur.line);
    playBtn.textContent = "▶";
  }
  function setSpeed(x) {
    speed = Math.min(Math.max(Number(x) || 1, 0.25), 4);
    speedSel.value = String(speed);
    return speed;
  }
  function resize() {
    const w = Math.max(view.clientWidth, 1);
    const h = Math.max(view.clientHeight, 1);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    requestRender();
  }
  window.addEventListener("resize", resize);

  // ---- The test hook (viewer/README.md).
  const worldPose = (m) => ({
    name: m.name,
    p_mm: [m.position.x, m.position.y, m.position.z],
    q: [m.quaternion.x, m.quaternion.y, m.quaternion.z, m.quaternion.w],
  });
  Object.assign(hook, {
    duration,
    seek,
    play,
    pause,
    setSpeed,
    clickLine: (n) => {
      const el = lineEls[n];
      if (el) el.dispatchEvent(new MouseEvent("click", { bubbles: true }));
      return t;
    },
    state: () => ({
      t,
      line: cur.line,
      links: twinArm.group.children.map((m) => m.name),
      parts: partMeshes.filter((p) => p.mesh.visible).map(({ mesh }) => worldPose(mesh)),
      planned_tcp_mm: cur.plannedTcp,
      twin_tcp_mm: cur.twinTcp,
      real_tcp_mm: cur.realTcp,
      real_links: realArm && realArm.group.visible ? realArm.group.children.length : 0,
      magnet: cur.magnet,
      playing,
      incidents: incidentMeshes.filter((m) => m.parent === scene).map(worldPose),
      pieces: twinArm.group.children.map(worldPose),
    }),
    // Poses the twin's arm at joints q (degrees) until the cursor moves; its pieces and TCP.
    poseArm: (q) => {
      const tcp_mm = poseArm(twinArm, q);
      requestRender();
      return { tcp_mm, pieces: twinArm.group.children.map(worldPose) };
    },
    project: (p) => {
      camera.updateMatrixWorld();
      const v = new T.Vector3(p[0], p[1], p[2]).project(camera);
      const r = renderer.domElement.getBoundingClientRect();
      return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
    },
    fps: () => (frames.length < 2 ? 0 : ((frames.length - 1) * 1000) / (frames[frames.length - 1] - frames[0])),
    // Resolves after the next frame is drawn (for screenshots).
    rendered: () => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(() => res(true)))),
  });

  resize();
  preset(query.get("view") || "home");
  update(Number(query.get("t")) || 0);
  if (query.has("speed")) setSpeed(Number(query.get("speed")));
  if (query.has("play")) play();
  hook.ready = true;
})();
