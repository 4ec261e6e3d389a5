// Canvas drawing: the static grid layers (rendered once per site into offscreen canvases)
// and, per animation frame, lane arrows, regions, plans, robots and the goal preview.
'use strict';
(() => {
  const { S, w2s, canvas, CAT_COLOR, REGION_STYLE, stateCategory, regionStatus } = AMR;
  const ctx = canvas.getContext('2d');

  // ---------- static layers: each grid rendered once into an offscreen canvas ----------
  function decodeCells(b64) {
    const bin = atob(b64 || ''), out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }

  // lut: 256 RGBA entries. Written as bytes and read back as Uint32 so it is endian-neutral.
  function buildLayer(grid, lutFn) {
    try { return gridToCanvas(grid, lutFn); } catch (e) { console.warn('bad grid layer:', e.message); return null; }
  }
  function gridToCanvas(grid, lutFn) {
    if (!grid || !grid.width || !grid.height) return null;
    const { width: W, height: H } = grid;
    const cells = decodeCells(grid.cells);
    if (cells.length < W * H) console.warn(`grid has ${cells.length} cells, expected ${W * H}`);
    const lut8 = new Uint8ClampedArray(256 * 4);
    for (let v = 0; v < 256; v++) lut8.set(lutFn(v), v * 4);
    const lut = new Uint32Array(lut8.buffer);
    const cv = document.createElement('canvas');
    cv.width = W; cv.height = H;
    const cx = cv.getContext('2d');
    const img = cx.createImageData(W, H);
    const px = new Uint32Array(img.data.buffer);
    // Grid row 0 is the bottom row; it is stored as image row 0 because the world
    // transform used for drawImage already flips y.
    const n = Math.min(cells.length, W * H);
    for (let i = 0; i < n; i++) px[i] = lut[cells[i]];
    cx.putImageData(img, 0, 0);
    return { canvas: cv, x: grid.origin[0], y: grid.origin[1], w: W * grid.resolution_m, h: H * grid.resolution_m };
  }

  const mapLut = (v) => {
    if (v === 0) return [255, 255, 255, 255];
    if (v === 255) return [160, 164, 170, 255];
    if (v === 254) return [38, 42, 48, 255];
    if (v === 253) return [105, 110, 118, 255];
    const g = Math.round(244 - v * 0.28); // graded cost: light to mid grey
    return [g, g, g, 255];
  };
  const keepoutLut = (v) => (v ? [255, 64, 160, 105] : [0, 0, 0, 0]);
  const laneLut = (v) => (v === 1 ? [40, 130, 255, 62] : [0, 0, 0, 0]);

  // ---------- canvas rendering ----------
  function requestDraw() {
    if (S.drawScheduled) return;
    S.drawScheduled = true;
    requestAnimationFrame(frame);
  }

  // Latency samples are taken here, right after the frame that shows the new poses.
  function frame() {
    S.drawScheduled = false;
    draw();
    AMR.recordLatency();
    if (!S.ready && S.site && S.live) S.ready = window.amrDashboard.ready = true;
  }

  // Only the grid images are drawn in world units; everything else in CSS pixels so that
  // line widths, text and markers keep their size at any zoom.
  function setWorldTransform() {
    const d = window.devicePixelRatio || 1, v = S.view;
    ctx.setTransform(d * v.s, 0, 0, -d * v.s, d * v.tx, d * v.ty);
  }
  const setScreenTransform = () => { const d = window.devicePixelRatio || 1; ctx.setTransform(d, 0, 0, d, 0, 0); };
  function tracePath(points, close) {
    ctx.beginPath();
    points.forEach(([x, y], i) => { const [px, py] = w2s(x, y); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
    if (close) ctx.closePath();
  }

  function draw() {
    setScreenTransform();
    ctx.fillStyle = '#d9dde2';
    ctx.fillRect(0, 0, S.cssW, S.cssH);
    drawGridLayers();
    drawLaneArrows();
    drawRegions();
    drawPlans();
    drawRobots();
    drawGoalPreview();
  }

  function drawGridLayers() {
    setWorldTransform();
    ctx.imageSmoothingEnabled = false;
    for (const L of [S.layers.map, S.layers.lanes, S.layers.keepout]) if (L) ctx.drawImage(L.canvas, L.x, L.y, L.w, L.h);
  }

  function drawLaneArrows() {
    const arrows = S.site && S.site.lanes && S.site.lanes.arrows;
    if (!arrows || !arrows.length) return;
    setScreenTransform();
    const len = Math.min(14, Math.max(6, 0.35 * S.view.s));
    const cell = len * 1.6, taken = new Set(); // thin out arrows that would overlap on screen
    ctx.strokeStyle = 'rgba(20,90,200,0.85)'; ctx.fillStyle = ctx.strokeStyle; ctx.lineWidth = 1.5;
    ctx.beginPath();
    for (const [x, y, yaw] of arrows) {
      const [px, py] = w2s(x, y);
      if (px < -20 || py < -20 || px > S.cssW + 20 || py > S.cssH + 20) continue;
      const key = `${Math.floor(px / cell)},${Math.floor(py / cell)}`;
      if (taken.has(key)) continue;
      taken.add(key);
      const dx = Math.cos(yaw), dy = -Math.sin(yaw);
      const hx = px + dx * len / 2, hy = py + dy * len / 2;
      ctx.moveTo(px - dx * len / 2, py - dy * len / 2); ctx.lineTo(hx, hy);
      ctx.moveTo(hx - dx * 4 - dy * 3, hy - dy * 4 + dx * 3); ctx.lineTo(hx, hy);
      ctx.lineTo(hx - dx * 4 + dy * 3, hy - dy * 4 - dx * 3);
    }
    ctx.stroke();
  }

  // Labels are kept inside the canvas; `alt` is the x to right-align to when `px` overflows.
  function label(text, px, py, { bg = 'rgba(255,255,255,0.9)', fg = '#1b1f24', bold = false, align = 'left', alt = null } = {}) {
    ctx.font = `${bold ? '600 ' : ''}12px system-ui, sans-serif`;
    const w = ctx.measureText(text).width + 8;
    let x = align === 'center' ? px - w / 2 : px;
    if (x + w > S.cssW - 2 && alt !== null) x = alt - w;
    if (px >= 0 && px <= S.cssW && py >= 0 && py <= S.cssH) { // never pin labels of off-screen things
      x = Math.max(2, Math.min(x, S.cssW - w - 2));
      py = Math.max(11, Math.min(py, S.cssH - 10));
    }
    ctx.fillStyle = bg; ctx.fillRect(x, py - 9, w, 17);
    ctx.fillStyle = fg; ctx.textBaseline = 'middle'; ctx.fillText(text, x + 4, py);
  }

  function drawRegions() {
    const regions = (S.site && S.site.regions) || [];
    for (const reg of regions) {
      const poly = reg.polygon || [];
      if (poly.length < 2) continue;
      const status = regionStatus(reg.id), st = REGION_STYLE[status];
      setScreenTransform();
      tracePath(poly, true);
      ctx.fillStyle = st.fill; ctx.fill();
      ctx.setLineDash(st.dash); ctx.strokeStyle = st.stroke; ctx.lineWidth = 2.5; ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = st.stroke;
      for (const [x, y] of reg.wait_points || []) { const [px, py] = w2s(x, y); ctx.fillRect(px - 3, py - 3, 6, 6); }
      const xs = poly.map((p) => p[0]), ys = poly.map((p) => p[1]);
      const [lx, ly] = w2s(Math.max(...xs), Math.max(...ys)), [ax, ay] = w2s(Math.min(...xs), Math.min(...ys));
      if (Math.max(lx - ax, ay - ly) < 12) continue; // zoomed far out: labels would only pile up
      const r = S.regionLive.get(reg.id) || {};
      const q = (r.queue || []).join(', ');
      const text = `${reg.id}: ${r.holder || 'free'}${q ? ` | queue ${q}` : ''}`;
      label(text, lx + 4, ly + 2, { bg: st.stroke, fg: st.fg, bold: true, alt: ax - 4 });
    }
  }

  function drawPlans() {
    setScreenTransform();
    ctx.lineJoin = 'round'; ctx.lineWidth = 2.5;
    for (const r of S.robots) {
      if (!r.plan || r.plan.length < 2) continue;
      ctx.strokeStyle = r.alive === false ? '#9aa0a6' : S.colors.get(r.id);
      ctx.globalAlpha = 0.85;
      ctx.setLineDash(r.alive === false ? [4, 4] : []);
      tracePath(r.plan, false);
      ctx.stroke();
      const [ex, ey] = w2s(...r.plan[r.plan.length - 1]);
      ctx.setLineDash([]); ctx.beginPath(); ctx.arc(ex, ey, 4, 0, 2 * Math.PI); ctx.stroke();
    }
    ctx.globalAlpha = 1; ctx.setLineDash([]);
  }

  function drawRobots() {
    setScreenTransform();
    for (const r of S.robots) {
      if (!Number.isFinite(r.x) || !Number.isFinite(r.y)) continue;
      const cat = stateCategory(r), lost = cat === 'lost';
      const [px, py] = w2s(r.x, r.y);
      const rad = Math.max(5, (r.radius_m || 0.3) * S.view.s);
      if (r.id === S.selected) {
        ctx.beginPath(); ctx.arc(px, py, rad + 6, 0, 2 * Math.PI);
        ctx.strokeStyle = '#4aa3ff'; ctx.lineWidth = 3; ctx.stroke();
      }
      ctx.beginPath(); ctx.arc(px, py, rad, 0, 2 * Math.PI);
      ctx.fillStyle = CAT_COLOR[cat]; ctx.globalAlpha = lost ? 0.55 : 0.8; ctx.fill(); ctx.globalAlpha = 1;
      ctx.setLineDash(lost ? [4, 3] : []);
      ctx.strokeStyle = lost ? '#555' : S.colors.get(r.id); ctx.lineWidth = 3; ctx.stroke();
      ctx.setLineDash([]);
      const yaw = r.yaw || 0;
      ctx.beginPath(); ctx.moveTo(px, py);
      ctx.lineTo(px + Math.cos(yaw) * rad * 1.25, py - Math.sin(yaw) * rad * 1.25);
      ctx.strokeStyle = lost ? '#555' : '#11161c'; ctx.lineWidth = 2.5; ctx.stroke();
      let text = r.id;
      if (lost) text += ' LOST';
      else if (cat === 'waiting' && r.status.waiting_for) text += ` \u2192 ${r.status.waiting_for}`;
      else if (cat === 'failed') text += ` ${r.status.state}`;
      label(text, px, py - rad - 12, {
        align: 'center', bold: true, fg: '#fff',
        bg: lost ? '#6b7077' : cat === 'failed' ? '#c9363b' : S.colors.get(r.id),
      });
    }
    if (S.lastGoal && Date.now() - S.lastGoal.t < 4000) {
      const [gx, gy] = w2s(S.lastGoal.x, S.lastGoal.y);
      ctx.strokeStyle = '#4aa3ff'; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(gx - 7, gy - 7); ctx.lineTo(gx + 7, gy + 7); ctx.moveTo(gx + 7, gy - 7); ctx.lineTo(gx - 7, gy + 7); ctx.stroke();
    }
  }

  function drawGoalPreview() {
    const d = S.drag;
    if (!d || d.mode !== 'goal') return;
    setScreenTransform();
    const [ax, ay] = w2s(d.wx, d.wy);
    const robot = S.robots.find((r) => r.id === S.selected);
    const rad = Math.max(5, ((robot && robot.radius_m) || 0.3) * S.view.s);
    ctx.setLineDash([5, 4]); ctx.strokeStyle = '#4aa3ff'; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(ax, ay, rad, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
    const yaw = AMR.goalYaw(d);
    const ex = ax + Math.cos(yaw) * rad * 1.6, ey = ay - Math.sin(yaw) * rad * 1.6;
    ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(ex, ey); ctx.lineWidth = 3; ctx.stroke();
  }

  Object.assign(AMR, { buildLayer, mapLut, keepoutLut, laneLut, requestDraw });
})();
