// keypose report player: draws the motion as a stick figure on a canvas from world positions that
// keypose computed (forward kinematics in C++) and embedded in the page as JSON, already in
// drawing coordinates (the skeleton's up axis, data.up, turned to +Y). The reconstructed figure is
// keypose's own rebuilt motion (data.interpolation names how it was rebuilt): the player never
// interpolates, so what it shows is what the reported errors measure. No network, no library.
// Stable hooks for tests: #player[data-current-frame] (file frame number), #frame-label,
// .key-marker[data-frame], a#gltf-download, window.keypose = {result, data, player}.
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('keypose-data').textContent);
  var result = JSON.parse(document.getElementById('keypose-result').textContent);

  var root = document.getElementById('player');
  var canvas = document.getElementById('player-canvas');
  var ctx = canvas.getContext('2d');
  var scrub = document.getElementById('scrub');
  var label = document.getElementById('frame-label');
  var playButton = document.getElementById('play');
  var modeSelect = document.getElementById('mode');
  var viewSelect = document.getElementById('view');
  var followBox = document.getElementById('follow');
  var speedSelect = document.getElementById('speed');
  var playhead = document.getElementById('playhead');
  var popup = document.getElementById('key-popup');
  var lanes = Array.prototype.slice.call(document.querySelectorAll('.key-lane'));
  var prevKeyButton = document.getElementById('prev-key');
  var nextKeyButton = document.getElementById('next-key');

  var frames = data.frames;          // analysed frames
  var P = data.points_per_frame;
  var fileFrames = data.file_frames; // file frame number of each analysed frame
  var keyRows = data.key_rows;
  var isKey = new Uint8Array(frames);
  keyRows.forEach(function (r) { if (r >= 0 && r < frames) isKey[r] = 1; });
  var tracks = { original: data.original, reconstructed: data.reconstructed || null };
  if (!tracks.reconstructed) {
    Array.prototype.slice.call(modeSelect.options).forEach(function (o) {
      if (o.value !== 'original') o.disabled = true;
    });
    modeSelect.value = 'original';
  }

  var state = { row: 0, playing: false, lastTime: 0, accum: 0 };
  // The reconstruction's name in the legend and the side-by-side title, e.g. "reconstructed (cubic)".
  var rebuiltName = 'reconstructed' + (data.interpolation ? ' (' + data.interpolation + ')' : '');

  function horizontal(view, x, z) { return view === 'side' ? -z : x; }

  // One scale for the whole motion (as in the key strip): vertical extent over both tracks; the
  // horizontal extent either around the root (follow) or over the whole stage.
  function extents(view) {
    var minY = Infinity, maxY = -Infinity, minH = Infinity, maxH = -Infinity, reach = 0;
    [tracks.original, tracks.reconstructed].forEach(function (t) {
      if (!t) return;
      for (var f = 0; f < frames; ++f) {
        var base = f * P * 3;
        var rootH = horizontal(view, t[base + data.root * 3], t[base + data.root * 3 + 2]);
        // Points before the root (the chain above the centring joint) are not drawn.
        for (var i = data.root; i < P; ++i) {
          var o = base + i * 3;
          var h = horizontal(view, t[o], t[o + 2]);
          var y = t[o + 1];
          if (y < minY) minY = y;
          if (y > maxY) maxY = y;
          if (h < minH) minH = h;
          if (h > maxH) maxH = h;
          var d = Math.abs(h - rootH);
          if (d > reach) reach = d;
        }
      }
    });
    if (!isFinite(minY)) { minY = 0; maxY = 1; minH = -1; maxH = 1; }
    return { minY: minY, maxY: maxY, minH: minH, maxH: maxH, reach: reach };
  }
  var extentCache = {};
  function extentFor(view) {
    if (!extentCache[view]) extentCache[view] = extents(view);
    return extentCache[view];
  }

  // The same left/right scheme for both figures (blue = left, red = right, dark = centre): the
  // original in thin dark lines, the reconstruction in wide light ones, so that overlaid the
  // original reads as a line inside a halo of the reconstruction wherever they agree.
  var colours = {
    original: { '-1': '#1f5fb4', '0': '#303030', '1': '#c62828' },
    reconstructed: { '-1': '#8fbff5', '0': '#b0b0b0', '1': '#f5a3a3' }
  };
  var widths = { original: 2.5, reconstructed: 7 };

  function drawTrack(t, row, view, tf, palette, width, alpha) {
    var base = row * P * 3;
    ctx.globalAlpha = alpha;
    ctx.lineWidth = width;
    ctx.lineCap = 'round';
    for (var b = 0; b < data.bones.length; ++b) {
      var bone = data.bones[b];
      var a = base + bone[0] * 3, c = base + bone[1] * 3;
      ctx.strokeStyle = palette[String(bone[2])];
      ctx.beginPath();
      ctx.moveTo(tf.x(horizontal(view, t[a], t[a + 2])), tf.y(t[a + 1]));
      ctx.lineTo(tf.x(horizontal(view, t[c], t[c + 2])), tf.y(t[c + 1]));
      ctx.stroke();
    }
    ctx.globalAlpha = 1;
  }

  // The canvas takes the width of the panel (its CSS width is 100 %) at the screen's pixel density,
  // half as high as wide (within 320 .. 640 CSS pixels).
  function fitCanvas() {
    var cssW = Math.max(320, Math.floor(canvas.clientWidth || canvas.parentNode.clientWidth || 760));
    var cssH = Math.round(Math.min(640, Math.max(320, cssW * 0.5)));
    var dpr = window.devicePixelRatio || 1;
    canvas.style.height = cssH + 'px';
    if (canvas.width !== Math.round(cssW * dpr) || canvas.height !== Math.round(cssH * dpr)) {
      canvas.width = Math.round(cssW * dpr);
      canvas.height = Math.round(cssH * dpr);
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { W: cssW, H: cssH };
  }

  // One figure in the box [x0, x0 + W] x [0, H] (CSS pixels): its own ground line and camera.
  function drawPanel(which, x0, W, H, view, e, follow, title) {
    var pad = 30;
    var spanH = follow ? 2 * e.reach : e.maxH - e.minH;
    var spanY = e.maxY - e.minY;
    var scale = Math.min((W - 2 * pad) / Math.max(spanH, 1e-9), (H - 2 * pad - 30) / Math.max(spanY, 1e-9));
    var ref = tracks.original;
    var base = state.row * P * 3;
    var centreH = follow ? horizontal(view, ref[base + data.root * 3], ref[base + data.root * 3 + 2])
                         : (e.minH + e.maxH) / 2;
    var groundY = H - pad - 30;
    var tf = {
      x: function (h) { return x0 + W / 2 + (h - centreH) * scale; },
      y: function (y) { return groundY - (y - e.minY) * scale; }
    };
    ctx.strokeStyle = '#9a8f7a';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x0 + pad / 2, groundY);
    ctx.lineTo(x0 + W - pad / 2, groundY);
    ctx.stroke();
    // Wide light reconstruction first, so the thin original stays visible on top of it.
    if (which !== 'original' && tracks.reconstructed) {
      drawTrack(tracks.reconstructed, state.row, view, tf, colours.reconstructed, widths.reconstructed, 1);
    }
    if (which !== 'reconstructed') drawTrack(tracks.original, state.row, view, tf, colours.original, widths.original, 1);
    if (title) {
      ctx.fillStyle = '#333333';
      ctx.font = 'bold 13px DejaVu Sans, Arial, sans-serif';
      ctx.fillText(title, x0 + 10, 20);
    }
  }

  // A legend swatch: a short line in a figure's colours and width.
  function swatch(x, y, palette, width) {
    ['-1', '0', '1'].forEach(function (side, i) {
      ctx.strokeStyle = palette[side];
      ctx.lineWidth = width;
      ctx.beginPath();
      ctx.moveTo(x + i * 12, y);
      ctx.lineTo(x + i * 12 + 8, y);
      ctx.stroke();
    });
    return x + 40;
  }

  function draw() {
    var view = viewSelect.value;
    var mode = modeSelect.value;
    var e = extentFor(view);
    var size = fitCanvas();
    var W = size.W, H = size.H;
    var follow = followBox.checked;
    ctx.fillStyle = '#ffffff';
    ctx.fillRect(0, 0, W, H);
    if (mode === 'side' && tracks.reconstructed) {
      drawPanel('original', 0, W / 2, H, view, e, follow, 'original');
      drawPanel('reconstructed', W / 2, W / 2, H, view, e, follow,
                'reconstructed from the keys' + (data.interpolation ? ' (' + data.interpolation + ')' : ''));
      ctx.strokeStyle = '#dddddd';
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(W / 2, 8);
      ctx.lineTo(W / 2, H - 40);
      ctx.stroke();
    } else {
      drawPanel(mode, 0, W, H, view, e, follow, '');
    }
    // Legend: which lines are which figure, and blue = left, red = right for both.
    ctx.lineCap = 'butt';
    ctx.font = '13px DejaVu Sans, Arial, sans-serif';
    var x = 10, y = H - 12;
    if (mode !== 'reconstructed') {
      x = swatch(x, y - 4, colours.original, widths.original);
      ctx.fillStyle = '#333333';
      ctx.fillText('original', x, y);
      x += ctx.measureText('original').width + 16;
    }
    if (mode !== 'original' && tracks.reconstructed) {
      x = swatch(x, y - 4, colours.reconstructed, 5);
      ctx.fillStyle = '#333333';
      ctx.fillText(rebuiltName, x, y);
      x += ctx.measureText(rebuiltName).width + 16;
    }
    ctx.fillStyle = '#333333';
    ctx.fillText('blue = left, red = right \u00b7 ' + view + ' view, up ' + (data.up || '+Y') +
                 (follow ? ', following the root' : ''), x, y);
    ctx.lineCap = 'round';
    if (isKey[state.row]) {
      ctx.fillStyle = '#ef6c00';
      ctx.font = 'bold 14px DejaVu Sans, Arial, sans-serif';
      ctx.fillText('KEY', W - 50, 22);
    }
  }

  // Timeline lanes: a marker sits at its frame's position; markers that would overlap (closer than
  // slot pixels) share one numbered group button that lists them in #key-popup.
  var slot = 14;
  function layoutLane(lane) {
    Array.prototype.slice.call(lane.querySelectorAll('.key-group')).forEach(function (g) { g.remove(); });
    var laneMarkers = Array.prototype.slice.call(lane.querySelectorAll('.key-marker, .compare-marker'));
    var width = lane.clientWidth;
    if (!(width > 0)) return;
    var bySlot = {};
    var pxOf = new Map();
    laneMarkers.forEach(function (m) {
      var row = Number(m.getAttribute('data-row'));
      var px = frames > 1 ? row / (frames - 1) * width : 0;
      var s = Math.min(Math.floor(px / slot), Math.max(0, Math.floor((width - 1) / slot)));
      pxOf.set(m, px);
      (bySlot[s] = bySlot[s] || []).push(m);
    });
    Object.keys(bySlot).forEach(function (s) {
      var members = bySlot[s];
      if (members.length === 1) {
        // Alone in its slot: at its frame, kept inside the slot so it never covers a neighbour
        // (the marker is 8 px wide, centred on its left).
        var m = members[0];
        var start = Number(s) * slot;
        m.style.left = Math.min(start + slot - 5, Math.max(start + 5, pxOf.get(m))) + 'px';
        m.removeAttribute('data-group');
        m.hidden = false;
        return;
      }
      var id = lane.getAttribute('data-method') + ':' + s;
      var group = document.createElement('button');
      group.type = 'button';
      group.className = 'key-group';
      group.setAttribute('data-group', id);
      group.textContent = String(members.length);
      var first = members[0].getAttribute('data-frame');
      var lastFrame = members[members.length - 1].getAttribute('data-frame');
      group.title = members.length + ' keys, frames ' + first + ' to ' + lastFrame + ': click to choose';
      group.style.left = (Number(s) * slot + 1) + 'px';
      group.style.width = (slot - 2) + 'px';
      members.forEach(function (m) { m.setAttribute('data-group', id); m.hidden = true; });
      group.addEventListener('click', function (ev) {
        ev.stopPropagation();
        openPopup(group, members);
      });
      lane.appendChild(group);
    });
  }
  function layoutLanes() {
    closePopup();
    lanes.forEach(layoutLane);
  }

  function openPopup(group, members) {
    popup.textContent = '';
    members.forEach(function (m) {
      var row = Number(m.getAttribute('data-row'));
      var b = document.createElement('button');
      b.type = 'button';
      b.className = 'key-choice';
      b.setAttribute('data-row', String(row));
      b.setAttribute('data-frame', m.getAttribute('data-frame'));
      b.textContent = 'frame ' + m.getAttribute('data-frame');
      b.addEventListener('click', function (ev) {
        ev.stopPropagation();
        closePopup();
        pause();
        seek(row);
      });
      popup.appendChild(b);
    });
    popup.hidden = false;
    var area = popup.parentNode.getBoundingClientRect();
    var g = group.getBoundingClientRect();
    var left = Math.max(0, Math.min(g.left - area.left - 20, area.width - popup.offsetWidth));
    popup.style.left = left + 'px';
    popup.style.top = (g.bottom - area.top + 4) + 'px';
    popup.setAttribute('data-group', group.getAttribute('data-group'));
  }
  function closePopup() {
    if (popup.hidden) return;
    popup.hidden = true;
    popup.textContent = '';
    popup.removeAttribute('data-group');
  }

  function updateLabels() {
    var f = fileFrames[state.row];
    root.setAttribute('data-current-frame', String(f));
    root.setAttribute('data-current-row', String(state.row));
    label.textContent = 'frame ' + f + ' \u00b7 ' + (f * data.frame_time).toFixed(3) + ' s' +
                        (isKey[state.row] ? ' \u00b7 key' : '');
    scrub.value = String(state.row);
    var pct = frames > 1 ? (100 * state.row / (frames - 1)) : 0;
    playhead.style.left = pct + '%';
    var currentGroups = {};
    Array.prototype.slice.call(document.querySelectorAll('.key-marker, .compare-marker')).forEach(function (m) {
      var here = Number(m.getAttribute('data-row')) === state.row;
      m.classList.toggle('current', here);
      if (here && m.hasAttribute('data-group')) currentGroups[m.getAttribute('data-group')] = true;
    });
    Array.prototype.slice.call(document.querySelectorAll('.key-group')).forEach(function (g) {
      g.classList.toggle('current', !!currentGroups[g.getAttribute('data-group')]);
    });
  }

  function seek(row) {
    row = Math.max(0, Math.min(frames - 1, Math.round(Number(row)) || 0));
    state.row = row;
    updateLabels();
    draw();
  }

  function seekFrame(fileFrame) {
    // File frame -> analysed row (frames can start after a skipped T-pose).
    var idx = fileFrames.indexOf(Number(fileFrame));
    if (idx >= 0) seek(idx);
  }

  function tick(now) {
    if (!state.playing) return;
    var dt = (now - state.lastTime) / 1000;
    state.lastTime = now;
    state.accum += dt * Number(speedSelect.value);
    var step = Math.floor(state.accum / data.frame_time);
    if (step > 0) {
      state.accum -= step * data.frame_time;
      if (state.row + step >= frames - 1) {
        seek(frames - 1);
        pause();
        return;
      }
      seek(state.row + step);
    }
    window.requestAnimationFrame(tick);
  }

  function play() {
    if (state.playing) return;
    if (state.row >= frames - 1) seek(0);
    state.playing = true;
    state.accum = 0;
    state.lastTime = window.performance.now();
    playButton.textContent = 'Pause';
    root.setAttribute('data-playing', 'true');
    window.requestAnimationFrame(tick);
  }

  function pause() {
    state.playing = false;
    playButton.textContent = 'Play';
    root.setAttribute('data-playing', 'false');
  }

  playButton.addEventListener('click', function () { if (state.playing) pause(); else play(); });
  scrub.addEventListener('input', function () { pause(); seek(scrub.value); });
  modeSelect.addEventListener('change', draw);
  window.addEventListener('resize', function () { layoutLanes(); draw(); });
  document.addEventListener('click', function (ev) {
    if (!popup.hidden && !popup.contains(ev.target)) closePopup();
  });
  popup.addEventListener('click', function (ev) { ev.stopPropagation(); });
  Array.prototype.slice.call(document.querySelectorAll('.lane-toggle')).forEach(function (box) {
    box.addEventListener('change', function () {
      var method = box.getAttribute('data-method');
      lanes.forEach(function (lane) {
        if (lane.classList.contains('compare-lane') && lane.getAttribute('data-method') === method) {
          lane.hidden = !box.checked;
          if (box.checked) layoutLane(lane);
        }
      });
      closePopup();
    });
  });
  // The key before / after the current frame (the main lane's keys).
  function stepKey(direction) {
    var target = -1;
    for (var i = 0; i < keyRows.length; ++i) {
      var r = keyRows[i];
      if (direction > 0 && r > state.row) { target = r; break; }
      if (direction < 0 && r < state.row) target = r;
    }
    if (target >= 0) { pause(); seek(target); }
  }
  prevKeyButton.addEventListener('click', function () { stepKey(-1); });
  nextKeyButton.addEventListener('click', function () { stepKey(1); });
  viewSelect.addEventListener('change', draw);
  followBox.addEventListener('change', draw);
  Array.prototype.slice.call(document.querySelectorAll('.key-marker, .compare-marker')).forEach(function (m) {
    m.addEventListener('click', function (ev) {
      ev.stopPropagation();
      pause();
      seek(Number(m.getAttribute('data-row')));
    });
  });
  lanes.forEach(function (lane) {
    lane.addEventListener('click', function (ev) {
      var rect = lane.getBoundingClientRect();
      if (rect.width <= 0) return;
      pause();
      seek((ev.clientX - rect.left) / rect.width * (frames - 1));
    });
  });
  // Clicking a pose of the key strip jumps there too.
  Array.prototype.slice.call(document.querySelectorAll('#keys .pose')).forEach(function (g) {
    g.style.cursor = 'pointer';
    g.addEventListener('click', function () { pause(); seek(Number(g.getAttribute('data-row'))); });
  });
  document.addEventListener('keydown', function (ev) {
    if (ev.target && (ev.target.tagName === 'INPUT' || ev.target.tagName === 'SELECT')) return;
    if (ev.key === ' ') { ev.preventDefault(); if (state.playing) pause(); else play(); }
    else if (ev.key === 'ArrowRight') { pause(); seek(state.row + 1); }
    else if (ev.key === 'ArrowLeft') { pause(); seek(state.row - 1); }
    else if (ev.key === 'PageDown') { ev.preventDefault(); stepKey(1); }
    else if (ev.key === 'PageUp') { ev.preventDefault(); stepKey(-1); }
    else if (ev.key === 'Escape') closePopup();
  });

  // The glTF download: the embedded .glb (base64) becomes a blob: URL, which has no size limit
  // such as browsers put on data: URLs and needs no request.
  var gltfLink = document.getElementById('gltf-download');
  var gltfData = document.getElementById('keypose-gltf');
  if (gltfLink && gltfData) {
    var binary = window.atob(gltfData.textContent.replace(/\s+/g, ''));
    var bytes = new Uint8Array(binary.length);
    for (var i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
    gltfLink.href = URL.createObjectURL(new Blob([bytes], { type: 'model/gltf-binary' }));
  }

  // The points the figure `which` is drawn from at the current row, [x, y, z] each.
  function pose(which) {
    var t = tracks[which];
    if (!t) return null;
    var base = state.row * P * 3, out = [];
    for (var i = 0; i < P; ++i) out.push([t[base + i * 3], t[base + i * 3 + 1], t[base + i * 3 + 2]]);
    return out;
  }

  viewSelect.value = data.view;
  window.keypose = {
    result: result,
    data: data,
    player: {
      seek: seek,
      seekFrame: seekFrame,
      play: play,
      pause: pause,
      row: function () { return state.row; },
      frame: function () { return fileFrames[state.row]; },
      pose: pose
    }
  };
  layoutLanes();
  seek(0);
  root.setAttribute('data-ready', 'true');
})();
