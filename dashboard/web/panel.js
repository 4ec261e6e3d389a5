// Side panel DOM: the robot and region lists, the event log and the top bar's server and
// site/seq/lag readouts, patched from AMR.S on every site or live update.
'use strict';
(() => {
  const { S, $, esc, fmtTime, setText, setAttr, stateCategory, regionStatus } = AMR;

  const ROBOT_TEMPLATE = `
    <div class="head"><span class="dot" data-f="dot"></span><span class="id" data-f="id"></span>
      <span class="lost-tag" data-f="lost" hidden>LOST</span><span class="state" data-f="state"></span>
      <span class="wait" data-f="wait"></span><span class="step" data-f="step"></span></div>
    <div class="row">loc <b data-f="loc"></b> <b class="warn" data-f="unc" hidden>UNCERTAIN</b>
      &middot; &sigma;xy <b data-f="std"></b> &middot; expl <b data-f="expl"></b> &middot; v <b data-f="v"></b></div>
    <div class="row">safety <b data-f="safety"></b> &middot; stop <b data-f="stop"></b></div>
    <div class="faults" data-f="faults" hidden></div>
    <div class="problem" data-f="problem" hidden></div>`;

  function makeItem(cls, html, id) {
    const el = document.createElement('div');
    el.className = cls;
    el.innerHTML = html;
    el.dataset.id = id;
    el._f = {};
    for (const n of el.querySelectorAll('[data-f]')) el._f[n.dataset.f] = n;
    return el;
  }
  const robotElement = (id) => makeItem('robot', ROBOT_TEMPLATE, id);
  const regionElement = (id) => makeItem('region', '<span class="id"></span><span class="st"></span><span class="info"></span>', id);

  // Elements are kept and patched in place so clicks are never lost to a re-render.
  function syncList(container, items, make, update) {
    const existing = new Map([...container.children].map((c) => [c.dataset.id, c]));
    items.forEach((item, i) => {
      const el = existing.get(item.id) || make(item.id);
      existing.delete(item.id);
      update(el, item);
      if (container.children[i] !== el) container.insertBefore(el, container.children[i] || null);
    });
    for (const el of existing.values()) el.remove();
  }

  function updateRobot(el, r) {
    const s = r.status || {}, f = el._f, cat = stateCategory(r);
    const state = s.state || 'unknown', known = !!r.status;
    el.className = `robot cat-${cat}${r.id === S.selected ? ' selected' : ''}`;
    setAttr(el, 'data-state', state);
    setAttr(el, 'data-waiting-for', s.waiting_for || '');
    setAttr(el, 'data-alive', String(r.alive !== false));
    f.dot.style.background = S.colors.get(r.id);
    setText(f.id, r.id);
    f.lost.hidden = r.alive !== false;
    setText(f.state, state);
    setText(f.wait, s.waiting_for ? `\u2192 ${s.waiting_for}` : '');
    setText(f.step, s.steps ? `step ${s.step}/${s.steps}${s.mission_done ? ' done' : ''}` : '');
    setText(f.loc, !known ? '?' : s.localized ? 'ok' : 'NOT localized');
    f.loc.className = known && !s.localized ? 'bad' : '';
    f.unc.hidden = !s.loc_uncertain;
    setText(f.std, Number.isFinite(s.loc_std_xy_m) ? `${(s.loc_std_xy_m * 100).toFixed(1)} cm` : '?');
    setText(f.expl, Number.isFinite(s.loc_explained) ? `${Math.round(s.loc_explained * 100)}%` : '?');
    setText(f.v, Number.isFinite(s.v_mps) ? `${s.v_mps.toFixed(2)} m/s` : '?');
    setText(f.safety, s.safety || '?');
    f.safety.className = s.safety === 'fault' ? 'bad' : s.safety === 'stopping' || s.safety === 'booting' ? 'warn' : '';
    setText(f.stop, s.stop_reason || '?');
    f.stop.className = s.stop_reason && s.stop_reason !== 'none' ? 'bad' : '';
    f.faults.hidden = !s.faults;
    setText(f.faults, s.faults ? `faults: ${s.faults}` : '');
    f.problem.hidden = !s.last_problem;
    setText(f.problem, s.last_problem ? `last problem: ${s.last_problem}` : '');
  }

  function updateRegion(el, reg) {
    const status = regionStatus(reg.id), live = S.regionLive.get(reg.id) || {};
    const holder = status === 'free' ? '' : live.holder;
    const queue = (live.queue || []).filter(Boolean);
    setAttr(el, 'data-holder', holder);
    setAttr(el, 'data-queue', queue.join(','));
    setAttr(el, 'data-status', status);
    const [idEl, stEl, infoEl] = el.children;
    setText(idEl, reg.id);
    setText(stEl, status === 'lost' ? 'holder lost' : status);
    const html = `${holder ? `holder <b>${esc(holder)}</b>` : ''}${queue.length ? `${holder ? ' | ' : ''}queue <b>${esc(queue.join(', '))}</b>` : ''}`;
    if (infoEl.innerHTML !== html) infoEl.innerHTML = html;
    const wantButton = status === 'lost' && !!(S.site && S.site.operator_actions);
    const btn = el.querySelector('button.release');
    if (wantButton && !btn) {
      el.insertAdjacentHTML('beforeend', `<button class="release" type="button" data-region="${esc(reg.id)}" title="Release from its lost holder">Release</button>`);
    } else if (!wantButton && btn) btn.remove();
  }

  function renderEvents(events) {
    const last = events[events.length - 1];
    const key = `${events.length}|${last ? `${last.t_ns}|${last.text}` : ''}`;
    if (key === S.eventsKey) return;
    S.eventsKey = key;
    let html = '';
    for (let i = events.length - 1; i >= 0; i--) {
      const e = events[i] || {};
      const text = e.text || [e.kind, e.robot, e.region].filter(Boolean).join(' ');
      html += `<div class="event k-${esc(e.kind || '')}"><span class="t">${fmtTime(e.t_ns)}</span><span class="x">${esc(text)}</span></div>`;
    }
    $('event-list').innerHTML = html;
  }

  function renderPanel() {
    const live = S.live || {};
    setText($('robot-count'), String(S.robots.length));
    syncList($('robot-list'), S.robots, robotElement, updateRobot);
    const regions = ((S.site && S.site.regions) || []).filter((r) => r && r.id).slice();
    for (const id of S.regionLive.keys()) if (!regions.some((r) => r.id === id)) regions.push({ id });
    syncList($('region-list'), regions, regionElement, updateRegion);
    renderEvents(Array.isArray(live.events) ? live.events : []);
    const srv = $('server');
    const present = live.server ? !!live.server.present : null;
    srv.className = present === null ? 'unknown' : present ? 'present' : 'absent';
    setText(srv, present === null ? 'server ?' : present ? 'server present' : 'server ABSENT');
    const lag = live.sent_ns ? Math.round(Date.now() - live.sent_ns / 1e6) : null;
    setText($('site-info'), `site v${S.siteVersion ?? '?'} \u00b7 seq ${live.seq ?? '-'}${lag !== null ? ` \u00b7 lag ${lag} ms` : ''}`);
  }

  Object.assign(AMR, { renderPanel });
})();
