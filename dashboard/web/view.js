// View transform (world <-> canvas pixels), fitting the site to the window, and the canvas
// input that moves the view: wheel zoom, drag pan, double-click / Fit, resize. A left drag
// in goal mode is handed to AMR.sendGoal (actions.js) when it ends.
'use strict';
(() => {
  const { S, $ } = AMR;
  const canvas = $('map');

  // ---------- view transform (world: x right, y up; screen: y down) ----------
  const w2s = (x, y) => [S.view.tx + x * S.view.s, S.view.ty - y * S.view.s];
  const s2w = (px, py) => [(px - S.view.tx) / S.view.s, (S.view.ty - py) / S.view.s];

  function worldBounds() {
    const m = S.site && S.site.map;
    if (m) return [m.origin[0], m.origin[1], m.origin[0] + m.width * m.resolution_m, m.origin[1] + m.height * m.resolution_m];
    const pts = [];
    for (const r of (S.site && S.site.regions) || []) pts.push(...(r.polygon || []));
    for (const r of S.robots) pts.push([r.x, r.y]);
    if (!pts.length) return [-5, -5, 5, 5];
    const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
    return [Math.min(...xs) - 2, Math.min(...ys) - 2, Math.max(...xs) + 2, Math.max(...ys) + 2];
  }

  function fitView() {
    if (!S.cssW || !S.cssH) return;
    const [x0, y0, x1, y1] = worldBounds();
    const w = Math.max(x1 - x0, 0.5), h = Math.max(y1 - y0, 0.5);
    const top = 40, availH = Math.max(50, S.cssH - 70); // keep clear of the legend and help overlays
    const s = Math.min(S.cssW / w, availH / h) * 0.96;
    S.view = { s, tx: S.cssW / 2 - ((x0 + x1) / 2) * s, ty: top + availH / 2 + ((y0 + y1) / 2) * s };
    AMR.requestDraw();
  }

  // Refit automatically only until the operator has zoomed/panned, and when the map extent changes.
  function maybeAutoFit() {
    // Without a map the bounds follow the robots; keying on them would refit on every move.
    const hasMap = !!(S.site && S.site.map);
    const key = hasMap ? `m${worldBounds().map((v) => v.toFixed(2)).join(',')}`
      : `n${((S.site && S.site.regions) || []).length},${S.robots.length > 0}`;
    if (key === S.fitKey) return;
    const hadMap = S.fitKey.startsWith('m');
    S.fitKey = key;
    if (!S.userMovedView || !hadMap) fitView();
  }

  // ---------- pan / zoom / goal input ----------
  function setupInput() {
    const pos = (ev) => { const b = canvas.getBoundingClientRect(); return [ev.clientX - b.left, ev.clientY - b.top]; };
    canvas.addEventListener('wheel', (ev) => {
      ev.preventDefault();
      const [mx, my] = pos(ev), [wx, wy] = s2w(mx, my);
      const f = Math.exp(-ev.deltaY * (ev.deltaMode === 1 ? 0.05 : 0.0015));
      const s = Math.min(5000, Math.max(0.5, S.view.s * f));
      S.view = { s, tx: mx - wx * s, ty: my + wy * s };
      S.userMovedView = true;
      AMR.requestDraw();
    }, { passive: false });
    canvas.addEventListener('contextmenu', (ev) => ev.preventDefault());
    canvas.addEventListener('pointerdown', (ev) => {
      const [mx, my] = pos(ev), [wx, wy] = s2w(mx, my);
      const mode = ev.button === 0 && AMR.goalMode() ? 'goal' : 'pan';
      S.drag = { mode, id: ev.pointerId, lx: mx, ly: my, wx, wy, cx: wx, cy: wy };
      canvas.setPointerCapture(ev.pointerId);
      if (mode === 'pan') canvas.classList.add('panning');
      ev.preventDefault();
    });
    canvas.addEventListener('pointermove', (ev) => {
      const d = S.drag;
      if (!d || d.id !== ev.pointerId) return;
      const [mx, my] = pos(ev);
      if (d.mode === 'goal') [d.cx, d.cy] = s2w(mx, my);
      else { S.view.tx += mx - d.lx; S.view.ty += my - d.ly; d.lx = mx; d.ly = my; S.userMovedView = true; }
      AMR.requestDraw();
    });
    const end = (ev, cancelled) => {
      const d = S.drag;
      if (!d || d.id !== ev.pointerId) return;
      S.drag = null;
      canvas.classList.remove('panning');
      if (d.mode === 'goal' && !cancelled && S.selected) AMR.sendGoal(d);
      AMR.requestDraw();
    };
    canvas.addEventListener('pointerup', (ev) => end(ev, false));
    canvas.addEventListener('pointercancel', (ev) => end(ev, true));
    const refit = () => { S.userMovedView = false; fitView(); };
    canvas.addEventListener('dblclick', () => { if (!AMR.goalMode()) refit(); });
    $('fit').addEventListener('click', refit);

    new ResizeObserver(() => {
      const wrap = $('map-wrap'), d = window.devicePixelRatio || 1;
      const first = !S.cssW;
      S.cssW = wrap.clientWidth; S.cssH = wrap.clientHeight;
      canvas.width = Math.max(1, Math.round(S.cssW * d)); canvas.height = Math.max(1, Math.round(S.cssH * d));
      if (first || !S.userMovedView) fitView(); else AMR.requestDraw();
    }).observe($('map-wrap'));
  }

  Object.assign(AMR, { canvas, w2s, s2w, maybeAutoFit, setupInput });
})();
