// The HTML report's style sheet and viewer script (report_page.h). Both are plain text inlined
// into the page: the report loads nothing, so it opens from a file, offline, and in CI.
#include "report_page.h"

namespace sandref::compare::detail {

const char* const kReportCss = R"CSS(
:root { color-scheme: light; }
body { font: 14px/1.4 system-ui, sans-serif; margin: 16px 24px; color: #1d1d1f; background: #fafafa; }
h1 { font-size: 20px; margin: 0 0 4px; }
h2 { font-size: 16px; margin: 24px 0 8px; }
code { font: 12px ui-monospace, monospace; background: #eee; padding: 1px 4px; border-radius: 3px; }
table { border-collapse: collapse; font-size: 13px; }
th, td { padding: 3px 8px; border-bottom: 1px solid #ddd; text-align: right; white-space: nowrap; }
th:first-child, td:first-child, td.l { text-align: left; }
td.vals { text-align: left; white-space: normal; max-width: 60em; font-size: 12px; }
tr.go { cursor: pointer; }
tr.go:hover { background: #e8f0fe; }
.PASS { color: #1a7f37; font-weight: 600; }
.WARNING { color: #9a6700; font-weight: 600; }
.FAIL { color: #cf222e; font-weight: 600; }
.controls { display: flex; flex-wrap: wrap; gap: 8px; align-items: center; margin-bottom: 8px; }
.controls button.on { background: #1d1d1f; color: #fff; }
button { font: inherit; padding: 2px 10px; border: 1px solid #999; border-radius: 4px; background: #fff; cursor: pointer; }
.panes { display: flex; flex-wrap: wrap; gap: 12px; align-items: flex-start; }
.pane { display: flex; flex-direction: column; gap: 4px; }
.pane[hidden], [hidden] { display: none !important; }
.stage { position: relative; overflow: hidden; background: #808080; cursor: grab; user-select: none; }
.stage img, .clip { position: absolute; left: 0; top: 0; }
.stage img { image-rendering: pixelated; max-width: none; pointer-events: none; }
.clip { overflow: hidden; height: 100%; }
.divider { position: absolute; top: 0; width: 1px; height: 100%; background: #ff0; pointer-events: none; }
.box { position: absolute; outline: 1px solid #0ff; pointer-events: none; }
.label { font-size: 12px; color: #555; }
.bar { image-rendering: pixelated; display: block; }
pre.probe { margin: 2px 0 8px; white-space: pre-wrap; }
)CSS";

const char* const kReportJs = R"JS(
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('sandref-data').textContent);
  var W = data.width, H = data.height;
  var ZOOMS = [1 / 8, 1 / 6, 1 / 4, 1 / 3, 1 / 2, 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 64];
  var fit = 0;
  for (var i = 0; i < ZOOMS.length; ++i) {
    if (W * ZOOMS[i] <= 640 && H * ZOOMS[i] <= 480) { fit = i; }
  }
  var VW = Math.max(1, Math.round(W * ZOOMS[fit])), VH = Math.max(1, Math.round(H * ZOOMS[fit]));
  var state = { layer: 0, mode: 'toggle', showTest: false, swipe: 50, zi: fit, x0: 0, y0: 0, box: null };
  var $ = function (id) { return document.getElementById(id); };
  var stages = Array.prototype.slice.call(document.querySelectorAll('.stage'));

  function stored(layer, role) { return $('img-' + layer + '-' + role); }
  function z() { return ZOOMS[state.zi]; }

  function clampView() {
    var vw = VW / z(), vh = VH / z();
    state.x0 = vw >= W ? (W - vw) / 2 : Math.min(Math.max(state.x0, 0), W - vw);
    state.y0 = vh >= H ? (H - vh) / 2 : Math.min(Math.max(state.y0, 0), H - vh);
  }

  function apply() {
    clampView();
    var s = z(), left = -Math.round(state.x0 * s), top = -Math.round(state.y0 * s);
    var w = Math.round(W * s), h = Math.round(H * s);
    stages.forEach(function (st) {
      st.style.width = VW + 'px';
      st.style.height = VH + 'px';
      st.querySelectorAll('img').forEach(function (im) {
        im.style.width = w + 'px';
        im.style.height = h + 'px';
        im.style.left = left + 'px';
        im.style.top = top + 'px';
      });
      var clip = st.querySelector('.clip');
      if (clip) {
        var cw = Math.round(VW * state.swipe / 100);
        clip.style.width = cw + 'px';
        var d = st.querySelector('.divider');
        d.style.left = cw + 'px';
        d.hidden = state.swipe <= 0 || state.swipe >= 100;
      }
      var box = st.querySelector('.box');
      if (state.box) {
        var b = state.box;
        box.hidden = false;
        box.style.left = (left + Math.round(b[0] * s)) + 'px';
        box.style.top = (top + Math.round(b[1] * s)) + 'px';
        box.style.width = Math.max(1, Math.round((b[2] - b[0] + 1) * s)) + 'px';
        box.style.height = Math.max(1, Math.round((b[3] - b[1] + 1) * s)) + 'px';
      } else {
        box.hidden = true;
      }
    });
    var t = $('st-toggle').querySelector('[data-role=test]');
    t.style.visibility = state.showTest ? 'visible' : 'hidden';
    $('lbl-toggle').textContent = state.showTest ? 'test (click or T: reference)' : 'reference (click or T: test)';
    $('zoom').textContent = s >= 1 ? s + '\u00d7' : '1/' + Math.round(1 / s) + '\u00d7';
  }

  function setMode(m) {
    state.mode = m;
    $('pane-toggle').hidden = m !== 'toggle';
    $('pane-swipe').hidden = m !== 'swipe';
    $('pane-ref').hidden = m !== 'side';
    $('pane-test').hidden = m !== 'side';
    document.querySelectorAll('[data-mode]').forEach(function (b) {
      b.classList.toggle('on', b.getAttribute('data-mode') === m);
    });
    apply();
  }

  function setLayer(key) {
    var idx = typeof key === 'number' ? key : data.layers.findIndex(function (l) { return l.name === key; });
    if (idx < 0 || idx >= data.layers.length) { throw new Error('no layer ' + key); }
    state.layer = idx;
    var L = data.layers[idx];
    $('layer').value = String(idx);
    stages.forEach(function (st) {
      st.querySelectorAll('img').forEach(function (im) {
        var role = im.getAttribute('data-role');
        var src = stored(idx, role) || (role === 'test' && L.testSame ? stored(idx, 'ref') : null);
        if (src) { im.src = src.src; }
      });
    });
    // A layer without FLIP has no FLIP image: the pane is hidden and holds no <img>.
    var flipStage = $('st-flip'), flipImg = flipStage.querySelector('img');
    if (L.flip && !flipImg) {
      flipImg = document.createElement('img');
      flipImg.setAttribute('data-role', 'flip');
      flipImg.alt = '';
      flipStage.insertBefore(flipImg, flipStage.firstChild);
    } else if (!L.flip && flipImg) {
      flipStage.removeChild(flipImg);
    }
    if (L.flip) { flipImg.src = stored(idx, 'flip').src; }
    $('pane-flip').hidden = !L.flip;
    $('bar-heat').src = stored(idx, 'bar').src;
    $('lbl-heat').textContent = 'heat map: largest |test \u2212 ref| of ' + L.name + ', scale ' + L.scale;
    $('lbl-display').textContent = L.display + (L.testSame ? '; the test shows exactly as the reference' : '');
    apply();
  }

  function zoomAt(zi, sx, sy) {
    zi = Math.min(Math.max(zi, 0), ZOOMS.length - 1);
    var ix = state.x0 + sx / z(), iy = state.y0 + sy / z();
    state.zi = zi;
    state.x0 = ix - sx / z();
    state.y0 = iy - sy / z();
    apply();
  }

  function setView(zoom, x0, y0) {
    var zi = ZOOMS.indexOf(zoom);
    if (zi < 0) { throw new Error('zoom must be one of ' + ZOOMS.join(', ')); }
    state.zi = zi;
    state.x0 = x0;
    state.y0 = y0;
    apply();
  }

  function setSwipe(v) {
    state.swipe = Math.min(Math.max(Number(v), 0), 100);
    $('swipe').value = String(state.swipe);
    apply();
  }

  // Shows a box of the image: the largest zoom at which it fits in 80 % of a pane, centred.
  function goTo(layer, b) {
    setLayer(layer);
    var bw = b[2] - b[0] + 1, bh = b[3] - b[1] + 1, zi = 0;
    for (var k = 0; k < ZOOMS.length; ++k) {
      if (bw * ZOOMS[k] <= 0.8 * VW && bh * ZOOMS[k] <= 0.8 * VH) { zi = k; }
    }
    state.zi = zi;
    state.x0 = (b[0] + b[2] + 1) / 2 - VW / z() / 2;
    state.y0 = (b[1] + b[3] + 1) / 2 - VH / z() / 2;
    state.box = b;
    apply();
  }

  var drag = null;
  stages.forEach(function (st) {
    st.addEventListener('wheel', function (e) {
      e.preventDefault();
      var r = st.getBoundingClientRect();
      zoomAt(state.zi + (e.deltaY < 0 ? 1 : -1), e.clientX - r.left, e.clientY - r.top);
    }, { passive: false });
    st.addEventListener('pointerdown', function (e) {
      drag = { x: e.clientX, y: e.clientY, x0: state.x0, y0: state.y0, moved: false };
      st.setPointerCapture(e.pointerId);
      st.style.cursor = 'grabbing';
    });
    st.addEventListener('pointermove', function (e) {
      var r = st.getBoundingClientRect();
      var px = Math.floor(state.x0 + (e.clientX - r.left) / z());
      var py = Math.floor(state.y0 + (e.clientY - r.top) / z());
      $('pos').textContent = px >= 0 && py >= 0 && px < W && py < H ? 'pixel (' + px + ', ' + py + ')' : '';
      if (!drag) { return; }
      var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) > 2) { drag.moved = true; }
      state.x0 = drag.x0 - dx / z();
      state.y0 = drag.y0 - dy / z();
      apply();
    });
    st.addEventListener('pointerup', function () {
      if (drag && !drag.moved && st.id === 'st-toggle') {
        state.showTest = !state.showTest;
        apply();
      }
      drag = null;
      st.style.cursor = '';
    });
  });

  document.addEventListener('keydown', function (e) {
    if (e.target && e.target.tagName === 'SELECT') { return; }
    var k = e.key;
    if (k === 't' || k === 'T') { state.showTest = !state.showTest; apply(); }
    else if (k === '+' || k === '=') { zoomAt(state.zi + 1, VW / 2, VH / 2); }
    else if (k === '-') { zoomAt(state.zi - 1, VW / 2, VH / 2); }
    else if (k === '0') { state.box = null; setView(ZOOMS[fit], 0, 0); }
    else if (k === '1') { setMode('toggle'); }
    else if (k === '2') { setMode('swipe'); }
    else if (k === '3') { setMode('side'); }
  });
  document.querySelectorAll('[data-mode]').forEach(function (b) {
    b.addEventListener('click', function () { setMode(b.getAttribute('data-mode')); });
  });
  $('zin').addEventListener('click', function () { zoomAt(state.zi + 1, VW / 2, VH / 2); });
  $('zout').addEventListener('click', function () { zoomAt(state.zi - 1, VW / 2, VH / 2); });
  $('zfit').addEventListener('click', function () { state.box = null; setView(ZOOMS[fit], 0, 0); });
  $('layer').addEventListener('change', function () { state.box = null; setLayer(Number($('layer').value)); });
  $('swipe').addEventListener('input', function () { setSwipe($('swipe').value); });
  document.querySelectorAll('tr.go').forEach(function (tr) {
    tr.addEventListener('click', function () {
      goTo(tr.getAttribute('data-layer'), tr.getAttribute('data-box').split(',').map(Number));
      $('viewer').scrollIntoView();
    });
  });

  window.sandrefReport = {
    setLayer: setLayer, setMode: setMode, setView: setView, setSwipe: setSwipe,
    viewport: function () { return { width: VW, height: VH, zoom: z(), x0: state.x0, y0: state.y0 }; }
  };
  setMode('toggle');
  setLayer(0);
})();
)JS";

} // namespace sandref::compare::detail
