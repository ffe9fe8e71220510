// The 3D view of a flextraj report: flat-shaded triangles on a Canvas 2D, sorted back to
// front. Data: the JSON in #flextraj-view-data (see src/report/view3d/mod.rs).
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("flextraj-view-data").textContent);
  var canvas = document.getElementById("flextraj-view-canvas");
  var ctx = canvas.getContext("2d");
  var slider = document.getElementById("flextraj-view-slider");
  var playButton = document.getElementById("flextraj-view-play");
  var timeLabel = document.getElementById("flextraj-view-time");
  var closestLabel = document.getElementById("flextraj-view-closest");
  var nFrames = data.t.length;
  var BACKGROUND = [250, 251, 252];
  var COLORS = {
    Base: [150, 160, 175], Link: [226, 140, 50], Payload: [70, 130, 200], KeepOut: [200, 60, 60]
  };
  var TRACK_TINT = [[1, 1, 1], [0.55, 0.85, 0.6]];

  // --- shapes as triangles in their part frame -------------------------------------------
  function ring(r, z, n) {
    var out = [];
    for (var i = 0; i < n; i++) {
      var a = 2 * Math.PI * i / n;
      out.push([r * Math.cos(a), r * Math.sin(a), z]);
    }
    return out;
  }
  function cylinder(r, l) {
    var n = 24, lo = ring(r, -l / 2, n), hi = ring(r, l / 2, n), tris = [];
    for (var i = 0; i < n; i++) {
      var j = (i + 1) % n;
      tris.push([lo[i], lo[j], hi[j]], [lo[i], hi[j], hi[i]]);
      tris.push([[0, 0, l / 2], hi[i], hi[j]], [[0, 0, -l / 2], lo[j], lo[i]]);
    }
    return tris;
  }
  function sphereCap(r, zc, from, to) {
    // Latitude bands from polar angle `from` to `to` (0 = +z), centred at z = zc.
    var n = 16, m = 6, tris = [];
    function p(th, ph) {
      return [r * Math.sin(th) * Math.cos(ph), r * Math.sin(th) * Math.sin(ph), zc + r * Math.cos(th)];
    }
    for (var a = 0; a < m; a++) {
      var t0 = from + (to - from) * a / m, t1 = from + (to - from) * (a + 1) / m;
      for (var i = 0; i < n; i++) {
        var p0 = 2 * Math.PI * i / n, p1 = 2 * Math.PI * (i + 1) / n;
        tris.push([p(t0, p0), p(t1, p0), p(t1, p1)], [p(t0, p0), p(t1, p1), p(t0, p1)]);
      }
    }
    return tris;
  }
  function box(s) {
    var x = s[0] / 2, y = s[1] / 2, z = s[2] / 2, tris = [];
    var v = [[-x, -y, -z], [x, -y, -z], [x, y, -z], [-x, y, -z], [-x, -y, z], [x, -y, z], [x, y, z], [-x, y, z]];
    var faces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
    faces.forEach(function (f) {
      tris.push([v[f[0]], v[f[1]], v[f[2]]], [v[f[0]], v[f[2]], v[f[3]]]);
    });
    return tris;
  }
  function triangles(part) {
    switch (part.type) {
      case "sphere": return sphereCap(part.r, 0, 0, Math.PI);
      case "cylinder": return cylinder(part.r, part.l);
      case "capsule":
        return cylinder(part.r, part.l).filter(function (t) {
          return !(t[0][0] === 0 && t[0][1] === 0);
        }).concat(sphereCap(part.r, part.l / 2, 0, Math.PI / 2),
                  sphereCap(part.r, -part.l / 2, Math.PI / 2, Math.PI));
      case "box": return box(part.size);
      case "mesh":
        var out = [];
        for (var i = 0; i + 2 < part.f.length; i += 3) {
          var a = part.f[i] * 3, b = part.f[i + 1] * 3, c = part.f[i + 2] * 3;
          out.push([part.v.slice(a, a + 3), part.v.slice(b, b + 3), part.v.slice(c, c + 3)]);
        }
        return out;
    }
    return [];
  }

  // --- rigid transforms: [x, y, z, qx, qy, qz, qw] ----------------------------------------
  function rotate(q, v) {
    var x = q[3], y = q[4], z = q[5], w = q[6];
    var tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
    return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)];
  }
  function apply(p, v) {
    var r = rotate(p, v);
    return [r[0] + p[0], r[1] + p[1], r[2] + p[2]];
  }

  // Each body's triangles in its body frame, once.
  var bodies = data.bodies.map(function (b) {
    var tris = [];
    b.parts.forEach(function (part) {
      triangles(part).forEach(function (t) {
        tris.push(t.map(function (v) { return apply(part.pose, v); }));
      });
    });
    return { name: b.name, kind: b.kind, tris: tris };
  });

  // Tracks side by side along y, one scene width apart.
  function extent(frame) {
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    var poses = data.tracks[0].poses[frame];
    bodies.forEach(function (b, i) {
      b.tris.forEach(function (t) {
        t.forEach(function (v) {
          var w = apply(poses[i], v);
          for (var c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], w[c]); hi[c] = Math.max(hi[c], w[c]); }
        });
      });
    });
    return [lo, hi];
  }
  var box0 = nFrames > 0 ? extent(0) : [[-1, -1, -1], [1, 1, 1]];
  var width = Math.max(box0[1][1] - box0[0][1], 1e-3);
  var offsets = data.tracks.map(function (_, i) { return [0, 1.6 * width * i, 0]; });
  var centre = [0, 1, 2].map(function (c) { return (box0[0][c] + box0[1][c]) / 2; });
  centre[1] += offsets[offsets.length - 1][1] / 2;
  var radius = 0.5 * Math.hypot(box0[1][0] - box0[0][0], box0[1][1] - box0[0][1] + offsets[offsets.length - 1][1],
                                box0[1][2] - box0[0][2]);

  var camera = { yaw: -0.4, pitch: 0.4, distance: 3.2 * Math.max(radius, 1e-3) };
  var current = 0, playing = false, lastTick = 0;

  function frameAt(t) {
    // The last frame at or before t (the frames' times increase).
    var lo = 0, hi = nFrames - 1;
    if (t <= data.t[0]) return 0;
    if (t >= data.t[hi]) return hi;
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (data.t[mid] <= t) lo = mid; else hi = mid;
    }
    return lo;
  }

  function draw() {
    var w = canvas.width, h = canvas.height;
    ctx.fillStyle = "rgb(" + BACKGROUND.join(",") + ")";
    ctx.fillRect(0, 0, w, h);
    if (nFrames === 0) return;
    var cy = Math.cos(camera.yaw), sy = Math.sin(camera.yaw), cp = Math.cos(camera.pitch), sp = Math.sin(camera.pitch);
    // Camera axes: forward f (towards the centre), right r, up u; z is up in the world.
    var f = [-cp * cy, -cp * sy, -sp];
    var r = [-sy, cy, 0];
    var u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]];
    var eye = [centre[0] - f[0] * camera.distance, centre[1] - f[1] * camera.distance, centre[2] - f[2] * camera.distance];
    var focal = 0.5 * h / Math.tan(0.5 * 0.7);
    var light = [0.3 * r[0] + 0.5 * u[0] - f[0], 0.3 * r[1] + 0.5 * u[1] - f[1], 0.3 * r[2] + 0.5 * u[2] - f[2]];
    var ll = Math.hypot(light[0], light[1], light[2]);
    light = light.map(function (x) { return x / ll; });
    function view(p) {
      var d = [p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]];
      return [d[0] * r[0] + d[1] * r[1] + d[2] * r[2], d[0] * u[0] + d[1] * u[1] + d[2] * u[2],
              d[0] * f[0] + d[1] * f[1] + d[2] * f[2]];
    }
    var closest = data.closest[current];
    var list = [];
    data.tracks.forEach(function (track, ti) {
      var poses = track.poses[current], off = offsets[ti], tint = TRACK_TINT[Math.min(ti, 1)];
      bodies.forEach(function (b, bi) {
        var base = COLORS[b.kind] || [160, 160, 160];
        if (ti === 0 && closest && (closest[0] === bi || closest[1] === bi)) {
          base = [0.5 * base[0] + 120, 0.5 * base[1] + 20, 0.5 * base[2] + 20];
        }
        var pose = poses[bi];
        b.tris.forEach(function (t) {
          var wv = t.map(function (v) { var x = apply(pose, v); return [x[0] + off[0], x[1] + off[1], x[2] + off[2]]; });
          var e1 = [wv[1][0] - wv[0][0], wv[1][1] - wv[0][1], wv[1][2] - wv[0][2]];
          var e2 = [wv[2][0] - wv[0][0], wv[2][1] - wv[0][1], wv[2][2] - wv[0][2]];
          var n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
          var nl = Math.hypot(n[0], n[1], n[2]);
          if (nl === 0) return;
          var vv = wv.map(view);
          if (vv[0][2] <= 1e-6 || vv[1][2] <= 1e-6 || vv[2][2] <= 1e-6) return;
          var toEye = [eye[0] - wv[0][0], eye[1] - wv[0][1], eye[2] - wv[0][2]];
          if (n[0] * toEye[0] + n[1] * toEye[1] + n[2] * toEye[2] <= 0) return; // back face
          var shade = 0.35 + 0.65 * Math.abs((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / nl);
          var c = [0, 1, 2].map(function (k) { return Math.round(Math.min(255, base[k] * tint[k] * shade)); });
          list.push({ z: (vv[0][2] + vv[1][2] + vv[2][2]) / 3, v: vv, c: "rgb(" + c.join(",") + ")" });
        });
      });
    });
    list.sort(function (a, b) { return b.z - a.z; });
    var cx = w / 2, cyy = h / 2;
    ctx.lineJoin = "round";
    ctx.lineWidth = 0.6;
    list.forEach(function (tri) {
      ctx.beginPath();
      for (var k = 0; k < 3; k++) {
        var x = cx + focal * tri.v[k][0] / tri.v[k][2], y = cyy - focal * tri.v[k][1] / tri.v[k][2];
        if (k === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
      }
      ctx.closePath();
      ctx.fillStyle = tri.c;
      ctx.strokeStyle = tri.c;
      ctx.fill();
      ctx.stroke();
    });
    // World axes at the origin, and the track labels.
    var axes = [[1, 0, 0, "#d33"], [0, 1, 0, "#3a3"], [0, 0, 1, "#36c"]];
    var o = view([0, 0, 0]), len = 0.25 * radius;
    if (o[2] > 1e-6) {
      axes.forEach(function (a) {
        var q = view([a[0] * len, a[1] * len, a[2] * len]);
        if (q[2] <= 1e-6) return;
        ctx.strokeStyle = a[3];
        ctx.lineWidth = 2;
        ctx.beginPath();
        ctx.moveTo(cx + focal * o[0] / o[2], cyy - focal * o[1] / o[2]);
        ctx.lineTo(cx + focal * q[0] / q[2], cyy - focal * q[1] / q[2]);
        ctx.stroke();
      });
    }
    ctx.fillStyle = "#333";
    ctx.font = "14px sans-serif";
    data.tracks.forEach(function (track, ti) {
      var p = view([centre[0], box0[0][1] + offsets[ti][1] + width / 2, box0[1][2] + 0.1 * radius]);
      if (p[2] > 1e-6) ctx.fillText(track.label, cx + focal * p[0] / p[2] - 30, cyy - focal * p[1] / p[2]);
    });
    timeLabel.textContent = "t = " + data.t[current].toFixed(2) + " s";
    closestLabel.textContent = closest
      ? "nearest its clearance (desired): " + data.bodies[closest[0]].name + " – " + data.bodies[closest[1]].name +
        ", " + (closest[2] < 0 ? "overlap " + (-closest[2]).toFixed(3) : "distance " + closest[2].toFixed(3)) +
        " m (clearance " + closest[3].toFixed(3) + " m)"
      : "";
  }

  function show(frame) {
    current = Math.max(0, Math.min(nFrames - 1, frame));
    slider.value = String(nFrames > 1 ? Math.round(1000 * current / (nFrames - 1)) : 0);
    draw();
  }

  slider.addEventListener("input", function () {
    show(Math.round(Number(slider.value) / 1000 * (nFrames - 1)));
  });
  function tick(now) {
    if (!playing) return;
    if (now - lastTick >= 1000 * (data.t[1] - data.t[0] || 0.04)) {
      lastTick = now;
      if (current >= nFrames - 1) { playing = false; playButton.textContent = "play"; return; }
      show(current + 1);
    }
    requestAnimationFrame(tick);
  }
  playButton.addEventListener("click", function () {
    playing = !playing;
    playButton.textContent = playing ? "pause" : "play";
    if (playing) {
      if (current >= nFrames - 1) show(0);
      lastTick = 0;
      requestAnimationFrame(tick);
    }
  });
  var drag = null;
  canvas.addEventListener("pointerdown", function (e) {
    drag = [e.clientX, e.clientY, camera.yaw, camera.pitch];
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointermove", function (e) {
    if (!drag) return;
    camera.yaw = drag[2] - 0.008 * (e.clientX - drag[0]);
    camera.pitch = Math.max(-1.5, Math.min(1.5, drag[3] + 0.008 * (e.clientY - drag[1])));
    draw();
  });
  canvas.addEventListener("pointerup", function () { drag = null; });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    camera.distance *= Math.exp(0.001 * e.deltaY);
    draw();
  }, { passive: false });

  // For scripts and tests: the poses drawn at time t, per track and body (world frame, the
  // side-by-side offset not included).
  function poses(t) {
    var k = frameAt(t);
    return {
      t: data.t[k],
      frame: k,
      tracks: data.tracks.map(function (track) {
        return {
          label: track.label,
          bodies: data.bodies.map(function (b, i) {
            var p = track.poses[k][i];
            return { name: b.name, position: p.slice(0, 3), quaternion: p.slice(3, 7) };
          })
        };
      })
    };
  }
  function drawnPixels() {
    var img = ctx.getImageData(0, 0, canvas.width, canvas.height).data, count = 0, hash = 2166136261;
    for (var i = 0; i < img.length; i += 4) {
      if (img[i] !== BACKGROUND[0] || img[i + 1] !== BACKGROUND[1] || img[i + 2] !== BACKGROUND[2]) count++;
      hash = Math.imul(hash ^ img[i] ^ (img[i + 1] << 8) ^ (img[i + 2] << 16), 16777619) >>> 0;
    }
    return { drawn: count, total: canvas.width * canvas.height, hash: hash };
  }
  window.flextrajView = { poses: poses, show: function (t) { show(frameAt(t)); }, pixels: drawnPixels, frames: nFrames };

  var param = new URLSearchParams(window.location.search).get("t");
  show(param === null ? 0 : frameAt(Number(param)));
  if (param !== null) {
    var state = poses(Number(param));
    state.pixels = drawnPixels();
    state.ready_ms = Math.round(performance.now());
    document.getElementById("flextraj-view-state").textContent = JSON.stringify(state);
  }
})();
