// Main thread: the plots' interaction: the surface's readout and zoom, the 3-D view's turning, the fit range dragged
// across the ADEV plot.

import { clearFieldMarks, ui } from './dom.js';
import { adevShown, drawAll, drawSurface3d, surfaceShown, view3d } from './plots.js';
import { run } from './session.js';

/**
 * The point under a mouse event in the plot's own (CSS-pixel) coordinates, `scale` device pixels each.
 * @returns {[number, number]}
 */
function canvasPoint(canvas, event, scale) {
  const r = canvas.getBoundingClientRect();
  return [(event.clientX - r.left) * (canvas.width / scale / r.width), (event.clientY - r.top) * (canvas.height / scale / r.height)];
}

function pointOnSurface(event) {
  return canvasPoint(ui.plotSurface, event, surfaceShown ? surfaceShown.frame.scale : 1);
}

/** Time (s) and τ (s) under a point of the surface, or null outside its plotting area. */
function surfaceAt([px, py]) {
  const f = surfaceShown && surfaceShown.frame;
  if (!f || px < f.x || px >= f.x + f.width || py < f.y || py >= f.y + f.height) return null;
  const t = f.t0 + ((px - f.x) / f.width) * (f.t1 - f.t0);
  const tau = Math.exp(Math.log(f.tauHi) - ((py - f.y) / f.height) * (Math.log(f.tauHi) - Math.log(f.tauLo)));
  return { t, tau };
}

function nearest(values, x, map = (v) => v) {
  let best = 0;
  for (let i = 1; i < values.length; i++) if (Math.abs(map(values[i]) - map(x)) < Math.abs(map(values[best]) - map(x))) best = i;
  return best;
}

function showReadout(event) {
  const at = surfaceAt(pointOnSurface(event));
  if (!at) return;
  const s = surfaceShown;
  const k = nearest(s.tCentre, at.t);
  const j = nearest(s.tau, at.tau, Math.log);
  const v = s.values[k * s.tau.length + j];
  ui.readout.textContent = `window ${s.k[k]} (centre ${s.tCentre[k].toFixed(2)} s), τ = ${s.tau[j].toPrecision(3)} s: ${s.quantity} ${Number.isFinite(v) ? v.toPrecision(4) : 'none (too few valid terms)'}`;
}

function turn3d(dYaw, dPitch) {
  view3d.yaw += dYaw;
  view3d.pitch = Math.min(1.5, Math.max(0, view3d.pitch + dPitch));
  const d = view3d.drawn;
  if (d && !view3d.pending) {
    view3d.pending = true;
    requestAnimationFrame(() => {
      view3d.pending = false;
      drawSurface3d(d.tCentre, d.tau, d.values, d.quantity);
    });
  }
}

function zoomTo(current, view) {
  current.view = view;
  ui.zoomReset.disabled = !view;
  drawAll(current);
}

// Dragging across the ADEV plot sets the fit's τ range.
function adevTauAt(event) {
  const f = adevShown;
  if (!f) return null;
  const [px] = canvasPoint(ui.adev, event, f.scale);
  if (px < f.x || px > f.x + f.width) return null;
  return Math.exp(Math.log(f.tauLo) + ((px - f.x) / f.width) * (Math.log(f.tauHi) - Math.log(f.tauLo)));
}
let fitDragFrom = null;
ui.adev.addEventListener('mousedown', (e) => {
  fitDragFrom = adevTauAt(e);
});
ui.adev.addEventListener('mouseup', (e) => {
  const to = adevTauAt(e);
  // A click is not a range: at least 2 % of the axis.
  if (run && fitDragFrom && to && Math.abs(Math.log(to / fitDragFrom)) > 0.02 * Math.log(adevShown.tauHi / adevShown.tauLo)) {
    ui.fitLo.value = Math.min(fitDragFrom, to).toPrecision(3);
    ui.fitHi.value = Math.max(fitDragFrom, to).toPrecision(3);
    clearFieldMarks();
    drawAll(run);
  }
  fitDragFrom = null;
});
ui.plotSurface.addEventListener('mousemove', showReadout);
let turning = null;
ui.surface3d.addEventListener('mousedown', (e) => {
  turning = [e.clientX, e.clientY];
});
window.addEventListener('mousemove', (e) => {
  if (!turning) return;
  turn3d((e.clientX - turning[0]) * 0.01, (e.clientY - turning[1]) * 0.01);
  turning = [e.clientX, e.clientY];
});
window.addEventListener('mouseup', () => {
  turning = null;
});
ui.surface3d.addEventListener('keydown', (e) => {
  const turns = { ArrowLeft: [-0.1, 0], ArrowRight: [0.1, 0], ArrowUp: [0, -0.1], ArrowDown: [0, 0.1] };
  if (!turns[e.key]) return;
  e.preventDefault();
  turn3d(...turns[e.key]);
});
// Dragging across the surface zooms both time plots to that stretch; "Whole record" (or a double click) undoes it.
let dragFrom = null;
ui.plotSurface.addEventListener('mousedown', (e) => {
  dragFrom = surfaceAt(pointOnSurface(e));
});
ui.plotSurface.addEventListener('mouseup', (e) => {
  const to = surfaceAt(pointOnSurface(e));
  if (run && dragFrom && to && Math.abs(to.t - dragFrom.t) > 0) {
    const f = surfaceShown.frame;
    // A click is not a zoom: at least 1 % of the width.
    if (Math.abs(to.t - dragFrom.t) > 0.01 * (f.t1 - f.t0)) zoomTo(run, [Math.min(dragFrom.t, to.t), Math.max(dragFrom.t, to.t)]);
  }
  dragFrom = null;
});
ui.plotSurface.addEventListener('dblclick', () => run && zoomTo(run, null));
// The same from the keyboard: + and − halve and double the span shown, ← → move it by a quarter, 0 shows all.
ui.plotSurface.addEventListener('keydown', (e) => {
  const f = surfaceShown && surfaceShown.frame;
  if (!run || !f) return;
  const [from, to] = run.view || [f.t0, f.t1];
  const [mid, half] = [(from + to) / 2, (to - from) / 2];
  const views = {
    '+': [mid - half / 2, mid + half / 2], '=': [mid - half / 2, mid + half / 2], '-': [mid - 2 * half, mid + 2 * half],
    ArrowLeft: [from - half / 2, to - half / 2], ArrowRight: [from + half / 2, to + half / 2], 0: null,
  };
  if (!(e.key in views)) return;
  e.preventDefault();
  zoomTo(run, views[e.key]);
});
ui.zoomReset.addEventListener('click', () => run && zoomTo(run, null));
