// Start-up, after every other script has filled in window.AMR: the page's public test/ops
// API (window.amrDashboard: latency(), robots(), ready) and the first fetch, stream and frame.
'use strict';
(() => {
  const { S } = AMR;
  window.amrDashboard = { latency: AMR.latency, robots: () => (S.live && Array.isArray(S.live.robots) ? S.live.robots : []), ready: false };
  AMR.setupActions();
  AMR.setupInput();
  AMR.fetchSite();
  AMR.connectLive();
  AMR.requestDraw();
})();
