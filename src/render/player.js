// keypose report player: draws the motion as a stick figure on a canvas from world positions that
// keypose computed (forward kinematics in C++) and embedded in the page as JSON, already in
// drawing coordinates (the skeleton's up axis, data.up, turned to +Y). No network, no library. Stable hooks for tests: #player[data-current-frame] (file frame number),
// #frame-label, .key-marker[data-frame], window.keypose = {result, data, player}.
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
  var timeline = document.getElementById('timeline');
  var playhead = document.getElementById('playhead');
  var markers = Array.prototype.slice.call(document.querySelectorAll('.key-marker'));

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

  var colours = {
    original: { '-1': '#1f5fb4', '0': '#303030', '1': '#c62828' },
    reconstructed: { '-1': '#2e9d5a', '0': '#2e9d5a', '1': '#2e9d5a' }
  };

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

  function draw() {
    var view = viewSelect.value;
    var mode = modeSelect.value;
    var e = extentFor(view);
    var W = canvas.width, H = canvas.height, pad = 30;
    var follow = followBox.checked;
    var spanH = follow ? 2 * e.reach : e.maxH - e.minH;
    var spanY = e.maxY - e.minY;
    var scale = Math.min((W - 2 * pad) / Math.max(spanH, 1e-9), (H - 2 * pad - 24) / Math.max(spanY, 1e-9));
    var ref = tracks.original;
    var base = state.row * P * 3;
    var centreH = follow ? horizontal(view, ref[base + data.root * 3], ref[base + data.root * 3 + 2])
                         : (e.minH + e.maxH) / 2;
    var groundY = H - pad - 24;
    var tf = {
      x: function (h) { return W / 2 + (h - centreH) * scale; },
      y: function (y) { return groundY - (y - e.minY) * scale; }
    };
    ctx.fillStyle = '#ffffff';
    ctx.fillRect(0, 0, W, H);
    ctx.strokeStyle = '#9a8f7a';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(pad / 2, groundY);
    ctx.lineTo(W - pad / 2, groundY);
    ctx.stroke();
    if (mode !== 'reconstructed') drawTrack(tracks.original, state.row, view, tf, colours.original, 3, 1);
    if (mode !== 'original' && tracks.reconstructed) {
      drawTrack(tracks.reconstructed, state.row, view, tf, colours.reconstructed, mode === 'both' ? 5 : 3,
                mode === 'both' ? 0.55 : 1);
    }
    ctx.fillStyle = '#333333';
    ctx.font = '13px DejaVu Sans, Arial, sans-serif';
    var legend = mode === 'both' ? 'original (blue/red/black), reconstructed (green)'
               : mode === 'original' ? 'original' : 'reconstructed from the keys';
    ctx.fillText(legend + ' \u00b7 ' + view + ' view, up ' + (data.up || '+Y') + (follow ? ', following the root' : ''),
                 10, H - 10);
    if (isKey[state.row]) {
      ctx.fillStyle = '#ef6c00';
      ctx.font = 'bold 14px DejaVu Sans, Arial, sans-serif';
      ctx.fillText('KEY', W - 50, 22);
    }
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
    markers.forEach(function (m) {
      m.classList.toggle('current', Number(m.getAttribute('data-row')) === state.row);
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
  viewSelect.addEventListener('change', draw);
  followBox.addEventListener('change', draw);
  markers.forEach(function (m) {
    m.addEventListener('click', function (ev) {
      ev.stopPropagation();
      pause();
      seek(Number(m.getAttribute('data-row')));
    });
  });
  timeline.addEventListener('click', function (ev) {
    var rect = timeline.getBoundingClientRect();
    if (rect.width <= 0) return;
    pause();
    seek((ev.clientX - rect.left) / rect.width * (frames - 1));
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
  });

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
      frame: function () { return fileFrames[state.row]; }
    }
  };
  seek(0);
  root.setAttribute('data-ready', 'true');
})();
