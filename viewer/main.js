// armc view, main.js: the page's start, the last of the viewer's scripts. Reads the run's data
// (#armc-data, the "armc-view 1" format written by `armc view`), publishes the test hook, builds
// the scene, the source panel, the readout and the timeline, and poses the cursor where the URL
// query says (`?t=`, `?view=`, `?speed=`, `?play`). Renders only when something changed or while
// playing (weak laptops, software GL).
"use strict";
(function (armc) {
  const $ = (id) => document.getElementById(id);
  const data = JSON.parse($("armc-data").textContent);
  const hook = armc.hook.publish(data);
  const query = new URLSearchParams(location.search);
  const duration = Math.max(data.duration_s || 0, 0);

  const view = armc.scene.makeScene(data, $("view"), query);
  let timeline = null;
  const source = armc.source.makeSource(data, $("source"), (t, line) => timeline.update(t, line));
  const readout = armc.readout.makeReadout(data, duration, view.maxSpeed);
  timeline = armc.timeline.makeTimeline(data, duration, view, source, readout);
  armc.hook.complete(hook, view, source, timeline, duration);

  view.resize();
  view.preset(query.get("view") || "home");
  timeline.update(Number(query.get("t")) || 0);
  if (query.has("speed")) timeline.setSpeed(Number(query.get("speed")));
  if (query.has("play")) timeline.play();
  hook.ready = true;
})((window.armcModules = window.armcModules || {}));
