// armc view, readout.js: the text over the view (time, executing line, planned and twin joints,
// TCP, speed, tracking error, the real arm's gap, magnet), the title and the time beside the
// timeline.
"use strict";
(function (armc) {
  const fmt = (v, d) => v.map((x) => x.toFixed(d)).join(", ");

  // `maxSpeed`: the plan's top TCP speed, the red end of the path's colours.
  function makeReadout(data, duration, maxSpeed) {
    const { sub, dist } = armc.pose;
    const el = document.getElementById("readout");
    const timeEl = document.getElementById("time");
    document.getElementById("title").textContent =
      `${data.title || "armc"} — ${duration.toFixed(2)} s` + (data.exit_status ? ` (exit ${data.exit_status})` : "");
    // What the cursor shows (the timeline's state at its time).
    function show(s) {
      timeEl.textContent = `${s.t.toFixed(2)} / ${duration.toFixed(2)} s`;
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
      el.innerHTML = rows.join("<br>");
    }
    return { show };
  }

  armc.readout = { makeReadout };
})((window.armcModules = window.armcModules || {}));
