// armc view, tracks.js: a track's samples (every dt_s from t0_s, 0 unless given) read at any
// time, linearly between samples; a track that starts later (a real trace) has nothing before
// its start. No DOM, no THREE.
"use strict";
(function (armc) {
  // Where time t falls: samples i and j and the weight f of j, or null (no samples, or before).
  function at(track, t) {
    const n = track ? track.n : 0;
    if (!n) return null;
    const t0 = track.t0_s || 0;
    if (t0 > 0 && t < t0 - 1e-9) return null;
    const x = Math.max(0, (t - t0) / track.dt_s);
    const i = Math.min(Math.floor(x), n - 1);
    return { i, j: Math.min(i + 1, n - 1), f: i + 1 < n ? Math.min(x - i, 1) : 0 };
  }
  // The w values of a flat series (w per sample) at s.
  function lerp(arr, w, s) {
    const out = new Array(w);
    for (let k = 0; k < w; k++) out[k] = arr[s.i * w + k] * (1 - s.f) + arr[s.j * w + k] * s.f;
    return out;
  }
  // A quaternion of a flat series at s: blended the short way round, normalised.
  function slerpish(arr, s) {
    const a = arr.slice(s.i * 4, s.i * 4 + 4);
    const b = arr.slice(s.j * 4, s.j * 4 + 4);
    const sign = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0 ? -1 : 1;
    const q = a.map((x, k) => x * (1 - s.f) + sign * b[k] * s.f);
    const len = Math.hypot(q[0], q[1], q[2], q[3]) || 1;
    return q.map((x) => x / len);
  }

  armc.tracks = { at, lerp, slerpish };
})((window.armcModules = window.armcModules || {}));
