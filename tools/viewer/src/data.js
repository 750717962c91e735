// The page's data, apart from any drawing: reading the JSON that `wavefit view` embeds
// (core/export/view_data.h describes it), mapping times to frames, the URL hash state and the
// timeline's events. Plain functions, so node's test runner checks them without a browser.

export const CAMERAS = ['iso', 'front', 'side', 'top'];
export const LAYOUTS = ['side', 'overlay'];

function fail(message) {
  throw new Error(`wavefit view data: ${message}`);
}

function checkLength(fit, key, expected) {
  const value = fit[key];
  if (!Array.isArray(value) || value.length !== expected) {
    fail(`fit '${fit.label}': "${key}" has ${Array.isArray(value) ? value.length : 'no'} values, expected ${expected}`);
  }
}

// Integers in steps -> Float32Array, null -> NaN (a gap).
function decode(values, step) {
  const out = new Float32Array(values.length);
  for (let i = 0; i < values.length; ++i) out[i] = values[i] === null ? NaN : values[i] * step;
  return out;
}

// Parses and checks the embedded JSON and decodes the per-frame arrays (metres; measured and
// errors NaN in gaps); each fit gains numFrames, numBodies, numMarkers and events.
export function readData(text) {
  let data;
  try {
    data = JSON.parse(text);
  } catch (e) {
    fail(`not JSON (${e.message})`);
  }
  if (!data || data.version !== 1 || !Array.isArray(data.fits) || data.fits.length === 0) {
    fail('expected {"version": 1, "fits": [...]} with at least one fit');
  }
  for (const fit of data.fits) {
    if (!Array.isArray(fit.times) || fit.times.length === 0) fail(`fit '${fit.label}': no frame times`);
    for (let i = 1; i < fit.times.length; ++i) {
      if (!(fit.times[i] > fit.times[i - 1])) fail(`fit '${fit.label}': frame times not increasing at ${i}`);
    }
    if (!Array.isArray(fit.bodies) || !Array.isArray(fit.markers)) fail(`fit '${fit.label}': no bodies or markers`);
    const frames = fit.times.length, bodies = fit.bodies.length, markers = fit.markers.length;
    checkLength(fit, 'poses', frames * bodies * 7);
    checkLength(fit, 'measured', frames * markers * 3);
    checkLength(fit, 'fitted', frames * markers * 3);
    checkLength(fit, 'errors', frames * markers);
    checkLength(fit, 'frame_rms', frames);
    const length = data.length_step_m, unit = data.unit_step;
    if (!(length > 0) || !(unit > 0)) fail('no "length_step_m" or "unit_step"');
    const poses = decode(fit.poses, length);
    for (let i = 0; i < poses.length; i += 7) {
      for (let c = 3; c < 7; ++c) poses[i + c] = fit.poses[i + c] * unit;
    }
    fit.poses = poses;
    fit.measured = decode(fit.measured, length);
    fit.fitted = decode(fit.fitted, length);
    fit.errors = decode(fit.errors, length);
    fit.frame_rms = decode(fit.frame_rms, length);
    fit.numFrames = frames;
    fit.numBodies = bodies;
    fit.numMarkers = markers;
    fit.events = collectEvents(fit);
  }
  return data;
}

// The frame shown at time t (s, on the fit's clock): the last frame at or before t, so stepping
// through frame times lands on each frame exactly; clamped to the clip.
export function frameAt(times, t) {
  if (!(t > times[0])) return 0;
  const last = times.length - 1;
  if (t >= times[last]) return last;
  // Half a microsecond absorbs times printed with rounding (#t=1.25 at 120 Hz is frame 150).
  const target = t + 5e-7;
  let lo = 0, hi = last;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= target) lo = mid;
    else hi = mid;
  }
  return times[hi] <= target ? hi : lo;
}

// Frame k +/- steps, clamped.
export function stepFrame(times, frame, steps) {
  return Math.min(times.length - 1, Math.max(0, frame + steps));
}

// Positions and error of marker j at frame k; measured and error are null while occluded.
export function markerAt(fit, k, j) {
  const i = (k * fit.numMarkers + j) * 3;
  const m = fit.measured;
  const measured = Number.isNaN(m[i]) ? null : [m[i], m[i + 1], m[i + 2]];
  const error = fit.errors[k * fit.numMarkers + j];
  return {
    name: fit.markers[j].name,
    link: fit.markers[j].link,
    measured,
    fitted: [fit.fitted[i], fit.fitted[i + 1], fit.fitted[i + 2]],
    error: Number.isNaN(error) ? null : error,
  };
}

// Body b's pose at frame k: position [x, y, z] and quaternion [x, y, z, w].
export function poseAt(fit, k, b) {
  const i = (k * fit.numBodies + b) * 7;
  const p = fit.poses;
  return { position: [p[i], p[i + 1], p[i + 2]], quaternion: [p[i + 3], p[i + 4], p[i + 5], p[i + 6]] };
}

// The lab's vertical axis (0 x, 1 y, 2 z): C3D captures are usually Z-up, OpenSim's TRCs Y-up.
// A standing or moving person spans more along the vertical than across, so at the first frame
// the axis of largest extent of the fitted markers is taken.
export function guessUpAxis(fit) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let j = 0; j < fit.numMarkers; ++j) {
    for (let c = 0; c < 3; ++c) {
      const v = fit.fitted[j * 3 + c];
      lo[c] = Math.min(lo[c], v);
      hi[c] = Math.max(hi[c], v);
    }
  }
  const extent = hi.map((h, c) => h - lo[c]);
  // Ties and a lying performer are rare; x is least likely up in either convention.
  return extent[2] >= extent[1] ? (extent[2] >= extent[0] ? 2 : 0) : (extent[1] >= extent[0] ? 1 : 0);
}

// Timeline events: the joint limit violations computed from the trajectory, and the event
// sections of report.json when the fit wrote them ("events", "data_quality", "contacts"), each
// as a list of objects with a time or span and a label. Sorted by start.
export function collectEvents(fit) {
  const events = [];
  for (const e of fit.limit_events || []) {
    events.push({ kind: e.kind, label: `${e.label} (${e.kind.replace('_', ' ')}, worst ${e.worst.toFixed(3)})`,
                  start: e.start_s, end: e.end_s });
  }
  const report = fit.report || {};
  const sections = [['events', report.events], ['data_quality', report.data_quality], ['contacts', report.contacts]];
  for (const [section, value] of sections) {
    let list = value;
    if (list && !Array.isArray(list) && typeof list === 'object') list = list.events || list.contacts || [];
    if (!Array.isArray(list)) continue;
    for (const item of list) {
      if (!item || typeof item !== 'object') continue;
      const start = firstNumber(item, ['start_s', 'start_time_s', 't', 'time_s', 'time']);
      if (start === null) continue;
      const end = firstNumber(item, ['end_s', 'end_time_s']);
      const name = ['label', 'name', 'kind', 'type', 'marker', 'foot', 'body'].map((k) => item[k]).find((v) => typeof v === 'string');
      events.push({ kind: section === 'events' ? (item.kind || 'event') : section, label: name || section,
                    start, end: end === null ? start : end });
    }
  }
  return events.sort((a, b) => a.start - b.start);
}

function firstNumber(item, keys) {
  for (const key of keys) {
    if (typeof item[key] === 'number' && Number.isFinite(item[key])) return item[key];
  }
  return null;
}

// "#t=1.25&paused=1&camera=front" -> {t: 1.25, paused: true, camera: 'front'}; unknown or bad
// values are dropped so a typo falls back to the default.
export function parseHash(hash) {
  const state = {};
  const text = (hash || '').replace(/^#/, '');
  for (const part of text.split('&')) {
    if (!part) continue;
    const eq = part.indexOf('=');
    const key = decodeURIComponent(eq < 0 ? part : part.slice(0, eq));
    const value = eq < 0 ? '' : decodeURIComponent(part.slice(eq + 1));
    if (key === 't' || key === 'speed') {
      const number = Number(value);
      if (value !== '' && Number.isFinite(number) && (key === 't' || number > 0)) state[key] = number;
    } else if (key === 'paused') {
      state.paused = value === '' || value === '1' || value === 'true';
    } else if (key === 'camera' && CAMERAS.includes(value)) {
      state.camera = value;
    } else if (key === 'layout' && LAYOUTS.includes(value)) {
      state.layout = value;
    } else if (key === 'up' && ['x', 'y', 'z'].includes(value)) {
      state.up = 'xyz'.indexOf(value);
    } else if (key === 'hide') {
      state.hide = value.split(',').filter(Boolean);
    }
  }
  return state;
}

export function formatHash(state) {
  const parts = [];
  if (state.t !== undefined) parts.push(`t=${Number(state.t.toFixed(4))}`);
  if (state.paused) parts.push('paused=1');
  if (state.camera) parts.push(`camera=${state.camera}`);
  if (state.speed !== undefined && state.speed !== 1) parts.push(`speed=${state.speed}`);
  if (state.layout) parts.push(`layout=${state.layout}`);
  return parts.length ? `#${parts.join('&')}` : '';
}

// Marker error colour: green up to 10 mm, through yellow at 25 mm to red from 50 mm.
export function errorColor(errorM) {
  const mm = errorM * 1000;
  const ramp = (a, b, x) => Math.min(1, Math.max(0, (x - a) / (b - a)));
  if (mm <= 25) return [ramp(10, 25, mm), 0.85, 0.2];
  return [1, 0.85 * (1 - ramp(25, 50, mm)), 0.2 * (1 - ramp(25, 50, mm))];
}
