// The tvcbf replay page: plays one run (log.csv, geometry.json, summary.json,
// embedded as JSON by `tvcbf view`) in 3D, with the h curves under it.
//
// Data (the #replay-data script, written by tools/tvcbf/view_command.cc):
//   {format: 1, ticks, frames, stride, geometry, summary, status_names,
//    columns: {t: [...], robot_x: [...], prim0_x: [...], obs0_qw: [...],
//              obs0_est_x: [...], h_true_r0_o0_p0: [...], h_ctrl_...: [...],
//              min_dist: [...], status: [index into status_names]}}
// null stands for a non-finite value. Quaternions are [w, x, y, z] as in the log.
//
// Status for tests and scripts: #status has data-state ("ok" or "error"),
// data-frames (frames in the data), data-rendered (renders so far), data-frame
// (the frame shown), data-errors / data-warnings (console.error / .warn calls),
// data-view-rect / data-plot-rect ("left,top,width,height" in CSS pixels) and
// data-shapes (how each primitive is drawn, "type:source" for the robot's then
// the obstacles' primitives, "polytope:halfspaces:V" with V vertices; see
// paramGeometry).
// URL query: ?selftest renders every frame once on load, then shows the
// closest approach (summary.min_h_true_time); ?t=1.5 seeks to t = 1.5 s;
// ?play starts playing; ?speed=2 sets the speed (one of the menu's values).

import {
  AmbientLight, BoxGeometry, BufferAttribute, BufferGeometry, CapsuleGeometry, Color, ConeGeometry, CylinderGeometry,
  DirectionalLight, EdgesGeometry, ExtrudeGeometry, GridHelper, Group, HemisphereLight, Line, LineBasicMaterial,
  LineSegments, Matrix4, Mesh, MeshLambertMaterial, PerspectiveCamera, Quaternion, Scene, Shape, SphereGeometry, Vector2,
  Vector3, WebGLRenderer, AxesHelper, Box3, Sphere,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { ConvexGeometry } from 'three/addons/geometries/ConvexGeometry.js';

const COLORS = { robot: 0x3a78c2, robotHit: 0xd0342c, obs: 0xe07b39, est: 0x1f9e4a, goal: 0x8e44ad, static: 0x9a9a9a };
// One colour per moving obstacle (geometry.json's order); static obstacles ("static": true) grey.
const OBS_PALETTE = [0xe07b39, 0x2ca02c, 0xd62728, 0x9467bd, 0x8c564b, 0xe377c2, 0xbcbd22, 0x17becf];

function obstacleColor(G, j) {
  const obs = (G && G.obstacles) || [];
  if (obs[j] && obs[j].static === true) return COLORS.static;
  let moving = 0;
  for (let i = 0; i < j; i++) if (!(obs[i] && obs[i].static === true)) moving++;
  return OBS_PALETTE[moving % OBS_PALETTE.length];
}

// "r0_o2_p0" -> geometry.json's readable label ("hand x board"), else the column's own name.
function pairLabel(G, pair) {
  const pairs = (G && G.pairs) || [], labels = (G && G.pair_labels) || [];
  const i = pairs.indexOf(pair);
  return i >= 0 && typeof labels[i] === 'string' && pairs.length === labels.length ? labels[i] : pair;
}
const $ = (id) => document.getElementById(id);

// ------------------------------------------------------------------ status
const statusEl = $('status');
let failed = false;
let rendered = 0;

function setStatus(state, text) {
  if (failed && state !== 'error') return;
  statusEl.dataset.state = state;
  statusEl.textContent = text;
  if (state === 'error') failed = true;
}
function fail(message) {
  setStatus('error', 'error: ' + message);
  const view = $('view3d');
  if (view && !$('error-overlay')) {
    const o = document.createElement('div');
    o.id = 'error-overlay';
    o.textContent = 'Replay error: ' + message;
    view.appendChild(o);
  }
}
window.addEventListener('error', (e) => fail(e.message || String(e.error)));
window.addEventListener('unhandledrejection', (e) => fail(String(e.reason)));
// console.error / console.warn (three.js reports shader and context problems
// there) are counted in #status data-errors / data-warnings.
for (const level of ['error', 'warn']) {
  const original = console[level].bind(console);
  const key = level === 'error' ? 'errors' : 'warnings';
  statusEl.dataset[key] = '0';
  console[level] = (...args) => {
    statusEl.dataset[key] = String(Number(statusEl.dataset[key] || 0) + 1);
    if (level === 'error') statusEl.dataset.lastError = args.map(String).join(' ').slice(0, 300);
    original(...args);
  };
}

// ------------------------------------------------------------------ data
function loadData() {
  const el = $('replay-data');
  const text = el ? el.textContent : '';
  if (!text || text.startsWith('@TVCBF')) throw new Error('no run data in the page (write it with `tvcbf view DIR`)');
  const d = JSON.parse(text);
  if (d.format !== 1) throw new Error('unknown data format ' + d.format);
  if (!d.columns || !Array.isArray(d.columns.t) || d.columns.t.length === 0) throw new Error('the run has no frames');
  return d;
}

const num = (v, fallback = 0) => (typeof v === 'number' && Number.isFinite(v) ? v : fallback);
const fmt = (v, digits = 3) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : 'n/a');

// Pose arrays of a prefix (prim3, obs0, obs0_est): null if any column is missing.
function poseColumns(cols, prefix) {
  const names = ['x', 'y', 'z', 'qw', 'qx', 'qy', 'qz'].map((s) => prefix + '_' + s);
  if (!names.every((n) => Array.isArray(cols[n]))) return null;
  return names.map((n) => cols[n]);
}
function applyPose(obj, pose, i) {
  if (!pose) return;
  const [x, y, z, qw, qx, qy, qz] = pose.map((c) => c[i]);
  const ok = [x, y, z, qw, qx, qy, qz].every((v) => typeof v === 'number' && Number.isFinite(v));
  obj.visible = ok;
  if (!ok) return;
  obj.position.set(x, y, z);
  obj.quaternion.set(qx, qy, qz, qw).normalize();
}

// ------------------------------------------------------------------ geometry
// A primitive with its parameters (arm geometry.json, shape_json keys): the
// three.js geometry in the primitive's body frame (DCOL conventions, see
// src/tvcbf/geometry/shape.h): capsules, cylinders and cones along body x
// (a cone's apex at x = -3h/4, its base at +h/4), boxes with full edge
// lengths, ellipsoids from "semi_axes" or "P" (x^T P x <= 1), polytopes from
// "A", "b" (A x <= b: the hull of the vertices where three planes meet), or
// from "vertices"; any shape whose parameters are missing from its 26
// "support_points" (a rough hull). geometry.userData.source says which was
// used ("params", "halfspaces:V" or "vertices:V" with V vertices, or
// "support_points").
function paramGeometry(p) {
  const g = shapeGeometry(p);
  if (g) {
    g.userData.source = g.userData.source || 'params';
    return g;
  }
  const h = hullGeometry(p.support_points);
  h.userData.source = 'support_points';
  return h;
}
function shapeGeometry(p) {
  switch (p.type) {
    case 'sphere':
      return new SphereGeometry(num(p.radius, 0.05), 24, 16);
    case 'capsule': {
      const g = new CapsuleGeometry(num(p.radius, 0.05), num(p.length, 0), 8, 20);
      g.rotateZ(-Math.PI / 2);  // three's capsule runs along y; ours along x
      return g;
    }
    case 'cylinder': {
      const g = new CylinderGeometry(num(p.radius, 0.05), num(p.radius, 0.05), num(p.length, 0.1), 24);
      g.rotateZ(-Math.PI / 2);
      return g;
    }
    case 'cone': {
      const h = num(p.height, NaN), a = num(p.half_angle, NaN);
      if (!(h > 0 && a > 0 && a < Math.PI / 2)) return null;
      const g = new ConeGeometry(h * Math.tan(a), h, 24);  // apex at +y h/2
      g.rotateZ(Math.PI / 2);  // apex at -x h/2
      g.translate(-h / 4, 0, 0);  // the origin at the centroid
      return g;
    }
    case 'ellipsoid': {
      const m = ellipsoidMatrix(p);
      if (!m) return null;
      const g = new SphereGeometry(1, 24, 16);
      g.applyMatrix4(m);
      return g;
    }
    case 'box': {
      const s = Array.isArray(p.size) ? p.size : [0.1, 0.1, 0.1];
      return new BoxGeometry(num(s[0], 0.1), num(s[1], 0.1), num(s[2], 0.1));
    }
    case 'polytope': {
      let source = 'halfspaces';
      let verts = polytopeVertices(p.A, p.b);
      if (verts.length < 4 && Array.isArray(p.vertices)) {
        source = 'vertices';
        verts = p.vertices.filter(isVec3);
      }
      const g = verts.length >= 4 ? convexGeometry(verts) : null;
      if (g) g.userData.source = source + ':' + verts.length;  // and the number of vertices
      return g;
    }
    default:
      return null;
  }
}

const isVec3 = (v) => Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === 'number' && Number.isFinite(x));

// The map of the unit ball onto an ellipsoid: diag(semi_axes), or L^-T for
// P = L L^T (then |L^T x| = |u| <= 1 for x = L^-T u, i.e. x^T P x <= 1).
// null if neither is given or P is not symmetric positive definite.
function ellipsoidMatrix(p) {
  const m = new Matrix4();
  if (isVec3(p.semi_axes) && p.semi_axes.every((v) => v > 0)) {
    const [a, b, c] = p.semi_axes;
    return m.makeScale(a, b, c);
  }
  const P = p.P;
  if (!Array.isArray(P) || P.length !== 3 || !P.every(isVec3)) return null;
  // Cholesky P = L L^T (lower L).
  const L = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
  for (let i = 0; i < 3; ++i) {
    for (let j = 0; j <= i; ++j) {
      let s = 0.5 * (P[i][j] + P[j][i]);
      for (let k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      if (i === j) {
        if (!(s > 0)) return null;
        L[i][i] = Math.sqrt(s);
      } else {
        L[i][j] = s / L[j][j];
      }
    }
  }
  // L^T is upper triangular; M = (L^T)^-1.
  m.set(L[0][0], L[1][0], L[2][0], 0, 0, L[1][1], L[2][1], 0, 0, 0, L[2][2], 0, 0, 0, 0, 1);
  return m.invert();
}

// The vertices of the polytope {x : A x <= b}: every point where three of
// the planes meet (independent normals) that satisfies all the inequalities
// to a tolerance relative to the polytope's size, without duplicates (more
// than three planes meet at a vertex of a pyramid). [] if A, b are malformed
// or give fewer than four vertices.
const kMaxPolytopeRows = 128;
function polytopeVertices(A, b) {
  if (!Array.isArray(A) || !Array.isArray(b) || A.length !== b.length || A.length < 4 || A.length > kMaxPolytopeRows) {
    return [];
  }
  const rows = [];  // unit normals with their offsets
  for (let i = 0; i < A.length; ++i) {
    if (!isVec3(A[i]) || typeof b[i] !== 'number' || !Number.isFinite(b[i])) return [];
    const n = Math.hypot(A[i][0], A[i][1], A[i][2]);
    if (n < 1e-300) {
      if (b[i] < 0) return [];  // 0 <= b < 0: empty
      continue;
    }
    rows.push([A[i][0] / n, A[i][1] / n, A[i][2] / n, b[i] / n]);
  }
  const scale = Math.max(1e-12, ...rows.map((r) => Math.abs(r[3])));
  const tol = 1e-9 * scale, dupTol = 1e-7 * scale;
  const cross = (u, v) => [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
  const dot = (u, v) => u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  const verts = [];
  const m = rows.length;
  for (let i = 0; i < m; ++i) {
    for (let j = i + 1; j < m; ++j) {
      const cij = cross(rows[i], rows[j]);
      if (Math.hypot(...cij) < 1e-9) continue;  // parallel planes
      for (let k = j + 1; k < m; ++k) {
        const det = dot(rows[k], cij);
        if (Math.abs(det) < 1e-9) continue;
        const cjk = cross(rows[j], rows[k]), cki = cross(rows[k], rows[i]);
        const x = [0, 1, 2].map((c) => (rows[i][3] * cjk[c] + rows[j][3] * cki[c] + rows[k][3] * cij[c]) / det);
        if (!rows.every((r) => dot(r, x) <= r[3] + tol)) continue;
        if (verts.some((v) => Math.hypot(v[0] - x[0], v[1] - x[1], v[2] - x[2]) <= dupTol)) continue;
        verts.push(x);
      }
    }
  }
  return verts.length >= 4 ? verts : [];
}

// A solid convex mesh through points ([x, y, z] lists): three's ConvexGeometry,
// or null if the points do not span a volume.
function convexGeometry(points) {
  const pts = (points || []).filter(isVec3).map((q) => new Vector3(q[0], q[1], q[2]));
  if (pts.length < 4) return null;
  try {
    const g = new ConvexGeometry(pts);
    if (g.attributes.position && g.attributes.position.count > 0) return g;
  } catch (e) { /* degenerate */ }
  return null;
}
function hullGeometry(points) {
  const g = convexGeometry(points);
  if (g) return g;
  const pts = (points || []).filter(isVec3).map((q) => new Vector3(q[0], q[1], q[2]));
  const box = new Box3().setFromPoints(pts.length ? pts : [new Vector3(-0.05, -0.05, -0.05), new Vector3(0.05, 0.05, 0.05)]);
  const size = box.getSize(new Vector3()).max(new Vector3(1e-3, 1e-3, 1e-3));
  const b = new BoxGeometry(size.x, size.y, size.z);
  const c = box.getCenter(new Vector3());
  b.translate(c.x, c.y, c.z);
  return b;
}

// A planar primitive (outline_xy only): a sphere for a sphere, otherwise the
// outline extruded over [-height/2, height/2] in z.
function outlineStats(outline) {
  let cx = 0, cy = 0;
  for (const [x, y] of outline) { cx += x; cy += y; }
  cx /= outline.length; cy /= outline.length;
  let r = 0;
  for (const [x, y] of outline) r = Math.max(r, Math.hypot(x - cx, y - cy));
  return { cx, cy, r };
}
function outlineGeometry(p, height) {
  const outline = (p.outline_xy || []).filter((q) => Array.isArray(q) && Number.isFinite(q[0]) && Number.isFinite(q[1]));
  if (outline.length < 3) return new SphereGeometry(0.05, 12, 8);
  const { cx, cy, r } = outlineStats(outline);
  if (p.type === 'sphere') {
    const g = new SphereGeometry(Math.max(r, 1e-3), 28, 18);
    g.translate(cx, cy, 0);
    return g;
  }
  // Drop repeated points (a polyhedron's outline repeats its corners).
  const pts = [];
  const eps = 1e-6 * Math.max(r, 1e-3);
  for (const [x, y] of outline) {
    const last = pts[pts.length - 1];
    if (!last || Math.hypot(x - last.x, y - last.y) > eps) pts.push(new Vector2(x, y));
  }
  while (pts.length > 3 && pts[0].distanceTo(pts[pts.length - 1]) <= eps) pts.pop();
  if (pts.length < 3) {
    const g = new SphereGeometry(Math.max(r, 1e-3), 16, 10);
    g.translate(cx, cy, 0);
    return g;
  }
  const g = new ExtrudeGeometry(new Shape(pts), { depth: height, bevelEnabled: false, curveSegments: 1 });
  g.translate(0, 0, -height / 2);
  return g;
}

function solid(geometry, color) {
  return new Mesh(geometry, new MeshLambertMaterial({ color }));
}
function wire(geometry, color) {
  return new LineSegments(new EdgesGeometry(geometry, 1), new LineBasicMaterial({ color }));
}

// A polyline over the frames; drawRange shows the travelled part.
function pathLine(xs, ys, zs, color, opacity) {
  const n = xs.length;
  const pos = new Float32Array(3 * n);
  let last = null;
  for (let i = 0; i < n; ++i) {
    let p = [xs[i], ys[i], zs ? zs[i] : 0];
    if (!p.every((v) => typeof v === 'number' && Number.isFinite(v))) p = last || [0, 0, 0];
    last = p;
    pos.set(p, 3 * i);
  }
  const g = new BufferGeometry();
  g.setAttribute('position', new BufferAttribute(pos, 3));
  const m = new LineBasicMaterial({ color, transparent: opacity < 1, opacity });
  return new Line(g, m);
}

// ------------------------------------------------------------------ the 3D scene
function buildScene(D, container) {
  const G = D.geometry || {};
  const cols = D.columns;
  const n = cols.t.length;
  const isArm = G.robot && G.robot.type === 'arm';

  let renderer;
  try {
    renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    throw new Error('WebGL is not available in this browser (' + (e && e.message ? e.message : e) + ')');
  }
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setClearColor(0xffffff, 1);
  container.appendChild(renderer.domElement);

  const scene = new Scene();
  const camera = new PerspectiveCamera(40, 1, 0.01, 1000);
  camera.up.set(0, 0, 1);
  scene.add(new HemisphereLight(0xffffff, 0x8090a0, 1.6));
  scene.add(new AmbientLight(0xffffff, 0.35));
  const sun = new DirectionalLight(0xffffff, 1.8);
  sun.position.set(3, -4, 6);
  scene.add(sun);

  // Robot.
  const robotMat = [];
  const robot = { group: new Group(), prims: [], pose: null };
  scene.add(robot.group);
  const rprims = (G.robot && G.robot.primitives) || [];
  let planarHeight = 0.2;
  if (!isArm) {
    let rmax = 0;
    for (const p of rprims) if (p.outline_xy && p.outline_xy.length) rmax = Math.max(rmax, outlineStats(p.outline_xy).r);
    planarHeight = Math.max(0.05, 1.2 * (rmax || 0.1));
  }
  // How each primitive was drawn, for #status data-shapes: "type:source", the
  // robot's primitives, then every obstacle's.
  const drawn = [];
  const geometryOf = (p) => {
    const g = isArm || !p.outline_xy ? paramGeometry(p) : outlineGeometry(p, planarHeight);
    drawn.push(String(p.type) + ':' + (g.userData.source || 'outline'));
    return g;
  };
  rprims.forEach((p, i) => {
    const mesh = solid(geometryOf(p), COLORS.robot);
    robotMat.push(mesh.material);
    if (isArm) {
      const pose = poseColumns(cols, 'prim' + i);
      scene.add(mesh);
      robot.prims.push({ obj: mesh, pose });
    } else {
      robot.group.add(mesh);
    }
  });
  const robotXYZ = isArm ? null : [cols.robot_x, cols.robot_y, cols.robot_z];
  // Arm: a thin skeleton from the base through the primitives' centres (the
  // collision model has no primitives on the first links).
  let skeleton = null;
  if (isArm && robot.prims.length) {
    const g = new BufferGeometry();
    g.setAttribute('position', new BufferAttribute(new Float32Array(3 * (robot.prims.length + 1)), 3));
    skeleton = new Line(g, new LineBasicMaterial({ color: 0x6b7785 }));
    scene.add(skeleton);
  }

  // Obstacles: true (solid) and estimated (wireframe), each a group in the
  // obstacle frame holding its primitives at their fixed offsets.
  const obstacles = [];
  (G.obstacles || []).forEach((o, j) => {
    const tru = new Group(), est = new Group();
    for (const p of o.primitives || []) {
      const geom = geometryOf(p);
      const a = solid(geom, obstacleColor(G, j)), b = wire(geom, COLORS.est);
      for (const m of [a, b]) {
        if (Array.isArray(p.position)) m.position.set(num(p.position[0]), num(p.position[1]), num(p.position[2]));
        if (Array.isArray(p.quaternion)) {
          const q = p.quaternion.map((v) => num(v));
          m.quaternion.copy(new Quaternion(q[1], q[2], q[3], q[0]).normalize());
        }
      }
      tru.add(a);
      est.add(b);
    }
    scene.add(tru, est);
    obstacles.push({ tru, est, pose: poseColumns(cols, 'obs' + j), estPose: poseColumns(cols, 'obs' + j + '_est') });
  });
  statusEl.dataset.shapes = drawn.join(',');

  // Paths: the robot's (planar) or the hand's (arm: the last primitive), the
  // obstacles' true and estimated; faint for the whole run, solid up to now.
  const paths = [];
  const addPath = (xs, ys, zs, color) => {
    if (!xs || !ys) return;
    scene.add(pathLine(xs, ys, zs, color, 0.22));
    const now = pathLine(xs, ys, zs, color, 1);
    scene.add(now);
    paths.push(now);
  };
  if (isArm) {
    const h = rprims.length - 1;
    if (h >= 0) addPath(cols['prim' + h + '_x'], cols['prim' + h + '_y'], cols['prim' + h + '_z'], COLORS.robot);
  } else {
    addPath(cols.robot_x, cols.robot_y, cols.robot_z, COLORS.robot);
  }
  obstacles.forEach((o, j) => {
    addPath(cols['obs' + j + '_x'], cols['obs' + j + '_y'], cols['obs' + j + '_z'], obstacleColor(G, j));
    addPath(cols['obs' + j + '_est_x'], cols['obs' + j + '_est_y'], cols['obs' + j + '_est_z'], COLORS.est);
  });

  // Goal.
  if (Array.isArray(G.goal) && G.goal.every(Number.isFinite)) {
    const g = solid(new SphereGeometry(0.04 * Math.max(1, planarHeight / 0.2), 16, 10), COLORS.goal);
    g.position.set(G.goal[0], G.goal[1], G.goal[2]);
    scene.add(g);
  }

  // The extent the camera and the floor grid cover: the robot over the run,
  // and the obstacles where they come near it (an obstacle that passes and
  // leaves would otherwise shrink the scene to a dot).
  const box = new Box3();
  const grow = (xs, ys, zs, pad, near) => {
    if (!xs || !ys) return;
    for (let i = 0; i < n; ++i) {
      const x = xs[i], y = ys[i], z = zs ? zs[i] : 0;
      if (![x, y, z].every((v) => typeof v === 'number' && Number.isFinite(v))) continue;
      if (near && Math.hypot(x - near.center.x, y - near.center.y, z - near.center.z) > near.limit) continue;
      box.expandByPoint(new Vector3(x - pad, y - pad, z - pad));
      box.expandByPoint(new Vector3(x + pad, y + pad, z + pad));
    }
  };
  if (isArm) {
    rprims.forEach((p, i) => grow(cols['prim' + i + '_x'], cols['prim' + i + '_y'], cols['prim' + i + '_z'], num(p.radius, 0.05)));
    box.expandByPoint(new Vector3(0, 0, 0));
  } else {
    grow(cols.robot_x, cols.robot_y, cols.robot_z, planarHeight);
  }
  if (box.isEmpty()) box.set(new Vector3(-1, -1, -1), new Vector3(1, 1, 1));
  const obsPad = obstacles.map((o) => {
    const local = new Box3().setFromObject(o.tru);
    return local.isEmpty() ? 0.1 : local.getSize(new Vector3()).length() / 2;
  });
  const near = {
    center: box.getCenter(new Vector3()),
    limit: Math.max(box.getSize(new Vector3()).length(), 4 * Math.max(0, ...obsPad), isArm ? 1 : 2),
  };
  obstacles.forEach((o, j) => grow(cols['obs' + j + '_x'], cols['obs' + j + '_y'], cols['obs' + j + '_z'], obsPad[j], near));
  if (box.isEmpty()) box.set(new Vector3(-1, -1, -1), new Vector3(1, 1, 1));
  const sphere = box.getBoundingSphere(new Sphere());
  const radius = Math.max(sphere.radius, 0.1);

  // The floor: z = 0 under an arm, just below the prisms for a planar robot.
  const floorZ = isArm ? Math.min(0, box.min.z) : -planarHeight / 2 - 1e-3;
  const span = Math.max(box.max.x - box.min.x, box.max.y - box.min.y);
  const step = Math.pow(10, Math.floor(Math.log10(Math.max(span, 1e-3) / 4)));
  const gridSize = Math.ceil((span * 1.3) / step) * step;
  const grid = new GridHelper(gridSize, Math.round(gridSize / step), 0xb8c0ca, 0xdde2e8);
  grid.rotation.x = Math.PI / 2;
  const center = box.getCenter(new Vector3());
  grid.position.set(Math.round(center.x / step) * step, Math.round(center.y / step) * step, floorZ);
  scene.add(grid);
  const axes = new AxesHelper(Math.max(step, radius * 0.15));
  axes.position.set(0, 0, grid.position.z + 1e-3);
  scene.add(axes);

  const controls = new OrbitControls(camera, renderer.domElement);
  const viewDir = isArm ? new Vector3(1.5, -1.3, 0.9) : new Vector3(0.25, -1.3, 1.1);
  function resetView() {
    const dist = (radius / Math.sin((camera.fov * Math.PI) / 360)) * 0.9;
    controls.target.copy(sphere.center);
    camera.position.copy(sphere.center).add(viewDir.clone().normalize().multiplyScalar(dist));
    camera.near = Math.max(dist / 1000, 1e-3);
    camera.far = dist * 20;
    camera.updateProjectionMatrix();
    controls.update();
  }
  resetView();

  function resize() {
    const w = Math.max(container.clientWidth, 10), h = Math.max(container.clientHeight, 10);
    renderer.setSize(w, h, true);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }
  resize();

  let hit = null;
  let follow = false;
  const anchor = new Vector3(), lastAnchor = new Vector3();
  function robotAnchor(out) {  // the planar robot's origin, or the arm's hand
    if (robotXYZ) return out.copy(robot.group.position);
    const hand = robot.prims[robot.prims.length - 1];
    return hand ? out.copy(hand.obj.position) : out.set(0, 0, 0);
  }
  function setFrame(i) {
    robotAnchor(lastAnchor);
    if (robotXYZ) {
      robot.group.position.set(num(robotXYZ[0] && robotXYZ[0][i]), num(robotXYZ[1] && robotXYZ[1][i]), num(robotXYZ[2] && robotXYZ[2][i]));
    }
    for (const p of robot.prims) applyPose(p.obj, p.pose, i);
    if (skeleton) {
      const a = skeleton.geometry.attributes.position;
      a.setXYZ(0, 0, 0, 0);
      robot.prims.forEach((p, k) => a.setXYZ(k + 1, p.obj.position.x, p.obj.position.y, p.obj.position.z));
      a.needsUpdate = true;
      skeleton.geometry.computeBoundingSphere();
    }
    if (follow) {  // keep the camera's offset from the robot
      const d = robotAnchor(anchor).sub(lastAnchor);
      camera.position.add(d);
      controls.target.add(d);
      controls.update();
    }
    for (const o of obstacles) {
      applyPose(o.tru, o.pose, i);
      applyPose(o.est, o.estPose, i);
    }
    for (const p of paths) p.geometry.setDrawRange(0, i + 1);
    const md = cols.min_dist ? cols.min_dist[i] : null;
    const nowHit = typeof md === 'number' && md <= 0;
    if (nowHit !== hit) {
      hit = nowHit;
      for (const m of robotMat) m.color = new Color(hit ? COLORS.robotHit : COLORS.robot);
    }
  }
  function render() {
    renderer.render(scene, camera);
  }
  function setFollow(on) {
    follow = on;
    if (on) {  // centre the view on the robot, at the current distance
      const d = robotAnchor(anchor).clone().sub(controls.target);
      controls.target.add(d);
      camera.position.add(d);
      controls.update();
    }
  }
  return { renderer, controls, setFrame, render, resize, resetView, setFollow };
}

// ------------------------------------------------------------------ the h plot
function seriesColor(k) {
  const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22'];
  if (k < palette.length) return palette[k];
  return `hsl(${(k * 137.508) % 360}, 62%, 42%)`;
}

function buildPlot(D, canvas, legendEl, onSeek) {
  const cols = D.columns;
  const t = cols.t;
  const n = t.length;
  const names = Object.keys(cols);
  const pairs = names.filter((c) => c.startsWith('h_true_')).map((c) => c.slice(7));
  const ctrl = names.filter((c) => c.startsWith('h_ctrl_')).map((c) => c.slice(7));
  const series = [];
  const colorOf = new Map();
  pairs.forEach((p) => colorOf.set(p, seriesColor(colorOf.size)));
  ctrl.forEach((p) => { if (!colorOf.has(p)) colorOf.set(p, seriesColor(colorOf.size)); });
  const G = D.geometry;
  for (const p of pairs) series.push({ label: 'h_true ' + pairLabel(G, p), data: cols['h_true_' + p], color: colorOf.get(p), dashed: false, on: true });
  for (const p of ctrl) series.push({ label: 'h_ctrl ' + pairLabel(G, p), data: cols['h_ctrl_' + p], color: colorOf.get(p), dashed: true, on: true });

  const t0 = num(t[0]), t1 = Math.max(num(t[n - 1]), t0 + 1e-9);
  let ymin = 0, ymax = 0;
  for (const s of series) for (const v of s.data) if (typeof v === 'number' && Number.isFinite(v)) { ymin = Math.min(ymin, v); ymax = Math.max(ymax, v); }
  if (ymax - ymin < 1e-9) ymax = ymin + 1;
  // "near the minimum": up to twice the largest per-series minimum (at least 1),
  // for runs where h grows far above the interesting range.
  let maxOfMins = 0;
  for (const s of series) {
    let m = Infinity;
    for (const v of s.data) if (typeof v === 'number' && Number.isFinite(v)) m = Math.min(m, v);
    if (Number.isFinite(m)) maxOfMins = Math.max(maxOfMins, m);
  }
  const full = [ymin, ymax];
  const low = [ymin, Math.min(ymax, Math.max(2 * maxOfMins, ymin + 1))];
  function setRange([a, b]) {
    const pad = 0.05 * (b - a);
    ymin = a - pad; ymax = b + pad;
  }
  setRange(full);

  const items = [];
  legendEl.textContent = '';
  series.forEach((s) => {
    const item = document.createElement('span');
    item.className = 'item';
    item.title = 'click to show / hide';
    const line = document.createElement('span');
    line.className = 'line' + (s.dashed ? ' dashed' : '');
    line.style.borderTopColor = s.color;
    const val = document.createElement('span');
    val.className = 'val';
    item.append(line, document.createTextNode(s.label), val);
    item.addEventListener('click', () => { s.on = !s.on; item.classList.toggle('off', !s.on); drawBase(); drawCursor(current); });
    legendEl.appendChild(item);
    items.push(val);
  });
  if (series.length === 0) legendEl.textContent = 'no h columns in this run (controller none without obstacles?)';

  const ctx = canvas.getContext('2d');
  const base = document.createElement('canvas');
  const bctx = base.getContext('2d');
  let W = 0, H = 0, dpr = 1;
  const M = { l: 52, r: 12, t: 10, b: 24 };
  const X = (tt) => M.l + ((tt - t0) / (t1 - t0)) * (W - M.l - M.r);
  const Y = (v) => M.t + ((ymax - v) / (ymax - ymin)) * (H - M.t - M.b);
  let current = 0;

  function ticks(lo, hi, count) {
    const raw = (hi - lo) / count;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-12; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    return out;
  }
  function drawBase() {
    dpr = window.devicePixelRatio || 1;
    W = Math.max(canvas.clientWidth, 50); H = Math.max(canvas.clientHeight, 50);
    for (const c of [canvas, base]) { c.width = Math.round(W * dpr); c.height = Math.round(H * dpr); }
    const g = bctx;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = '#fff'; g.fillRect(0, 0, W, H);
    g.font = '11px system-ui, sans-serif';
    g.strokeStyle = '#e6e9ee'; g.fillStyle = '#5b6673'; g.lineWidth = 1;
    g.textAlign = 'right'; g.textBaseline = 'middle';
    for (const v of ticks(ymin, ymax, 5)) {
      g.beginPath(); g.moveTo(M.l, Y(v)); g.lineTo(W - M.r, Y(v)); g.stroke();
      g.fillText(String(+v.toPrecision(6)), M.l - 5, Y(v));
    }
    g.textAlign = 'center'; g.textBaseline = 'top';
    for (const v of ticks(t0, t1, 10)) {
      g.beginPath(); g.moveTo(X(v), M.t); g.lineTo(X(v), H - M.b); g.stroke();
      g.fillText(String(+v.toPrecision(6)), X(v), H - M.b + 4);
    }
    g.save(); g.translate(12, M.t + (H - M.t - M.b) / 2); g.rotate(-Math.PI / 2);
    g.textAlign = 'center'; g.textBaseline = 'middle'; g.fillText('h', 0, 0); g.restore();
    g.textAlign = 'right'; g.textBaseline = 'bottom'; g.fillText('t (s)', W - M.r, H - 2);
    // h = 0.
    g.strokeStyle = '#b3261e'; g.setLineDash([4, 3]);
    g.beginPath(); g.moveTo(M.l, Y(0)); g.lineTo(W - M.r, Y(0)); g.stroke();
    g.setLineDash([]);
    g.save();
    g.beginPath(); g.rect(M.l, M.t, W - M.l - M.r, H - M.t - M.b); g.clip();
    for (const s of series) {
      if (!s.on) continue;
      g.strokeStyle = s.color; g.lineWidth = 1.4; g.setLineDash(s.dashed ? [5, 3] : []);
      g.beginPath();
      let pen = false;
      for (let i = 0; i < n; ++i) {
        const v = s.data[i], tt = t[i];
        if (typeof v !== 'number' || !Number.isFinite(v) || typeof tt !== 'number') { pen = false; continue; }
        if (pen) g.lineTo(X(tt), Y(v)); else g.moveTo(X(tt), Y(v));
        pen = true;
      }
      g.stroke();
    }
    g.restore();
    g.setLineDash([]);
    g.strokeStyle = '#9aa3ad'; g.strokeRect(M.l + 0.5, M.t + 0.5, W - M.l - M.r - 1, H - M.t - M.b - 1);
  }
  function drawCursor(i) {
    current = i;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(base, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const x = X(num(t[i], t0));
    ctx.strokeStyle = '#1d232a'; ctx.lineWidth = 1.2;
    ctx.beginPath(); ctx.moveTo(x, M.t); ctx.lineTo(x, H - M.b); ctx.stroke();
    for (const s of series) {
      const v = s.data[i];
      if (!s.on || typeof v !== 'number' || !Number.isFinite(v)) continue;
      ctx.fillStyle = s.color;
      ctx.beginPath(); ctx.arc(x, Y(v), 2.6, 0, 2 * Math.PI); ctx.fill();
    }
    series.forEach((s, k) => { items[k].textContent = fmt(s.data[i]); });
  }
  canvas.addEventListener('pointerdown', (e) => {
    const seek = (ev) => {
      const r = canvas.getBoundingClientRect();
      const tt = t0 + ((ev.clientX - r.left - M.l) / (W - M.l - M.r)) * (t1 - t0);
      onSeek(Math.min(Math.max(tt, t0), t1));
    };
    seek(e);
    const move = (ev) => seek(ev);
    const up = () => { window.removeEventListener('pointermove', move); window.removeEventListener('pointerup', up); };
    window.addEventListener('pointermove', move);
    window.addEventListener('pointerup', up);
  });
  drawBase();
  function setLowRange(on) {
    setRange(on ? low : full);
    drawBase();
    drawCursor(current);
  }
  return { drawBase, drawCursor, setLowRange };
}

// ------------------------------------------------------------------ page
function summaryHtml(D) {
  const s = D.summary || {};
  const G = D.geometry || {};
  const parts = [];
  const esc = (x) => String(x).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
  parts.push(esc(s.controller || G.controller || '?') + (s.seed !== undefined ? ', seed ' + esc(s.seed) : ''));
  if (s.collided !== undefined) {
    parts.push(s.collided ? '<span class="bad">COLLIDED' + (s.first_collision_time != null ? ' at t = ' + fmt(s.first_collision_time) + ' s' : '') + '</span>'
      : '<span class="good">safe</span>');
  }
  if (s.min_distance !== undefined) parts.push('min distance ' + fmt(s.min_distance) + ' m');
  if (s.min_h_true !== undefined) parts.push('min h_true ' + fmt(s.min_h_true) + (s.min_h_true_time != null ? ' (t = ' + fmt(s.min_h_true_time) + ' s)' : ''));
  if (G.robot && G.robot.type !== 'arm' && s.goal_reached !== undefined) parts.push('goal ' + (s.goal_reached ? 'reached' : 'not reached'));
  if (s.max_abs_y !== undefined) parts.push('max |dy| ' + fmt(s.max_abs_y) + ' m');
  parts.push(D.frames + ' frames' + (D.ticks > D.frames ? ' of ' + D.ticks + ' ticks' : ''));
  let html = parts.join(' &middot; ');
  if (s.description) html = esc(s.description) + '<br>' + html;
  return html;
}

function main() {
  const D = loadData();
  const cols = D.columns;
  const t = cols.t;
  const n = t.length;
  const name = (D.geometry && D.geometry.scenario) || (D.summary && D.summary.scenario) || 'run';
  document.title = name + ' - tvcbf replay';
  $('title').textContent = name;
  $('summary').innerHTML = summaryHtml(D);
  statusEl.dataset.frames = String(n);

  const view = buildScene(D, $('view3d'));
  let frame = 0;
  let simTime = num(t[0]);
  let playing = false;
  let lastWall = null;
  let dirty = true;
  const slider = $('slider'), playBtn = $('play'), speedSel = $('speed'), timeEl = $('time'), infoEl = $('frameinfo');
  slider.max = String(n - 1);
  const tEnd = num(t[n - 1]);

  const plot = buildPlot(D, $('hplot'), $('legend'), (tt) => { seekTime(tt); });

  const statusNames = D.status_names || [];
  function frameAt(tt) {  // last frame with t <= tt
    let lo = 0, hi = n - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (num(t[mid], -Infinity) <= tt) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function showFrame(i) {
    frame = Math.min(Math.max(i, 0), n - 1);
    statusEl.dataset.frame = String(frame);
    view.setFrame(frame);
    plot.drawCursor(frame);
    slider.value = String(frame);
    timeEl.textContent = 't = ' + fmt(t[frame]) + ' / ' + fmt(tEnd) + ' s';
    const bits = ['frame ' + (frame + 1) + '/' + n];
    let hmin = Infinity, hname = '';
    for (const c of Object.keys(cols)) {
      if (!c.startsWith('h_true_')) continue;
      const v = cols[c][frame];
      if (typeof v === 'number' && v < hmin) { hmin = v; hname = c.slice(7); }
    }
    if (hname) bits.push('min h_true ' + fmt(hmin) + ' (' + pairLabel(D.geometry, hname) + ')');
    if (cols.min_dist) {
      const md = cols.min_dist[frame];
      bits.push(typeof md === 'number' && md <= 0 ? '<span class="bad">distance ' + fmt(md) + ' m: collision</span>' : 'min distance ' + fmt(md) + ' m');
    }
    if (cols.status && statusNames.length) {
      const st = statusNames[cols.status[frame]];
      if (st !== undefined) bits.push('controller ' + (st === 'ok' ? 'ok' : '<span class="bad">' + st + '</span>'));
    }
    infoEl.innerHTML = bits.join(' &middot; ');
    dirty = true;
  }
  function seekTime(tt) {
    simTime = tt;
    showFrame(frameAt(tt));
  }
  function setPlaying(p) {
    playing = p;
    playBtn.textContent = p ? 'Pause' : 'Play';
    lastWall = null;
    if (p && frame >= n - 1) seekTime(num(t[0]));
  }
  playBtn.addEventListener('click', () => setPlaying(!playing));
  slider.addEventListener('input', () => { const i = Number(slider.value); simTime = num(t[i]); showFrame(i); });
  $('reset-view').addEventListener('click', () => { view.resetView(); $('follow').checked = false; view.setFollow(false); dirty = true; });
  $('follow').addEventListener('change', () => { view.setFollow($('follow').checked); dirty = true; });
  $('hrange').addEventListener('change', () => { plot.setLowRange($('hrange').value === 'low'); });
  view.controls.addEventListener('change', () => { dirty = true; });
  window.addEventListener('keydown', (e) => {
    if (e.target && (e.target.tagName === 'SELECT' || e.target.tagName === 'INPUT' && e.target.type !== 'range')) return;
    if (e.code === 'Space') { e.preventDefault(); setPlaying(!playing); }
    else if (e.code === 'ArrowRight' || e.code === 'ArrowLeft') {
      e.preventDefault();
      setPlaying(false);
      const i = frame + (e.code === 'ArrowRight' ? 1 : -1);
      simTime = num(t[Math.min(Math.max(i, 0), n - 1)]);
      showFrame(i);
    }
  });
  window.addEventListener('resize', () => { view.resize(); plot.drawBase(); plot.drawCursor(frame); dirty = true; });

  function renderNow() {
    view.render();
    rendered += 1;
    statusEl.dataset.rendered = String(rendered);
  }
  function tick(now) {
    if (failed) return;
    if (playing) {
      if (lastWall !== null) {
        simTime += ((now - lastWall) / 1000) * Number(speedSel.value);
        if (simTime >= tEnd) {
          if ($('loop').checked) simTime = num(t[0]);
          else { simTime = tEnd; setPlaying(false); }
        }
        const i = frameAt(simTime);
        if (i !== frame) showFrame(i);
      }
      lastWall = now;
    }
    if (dirty) { renderNow(); dirty = false; }
    requestAnimationFrame(tick);
  }

  // Where the 3D view and the plot are on the page (CSS pixels), for screenshot checks.
  const rectOf = (el) => { const r = el.getBoundingClientRect(); return [r.left, r.top, r.width, r.height].map(Math.round).join(','); };
  statusEl.dataset.viewRect = rectOf($('view3d'));
  statusEl.dataset.plotRect = rectOf($('hplot'));

  showFrame(0);
  renderNow();
  dirty = false;
  const query = new URLSearchParams(location.search);
  if ([...speedSel.options].some((o) => o.value === query.get('speed'))) speedSel.value = query.get('speed');
  if (query.has('t') && !query.has('selftest')) seekTime(Number(query.get('t')) || 0);
  if (query.has('play')) setPlaying(true);
  if (query.has('selftest')) {
    // Every frame once, as the replay would show it.
    for (let i = 0; i < n; ++i) { showFrame(i); renderNow(); }
    // The view options once each.
    view.setFollow(true);
    for (let i = 0; i < n; i += Math.max(1, n >> 3)) { showFrame(i); renderNow(); }
    view.setFollow(false);
    view.resetView();
    plot.setLowRange(true);
    plot.setLowRange(false);
    // Then stay at the closest approach (summary min_h_true_time), or ?t=.
    const tShow = query.has('t') ? Number(query.get('t')) : num(D.summary && D.summary.min_h_true_time, num(t[n - 1]));
    seekTime(tShow);
    renderNow();
    const gl = view.renderer.getContext();
    const err = gl.getError();
    if (gl.isContextLost()) throw new Error('the WebGL context was lost');
    if (err !== gl.NO_ERROR) throw new Error('WebGL error 0x' + err.toString(16));
    dirty = false;
    setStatus('ok', 'ok: rendered ' + n + ' frames (' + rendered + ' renders), three.js ' + __THREE_VERSION__);
  } else {
    setStatus('ok', 'ok: ' + n + ' frames, three.js ' + __THREE_VERSION__);
  }
  requestAnimationFrame(tick);
}

try {
  main();
} catch (e) {
  fail(e && e.message ? e.message : String(e));
  if (typeof console !== 'undefined') console.error(e);
}
