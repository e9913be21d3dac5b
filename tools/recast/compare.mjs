// Recast/Detour (recast-navigation-js, wasm) on a scene of `./dev bench`, for its
// side-by-side table: `node compare.mjs REQUEST.json` prints one JSON line. One scene a
// run: a build that runs out of wasm memory leaves nothing broken for the next.
//
// REQUEST.json (written by navcell/bench.py):
//   {"config": Recast's settings (the generator's names and units),
//    "frames", "stride", "turn_frames",
//    "scene": {"name", "obj" (a Y-up OBJ file), "starts": [[x, y, z], ...] (Y up),
//              "seeds": [...]}}
// The line: {"name", "build_ms", "navmesh_bytes", "polys", "move_us": {"p50", "p999"},
// "height_us": {"p50", "p999"}, "frames", "starts_found", "reachable_area"} or
// {"name", "error"}.

import { readFileSync } from 'node:fs';
import { exportNavMesh, init, NavMeshQuery } from '@recast-navigation/core';
import { generateSoloNavMesh } from '@recast-navigation/generators';

const EXTERNAL_LINK = 0x8000;   // dtPoly.neis: a neighbour in another tile (none in a solo mesh)
const START_SEARCH = { x: 1, y: 2, z: 1 };   // half extents around a start for its polygon
const BLOCKED_SHARE = 0.5;      // a move shorter than this share of the stride was blocked

// OBJ vertices and faces, each face a fan of triangles (as RecastDemo's loader does)
function readObj(path) {
  const positions = [];
  const indices = [];
  for (const line of readFileSync(path, 'utf8').split('\n')) {
    const parts = line.trim().split(/\s+/);
    if (parts[0] === 'v') {
      positions.push(Number(parts[1]), Number(parts[2]), Number(parts[3]));
    } else if (parts[0] === 'f') {
      const corners = parts.slice(1).map((p) => parseInt(p.split('/')[0], 10) - 1);
      for (let i = 1; i + 1 < corners.length; i++) {
        indices.push(corners[0], corners[i], corners[i + 1]);
      }
    }
  }
  return { positions, indices };
}

// a small seeded generator (mulberry32): the same tour on every run
function random(seed) {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function percentile(sorted, share) {
  return sorted[Math.min(sorted.length - 1, Math.floor(share * sorted.length))];
}

// a frame-by-frame walk like navcell's: straight on, turning at random when blocked or every
// turn_frames; the per-call times of moveAlongSurface and of getPolyHeight (in ms)
function tour(query, ref, position, seed, request, times) {
  const next = random(seed);
  let heading = 0;
  for (let frame = 0; frame < request.frames; frame++) {
    if (frame % request.turn_frames === 0) heading = 2 * Math.PI * next();
    const target = {
      x: position.x + request.stride * Math.cos(heading),
      y: position.y,
      z: position.z + request.stride * Math.sin(heading),
    };
    const started = performance.now();
    const moved = query.moveAlongSurface(ref, position, target);
    const between = performance.now();
    const end = moved.visited.length ? moved.visited[moved.visited.length - 1] : ref;
    const height = query.getPolyHeight(end, moved.resultPosition);
    times.move.push(between - started);
    times.height.push(performance.now() - between);
    const step = Math.hypot(moved.resultPosition.x - position.x,
      moved.resultPosition.z - position.z);
    ref = end;
    position = { ...moved.resultPosition, y: height.success ? height.height : position.y };
    if (step < BLOCKED_SHARE * request.stride) heading = 2 * Math.PI * next();
  }
}

// the plan area (x, z) of the polygons connected to the start polygon
function reachableArea(navMesh, startRef) {
  const tile = navMesh.getTile(navMesh.decodePolyId(startRef).tileIndex);
  const first = navMesh.decodePolyId(startRef).tilePolygonIndex;
  const seen = new Set([first]);
  const waiting = [first];
  let area = 0;
  while (waiting.length) {
    const poly = tile.polys(waiting.pop());
    const n = poly.vertCount();
    let twice = 0;
    for (let i = 0; i < n; i++) {
      const a = poly.verts(i) * 3;
      const b = poly.verts((i + 1) % n) * 3;
      twice += tile.verts(a) * tile.verts(b + 2) - tile.verts(b) * tile.verts(a + 2);
      const neighbour = poly.neis(i);
      if (neighbour && !(neighbour & EXTERNAL_LINK) && !seen.has(neighbour - 1)) {
        seen.add(neighbour - 1);
        waiting.push(neighbour - 1);
      }
    }
    area += Math.abs(twice) / 2;
  }
  return area;
}

// how many voxel columns the scene's plan covers: what a solo navmesh's memory grows with
function gridSize(scene, request) {
  const { positions } = readObj(scene.obj);
  const extent = [0, 2].map((axis) => {
    let lo = Infinity;
    let hi = -Infinity;
    for (let i = axis; i < positions.length; i += 3) {
      lo = Math.min(lo, positions[i]);
      hi = Math.max(hi, positions[i]);
    }
    return Math.ceil((hi - lo) / request.config.cs);
  });
  return `a grid of ${extent[0]} x ${extent[1]} voxel columns`;
}

function failed(scene, request, what) {
  return { name: scene.name, error: `Recast: ${what} (${gridSize(scene, request)})` };
}

function compare(scene, request) {
  const { positions, indices } = readObj(scene.obj);
  const started = performance.now();
  const built = generateSoloNavMesh(positions, indices, request.config);
  const buildMs = performance.now() - started;
  if (!built.success) return failed(scene, request, built.error);
  const navMesh = built.navMesh;
  const query = new NavMeshQuery(navMesh);
  const times = { move: [], height: [] };
  let reachable = null;
  let found = 0;
  scene.starts.forEach(([x, y, z], i) => {
    const start = query.findNearestPoly({ x, y, z }, { halfExtents: START_SEARCH });
    if (!start.success || !start.nearestRef) return;
    if (i === 0) reachable = reachableArea(navMesh, start.nearestRef);
    found += 1;
    tour(query, start.nearestRef, start.nearestPoint, scene.seeds[i], request, times);
  });
  const result = {
    name: scene.name,
    build_ms: buildMs,
    navmesh_bytes: exportNavMesh(navMesh).length,
    polys: navMesh.getTile(0).header().polyCount(),
    frames: times.move.length,
    starts_found: found,
    reachable_area: reachable,
  };
  for (const kind of ['move', 'height']) {
    const sorted = Float64Array.from(times[kind]).sort();
    result[`${kind}_us`] = sorted.length
      ? { p50: 1000 * percentile(sorted, 0.5), p999: 1000 * percentile(sorted, 0.999) }
      : null;
  }
  query.destroy();
  navMesh.destroy();
  return result;
}

const request = JSON.parse(readFileSync(process.argv[2], 'utf8'));
await init();
// the first build pays for compiling the wasm code: not the scene's
generateSoloNavMesh([0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 1], [0, 2, 1, 0, 3, 2],
  request.config).navMesh?.destroy();
let answer;
try {
  answer = compare(request.scene, request);
} catch (error) {
  answer = failed(request.scene, request, error?.message ?? error);
}
console.log(JSON.stringify(answer));
