// armc view, hook.js: the test hook `window.armcView` (its members in viewer/README.md), what
// tests/e2e/view.rs and scripts drive the page through. Published with the data before anything is
// built (`ready` false), completed once the page stands.
"use strict";
(function (armc) {
  function publish(data) {
    const hook = { ready: false, data };
    window.armcView = hook;
    return hook;
  }

  // Its members over the page's scene (`view`), source panel and timeline.
  function complete(hook, view, source, timeline, duration) {
    const { worldPose } = armc.scene;
    const { twinArm, realArm } = view;
    Object.assign(hook, {
      duration,
      seek: timeline.seek,
      play: timeline.play,
      pause: timeline.pause,
      setSpeed: timeline.setSpeed,
      clickLine: (n) => {
        source.click(n);
        return timeline.time();
      },
      state: () => {
        const cur = timeline.current();
        return {
          t: timeline.time(),
          line: cur.line,
          links: twinArm.group.children.map((m) => m.name),
          parts: view.partMeshes.filter((p) => p.mesh.visible).map(({ mesh }) => worldPose(mesh)),
          planned_tcp_mm: cur.plannedTcp,
          twin_tcp_mm: cur.twinTcp,
          real_tcp_mm: cur.realTcp,
          real_links: realArm && realArm.group.visible ? realArm.group.children.length : 0,
          magnet: cur.magnet,
          playing: timeline.playing(),
          incidents: view.incidentMeshes.filter((m) => m.parent === view.scene).map(worldPose),
          pieces: twinArm.group.children.map(worldPose),
        };
      },
      // Poses the twin's arm at joints q (degrees) until the cursor moves; its pieces and TCP.
      poseArm: (q) => {
        const tcp_mm = view.poseArm(twinArm, q);
        view.requestRender();
        return { tcp_mm, pieces: twinArm.group.children.map(worldPose) };
      },
      project: view.project,
      fps: timeline.fps,
      // Resolves after the next frame is drawn (for screenshots).
      rendered: () => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(() => res(true)))),
    });
  }

  armc.hook = { publish, complete };
})((window.armcModules = window.armcModules || {}));
