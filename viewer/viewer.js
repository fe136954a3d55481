// armc view: the page's program (viewer/README.md). Reads the run's data from #armc-data and
// builds the scene with the global THREE (viewer/vendor/three.bundle.js).
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("armc-data").textContent);
  window.armcView = { ready: true, data };
})();
