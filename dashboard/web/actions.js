// Operator actions: the token (kept in sessionStorage), robot selection and goal mode, and the
// POSTs for /api/release (region list button) and /api/goal (map click/drag, via view.js).
'use strict';
(() => {
  const { S, $, fmtTime, setText, canvas, requestDraw } = AMR;
  const TOKEN_KEY = 'amrDashboardToken';

  function showResult(ok, text) {
    $('action-result').className = ok ? 'ok' : 'err';
    $('action-result').textContent = `${fmtTime(Date.now() * 1e6)} ${text}`;
  }

  async function postAction(path, body) {
    const token = $('token').value.trim();
    try {
      const headers = { 'Content-Type': 'application/json', Authorization: `Bearer ${token}` };
      const res = await fetch(path, { method: 'POST', headers, body: JSON.stringify(body) });
      let data = null;
      try { data = await res.json(); } catch (_) { /* non-JSON error page */ }
      const ok = res.ok && (!data || data.ok !== false);
      const text = (data && (ok ? data.message : data.error)) || `HTTP ${res.status} ${res.statusText}`;
      showResult(ok, `${path.replace('/api/', '')}: ${ok ? text || 'ok' : text}`);
    } catch (e) {
      showResult(false, `${path}: ${e.message}`);
    }
  }

  function selectRobot(id) {
    S.selected = id;
    for (const el of $('robot-list').children) el.classList.toggle('selected', el.dataset.id === id);
    canvas.classList.toggle('goal', goalMode());
    setText($('goal-hint'), id ? `Goal for ${id}: click the map (drag to set heading). Esc cancels.` : 'Select a robot below, then click the map to send a goal.');
    requestDraw();
  }
  const goalMode = () => !!(S.selected && S.site && S.site.operator_actions);

  function goalYaw(d) {
    const dx = d.cx - d.wx, dy = d.cy - d.wy;
    if (Math.hypot(dx, dy) > 0.2) return Math.atan2(dy, dx);
    const r = S.robots.find((x) => x.id === S.selected);
    return r && Number.isFinite(r.yaw) ? r.yaw : 0;
  }

  function setupActions() {
    const tok = $('token');
    tok.value = sessionStorage.getItem(TOKEN_KEY) || '';
    tok.addEventListener('input', () => sessionStorage.setItem(TOKEN_KEY, tok.value));
    $('robot-list').addEventListener('click', (ev) => {
      const el = ev.target.closest('.robot');
      if (el) selectRobot(S.selected === el.dataset.id ? null : el.dataset.id);
    });
    $('region-list').addEventListener('click', (ev) => {
      const btn = ev.target.closest('button.release');
      if (btn) postAction('/api/release', { region: btn.dataset.region });
    });
    window.addEventListener('keydown', (ev) => { if (ev.key === 'Escape') { S.drag = null; selectRobot(null); } });
  }

  // A finished left drag in goal mode (view.js): the press point is the goal, the drag the heading.
  function sendGoal(d) {
    const round = (v, k) => Math.round(v * k) / k;
    const goal = { robot: S.selected, x: round(d.wx, 1000), y: round(d.wy, 1000), yaw: round(goalYaw(d), 10000) };
    S.lastGoal = { x: goal.x, y: goal.y, t: Date.now() };
    setTimeout(requestDraw, 4100); // clear the marker even when no live data arrives
    postAction('/api/goal', goal);
  }

  Object.assign(AMR, { selectRobot, goalMode, goalYaw, setupActions, sendGoal });
})();
