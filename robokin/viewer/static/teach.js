/* robokin teach panel: joint sliders, forward kinematics in float64, loop closure,
 * the tool pose, the #q= fragment, and (live viewer) Cartesian jog over a websocket.
 *
 * robokinTeach(viewer, spec, options) is called by the page with the kinematic tree
 * of robokin.viewer.teach.teach_spec. Matrices are flat arrays of 16 numbers,
 * row-major, as in the spec; meshcat wants column-major, converted at the end.
 * Public interface (contract section 7): window.robokin.setJoints(array),
 * window.robokin.toolPose(), and the element #tool-pose with data-T.
 */
function robokinTeach(viewer, spec, options) {
  "use strict";
  options = options || {};
  var joints = spec.joints, active = spec.active, frames = spec.frames;
  var nj = joints.length, nq = active.length;
  var hasLoops = spec.loops.length > 0;
  var DEG = 180 / Math.PI;

  // ---------------------------------------------------------------- 4x4 algebra
  function eye() { return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]; }
  function mul(A, B) {
    var C = new Array(16);
    for (var r = 0; r < 4; r++) {
      for (var c = 0; c < 4; c++) {
        C[4 * r + c] = A[4 * r] * B[c] + A[4 * r + 1] * B[4 + c] +
          A[4 * r + 2] * B[8 + c] + A[4 * r + 3] * B[12 + c];
      }
    }
    return C;
  }
  function motion(jt, x) {  // the joint's own motion: rotation about / translation along axis
    var u = jt.axis, T = eye();
    if (jt.kind === "R") {
      var c = Math.cos(x), s = Math.sin(x), v = 1 - c;
      T[0] = c + v * u[0] * u[0]; T[1] = v * u[0] * u[1] - s * u[2]; T[2] = v * u[0] * u[2] + s * u[1];
      T[4] = v * u[1] * u[0] + s * u[2]; T[5] = c + v * u[1] * u[1]; T[6] = v * u[1] * u[2] - s * u[0];
      T[8] = v * u[2] * u[0] - s * u[1]; T[9] = v * u[2] * u[1] + s * u[0]; T[10] = c + v * u[2] * u[2];
    } else {
      T[3] = u[0] * x; T[7] = u[1] * x; T[11] = u[2] * x;
    }
    return T;
  }
  // ancestor[j][i]: joint j is joint i or one of its ancestors
  var ancestor = [];
  for (var j = 0; j < nj; j++) {
    ancestor.push(new Array(nj).fill(false));
  }
  for (var i = 0; i < nj; i++) {
    for (var k = i; k >= 0; k = joints[k].parent) { ancestor[k][i] = true; }
  }

  // ---------------------------------------------------------------- forward kinematics
  function jointPoses(x) {  // oMi per joint, as Pinocchio: oMi[parent] * (M * motion)
    var oMi = new Array(nj);
    for (var i = 0; i < nj; i++) {
      var jt = joints[i], liMi = mul(jt.M, motion(jt, x[i]));
      oMi[i] = jt.parent < 0 ? liMi : mul(oMi[jt.parent], liMi);
    }
    return oMi;
  }
  function framePose(oMi, f) { return f.joint < 0 ? f.M.slice() : mul(oMi[f.joint], f.M); }

  // ---------------------------------------------------------------- loop closure
  var passiveIdx = [], activeIdx = new Array(nq);
  joints.forEach(function (jt, i) {
    if (jt.passive !== null) { passiveIdx.push(i); }
    if (jt.active !== null) { activeIdx[jt.active] = i; }
  });
  function closure(x) {  // residual e (3L) [m] and its Jacobian over the passive joints
    var oMi = jointPoses(x), e = [], J = [];
    spec.loops.forEach(function (pair) {
      var fa = frames[pair[0]], fb = frames[pair[1]];
      var Ta = framePose(oMi, fa), Tb = framePose(oMi, fb);
      var pa = [Ta[3], Ta[7], Ta[11]], pb = [Tb[3], Tb[7], Tb[11]];
      for (var r = 0; r < 3; r++) {
        e.push(pa[r] - pb[r]);
        J.push(new Array(passiveIdx.length).fill(0));
      }
      var row0 = e.length - 3;
      passiveIdx.forEach(function (jidx, col) {
        var T = oMi[jidx], u = joints[jidx].axis;
        var w = [T[0] * u[0] + T[1] * u[1] + T[2] * u[2], T[4] * u[0] + T[5] * u[1] + T[6] * u[2],
          T[8] * u[0] + T[9] * u[1] + T[10] * u[2]];
        [[fa, pa, 1], [fb, pb, -1]].forEach(function (item) {
          var f = item[0], p = item[1], sign = item[2];
          if (f.joint < 0 || !ancestor[jidx][f.joint]) { return; }
          var d;
          if (joints[jidx].kind === "R") {
            var o = [p[0] - T[3], p[1] - T[7], p[2] - T[11]];
            d = [w[1] * o[2] - w[2] * o[1], w[2] * o[0] - w[0] * o[2], w[0] * o[1] - w[1] * o[0]];
          } else {
            d = w;
          }
          for (var r = 0; r < 3; r++) { J[row0 + r][col] += sign * d[r]; }
        });
      });
    });
    return { e: e, J: J };
  }
  function norm(v) { var s = 0; v.forEach(function (a) { s += a * a; }); return Math.sqrt(s); }
  function solveNormal(J, e) {  // argmin |e + J dx| by (J'J + mu I) dx = -J'e
    var n = J.length ? J[0].length : 0, A = [], b = [], i, j, k;
    for (i = 0; i < n; i++) {
      A.push(new Array(n).fill(0));
      b.push(0);
      for (k = 0; k < J.length; k++) { b[i] -= J[k][i] * e[k]; }
      for (j = 0; j < n; j++) {
        for (k = 0; k < J.length; k++) { A[i][j] += J[k][i] * J[k][j]; }
      }
    }
    var scale = 0;
    for (i = 0; i < n; i++) { scale = Math.max(scale, A[i][i]); }
    for (i = 0; i < n; i++) { A[i][i] += 1e-15 * scale + 1e-300; }
    for (i = 0; i < n; i++) {  // Gaussian elimination, partial pivoting
      var p = i;
      for (k = i + 1; k < n; k++) { if (Math.abs(A[k][i]) > Math.abs(A[p][i])) { p = k; } }
      var t = A[i]; A[i] = A[p]; A[p] = t; t = b[i]; b[i] = b[p]; b[p] = t;
      for (k = i + 1; k < n; k++) {
        var f = A[k][i] / A[i][i];
        for (j = i; j < n; j++) { A[k][j] -= f * A[i][j]; }
        b[k] -= f * b[i];
      }
    }
    var dx = new Array(n).fill(0);
    for (i = n - 1; i >= 0; i--) {
      var s = b[i];
      for (j = i + 1; j < n; j++) { s -= A[i][j] * dx[j]; }
      dx[i] = s / A[i][i];
    }
    return dx;
  }
  function newton(x) {  // Gauss-Newton on the passive joints (active ones held)
    var c = closure(x), r = norm(c.e);
    for (var it = 0; it < 60 && r > 1e-15; it++) {
      var dx = solveNormal(c.J, c.e), big = 0;
      dx.forEach(function (v) { big = Math.max(big, Math.abs(v)); });
      if (!(big > 0) || !isFinite(big)) { break; }
      var t = big > 0.5 ? 0.5 / big : 1, improved = false;
      for (var ls = 0; ls < 30; ls++, t *= 0.5) {
        var trial = x.slice();
        passiveIdx.forEach(function (jidx, col) { trial[jidx] += t * dx[col]; });
        var ct = closure(trial), rt = norm(ct.e);
        if (rt < r) { x = trial; c = ct; r = rt; improved = true; break; }
      }
      if (!improved) { break; }
    }
    return { x: x, residual: r };
  }
  var LOOP_TOL = 1e-10;  // [m], as robokin.kinematics.loops.LoopSettings.tol
  function closeFrom(start, q) {  // continuation from a closed start to the active q
    var x = start.slice(), q0 = activeIdx.map(function (i) { return start[i]; });
    var big = 0;
    q.forEach(function (v, k) { big = Math.max(big, Math.abs(v - q0[k])); });
    var steps = Math.max(1, Math.ceil(big / 0.1)), res = { x: x, residual: 0 };
    for (var s = 1; s <= steps; s++) {
      activeIdx.forEach(function (i, k) { x[i] = q0[k] + (q[k] - q0[k]) * s / steps; });
      res = newton(x);
      x = res.x;
      if (!(res.residual <= LOOP_TOL)) { return null; }
    }
    activeIdx.forEach(function (i, k) { x[i] = q[k]; });
    return x;
  }
  function fullFromQ(q, start) {  // every joint's value for the active q (null: cannot close)
    if (!hasLoops) {
      var x = new Array(nj).fill(0);
      activeIdx.forEach(function (i, k) { x[i] = q[k]; });
      return x;
    }
    return closeFrom(start || spec.reference, q) || (start ? closeFrom(spec.reference, q) : null);
  }

  // ---------------------------------------------------------------- the scene nodes
  var base = spec.path.split("/").filter(function (s) { return s.length; });
  var nodes = spec.nodes.map(function (n) {
    return {
      spec: n,
      node: viewer.scene_tree.find(base.concat(n.path.split("/").filter(function (s) { return s.length; }))),
    };
  });
  function colMajor(T, s) {
    return [T[0] * s[0], T[4] * s[0], T[8] * s[0], 0, T[1] * s[1], T[5] * s[1], T[9] * s[1], 0,
      T[2] * s[2], T[6] * s[2], T[10] * s[2], 0, T[3], T[7], T[11], 1];
  }

  // ---------------------------------------------------------------- state and panel
  var state = { q: null, x: null, T: null, message: "" };
  var panel = document.createElement("div");
  panel.id = "robokin-teach";
  var title = document.createElement("div");
  title.className = "rk-title";
  title.textContent = spec.name + ": teach";
  panel.appendChild(title);
  var rows = active.map(function (a, k) {
    var unit = a.kind === "prismatic" ? 1000 : DEG;
    var row = document.createElement("div");
    row.className = "rk-joint";
    var label = document.createElement("label");
    label.textContent = a.name;
    var slider = document.createElement("input");
    slider.type = "range";
    slider.id = "rk-slider-" + k;
    var lo = isFinite(a.lower) ? a.lower : -Math.PI, hi = isFinite(a.upper) ? a.upper : Math.PI;
    slider.min = String(lo * unit);
    slider.max = String(hi * unit);
    slider.step = "any";
    var box = document.createElement("input");
    box.type = "number";
    box.id = "rk-value-" + k;
    box.step = a.kind === "prismatic" ? "1" : "0.5";
    var u = document.createElement("span");
    u.className = "rk-unit";
    u.textContent = a.kind === "prismatic" ? "mm" : "deg";
    row.appendChild(label); row.appendChild(slider); row.appendChild(box); row.appendChild(u);
    panel.appendChild(row);
    function fromInput(el) {
      var v = parseFloat(el.value);
      if (!isFinite(v)) { return; }
      var q = state.q.slice();
      q[k] = v / unit;
      apply(q, { from: el });
    }
    slider.addEventListener("input", function () { fromInput(slider); });
    box.addEventListener("change", function () { fromInput(box); });
    return { slider: slider, box: box, unit: unit, lo: lo, hi: hi };
  });
  var status = document.createElement("div");
  status.id = "rk-status";
  panel.appendChild(status);
  var jogBox = document.createElement("div");
  jogBox.id = "rk-jog";
  panel.appendChild(jogBox);
  var pose = document.createElement("pre");
  pose.id = "tool-pose";
  panel.appendChild(pose);
  document.body.appendChild(panel);

  function fmt(v, d) {  // fixed decimals, a space for the sign of positives, no "-0.000"
    var s = (Math.abs(v) < 0.5 * Math.pow(10, -d) ? 0 : v).toFixed(d);
    return s.charAt(0) === "-" ? s : " " + s;
  }
  function rpy(T) {  // URDF roll, pitch, yaw of R = Rz(y) Ry(p) Rx(r)
    return [Math.atan2(T[9], T[10]), Math.atan2(-T[8], Math.hypot(T[0], T[4])), Math.atan2(T[4], T[0])];
  }
  function showPose(T) {
    var a = rpy(T), lines = [];
    lines.push("xyz [m]   " + [T[3], T[7], T[11]].map(function (v) { return fmt(v, 5); }).join(" "));
    lines.push("rpy [deg] " + a.map(function (v) { return fmt(v * DEG, 3); }).join(" "));
    lines.push("T (" + frames[spec.tool].name + " in base_link)");
    for (var r = 0; r < 4; r++) {
      lines.push("  " + T.slice(4 * r, 4 * r + 4).map(function (v) { return fmt(v, 5); }).join(" "));
    }
    pose.textContent = lines.join("\n");
    pose.setAttribute("data-T", T.map(String).join(","));
  }
  // the fragment follows the sliders off the slider's path, at most every 200 ms (the
  // browser rate-limits history updates, and each costs a few ms)
  var fragment = { pending: null, timer: null, last: -1e9 };
  function flushFragment() {
    fragment.timer = null;
    fragment.last = performance.now();
    var h = fragment.pending;
    if (location.hash === h) { return; }
    try { history.replaceState(null, "", h); } catch (err) {
      try { location.hash = h; } catch (err2) { /* about:srcdoc: no fragment */ }
    }
  }
  function writeFragment(q) {
    fragment.pending = "#q=" + q.map(String).join(",");
    if (fragment.timer === null) {
      fragment.timer = setTimeout(flushFragment, Math.max(0, 200 - (performance.now() - fragment.last)));
    }
  }
  function say(text) { state.message = text || ""; status.textContent = state.message; }

  function apply(q, opts) {  // show the arm at the active q: the one place the state changes
    opts = opts || {};
    var t0 = performance.now();
    q = Array.prototype.map.call(q, Number);
    if (q.length !== nq || !q.every(isFinite)) {
      say("expected " + nq + " finite joint values, got " + q.length);
      return false;
    }
    var clipped = [];
    q = q.map(function (v, k) {
      var lo = active[k].lower, hi = active[k].upper;
      if (v < lo - 1e-9 || v > hi + 1e-9) { clipped.push(active[k].name); }
      return Math.min(Math.max(v, lo), hi);
    });
    var x = fullFromQ(q, state.x);
    if (x === null) {
      say("the loop cannot close there: kept the last configuration");
      refreshInputs(null);
      return false;
    }
    // a user's move stops a playing animation (--sweep, --trajectory); opening the page does not
    if (!opts.initial && viewer.animator && viewer.animator.playing) { viewer.animator.pause(); }
    var oMi = jointPoses(x);
    var F = frames.map(function (f) { return framePose(oMi, f); });
    nodes.forEach(function (n) {
      var s = n.spec, T = s.frame !== undefined ? F[s.frame] : (s.joint < 0 ? s.M : mul(oMi[s.joint], s.M));
      n.node.set_transform(colMajor(T, s.scale));
    });
    viewer.set_dirty();
    state.q = q; state.x = x; state.T = F[spec.tool];
    refreshInputs(opts.from || null);
    showPose(state.T);
    if (opts.fragment !== false) { writeFragment(q); }
    if (!opts.initial && !opts.remote && api.share) { api.share(q); }
    say(clipped.length ? "clipped to the joint limits: " + clipped.join(", ") : (opts.message || ""));
    api.lastUpdateMs = performance.now() - t0;
    return true;
  }
  function refreshInputs(except) {
    if (state.q === null) { return; }
    rows.forEach(function (row, k) {
      var v = state.q[k] * row.unit;
      if (row.slider !== except) { row.slider.value = String(v); }
      if (row.box !== except) { row.box.value = String(Math.round(v * 1000) / 1000); }
    });
  }
  function fromFragment() {
    var m = /^#q=(.*)$/.exec(location.hash || "");
    if (!m) { return null; }
    var text;
    try { text = decodeURIComponent(m[1]); } catch (e) { text = ""; }  // "#q=%": not a URI
    var q = text.split(",").map(function (s) {  // strict: "0.3abc" is no number
      return s.trim() === "" ? NaN : Number(s);
    });
    if (q.length !== nq || !q.every(isFinite)) {
      say("ignored " + location.hash.slice(0, 60) + ": expected " + nq +
        " numbers (SI, active joints in row order)");
      return null;
    }
    return q;
  }

  // ---------------------------------------------------------------- public interface
  var api = {
    ready: false,
    lastUpdateMs: null,
    names: active.map(function (a) { return a.name; }),
    setJoints: function (q) { apply(q); return state.q.slice(); },
    toolPose: function () { return state.T.slice(); },
    q: function () { return state.q.slice(); },
    jointValues: function () { return state.x.slice(); },  // every Pinocchio joint, model order
    message: function () { return state.message; },
    displayed: function (rel) {  // the three.js matrix of a node (relative to the arm), row-major
      var n = viewer.scene_tree.find(base.concat(rel.split("/")));
      n.object.updateMatrix();
      var e = n.object.matrix.elements, out = [];
      for (var r = 0; r < 4; r++) { for (var c = 0; c < 4; c++) { out.push(e[4 * c + r]); } }
      return out;
    },
  };
  window.robokin = api;
  window.addEventListener("hashchange", function () {
    var q = fromFragment();
    if (q) { apply(q, { fragment: false }); }
  });

  // ---------------------------------------------------------------- live: Cartesian jog
  if (options.live) {
    var socket = null, pending = {}, nextId = 1;
    var ui = document.createElement("div");
    ui.innerHTML =
      '<div class="rk-jog-row">jog in <label><input type="radio" name="rk-frame" value="base" checked> base</label>' +
      '<label><input type="radio" name="rk-frame" value="tool"> tool</label> axes</div>' +
      '<div class="rk-jog-row">step <input id="rk-step-mm" type="number" value="10" min="0" step="1"> mm' +
      ' <input id="rk-step-deg" type="number" value="5" min="0" step="0.5"> deg</div>' +
      '<div class="rk-keys">keys: x y z move, a b c rotate, Shift: minus, t: base/tool</div>';
    jogBox.appendChild(ui);
    var AXES = ["x", "y", "z", "rx", "ry", "rz"], KEYS = { x: "x", y: "y", z: "z", a: "rx", b: "ry", c: "rz" };
    var grid = document.createElement("div");
    grid.className = "rk-jog-grid";
    AXES.forEach(function (axis) {
      [-1, 1].forEach(function (sign) {
        var b = document.createElement("button");
        b.type = "button";
        b.id = "rk-jog-" + axis + (sign > 0 ? "-plus" : "-minus");
        b.textContent = (sign > 0 ? "+" : "\u2212") + (axis.length > 1 ? "R" + axis[1] : axis.toUpperCase());
        b.addEventListener("click", function () { api.jog(axis, sign); });
        grid.appendChild(b);
      });
    });
    jogBox.appendChild(grid);
    var opening = null;  // the promise of the open (or opening) socket
    var connect = function () {
      if (opening) { return opening; }
      opening = new Promise(function (resolve, reject) {
        socket = new WebSocket("ws://" + location.host + options.live);
        socket.onopen = function () { resolve(socket); };
        socket.onerror = function () { reject(new Error("no connection to the viewer")); };
        socket.onclose = function () {  // answer what is pending: nothing blocks the next jog
          Object.keys(pending).forEach(function (id) {
            pending[id]({ q: state.q.slice(), message: "the viewer closed the connection" });
            delete pending[id];
          });
          socket = null;
          opening = null;
        };
        socket.onmessage = function (msg) {
          var data = JSON.parse(msg.data);
          if (data.type === "q" && Array.isArray(data.q)) {  // Python or another page moved it
            apply(data.q, { remote: true });
          } else if (data.type === "error") {  // refused (bad, too many, busy)
            say(data.message);
            if (pending[data.id]) { pending[data.id]({ q: state.q.slice(), message: data.message }); delete pending[data.id]; }
          } else if (data.type === "jog" && pending[data.id]) {
            if (data.q) { apply(data.q, { message: data.message, remote: true }); } else { say(data.message); }
            pending[data.id]({ q: state.q.slice(), message: data.message || "" });
            delete pending[data.id];
          }
        };
      });
      return opening;
    };
    // the sliders' q goes to Python (arm.q) and the other pages, at most every 100 ms
    var sharing = { q: null, timer: null };
    api.share = function (q) {
      sharing.q = q.slice();
      if (sharing.timer !== null) { return; }
      sharing.timer = setTimeout(function () {
        sharing.timer = null;
        connect().then(function (ws) {
          ws.send(JSON.stringify({ type: "q", q: sharing.q }));
        }).catch(function (err) { say(err.message); });
      }, 100);
    };
    api.jog = function (axis, sign) {
      if (Object.keys(pending).length) {  // one jog at a time (a held key repeats)
        return Promise.resolve({ q: state.q.slice(), message: "busy" });
      }
      var frame = document.querySelector('input[name="rk-frame"]:checked').value;
      var rot = axis.length > 1;
      var step = parseFloat(document.getElementById(rot ? "rk-step-deg" : "rk-step-mm").value);
      step = (sign < 0 ? -1 : 1) * step / (rot ? DEG : 1000);
      var id = nextId++;
      return connect().then(function (ws) {
        return new Promise(function (resolve) {
          pending[id] = resolve;
          ws.send(JSON.stringify({ type: "jog", id: id, q: state.q, axis: axis, step: step, frame: frame }));
        });
      }).catch(function (err) {
        say(err.message);
        return { q: state.q.slice(), message: err.message };
      });
    };
    connect().catch(function (err) { say(err.message); });  // hear Python's arm.display(q)
    document.addEventListener("keydown", function (ev) {
      var t = ev.target || {}, typing = t.tagName === "TEXTAREA" ||
        (t.tagName === "INPUT" && (t.type === "number" || t.type === "text"));
      if (typing || ev.ctrlKey || ev.metaKey || ev.altKey) { return; }
      var key = ev.key.toLowerCase();
      if (key === "t") {
        var other = document.querySelector('input[name="rk-frame"]:not(:checked)');
        other.checked = true;
        return;
      }
      if (KEYS[key]) { api.jog(KEYS[key], ev.shiftKey ? -1 : 1); ev.preventDefault(); }
    });
  }

  var start = fromFragment();
  if (!(start && apply(start, { fragment: false, initial: true }))) {
    apply(spec.q0, { fragment: false, initial: true, message: state.message });
  }
  api.ready = true;
  return api;
}
