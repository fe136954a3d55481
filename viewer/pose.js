// armc view, pose.js: poses {p: [x, y, z] mm, q: [x, y, z, w]} and the arm posed from its joints,
// the same math as cell::arm (parry's Pose; tests/e2e/view.rs compares the two). No DOM, no THREE.
"use strict";
(function (armc) {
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

  // The arm of the data (`data.arm`): its links' frames, its pieces' poses and its TCP.
  function armPoses(arm) {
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
    return { linkPoses, poseOf, tcpOf };
  }

  armc.pose = { I, sub, dist, armPoses };
})((window.armcModules = window.armcModules || {}));
