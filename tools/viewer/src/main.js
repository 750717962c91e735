// The page `wavefit view` writes: a three.js scene of one fit (or two, side by side or
// overlaid), a transport bar and a plot of the per-frame marker RMS with the fit's events.
// State that matters for a reproducible picture comes from the URL hash (data.js parseHash).

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import {
  readData, frameAt, stepFrame, markerAt, guessUpAxis, parseHash, formatHash,
} from './data.js';
import { FIT_COLOURS, FitView, labRotation } from './fit_view.js';

const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 4];
const CSS = `
html, body { margin: 0; height: 100%; background: #1d2127; color: #dde3ea;
  font: 13px/1.35 system-ui, "DejaVu Sans", sans-serif; overflow: hidden; }
#wf-root { display: flex; flex-direction: column; height: 100%; }
#wf-view { position: relative; flex: 1; min-height: 120px; }
#wf-view canvas { display: block; width: 100%; height: 100%; }
.wf-label { position: absolute; top: 6px; padding: 2px 8px; background: rgba(0,0,0,0.45); border-radius: 4px;
  pointer-events: none; white-space: nowrap; }
#wf-info { position: absolute; right: 8px; bottom: 8px; max-width: 420px; padding: 6px 10px;
  background: rgba(0,0,0,0.6); border-radius: 4px; display: none; }
#wf-bar { display: flex; gap: 10px; align-items: center; padding: 6px 10px; background: #262b33; }
#wf-bar input[type=range] { flex: 1; }
#wf-bar button, #wf-bar select { background: #394150; color: #eef; border: 1px solid #4a5363; border-radius: 4px;
  padding: 2px 8px; font: inherit; }
#wf-time { font-variant-numeric: tabular-nums; min-width: 150px; }
#wf-plot { height: 150px; display: block; width: 100%; cursor: crosshair; background: #20252c; }
#wf-error { padding: 20px; color: #ff9d8a; font-size: 15px; }
#wf-legend { position: absolute; left: 8px; bottom: 8px; padding: 4px 8px; background: rgba(0,0,0,0.45);
  border-radius: 4px; font-size: 12px; pointer-events: none; }
#wf-legend span { display: inline-block; margin-left: 10px; }
`;

function element(tag, attributes = {}, parent = null) {
  const e = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (key === 'text') e.textContent = value;
    else e.setAttribute(key, value);
  }
  if (parent) parent.appendChild(e);
  return e;
}

function drawPlot(canvas, data, t, events) {
  const ratio = window.devicePixelRatio || 1;
  const width = canvas.clientWidth, height = canvas.clientHeight;
  if (canvas.width !== Math.round(width * ratio) || canvas.height !== Math.round(height * ratio)) {
    canvas.width = Math.round(width * ratio);
    canvas.height = Math.round(height * ratio);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, width, height);
  const left = 52, right = 12, top = 22, bottom = 22;
  const times = data.fits[0].times;
  const t0 = times[0], t1 = times[times.length - 1] > t0 ? times[times.length - 1] : t0 + 1;
  let maxRms = 0;
  for (const fit of data.fits) for (const v of fit.frame_rms) maxRms = Math.max(maxRms, v);
  // A round tick step (1, 2 or 5 times a power of ten) with four or five ticks.
  const rawStep = Math.max(maxRms * 1000, 1) / 4;
  const power = 10 ** Math.floor(Math.log10(rawStep));
  const tick = [1, 2, 5, 10].map((m) => m * power).find((s) => s >= rawStep);
  const ticks = Math.ceil(Math.max(maxRms * 1000, 1) / tick);
  const maxMm = ticks * tick;
  const x = (time) => left + (time - t0) / (t1 - t0) * (width - left - right);
  const y = (mm) => height - bottom - mm / maxMm * (height - top - bottom);
  ctx.strokeStyle = '#3a424e';
  ctx.fillStyle = '#9aa6b4';
  ctx.font = '11px system-ui, "DejaVu Sans", sans-serif';
  ctx.lineWidth = 1;
  for (let i = 0; i <= ticks; ++i) {
    const mm = tick * i;
    ctx.beginPath();
    ctx.moveTo(left, y(mm));
    ctx.lineTo(width - right, y(mm));
    ctx.stroke();
    ctx.fillText(`${Number(mm.toPrecision(3))}`, 8, y(mm) + 4);
  }
  ctx.fillText('marker RMS, mm', left + 4, 12);
  ctx.fillText(`${t0.toFixed(2)} s`, left, height - 6);
  ctx.fillText(`${t1.toFixed(2)} s`, width - right - 40, height - 6);
  // Events: a band at the top per span, a tick for an instant.
  const kindColour = { position_limit: '#e05d5d', velocity_limit: '#d08fe0', data_quality: '#e0c45d', contacts: '#5dc4e0' };
  for (const e of events) {
    ctx.fillStyle = kindColour[e.kind] || '#c0c0c0';
    const xa = x(e.start), xb = Math.max(x(e.end), xa + 2);
    ctx.globalAlpha = 0.25;
    ctx.fillRect(xa, top, xb - xa, height - top - bottom);
    ctx.globalAlpha = 1;
    ctx.fillRect(xa, top - 6, xb - xa, 5);
  }
  // The first fit last, on top; the second dashed, so two close curves both show.
  [...data.fits.keys()].reverse().forEach((i) => {
    const fit = data.fits[i];
    ctx.strokeStyle = `#${FIT_COLOURS[i % FIT_COLOURS.length].toString(16).padStart(6, '0')}`;
    ctx.lineWidth = 1.5;
    ctx.setLineDash(i > 0 ? [5, 4] : []);
    ctx.beginPath();
    fit.times.forEach((time, k) => {
      const px = x(time), py = y(fit.frame_rms[k] * 1000);
      if (k === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    });
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = ctx.strokeStyle;
    ctx.fillText(`${i > 0 ? '- - ' : '— '}${fit.label}`, left + 120 + 220 * i, 12);
  });
  ctx.strokeStyle = '#ffffff';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(x(t), top - 8);
  ctx.lineTo(x(t), height - bottom);
  ctx.stroke();
  return { x, t0, t1, left, right, width };
}

function start() {
  const style = element('style', { text: CSS }, document.head);
  style.id = 'wf-style';
  let data;
  try {
    data = readData(document.getElementById('wavefit-data').textContent);
  } catch (e) {
    element('div', { id: 'wf-error', text: e.message }, document.body);
    throw e;
  }
  const fits = data.fits;
  const root = element('div', { id: 'wf-root' }, document.body);
  const view = element('div', { id: 'wf-view' }, root);
  const info = element('div', { id: 'wf-info' }, view);
  const legend = element('div', { id: 'wf-legend' }, view);
  legend.innerHTML = '<span>&#9679; measured</span><span>&#9711; fitted</span>' +
    '<span style="color:#9a9a9a">&#9711; fitted, marker in a gap</span>' +
    '<span><b style="color:#3d3">&#8212;</b>&#8201;<b style="color:#fd3">&#8212;</b>&#8201;<b style="color:#f33">&#8212;</b> error 10 / 25 / 50 mm</span>' +
    '<span>click a marker</span>';
  const bar = element('div', { id: 'wf-bar' }, root);
  const play = element('button', { id: 'wf-play', title: 'Play/pause (space)', text: 'Pause' }, bar);
  const slider = element('input', { id: 'wf-slider', type: 'range', min: 0, max: fits[0].numFrames - 1, step: 1, value: 0 }, bar);
  const timeText = element('span', { id: 'wf-time' }, bar);
  const speedSelect = element('select', { id: 'wf-speed', title: 'Speed' }, bar);
  for (const s of SPEEDS) element('option', { value: s, text: `${s}x` }, speedSelect);
  const cameraSelect = element('select', { id: 'wf-camera', title: 'Camera' }, bar);
  for (const c of ['iso', 'front', 'side', 'top']) element('option', { value: c, text: c }, cameraSelect);
  let layoutSelect = null;
  if (fits.length > 1) {
    layoutSelect = element('select', { id: 'wf-layout', title: 'Two fits' }, bar);
    element('option', { value: 'side', text: 'side by side' }, layoutSelect);
    element('option', { value: 'overlay', text: 'overlaid' }, layoutSelect);
  }
  const plot = element('canvas', { id: 'wf-plot' }, root);

  const initial = parseHash(location.hash);
  const state = {
    t: fits[0].times[0], playing: true, speed: 1, camera: 'iso', layout: 'side', hide: [],
  };
  const up = initial.up !== undefined ? initial.up : guessUpAxis(fits[0]);

  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  view.insertBefore(renderer.domElement, info);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1d2127);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404850, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, 6, 4);
  scene.add(sun);
  const lab = new THREE.Group();
  lab.quaternion.copy(labRotation(up));
  scene.add(lab);
  const fitViews = fits.map((fit, i) => new FitView(fit, i, lab));
  const labels = fitViews.map((fv) => element('div', { class: 'wf-label' }, view));

  // The floor under the lowest marker of the clip, centred on the motion.
  const box = new THREE.Box3();
  const point = new THREE.Vector3();
  for (const fit of fits) {
    for (let i = 0; i < fit.fitted.length; i += 3) {
      point.set(fit.fitted[i], fit.fitted[i + 1], fit.fitted[i + 2]).applyQuaternion(lab.quaternion);
      box.expandByPoint(point);
    }
  }
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const gridSize = Math.max(4, Math.ceil(Math.max(size.x, size.z) + 2));
  const grid = new THREE.GridHelper(gridSize, gridSize * 2, 0x55606e, 0x343b45);
  grid.position.set(Math.round(centre.x), box.min.y, Math.round(centre.z));
  scene.add(grid);

  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(centre.x, box.min.y + Math.min(size.y, 2.2) * 0.5, centre.z);
  const setCamera = (name) => {
    state.camera = name;
    cameraSelect.value = name;
    const directions = { iso: [1, 0.55, 1], front: [0, 0.12, 1], side: [1, 0.12, 0], top: [0, 1, 0.0001] };
    const direction = new THREE.Vector3(...directions[name]).normalize();
    const radius = Math.max(1.2, 0.5 * Math.hypot(size.x, size.y, size.z));
    const distance = radius / Math.tan(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.05;
    camera.position.copy(controls.target).addScaledVector(direction, distance);
    controls.update();
  };

  let dirty = true;
  controls.addEventListener('change', () => { dirty = true; });

  const frameOf = (fit) => frameAt(fit.times, state.t);
  const visibleFits = () => {
    if (fits.length === 1 || state.layout === 'overlay') return [fitViews.map((fv) => fv.index)];
    return fitViews.map((fv) => [fv.index]);
  };

  function resize() {
    const w = view.clientWidth, h = view.clientHeight;
    renderer.setSize(w, h, false);
    dirty = true;
  }
  window.addEventListener('resize', resize);

  let events = [];
  for (const fit of fits) events = events.concat(fit.events);

  function updateFrame() {
    for (const fv of fitViews) {
      const k = frameOf(fv.fit);
      if (k !== fv.frame) fv.setFrame(k);
    }
    const k0 = fitViews[0].frame;
    slider.value = k0;
    timeText.textContent = `${state.t.toFixed(3)} s  frame ${k0 + 1}/${fits[0].numFrames}`;
    play.textContent = state.playing ? 'Pause' : 'Play';
    drawPlot(plot, data, fits[0].times[k0], events);
    dirty = true;
  }

  function setTime(t) {
    const times = fits[0].times;
    state.t = Math.min(times[times.length - 1], Math.max(times[0], t));
    updateFrame();
  }

  function writeHash() {
    const text = formatHash({ t: state.t, paused: !state.playing, camera: state.camera,
      speed: state.speed, layout: fits.length > 1 ? state.layout : undefined });
    history.replaceState(null, '', text || location.pathname);
  }

  function applyHash(hash) {
    const h = parseHash(hash);
    if (h.camera) setCamera(h.camera);
    if (h.speed) {
      state.speed = h.speed;
      speedSelect.value = String(SPEEDS.includes(h.speed) ? h.speed : 1);
    }
    if (h.layout && layoutSelect) {
      state.layout = h.layout;
      layoutSelect.value = h.layout;
    }
    if (h.paused !== undefined) state.playing = !h.paused;
    state.hide = h.hide || [];
    for (const fv of fitViews) {
      fv.model.visible = !state.hide.includes('model');
      fv.markers.visible = !state.hide.includes('markers');
    }
    grid.visible = !state.hide.includes('grid');
    setTime(h.t !== undefined ? h.t : state.t);
  }

  setCamera('iso');
  speedSelect.value = '1';
  resize();
  applyHash(location.hash);
  window.addEventListener('hashchange', () => applyHash(location.hash));

  play.addEventListener('click', () => {
    state.playing = !state.playing;
    updateFrame();
    writeHash();
  });
  slider.addEventListener('input', () => {
    state.playing = false;
    setTime(fits[0].times[Number(slider.value)]);
    writeHash();
  });
  speedSelect.addEventListener('change', () => { state.speed = Number(speedSelect.value); writeHash(); });
  cameraSelect.addEventListener('change', () => { setCamera(cameraSelect.value); writeHash(); });
  if (layoutSelect) layoutSelect.addEventListener('change', () => { state.layout = layoutSelect.value; dirty = true; writeHash(); });
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLSelectElement) return;
    const times = fits[0].times;
    const k = fitViews[0].frame;
    if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      state.playing = false;
      const steps = (e.key === 'ArrowRight' ? 1 : -1) * (e.shiftKey ? 10 : 1);
      setTime(times[stepFrame(times, k, steps)]);
      writeHash();
      e.preventDefault();
    } else if (e.key === ' ') {
      state.playing = !state.playing;
      updateFrame();
      writeHash();
      e.preventDefault();
    } else if (e.key === 'Home' || e.key === 'End') {
      state.playing = false;
      setTime(e.key === 'Home' ? times[0] : times[times.length - 1]);
      writeHash();
    }
  });

  let plotGeometry = null;
  const scrubPlot = (e) => {
    if (!plotGeometry) return;
    const rect = plot.getBoundingClientRect();
    const px = e.clientX - rect.left;
    const { t0, t1, left, right, width } = plotGeometry;
    state.playing = false;
    setTime(t0 + (px - left) / (width - left - right) * (t1 - t0));
    writeHash();
  };
  let scrubbing = false;
  plot.addEventListener('pointerdown', (e) => { scrubbing = true; scrubPlot(e); });
  window.addEventListener('pointerup', () => { scrubbing = false; });
  plot.addEventListener('pointermove', (e) => {
    if (scrubbing) scrubPlot(e);
    if (!plotGeometry) return;
    const rect = plot.getBoundingClientRect();
    const px = e.clientX - rect.left;
    const near = events.filter((ev) => px >= plotGeometry.x(ev.start) - 3 && px <= plotGeometry.x(ev.end) + 3);
    plot.title = near.map((ev) => `${ev.start.toFixed(2)}-${ev.end.toFixed(2)} s: ${ev.label}`).join('\n');
  });

  // Clicking a marker (its dot or ring) names it, its link and its error in every fit shown.
  const raycaster = new THREE.Raycaster();
  let downAt = null;
  renderer.domElement.addEventListener('pointerdown', (e) => { downAt = [e.clientX, e.clientY]; });
  renderer.domElement.addEventListener('pointerup', (e) => {
    if (!downAt || Math.hypot(e.clientX - downAt[0], e.clientY - downAt[1]) > 4) return;
    const rect = renderer.domElement.getBoundingClientRect();
    const groups = visibleFits();
    const pane = Math.min(groups.length - 1, Math.floor((e.clientX - rect.left) / rect.width * groups.length));
    const paneWidth = rect.width / groups.length;
    const ndc = new THREE.Vector2(((e.clientX - rect.left - pane * paneWidth) / paneWidth) * 2 - 1,
      -((e.clientY - rect.top) / rect.height) * 2 + 1);
    camera.aspect = paneWidth / rect.height;
    camera.updateProjectionMatrix();
    raycaster.setFromCamera(ndc, camera);
    const targets = [];
    for (const i of groups[pane]) targets.push(...fitViews[i].dots.filter((d) => d.visible), ...fitViews[i].rings);
    const hit = raycaster.intersectObjects(targets, false)[0];
    if (!hit) {
      info.style.display = 'none';
      return;
    }
    const j = hit.object.userData.marker;
    const lines = [];
    for (const fv of fitViews) {
      if (j >= fv.fit.numMarkers) continue;
      const m = markerAt(fv.fit, fv.frame, j);
      lines.push(`${fv.fit.label}: ${m.error === null ? 'in a gap (not measured)' : `error ${(m.error * 1000).toFixed(1)} mm`}`);
    }
    const m = markerAt(fitViews[hit.object.userData.fit].fit, 0, j);
    info.innerHTML = '';
    element('b', { text: m.name }, info);
    element('span', { text: ` on link ${m.link}` }, info);
    for (const line of lines) element('div', { text: line }, info);
    info.style.display = 'block';
    info.dataset.marker = m.name;
  });

  // Screen boxes of what moves, per pane, in CSS pixels of the page (for the browser test).
  function screenBoxes() {
    const rect = renderer.domElement.getBoundingClientRect();
    const groups = visibleFits();
    const paneWidth = rect.width / groups.length;
    camera.aspect = paneWidth / rect.height;
    camera.updateProjectionMatrix();
    lab.updateMatrixWorld(true);
    return groups.map((group, pane) => {
      const b = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity };
      for (const i of group) {
        for (const p of fitViews[i].keyPoints()) {
          const v = p.applyMatrix4(lab.matrixWorld).project(camera);
          const sx = rect.left + pane * paneWidth + (v.x + 1) / 2 * paneWidth, sy = rect.top + (1 - v.y) / 2 * rect.height;
          b.x0 = Math.min(b.x0, sx); b.x1 = Math.max(b.x1, sx); b.y0 = Math.min(b.y0, sy); b.y1 = Math.max(b.y1, sy);
        }
      }
      return b;
    });
  }

  let last = performance.now();
  let rendered = 0;
  function animate(now) {
    // Real time, except after a pause of the page (a hidden tab) longer than a quarter second.
    const dt = Math.min(0.25, (now - last) / 1000);
    last = now;
    if (state.playing) {
      const times = fits[0].times;
      let t = state.t + dt * state.speed;
      if (t > times[times.length - 1]) t = times[0];
      state.t = t;
      updateFrame();
    }
    if (dirty) {
      const rect = renderer.domElement.getBoundingClientRect();
      const groups = visibleFits();
      const w = rect.width / groups.length, h = rect.height;
      renderer.setScissorTest(true);
      groups.forEach((group, pane) => {
        for (const fv of fitViews) fv.group.visible = group.includes(fv.index);
        camera.aspect = w / h;
        camera.updateProjectionMatrix();
        for (const fv of fitViews) fv.faceCamera(camera, lab.quaternion);
        renderer.setViewport(pane * w, 0, w, h);
        renderer.setScissor(pane * w, 0, w, h);
        renderer.render(scene, camera);
      });
      for (const fv of fitViews) fv.group.visible = true;
      labels.forEach((label, i) => {
        const fv = fitViews[i];
        const pane = groups.findIndex((g) => g.includes(i));
        const inPane = groups[pane].indexOf(i);
        label.style.left = `${pane * w + 8}px`;
        label.style.top = `${6 + inPane * 24}px`;
        label.style.color = `#${FIT_COLOURS[i % FIT_COLOURS.length].toString(16).padStart(6, '0')}`;
        const rms = fv.fit.frame_rms[fv.frame] * 1000;
        let gaps = 0;
        for (let j = 0; j < fv.fit.numMarkers; ++j) if (markerAt(fv.fit, fv.frame, j).measured === null) ++gaps;
        label.textContent = `${fv.fit.label}: marker RMS ${rms.toFixed(1)} mm at this frame` +
          `${gaps ? ` (${gaps} of ${fv.fit.numMarkers} markers in gaps)` : ''}, ` +
          `${((fv.fit.report.marker_rms_m || 0) * 1000).toFixed(1)} mm overall`;
      });
      plotGeometry = drawPlot(plot, data, fits[0].times[fitViews[0].frame], events);
      dirty = false;
      ++rendered;
    }
    window.wavefitViewer.rendered = rendered;
    requestAnimationFrame(animate);
  }
  window.wavefitViewer = {
    rendered: 0,
    state: () => ({ t: state.t, frame: fitViews[0].frame, playing: state.playing, camera: state.camera, layout: state.layout }),
    screenBoxes,
    canvasRect: () => renderer.domElement.getBoundingClientRect().toJSON(),
    // Where fit i's fitted marker j is drawn, in CSS pixels of the page.
    markerScreenPosition: (i, j) => {
      const rect = renderer.domElement.getBoundingClientRect();
      const groups = visibleFits();
      const pane = groups.findIndex((g) => g.includes(i));
      const paneWidth = rect.width / groups.length;
      camera.aspect = paneWidth / rect.height;
      camera.updateProjectionMatrix();
      lab.updateMatrixWorld(true);
      const v = fitViews[i].rings[j].position.clone().applyMatrix4(lab.matrixWorld).project(camera);
      return { x: rect.left + pane * paneWidth + (v.x + 1) / 2 * paneWidth, y: rect.top + (1 - v.y) / 2 * rect.height,
               name: fits[i].markers[j].name };
    },
    setTime,
  };
  requestAnimationFrame(animate);
}

start();
