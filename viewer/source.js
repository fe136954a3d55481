// armc view, source.js: the program's source beside the view — one element a line, the lines
// with a motion clickable (a click jumps to the line's first motion), the executing line
// highlighted — and which line executes at a time (the plan's moves).
"use strict";
(function (armc) {
  // The panel in element `el` for `data`; `jump(t, line)` is called for a click on a line.
  function makeSource(data, el, jump) {
    const firstMotion = new Map();
    for (const l of data.lines || []) if (!firstMotion.has(l.line)) firstMotion.set(l.line, l.t);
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
      el.appendChild(div);
      lineEls[n] = div;
    });
    // A click on a line with a motion: the cursor to its first motion.
    el.addEventListener("click", (e) => {
      const div = e.target.closest(".ln");
      const n = div ? Number(div.dataset.line) : 0;
      if (firstMotion.has(n)) jump(firstMotion.get(n), n);
    });
    // Dispatches a real click on line n (the test hook's clickLine), through the same handler.
    function click(n) {
      const line = lineEls[n];
      if (line) line.dispatchEvent(new MouseEvent("click", { bubbles: true }));
    }

    // The line of the last move started by time t (null before the first).
    const moves = ((data.plan && data.plan.moves) || []).slice().sort((a, b) => a.t - b.t);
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

    // Highlights line n as executing (scrolled into view), the one before no longer.
    let shown = null;
    function show(n) {
      if (n === shown) return;
      if (lineEls[shown]) lineEls[shown].classList.remove("now");
      if (lineEls[n]) {
        lineEls[n].classList.add("now");
        lineEls[n].scrollIntoView({ block: "nearest" });
      }
      shown = n;
    }

    return { click, lineAt, show };
  }

  armc.source = { makeSource };
})((window.armcModules = window.armcModules || {}));
