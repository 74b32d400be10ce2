// packmap pick: the single-page point picker. Plain JavaScript, no build step, nothing loaded
// from elsewhere. Image coordinates are those of bundle.md §1: origin at the top-left corner of the
// first pixel, u right, v down; screen = image · scale + offset.
'use strict';

const token = new URLSearchParams(location.search).get('token') || '';
const $ = (id) => document.getElementById(id);
const canvas = $('canvas');
const ctx = canvas.getContext('2d');

const S = {
  project: null,
  images: [],
  current: null,        // image object from /api/project
  measurements: [],
  selected: null,       // measurement id
  epipolar: null,       // {image, point, lines: {name: [[[u,v]...]...]}}
  back: [],
  lastCentre: null,     // {image, centre}
  adjustment: null,     // the current photo's residuals and point σ (GET /api/adjustment)
  view: { scale: 1, ox: 0, oy: 0 },
  levels: new Map(),    // "id/k" -> HTMLImageElement (loaded)
  ready: false,
};

async function api(path, opt = {}) {
  const headers = Object.assign({}, opt.headers || {}, { 'X-Packmap-Token': token });
  const r = await fetch(path, Object.assign({}, opt, { headers }));
  const ct = r.headers.get('content-type') || '';
  const body = ct.includes('json') ? await r.json() : await r.text();
  if (!r.ok) throw new Error((body && body.error) || body || r.statusText);
  return body;
}

function status(msg, error = false) {
  const f = $('status');
  f.textContent = msg;
  f.className = error ? 'error' : '';
}

// ---- view -------------------------------------------------------------------------------------
function resize() {
  const v = $('view');
  canvas.width = v.clientWidth;
  canvas.height = v.clientHeight;
  draw();
}

function fit() {
  if (!S.current) return;
  const s = Math.min(canvas.width / S.current.width, canvas.height / S.current.height);
  S.view = { scale: s, ox: (canvas.width - S.current.width * s) / 2, oy: (canvas.height - S.current.height * s) / 2 };
  draw();
}

function zoomAt(factor, cx, cy) {
  const v = S.view;
  const s = Math.min(64, Math.max(0.02, v.scale * factor));
  const f = s / v.scale;
  S.view = { scale: s, ox: cx - (cx - v.ox) * f, oy: cy - (cy - v.oy) * f };
  draw();
}

function toImage(cx, cy) { return { u: (cx - S.view.ox) / S.view.scale, v: (cy - S.view.oy) / S.view.scale }; }
function toScreen(u, v) { return { x: u * S.view.scale + S.view.ox, y: v * S.view.scale + S.view.oy }; }

function levelFor(img) {
  let k = Math.floor(Math.log2(1 / S.view.scale));
  k = Math.max(0, Math.min(6, k));
  while (k > 0 && ((img.width >> k) < 1 || (img.height >> k) < 1)) k--;
  return k;
}

function levelImage(img, k) {
  const key = img.id + '/' + k;
  const have = S.levels.get(key);
  if (have) return have.complete && have.naturalWidth ? have : null;
  const el = new Image();
  el.onload = () => draw();
  el.onerror = () => status('cannot load level ' + k + ' of ' + img.name, true);
  el.src = `/api/images/${img.id}/level/${k}?token=${encodeURIComponent(token)}`;
  S.levels.set(key, el);
  return null;
}

function draw() {
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = '#000';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  const img = S.current;
  if (!img) return;
  const want = levelFor(img);
  let el = null;
  for (let k = want; k <= 6 && !el; k++) el = levelImage(img, k);
  if (!el) for (let k = want - 1; k >= 0 && !el; k--) el = levelImage(img, k);
  const v = S.view;
  ctx.imageSmoothingEnabled = v.scale < 2;
  if (el) ctx.drawImage(el, v.ox, v.oy, img.width * v.scale, img.height * v.scale);
  $('zoom-label').textContent = `zoom ${(v.scale * 100).toFixed(v.scale < 1 ? 0 : 0)} %`;
  if ($('backproj').checked) drawBack();
  if ($('epipolar').checked) drawEpipolar();
  drawCentre();
  drawMeasurements();
}

function cross(x, y, r, colour) {
  ctx.strokeStyle = colour;
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(x - r, y); ctx.lineTo(x - 2, y); ctx.moveTo(x + 2, y); ctx.lineTo(x + r, y);
  ctx.moveTo(x, y - r); ctx.lineTo(x, y - 2); ctx.moveTo(x, y + 2); ctx.lineTo(x, y + r);
  ctx.stroke();
}

function label(text, x, y, colour) {
  ctx.font = '12px system-ui, sans-serif';
  ctx.fillStyle = '#000';
  ctx.fillText(text, x + 1, y + 1);
  ctx.fillStyle = colour;
  ctx.fillText(text, x, y);
}

// Cross colours by how a measurement was made; the legend's swatches (style.css) match.
const METHOD_COLOUR = { centred: '#3cff6e', auto: '#b58cff' };

function drawMeasurements() {
  for (const m of S.measurements) {
    const p = toScreen(m.x, m.y);
    const sel = m.id === S.selected;
    const colour = sel ? '#ffd400' : (METHOD_COLOUR[m.method] || '#ff9a3c');
    cross(p.x, p.y, sel ? 12 : 9, colour);
    label(m.point, p.x + 8, p.y - 8, colour);
  }
}

function drawCentre() {
  const c = S.lastCentre;
  if (!c || c.image !== S.current.name) return;
  const p = toScreen(c.centre.x, c.centre.y);
  ctx.strokeStyle = '#3cff6e';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.ellipse(p.x, p.y, c.centre.semi_major_px * S.view.scale, c.centre.semi_minor_px * S.view.scale,
    c.centre.angle_deg * Math.PI / 180, 0, 2 * Math.PI);
  ctx.stroke();
}

function drawEpipolar() {
  const e = S.epipolar;
  if (!e || e.image === S.current.name) return;
  const lines = e.lines[S.current.name] || [];
  ctx.strokeStyle = '#33d6ff';
  ctx.lineWidth = 1.2;
  for (const line of lines) {
    ctx.beginPath();
    line.forEach(([u, v], i) => { const p = toScreen(u, v); if (i) ctx.lineTo(p.x, p.y); else ctx.moveTo(p.x, p.y); });
    ctx.stroke();
    if (line.length) { const p = toScreen(line[0][0], line[0][1]); label('epipolar of ' + e.point + ' (' + e.image + ')', p.x + 4, p.y + 14, '#33d6ff'); }
  }
}

function drawBack() {
  for (const b of S.back) {
    const p = toScreen(b.projected[0], b.projected[1]);
    ctx.strokeStyle = '#ff4fd8';
    ctx.lineWidth = 1.2;
    ctx.beginPath();
    ctx.arc(p.x, p.y, 6, 0, 2 * Math.PI);
    ctx.stroke();
    if (b.residual) {
      const q = toScreen(b.measured[0], b.measured[1]);
      const r = Math.hypot(b.residual[0], b.residual[1]);
      ctx.strokeStyle = r > 5 ? '#ff3030' : '#ff4fd8';
      ctx.beginPath(); ctx.moveTo(p.x, p.y); ctx.lineTo(q.x, q.y); ctx.stroke();
      if (r > 2) label(r.toFixed(1) + ' px', p.x + 8, p.y + 14, ctx.strokeStyle);
    } else {
      label(b.point + '?', p.x + 8, p.y + 14, '#ff4fd8');
    }
  }
}

// ---- data -------------------------------------------------------------------------------------
const NATURAL = new Intl.Collator(undefined, { numeric: true, sensitivity: 'base' });

async function loadProject() {
  S.project = await api('/api/project');
  // The point list comes in pages (GET /api/points?offset=N) so that no response is unbounded.
  for (let next = S.project.points_next; next != null; ) {
    const page = await api('/api/points?offset=' + next);
    S.project.points.push(...page.points);
    next = page.next;
  }
  // Names sort as a person reads them: IMG_2 before IMG_10, point 2 before point 10.
  S.images = S.project.images.slice().sort((a, b) => NATURAL.compare(a.name, b.name));
  S.project.points.sort((a, b) => NATURAL.compare(a.name, b.name));
  $('project').textContent = S.project.name;
  $('export-path').textContent = '→ ' + S.project.export_path;
  $('export-path').title = 'Export writes here (a different file already there is kept as .bak-N)';
  $('export-note').textContent = `Export writes ${S.project.export_path}. Stop (top right), or Ctrl-C in the terminal that started packmap pick, stops the server; measurements are kept in ${S.project.database}.`;
  showAdjustment();
  const list = $('images');
  list.innerHTML = '';
  for (const img of S.images) {
    const li = document.createElement('li');
    li.dataset.name = img.name;
    li.innerHTML = `<span></span><span class="n"></span>`;
    li.firstChild.textContent = img.name + (img.oriented ? '' : ' (no orientation)');
    li.lastChild.textContent = img.measurements;
    li.onclick = () => show(img.name);
    list.appendChild(li);
  }
  const names = $('point-names');
  names.innerHTML = '';
  for (const p of S.project.points) {
    const o = document.createElement('option');
    o.value = p.name;
    o.label = p.role;
    names.appendChild(o);
  }
}

// The adjustment's fit of each measurement of the current photo ({residuals, points} or null).
async function loadAdjustment() {
  S.adjustment = null;
  if (!S.project.adjustment) return;
  try { S.adjustment = await api('/api/adjustment?image=' + encodeURIComponent(S.current.name)); } catch (e) { status(e.message, true); }
}

// A number to n decimals; '–' for none, and no '-0.00' for a tiny negative.
function fixed(x, n) {
  if (x == null || !Number.isFinite(x)) return '–';
  const t = x.toFixed(n);
  return Number(t) === 0 ? (0).toFixed(n) : t;
}

// The residual and σ cells of one measurement: vx, vy, |v|, w [px and unitless], σE, σN, σU [m].
function adjustmentCells(m) {
  const a = S.adjustment;
  const r = a && a.residuals[m.point];
  const p = a && a.points[m.point];
  const cells = [];
  if (!r) cells.push(['not in the adjustment', 4, 'adj none']);
  else if (r.status !== 'used') cells.push(['excluded (see report.txt)', 4, 'adj excluded']);
  else {
    // The residual belongs to the position the adjustment used: a measurement moved since is marked.
    const stale = Math.hypot(m.x - r.x_px, m.y - r.y_px) > 1e-3;
    const cls = 'adj v' + (stale ? ' stale' : '') + (Math.abs(r.w) > 3.29 ? ' large-w' : '');
    for (const [x, n] of [[r.vx_px, 2], [r.vy_px, 2], [r.v_px, 2], [r.w, 2]]) cells.push([fixed(x, n), 1, cls]);
  }
  for (const x of p ? [p.se_m, p.sn_m, p.su_m] : [null, null, null]) cells.push([fixed(x, 3), 1, 'adj sigma']);
  return cells;
}

// Says which adjustment the residual and σ columns come from, or that there is none.
function showAdjustment() {
  const a = S.project.adjustment;
  $('measurements').classList.toggle('with-adjustment', !!a);
  $('adjustment-note').textContent = a
    ? `Residuals (v = adjusted − measured, px; w: Baarda's w, |w| > 3.29 flagged) and point σ (m) from ${a.source}` + (a.sigma0 != null ? `, σ0 ${a.sigma0.toFixed(3)}` : '') + '.'
    : 'No adjustment loaded: start packmap pick with --adjusted DIR (the -o directory of packmap adjust) to see each measurement\'s residual and each point\'s σ.';
  $('adjustment-note').className = 'keys' + (a ? '' : ' none');
}

async function refresh() {
  if (!S.current) return;
  S.measurements = await api('/api/measurements?image=' + encodeURIComponent(S.current.name));
  S.measurements.sort((a, b) => NATURAL.compare(a.point, b.point));
  await loadAdjustment();
  const tbody = $('measurements').querySelector('tbody');
  tbody.innerHTML = '';
  for (const m of S.measurements) {
    const tr = document.createElement('tr');
    tr.dataset.id = m.id;
    tr.dataset.method = m.method;
    if (m.id === S.selected) tr.className = 'selected';
    // An automatic measurement is shown as "auto, review" until a person moves it (it becomes manual).
    const method = m.method === 'auto' ? [m.method + ', review', 1, 'review'] : [m.method, 1, ''];
    const cells = [[m.point, 1, ''], [m.x.toFixed(2), 1, ''], [m.y.toFixed(2), 1, ''], method];
    if (S.project.adjustment) cells.push(...adjustmentCells(m));
    for (const [t, span, cls] of cells) {
      const td = document.createElement('td');
      td.textContent = t;
      if (span > 1) td.colSpan = span;
      if (cls) td.className = cls;
      if (cls === 'review') td.title = 'measured by packmap measure: check it, and drag it if it is off';
      if (cls.includes('stale')) td.title = 'moved since the adjustment: this is the residual of the position it used';
      tr.appendChild(td);
    }
    const td = document.createElement('td');
    const del = document.createElement('button');
    del.textContent = '×';
    del.title = 'delete (kept in the history)';
    del.onclick = (ev) => { ev.stopPropagation(); remove(m.id); };
    td.appendChild(del);
    tr.appendChild(td);
    tr.onclick = () => select(m.id);
    tbody.appendChild(tr);
  }
  S.back = [];
  if (S.current.oriented && S.project.object_points) {
    try { S.back = await api('/api/backprojection?image=' + encodeURIComponent(S.current.name)); } catch (e) { status(e.message, true); }
  }
  for (const li of $('images').children) {
    if (li.dataset.name === S.current.name) li.lastChild.textContent = S.measurements.length;
  }
  await undoState();
  draw();
}

// ---- undo, redo, stop -------------------------------------------------------------------------
const stepText = (s) => `${s.action} of ${s.point} in ${s.image}`;

async function undoState() {
  try {
    const u = await api('/api/undo');
    S.undo = u;
    $('undo').disabled = !u.undo;
    $('redo').disabled = !u.redo;
    $('undo').title = u.undo ? `undo the ${stepText(u.undo)} (Ctrl+Z; ${u.undo_depth} steps)` : 'nothing to undo';
    $('redo').title = u.redo ? `redo the ${stepText(u.redo)} (Ctrl+Shift+Z; ${u.redo_depth} steps)` : 'nothing to redo';
  } catch (e) { status(e.message, true); }
}

async function undoRedo(which) {
  try {
    const r = await api('/api/' + which, { method: 'POST' });
    status(`${which === 'undo' ? 'undid' : 'redid'} the ${stepText(r.step)}`);
    // Show the photo the step changed, so the change is seen.
    if (!S.current || S.current.name !== r.step.image) await show(r.step.image);
    S.selected = r.measurement ? r.measurement.id : null;
    S.epipolar = null;
    await refresh();
  } catch (e) { status(e.message, true); await undoState(); }
}

async function stopServer() {
  if (!confirm('Stop the picker? The server ends as with Ctrl-C in its terminal; measurements stay in its database.')) return;
  try {
    const r = await api('/api/stop', { method: 'POST' });
    document.body.classList.add('is-stopped');
    const box = $('stopped');
    box.textContent = `The picker has stopped. Measurements are kept in ${r.database}; Export writes ${r.export_path}. Run packmap pick again to continue.`;
    box.hidden = false;
    status('stopped');
  } catch (e) { status(e.message, true); }
}

async function show(name) {
  const img = S.images.find((i) => i.name === name);
  if (!img) return;
  const first = !S.current || S.current.width !== img.width || S.current.height !== img.height;
  S.current = img;
  for (const li of $('images').children) li.className = li.dataset.name === name ? 'current' : '';
  if (first) fit();
  await refresh();
  status(`${img.name}: ${img.width}×${img.height} px` + (img.oriented ? ', oriented' : ''));
}

async function select(id) {
  S.selected = id;
  const m = S.measurements.find((x) => x.id === id);
  S.epipolar = null;
  if (m && S.current.oriented) {
    try {
      const lines = await api(`/api/epipolar?image=${encodeURIComponent(m.image)}&x=${m.x}&y=${m.y}`);
      S.epipolar = { image: m.image, point: m.point, lines };
    } catch (e) { status(e.message, true); }
  }
  await refresh();
}

async function measure(u, v) {
  const point = $('point').value.trim();
  if (!point) { status('type a point name first', true); $('point').focus(); return; }
  const centre = $('centring').checked;
  try {
    const r = await api('/api/measurements', {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ image: S.current.name, point, x: u, y: v, centre }),
    });
    if (r.centre) {
      S.lastCentre = { image: S.current.name, centre: r.centre };
      status(`${point} centred at (${r.centre.x.toFixed(3)}, ${r.centre.y.toFixed(3)}) ± (${r.centre.sigma_x.toFixed(3)}, ${r.centre.sigma_y.toFixed(3)}) px, σ0 ${r.centre.sigma0_px.toFixed(3)} px`);
    } else {
      status(`${point} measured at (${u.toFixed(2)}, ${v.toFixed(2)})`);
    }
    if (!S.project.points.some((p) => p.name === point)) await loadProject().then(() => {
      for (const li of $('images').children) li.className = li.dataset.name === S.current.name ? 'current' : '';
    });
    await select(r.measurement.id);
  } catch (e) { status(e.message, true); }
}

async function moveTo(id, u, v) {
  try {
    await api('/api/measurements/' + id, { method: 'PUT', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ x: u, y: v }) });
    status(`moved to (${u.toFixed(2)}, ${v.toFixed(2)})`);
    await select(id);
  } catch (e) { status(e.message, true); await refresh(); }
}

async function remove(id) {
  try {
    const m = await api('/api/measurements/' + id, { method: 'DELETE' });
    status(`deleted ${m.point} in ${m.image} (kept in the history)`);
    if (S.selected === id) { S.selected = null; S.epipolar = null; }
    await refresh();
  } catch (e) { status(e.message, true); }
}

// ---- interaction ------------------------------------------------------------------------------
let press = null;

function hit(cx, cy) {
  let best = null, bd = 9;
  for (const m of S.measurements) {
    const p = toScreen(m.x, m.y);
    const d = Math.hypot(p.x - cx, p.y - cy);
    if (d < bd) { bd = d; best = m; }
  }
  return best;
}

canvas.addEventListener('mousedown', (ev) => {
  const r = canvas.getBoundingClientRect();
  const cx = ev.clientX - r.left, cy = ev.clientY - r.top;
  press = { cx, cy, ox: S.view.ox, oy: S.view.oy, mark: hit(cx, cy), moved: false };
});

window.addEventListener('mousemove', (ev) => {
  if (!press) return;
  const r = canvas.getBoundingClientRect();
  const cx = ev.clientX - r.left, cy = ev.clientY - r.top;
  if (Math.hypot(cx - press.cx, cy - press.cy) > 3) press.moved = true;
  if (!press.moved) return;
  if (press.mark) {
    const p = toImage(cx, cy);
    press.mark.x = p.u; press.mark.y = p.v;
  } else {
    S.view.ox = press.ox + cx - press.cx;
    S.view.oy = press.oy + cy - press.cy;
  }
  draw();
});

window.addEventListener('mouseup', (ev) => {
  if (!press) return;
  const p = press;
  press = null;
  const r = canvas.getBoundingClientRect();
  const cx = ev.clientX - r.left, cy = ev.clientY - r.top;
  if (p.moved && p.mark) { const q = toImage(cx, cy); moveTo(p.mark.id, q.u, q.v); return; }
  if (p.moved) return;
  if (p.mark) { select(p.mark.id); return; }
  const q = toImage(cx, cy);
  if (S.current && q.u >= 0 && q.v >= 0 && q.u <= S.current.width && q.v <= S.current.height) measure(q.u, q.v);
});

canvas.addEventListener('wheel', (ev) => {
  ev.preventDefault();
  const r = canvas.getBoundingClientRect();
  zoomAt(ev.deltaY < 0 ? 1.25 : 0.8, ev.clientX - r.left, ev.clientY - r.top);
}, { passive: false });

window.addEventListener('keydown', (ev) => {
  if (ev.target instanceof HTMLInputElement && ev.target.type !== 'checkbox') {
    if (ev.key === 'Enter' || ev.key === 'Escape') ev.target.blur();
    return;
  }
  if ((ev.ctrlKey || ev.metaKey) && !ev.altKey) {
    const k = ev.key.toLowerCase();
    if (k === 'z') undoRedo(ev.shiftKey ? 'redo' : 'undo');
    else if (k === 'y') undoRedo('redo');
    else return;
    ev.preventDefault();
    return;
  }
  const c = { x: canvas.width / 2, y: canvas.height / 2 };
  const i = S.images.findIndex((x) => S.current && x.name === S.current.name);
  switch (ev.key) {
    case '+': case '=': zoomAt(1.5, c.x, c.y); break;
    case '-': zoomAt(1 / 1.5, c.x, c.y); break;
    case '0': fit(); break;
    case '1': zoomAt(1 / S.view.scale, c.x, c.y); break;
    case 'ArrowLeft': S.view.ox += 50; draw(); break;
    case 'ArrowRight': S.view.ox -= 50; draw(); break;
    case 'ArrowUp': S.view.oy += 50; draw(); break;
    case 'ArrowDown': S.view.oy -= 50; draw(); break;
    case 'n': case 'N': if (i >= 0) show(S.images[(i + 1) % S.images.length].name); break;
    case 'p': case 'P': if (i >= 0) show(S.images[(i - 1 + S.images.length) % S.images.length].name); break;
    case 'Delete': case 'Backspace': if (S.selected) remove(S.selected); break;
    case 'c': case 'C': $('centring').checked = !$('centring').checked; break;
    case 'e': case 'E': $('epipolar').checked = !$('epipolar').checked; draw(); break;
    case 'b': case 'B': $('backproj').checked = !$('backproj').checked; draw(); break;
    default: return;
  }
  ev.preventDefault();
});

for (const id of ['epipolar', 'backproj']) $(id).addEventListener('change', draw);
$('undo').onclick = () => undoRedo('undo');
$('redo').onclick = () => undoRedo('redo');
$('stop').onclick = stopServer;

$('export').onclick = async () => {
  try {
    const r = await api('/api/export', { method: 'POST' });
    status(`exported ${r.rows} measurements to ${r.path}` + (r.backup ? ` (previous file kept as ${r.backup})` : ''));
    $('export').dataset.done = String(r.rows);
  } catch (e) { status(e.message, true); }
};

async function imported(r) {
  status(`imported: ${r.added} added, ${r.replaced} replaced, ${r.unchanged} unchanged` + (r.unknown_photos ? `, ${r.unknown_photos} unknown photos` : ''));
  await loadProject();
  if (S.current) await show(S.current.name);
}

$('import-project').onclick = async () => {
  try { await imported(await api('/api/import?from=project', { method: 'POST' })); } catch (e) { status(e.message, true); }
};

$('import-file').onchange = async (ev) => {
  const f = ev.target.files[0];
  if (!f) return;
  try { await imported(await api('/api/import', { method: 'POST', headers: { 'Content-Type': 'text/csv' }, body: await f.text() })); } catch (e) { status(e.message, true); }
  ev.target.value = '';
};

window.addEventListener('resize', resize);

// For scripted use (the browser test): image ↔ client coordinates and the state.
window.packmap = {
  state: S,
  imageToClient(u, v) { const r = canvas.getBoundingClientRect(); const p = toScreen(u, v); return { x: r.left + p.x, y: r.top + p.y }; },
  show,
  zoomAt,
};

(async () => {
  try {
    resize();
    await loadProject();
    if (S.images.length) await show(S.images[0].name);
    S.ready = true;
  } catch (e) { status(e.message, true); }
})();
