// armc view, scene.js: the 3D scene with the global THREE (viewer/vendor/three.bundle.js) — the
// cell, the parts and goals, the twin's arm (and a translucent real one for a trace) posed from
// joints, the paths, zones and incidents, the camera with its presets, and drawing on demand.
// World frame: z up, millimetres.
"use strict";
(function (armc) {
  const T = window.THREE;

  // Antialiasing costs a software renderer (no GPU: SwiftShader, llvmpipe) about a third of its
  // frames: off there unless asked for (`?aa=1`), on with a GPU unless `?aa=0`.
  function softwareGL() {
    const gl = document.createElement("canvas").getContext("webgl");
    const info = gl && gl.getExtension("WEBGL_debug_renderer_info");
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : "";
    return /swiftshader|llvmpipe|software/i.test(name);
  }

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
  function partGeom(p) {
    if (p.half_mm) return boxGeom(p.half_mm);
    const g = new T.CylinderGeometry(p.radius_mm, p.radius_mm, p.height_mm || 1, 20);
    g.rotateX(Math.PI / 2); // three's cylinders stand on y, the scene's on z
    return g;
  }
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
  // A mesh's pose in the world, for the test hook: {name, p_mm, q}.
  const worldPose = (m) => ({
    name: m.name,
    p_mm: [m.position.x, m.position.y, m.position.z],
    q: [m.quaternion.x, m.quaternion.y, m.quaternion.z, m.quaternion.w],
  });

  // The scene of `data`, drawn into element `view`; `query` the page's URL query.
  function makeScene(data, view, query) {
    const arm = armc.pose.armPoses(data.arm);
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

    // The cell: floor grid, table and fixtures, the parts, the goals as outlines.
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
      for (const piece of data.arm.pieces) {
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
    // Poses arm `a` at joints q (degrees); returns its TCP.
    function poseArm(a, q) {
      const links = arm.linkPoses(q);
      for (const { mesh, piece } of a.meshes) {
        const w = arm.poseOf(piece, links);
        place(mesh, w.p, w.q);
      }
      return arm.tcpOf(links);
    }
    const twinArm = buildArm(false);
    const realArm = data.real ? buildArm(true) : null;
    const showMagnet = (on) => {
      if (twinArm.magnet) twinArm.magnet.color.copy(on ? magnetOn : magnetOff);
    };

    // Paths: the plan's TCP coloured by speed (blue slow → red fast), zones, the twin's followed path.
    const plan = data.plan || { n: 0 };
    const maxSpeed = Math.max(1, ...(plan.speed_mm_s || [0]));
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
    const incidentMat = new T.MeshBasicMaterial({ color: 0xe00000, transparent: true, opacity: 0.7 });
    const incidentMeshes = [];
    for (const inc of data.incidents || []) {
      if (!inc.p) continue;
      const s = new T.Mesh(new T.SphereGeometry(9, 14, 10), incidentMat);
      s.name = "incident " + inc.kind;
      place(s, inc.p);
      scene.add(s);
      incidentMeshes.push(s);
    }

    // Drawing: on demand, or every frame while `beforeFrame(now)` (set by the timeline) says so.
    const drawn = { beforeFrame: null };
    let pending = false;
    function requestRender() {
      if (!pending) {
        pending = true;
        requestAnimationFrame(frame);
      }
    }
    function frame(now) {
      pending = false;
      const again = drawn.beforeFrame ? drawn.beforeFrame(now) : false;
      renderer.render(scene, camera);
      if (again) requestRender();
    }

    // The camera: orbit, pan, zoom; presets (z up), also on the header's buttons.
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
    for (const b of document.querySelectorAll("[data-view]")) b.addEventListener("click", () => preset(b.dataset.view));
    function resize() {
      const w = Math.max(view.clientWidth, 1);
      const h = Math.max(view.clientHeight, 1);
      renderer.setSize(w, h);
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
      requestRender();
    }
    window.addEventListener("resize", resize);
    // A world point's position on the page, CSS pixels [x, y].
    function project(p) {
      camera.updateMatrixWorld();
      const v = new T.Vector3(p[0], p[1], p[2]).project(camera);
      const r = renderer.domElement.getBoundingClientRect();
      return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
    }

    return Object.assign(drawn, {
      scene,
      arm,
      twinArm,
      realArm,
      partMeshes,
      incidentMeshes,
      ghost,
      maxSpeed,
      place,
      poseArm,
      showMagnet,
      requestRender,
      preset,
      resize,
      project,
    });
  }

  armc.scene = { makeScene, worldPose };
})((window.armcModules = window.armcModules || {}));
