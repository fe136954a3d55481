// armc view, timeline.js: the cursor — everything posed for a time t (the plan's TCP, the twin's
// arm, parts and magnet, the real arm, the executing line, the readout) — and the controls that
// move it: the slider, the incidents' markers, play/pause (button or space), the speed.
// Playback advances t by the frames' own clock, times the speed.
"use strict";
(function (armc) {
  const { at, lerp, slerpish } = armc.tracks;

  // The timeline over `view` (the scene), `source` and `readout` for `data`.
  function makeTimeline(data, duration, view, source, readout) {
    const plan = data.plan || { n: 0 };
    const twin = data.twin || { n: 0 };
    const { arm, twinArm, realArm, place } = view;
    const slider = document.getElementById("scrub");
    const playBtn = document.getElementById("play");
    const speedSel = document.getElementById("speed");

    let t = 0;
    let playing = false;
    let speed = 1;
    let cur = null;
    let textAt = -1e9;
    // `line`: the line to show as executing (a clicked one: another move may start at the same time).
    function update(time, line) {
      t = Math.min(Math.max(Number(time) || 0, 0), duration);
      const s = { t, line: line || source.lineAt(t), plannedTcp: null, twinTcp: null, realTcp: null, magnet: false, speed: null };
      const ps = at(plan, t);
      if (ps) {
        s.plannedQ = lerp(plan.joints_deg, 3, ps);
        s.plannedTcp = arm.tcpOf(arm.linkPoses(s.plannedQ));
        s.speed = lerp(plan.speed_mm_s, 1, ps)[0];
        place(view.ghost, s.plannedTcp);
      }
      const ts = at(twin, t);
      const qTwin = ts ? lerp(twin.joints_deg, 3, ts) : s.plannedQ || [0, 90, -90];
      s.twinQ = ts ? qTwin : null;
      const tcp = view.poseArm(twinArm, qTwin);
      if (ts) s.twinTcp = tcp;
      s.magnet = ts ? twin.magnet[ts.i] === 1 : ps ? plan.magnet[ps.i] === 1 : false;
      view.showMagnet(s.magnet);
      for (const { mesh, track, part } of view.partMeshes) {
        const k = track && track.p.length && ts ? ts : null;
        if (k) place(mesh, lerp(track.p, 3, k), slerpish(track.q, k));
        else if (part.p) place(mesh, part.p, armc.pose.I); // no twin: where the scene puts it
        mesh.visible = !!k || !!part.p;
      }
      const rs = realArm ? at(data.real, t) : null;
      if (rs) {
        s.realQ = lerp(data.real.joints_deg, 3, rs);
        s.realTcp = view.poseArm(realArm, s.realQ);
        s.gap = lerp(data.real.gap_deg, 3, rs);
      }
      if (realArm) realArm.group.visible = !!rs;
      source.show(s.line);
      cur = s;
      // The text at most 10 times a second while playing: no one reads it faster.
      const now = performance.now();
      if (!playing || now - textAt > 100) {
        textAt = now;
        slider.value = t;
        readout.show(s);
      }
      view.requestRender();
    }
    function seek(time) {
      update(time);
      return t;
    }

    // Playing: each frame moves the cursor on; fps measured over the frames played.
    let last = null;
    let frames = [];
    view.beforeFrame = (now) => {
      if (playing) {
        if (last != null) update(t + ((now - last) / 1000) * speed);
        last = now;
        frames.push(now);
        if (frames.length > 240) frames.shift();
        if (t >= duration) pause();
      }
      return playing;
    };
    function play() {
      if (t >= duration) update(0);
      playing = true;
      last = null;
      frames = [];
      playBtn.textContent = "❚❚";
      view.requestRender();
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
    const fps = () => (frames.length < 2 ? 0 : ((frames.length - 1) * 1000) / (frames[frames.length - 1] - frames[0]));

    slider.max = duration;
    slider.addEventListener("input", () => seek(Number(slider.value)));
    const markers = document.getElementById("markers");
    for (const inc of data.incidents || []) {
      const mk = document.createElement("div");
      mk.className = "marker " + inc.kind;
      mk.style.left = (duration > 0 ? (100 * inc.t) / duration : 0) + "%";
      mk.title = `${inc.t.toFixed(2)} s ${inc.kind}: ${inc.message || ""}`;
      mk.addEventListener("click", () => seek(inc.t));
      markers.appendChild(mk);
    }
    playBtn.addEventListener("click", () => (playing ? pause() : play()));
    speedSel.addEventListener("change", () => setSpeed(Number(speedSel.value)));
    document.addEventListener("keydown", (e) => {
      if (e.key === " " && e.target === document.body) {
        e.preventDefault();
        playing ? pause() : play();
      }
    });

    return {
      update,
      seek,
      play,
      pause,
      setSpeed,
      fps,
      time: () => t,
      playing: () => playing,
      current: () => cur,
    };
  }

  armc.timeline = { makeTimeline };
})((window.armcModules = window.armcModules || {}));
