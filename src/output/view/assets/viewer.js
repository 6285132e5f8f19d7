// The walkthrough viewer of `twopass view` (the project's own code; served
// from the binary, no network beyond its own server).
//
// It draws the baked solution (/scene.glb: one node per object, the
// outgoing diffuse radiance L = B / pi per vertex in `_RADIANCE`) with
// WebGL 2, Gouraud-interpolated, through exactly twopass's pinhole camera
// (src/camera.rs: vfov is the full vertical field of view, image right =
// cross(forward, up), pixel (0, 0) top-left), and encodes it as twopass's
// PNGs do (src/image.rs `to_srgb8`: 2^exposure, clamp to [0, 1], the sRGB
// curve, rounded to 8 bits), with /config's sky (uniform or CIE overcast)
// behind it per pixel centre, so a frame at the scene camera is the
// diffuse-only render of that view. When the camera has rested for
// REST_MS it asks /refine for the full two-pass image of the view and
// fades it in over the WebGL frame; any camera change hides it at once and
// aborts the request in flight.
//
// Page query: ?size=window (canvas = window), ?width=W&height=H (canvas
// size; default the scene camera's), ?bench=N (spin the camera for N
// frames at load and report the rate in state().bench).
//
// Test hook (used by tests/view_browser.rs and the benchmark):
//   window.twopassViewer = {
//     state(),          // {ready, error, viewId, drawnView, refining, refinedView, frames, bench, lastRefineMs, lastRenderMs}
//     camera(),         // the current camera as twopass camera JSON
//     frameDataURL(),   // the WebGL frame as a PNG data URL
//     refinedDataURL(), // the refined image shown (PNG data URL) or null
//     fps(),            // frames drawn in the last second
//     bench(n),         // Promise of {frames, ms, fps}: spin the camera for n frames
//     reset(),          // back to the scene camera
//   }
'use strict';

const REST_MS = 500;

// ---------------------------------------------------------------- vectors
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const len = (a) => Math.sqrt(dot(a, a));
const norm = (a) => scale(a, 1 / len(a));
// Rotation of v about unit axis k by angle t (Rodrigues).
function rotate(v, k, t) {
  const c = Math.cos(t), s = Math.sin(t);
  return add(add(scale(v, c), scale(cross(k, v), s)), scale(k, dot(k, v) * (1 - c)));
}

// ---------------------------------------------------------------- GL
const VERT = `#version 300 es
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aRad;
layout(location = 3) in vec4 aPlane;
layout(location = 4) in vec4 aUMap;
layout(location = 5) in vec4 aVMap;
uniform mat4 uModel;
uniform mat4 uViewProj;
out vec3 vRad;
flat out vec4 vPlane, vUMap, vVMap;
void main() {
  vRad = aRad;
  vPlane = aPlane; vUMap = aUMap; vVMap = aVMap;
  gl_Position = uViewProj * (uModel * vec4(aPos, 1.0));
}`;

// What both fragment shaders share: the sRGB curve (src/color.rs
// srgb_encode after src/image.rs's 2^exposure; the 8-bit conversion of the
// framebuffer rounds to nearest as to_srgb8's + 0.5 does) and the ray
// through the pixel centre (gl_FragCoord, origin bottom-left, is twopass's
// pixel (x, H - y) centre: View::direction's sx, sy; not normalised).
const COMMON = `#version 300 es
precision highp float;
uniform vec2 uSize;
uniform vec2 uHalf; // half extents of the image window at unit distance
uniform vec3 uEye, uForward, uRight, uUp;
uniform float uScale;
out vec4 outColor;
float srgb(float v) {
  v = clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}
vec3 ray() {
  float sx = (2.0 * gl_FragCoord.x / uSize.x - 1.0) * uHalf.x;
  float sy = (1.0 - 2.0 * (uSize.y - gl_FragCoord.y) / uSize.y) * uHalf.y;
  return uForward + uRight * sx + uUp * sy;
}
void encode(vec3 l) {
  l *= uScale;
  outColor = vec4(srgb(l.r), srgb(l.g), srgb(l.b), 1.0);
}
`;

const FRAG = COMMON + `
in vec3 vRad;
flat in vec4 vPlane, vUMap, vVMap;
uniform bool uTextured;
uniform vec3 uFactor;
uniform sampler2D uTex;
void main() {
  vec3 l = vRad;
  // Textured primitives carry the irradiance part H / pi: times kd
  // (baseColorFactor) and the texel, as Mesh::textured_radiosity, the
  // texel at the point of the plane the pixel centre's ray meets.
  if (uTextured) {
    vec3 d = ray();
    vec3 p = uEye + d * (-(dot(vPlane.xyz, uEye) + vPlane.w) / dot(vPlane.xyz, d));
    vec2 uv = vec2(dot(vUMap.xyz, p) + vUMap.w, dot(vVMap.xyz, p) + vVMap.w);
    l *= uFactor * texture(uTex, uv).rgb;
  }
  encode(l);
}`;

// The sky behind the mesh, one full-screen triangle: the radiance of the
// ray through each pixel centre as src/light.rs Sky::radiance (uniform, or
// CIE overcast L_z (1 + 2 cos theta) / 3 above the horizon), with the
// mesh's exposure and sRGB curve. No sun disc: the diffuse-only render has
// none.
const SKY_VERT = `#version 300 es
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}`;

const SKY_FRAG = COMMON + `
uniform vec3 uSkyUp;
uniform vec3 uSkyRadiance;
uniform bool uOvercast;
void main() {
  vec3 l = uSkyRadiance;
  if (uOvercast) {
    float c = dot(normalize(ray()), uSkyUp);
    l = c <= 0.0 ? vec3(0.0) : uSkyRadiance * ((1.0 + 2.0 * c) / 3.0);
  }
  encode(l);
}`;

// COMMON's camera uniforms of a program, and their values for `cam`
// (src/camera.rs Camera::view: right = cross(forward, up), up re-made).
function rayUniforms(gl, p) {
  const l = (n) => gl.getUniformLocation(p, n);
  return { size: l('uSize'), half: l('uHalf'), eye: l('uEye'), forward: l('uForward'), right: l('uRight'), up: l('uUp') };
}
function setRay(gl, u, cam) {
  const f = norm(sub(cam.target, cam.eye));
  const r = norm(cross(f, cam.up));
  const hh = Math.tan(cam.vfov_deg * Math.PI / 360);
  gl.uniform2f(u.size, cam.width, cam.height);
  gl.uniform2f(u.half, hh * cam.width / cam.height, hh);
  gl.uniform3fv(u.eye, cam.eye);
  gl.uniform3fv(u.forward, f);
  gl.uniform3fv(u.right, r);
  gl.uniform3fv(u.up, cross(r, f));
}

function compile(gl, type, src) {
  const s = gl.createShader(type);
  gl.shaderSource(s, src);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error('shader: ' + gl.getShaderInfoLog(s));
  return s;
}

function program(gl, vert, frag) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vert));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, frag));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error('program: ' + gl.getProgramInfoLog(p));
  return p;
}

// Uploads every primitive of every node of the default scene: a list of
// {vao, count, indexType, model, texture} and the world bounds.
async function upload(gl, g0) {
  const g = alignedGlb(g0);
  const draws = [], lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  const textures = new Map();
  const visit = async (ni, parent) => {
    const node = g.json.nodes[ni];
    const model = mul4(parent, localMatrix(node));
    if (node.mesh !== undefined) {
      for (const prim of g.json.meshes[node.mesh].primitives) {
        if ((prim.mode === undefined ? 4 : prim.mode) !== 4) continue; // triangles only
        const a = prim.attributes;
        const radiance = a._RADIANCE !== undefined ? a._RADIANCE : a.COLOR_0;
        if (a.POSITION === undefined || radiance === undefined) continue;
        const vao = gl.createVertexArray();
        gl.bindVertexArray(vao);
        const buffer = (loc, data, size, stride) => {
          gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
          gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
          gl.enableVertexAttribArray(loc);
          // COLOR_0 may be RGBA: read its first three components.
          gl.vertexAttribPointer(loc, size, gl.FLOAT, false, stride * 4, 0);
          return data;
        };
        const attr = (loc, acc, size) => buffer(loc, readAccessor(g, acc, true), size, COMPONENTS[g.json.accessors[acc].type]);
        const pos = readAccessor(g, a.POSITION, true);
        for (let i = 0; i < pos.length; i += 3) {
          const p = [0, 1, 2].map((r) => model[r] * pos[i] + model[4 + r] * pos[i + 1] + model[8 + r] * pos[i + 2] + model[12 + r]);
          for (let c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], p[c]); hi[c] = Math.max(hi[c], p[c]); }
        }
        // The COLOR_0 fallback carries the exposure already (uScale 1).
        const isColor = a._RADIANCE === undefined;
        const mat = prim.material !== undefined ? g.json.materials[prim.material] : {};
        const bct = mat.pbrMetallicRoughness && mat.pbrMetallicRoughness.baseColorTexture;
        let texture = null;
        const factor = (mat.pbrMetallicRoughness && mat.pbrMetallicRoughness.baseColorFactor) || [1, 1, 1, 1];
        const idx = prim.indices !== undefined ? readAccessor(g, prim.indices, false) : null;
        let count = g.json.accessors[a.POSITION].count, indexType = null, drawModel = model;
        if (bct && a.TEXCOORD_0 !== undefined) {
          // Separate triangles in world space with their planes and UV
          // maps (planarTriangles, glb.js), drawn unindexed.
          const rn = COMPONENTS[g.json.accessors[radiance].type], r4 = readAccessor(g, radiance, true);
          const rad = rn === 3 ? r4 : r4.filter((_, i) => i % rn < 3);
          const tri = planarTriangles(pos, rad, readAccessor(g, a.TEXCOORD_0, true), idx, model);
          buffer(0, tri.pos, 3, 3);
          buffer(1, tri.rad, 3, 3);
          buffer(3, tri.plane, 4, 4);
          buffer(4, tri.uMap, 4, 4);
          buffer(5, tri.vMap, 4, 4);
          count = tri.count;
          drawModel = IDENTITY;
          if (!textures.has(bct.index)) textures.set(bct.index, await loadTexture(gl, g, bct.index));
          texture = textures.get(bct.index);
        } else {
          buffer(0, pos, 3, 3);
          attr(1, radiance, 3);
          if (idx) {
            gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
            gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
            count = idx.length;
            indexType = { 1: gl.UNSIGNED_BYTE, 2: gl.UNSIGNED_SHORT, 4: gl.UNSIGNED_INT }[idx.BYTES_PER_ELEMENT];
          }
        }
        gl.bindVertexArray(null);
        draws.push({ vao, count, indexType, model: new Float32Array(drawModel), texture, factor: factor.slice(0, 3), isColor });
      }
    }
    for (const c of node.children || []) await visit(c, model);
  };
  const scene = g.json.scenes ? g.json.scenes[g.json.scene || 0] : { nodes: g.json.nodes.map((_, i) => i) };
  for (const ni of scene.nodes) await visit(ni, IDENTITY);
  return { draws, lo, hi };
}

// twopass's pinhole camera as a column-major view-projection matrix:
// view coordinates (x right = cross(forward, up), y up, z forward) divided
// by the half extents of the image window at unit distance, so clip x and y
// are exactly View::direction's sx and sy; depth maps near..far to -1..1.
function viewProjection(cam, near, far) {
  const f = norm(sub(cam.target, cam.eye));
  const r = norm(cross(f, cam.up));
  const u = cross(r, f);
  const hh = Math.tan(cam.vfov_deg * Math.PI / 360);
  const hw = hh * cam.width / cam.height;
  const a = (far + near) / (far - near), b = -2 * far * near / (far - near);
  const e = cam.eye;
  const rows = [
    [r[0] / hw, r[1] / hw, r[2] / hw, -dot(r, e) / hw],
    [u[0] / hh, u[1] / hh, u[2] / hh, -dot(u, e) / hh],
    [a * f[0], a * f[1], a * f[2], -a * dot(f, e) + b],
    [f[0], f[1], f[2], -dot(f, e)],
  ];
  const m = new Float32Array(16);
  for (let c = 0; c < 4; c++) for (let rr = 0; rr < 4; rr++) m[c * 4 + rr] = rows[rr][c];
  return m;
}

// ---------------------------------------------------------------- viewer
const WALK = { KeyW: [1, 0, 0], ArrowUp: [1, 0, 0], KeyS: [-1, 0, 0], ArrowDown: [-1, 0, 0],
  KeyA: [0, -1, 0], ArrowLeft: [0, -1, 0], KeyD: [0, 1, 0], ArrowRight: [0, 1, 0], KeyQ: [0, 0, -1], KeyE: [0, 0, 1] };

// The GL state of one loaded scene: the program, its uniforms, the draws.
class Renderer {
  constructor(gl, scene, exposure, sky) {
    this.gl = gl;
    this.scene = scene;
    this.prog = program(gl, VERT, FRAG);
    const loc = (n) => gl.getUniformLocation(this.prog, n);
    this.u = { model: loc('uModel'), viewProj: loc('uViewProj'), scale: loc('uScale'), textured: loc('uTextured'), tex: loc('uTex'), factor: loc('uFactor'),
      ray: rayUniforms(gl, this.prog) };
    this.exposureScale = Math.pow(2, exposure || 0);
    // The sky (the server's /config `sky`, null without one: then the
    // clear colour, black, is the render's sky).
    this.sky = sky || null;
    if (this.sky) {
      this.skyProg = program(gl, SKY_VERT, SKY_FRAG);
      const sl = (n) => gl.getUniformLocation(this.skyProg, n);
      this.su = { ray: rayUniforms(gl, this.skyProg), skyUp: sl('uSkyUp'), radiance: sl('uSkyRadiance'), overcast: sl('uOvercast'), scale: sl('uScale') };
      this.skyVao = gl.createVertexArray();
    }
    this.diag = len(sub(scene.hi, scene.lo)) || 1;
    this.centre = scale(add(scene.lo, scene.hi), 0.5);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.CULL_FACE);
    gl.cullFace(gl.BACK);
    gl.frontFace(gl.CCW);
  }

  draw(cam) {
    const { gl, u } = this;
    // Depth range from the bounds: everything lies within far.
    const far = len(sub(cam.eye, this.centre)) + this.diag;
    const near = Math.max(far * 1e-5, 1e-6);
    gl.viewport(0, 0, cam.width, cam.height);
    gl.clearColor(0, 0, 0, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (this.sky) this.drawSky(cam);
    gl.useProgram(this.prog);
    gl.uniformMatrix4fv(u.viewProj, false, viewProjection(cam, near, far));
    setRay(gl, u.ray, cam);
    gl.uniform1i(u.tex, 0);
    this.drawMesh(false);
    // Where the nearest surface is the back of a one-sided one, the render
    // shows black (Primary's BACK item), not what lies behind it nor the
    // sky: the back faces drawn black, pushed back by a polygon offset so
    // the front of a two-sided surface's other side, at the same place,
    // wins. After the front faces, so the depth test rejects most of it.
    // Only under a sky: SwiftShader still pays the rejected fragments (the
    // Cornell box: 34 -> 28 fps at 640 x 480), and without a sky what
    // shows instead is black where nothing lies behind.
    if (this.sky) {
      gl.cullFace(gl.FRONT);
      gl.enable(gl.POLYGON_OFFSET_FILL);
      gl.polygonOffset(1, 1);
      this.drawMesh(true);
      gl.disable(gl.POLYGON_OFFSET_FILL);
      gl.cullFace(gl.BACK);
    }
    gl.bindVertexArray(null);
  }

  // Every primitive; `black`: radiance scaled by 0 (the back-face pass).
  drawMesh(black) {
    const { gl, u } = this;
    for (const d of this.scene.draws) {
      gl.uniformMatrix4fv(u.model, false, d.model);
      gl.uniform1f(u.scale, black ? 0 : d.isColor ? 1 : this.exposureScale);
      gl.uniform1i(u.textured, d.texture && !black ? 1 : 0);
      gl.uniform3fv(u.factor, d.factor);
      if (d.texture) { gl.activeTexture(gl.TEXTURE0); gl.bindTexture(gl.TEXTURE_2D, d.texture); }
      gl.bindVertexArray(d.vao);
      if (d.indexType) gl.drawElements(gl.TRIANGLES, d.count, d.indexType, 0);
      else gl.drawArrays(gl.TRIANGLES, 0, d.count);
    }
  }

  // The sky pass: every pixel, no depth; the mesh then covers it.
  drawSky(cam) {
    const { gl, su, sky } = this;
    gl.useProgram(this.skyProg);
    setRay(gl, su.ray, cam);
    gl.uniform3fv(su.skyUp, sky.up);
    gl.uniform3fv(su.radiance, sky.radiance);
    gl.uniform1i(su.overcast, sky.model === 'cie_overcast' ? 1 : 0);
    gl.uniform1f(su.scale, this.exposureScale);
    gl.disable(gl.DEPTH_TEST);
    gl.depthMask(false);
    gl.bindVertexArray(this.skyVao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.depthMask(true);
    gl.enable(gl.DEPTH_TEST);
  }
}

// The page: camera, navigation, the frame loop and the refinements.
class Viewer {
  constructor(canvas, refinedImg, status, renderer, home) {
    Object.assign(this, { canvas, refinedImg, status, renderer, home });
    this.cam = JSON.parse(JSON.stringify(home));
    this.upWorld = norm(home.up);
    this.st = { ready: false, error: null, viewId: 0, drawnView: null, refining: false, refinedView: null, frames: 0, bench: null, lastRefineMs: null, lastRenderMs: null };
    this.fpsNow = 0; this.fpsCount = 0; this.fpsT0 = performance.now();
    this.dirty = true; this.restTimer = null; this.inflight = null; this.movedAt = performance.now();
    this.statusExtra = ''; this.refinedURL = null; this.benchRun = null; this.keys = new Set();
    this.last = performance.now();
  }

  draw() {
    this.renderer.draw(this.cam);
    this.st.frames++;
    this.st.drawnView = this.st.viewId;
    this.fpsCount++;
  }

  // Every camera change: a new view id, the refined image hidden at once,
  // the request in flight aborted, the rest timer restarted.
  changed() {
    const st = this.st;
    st.viewId++;
    this.dirty = true;
    this.movedAt = performance.now();
    this.refinedImg.classList.remove('shown');
    st.refinedView = null;
    this.statusExtra = '';
    if (this.inflight) { this.inflight.abort(); this.inflight = null; st.refining = false; }
    if (this.restTimer) clearTimeout(this.restTimer);
    this.restTimer = setTimeout(() => { this.restTimer = null; this.refine(); }, REST_MS);
  }

  async refine() {
    const st = this.st, id = st.viewId, c = this.cam;
    const q = `eye=${c.eye.join(',')}&target=${c.target.join(',')}&up=${c.up.join(',')}` +
      `&vfov=${c.vfov_deg}&width=${c.width}&height=${c.height}&view=${id}`;
    const ctl = new AbortController();
    this.inflight = ctl;
    st.refining = true;
    this.statusExtra = 'refining...';
    try {
      const r = await fetch('/refine?' + q, { signal: ctl.signal, cache: 'no-store' });
      const echoed = r.headers.get('X-View-Id');
      if (id !== st.viewId || (echoed !== null && echoed !== String(id))) return; // stale
      if (r.status === 409 || r.status === 204) return; // superseded server-side
      if (!r.ok) { this.statusExtra = `refine failed: ${r.status} ${(await r.text()).trim()}`; return; }
      const url = URL.createObjectURL(await r.blob());
      this.refinedImg.src = url;
      await this.refinedImg.decode();
      if (id !== st.viewId) { URL.revokeObjectURL(url); return; }
      if (this.refinedURL) URL.revokeObjectURL(this.refinedURL);
      this.refinedURL = url;
      this.refinedImg.classList.add('shown');
      st.refinedView = id;
      st.lastRefineMs = Math.round(performance.now() - this.movedAt);
      st.lastRenderMs = parseFloat(r.headers.get('X-Render-Ms'));
      this.statusExtra = `refined in ${st.lastRefineMs} ms after the last move (render ${Math.round(st.lastRenderMs)} ms)`;
    } catch (e) {
      if (e.name !== 'AbortError' && id === st.viewId) this.statusExtra = 'refine failed: ' + e.message;
    } finally {
      if (this.inflight === ctl) { this.inflight = null; st.refining = false; }
    }
  }

  orbit(dx, dy) {
    const cam = this.cam;
    let off = rotate(sub(cam.eye, cam.target), this.upWorld, -dx * 0.005);
    const right = norm(cross(scale(off, -1), this.upWorld));
    const turned = rotate(off, right, -dy * 0.005);
    // Stay off the poles, where up would be parallel to the view.
    if (Math.abs(dot(norm(turned), this.upWorld)) < 0.995) off = turned;
    cam.eye = add(cam.target, off);
    this.changed();
  }

  pan(dx, dy) {
    const cam = this.cam;
    const f = norm(sub(cam.target, cam.eye));
    const r = norm(cross(f, cam.up)), u = cross(r, f);
    const k = len(sub(cam.eye, cam.target)) * 2 * Math.tan(cam.vfov_deg * Math.PI / 360) / cam.height;
    this.move(add(scale(r, -dx * k), scale(u, dy * k)));
  }

  dolly(amount) {
    const cam = this.cam, off = sub(cam.eye, cam.target), s = Math.exp(amount);
    if (len(off) * s < this.renderer.diag * 1e-3) return;
    cam.eye = add(cam.target, scale(off, s));
    this.changed();
  }

  walk(fwd, side, vert) {
    const f = norm(sub(this.cam.target, this.cam.eye));
    const r = norm(cross(f, this.upWorld));
    this.move(add(add(scale(f, fwd), scale(r, side)), scale(this.upWorld, vert)));
  }

  move(d) {
    this.cam.eye = add(this.cam.eye, d);
    this.cam.target = add(this.cam.target, d);
    this.changed();
  }

  reset() { this.cam = JSON.parse(JSON.stringify(this.home)); this.changed(); }

  attachInput() {
    const canvas = this.canvas;
    let drag = null;
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
    canvas.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY, button: e.button };
      canvas.setPointerCapture(e.pointerId);
      canvas.focus();
    });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (dx === 0 && dy === 0) return;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.button === 2 || e.shiftKey) this.pan(dx, dy); else this.orbit(dx, dy);
    });
    const up = () => { drag = null; };
    canvas.addEventListener('pointerup', up);
    canvas.addEventListener('pointercancel', up);
    canvas.addEventListener('wheel', (e) => { e.preventDefault(); this.dolly(e.deltaY * 0.001); }, { passive: false });
    window.addEventListener('keydown', (e) => {
      if (e.code === 'KeyR') { this.reset(); return; }
      if (WALK[e.code]) { this.keys.add(e.code); e.preventDefault(); }
    });
    window.addEventListener('keyup', (e) => this.keys.delete(e.code));
    window.addEventListener('blur', () => this.keys.clear());
  }

  bench(n) {
    return new Promise((resolve) => { this.benchRun = { n, i: 0, t0: null, resolve, pixel: new Uint8Array(4) }; });
  }

  // One animation frame: held keys walk, a bench run spins, a changed
  // camera redraws; the fps count and the status line.
  frame(now) {
    const dt = Math.min(0.1, (now - this.last) / 1000);
    this.last = now;
    if (this.keys.size) {
      const v = [0, 0, 0];
      for (const k of this.keys) for (let c = 0; c < 3; c++) v[c] += WALK[k][c];
      const s = this.renderer.diag * 0.25 * dt;
      this.walk(v[0] * s, v[1] * s, v[2] * s);
    }
    const b = this.benchRun;
    if (b) {
      // One full turn about the target over the run; each frame is read
      // back (one pixel) so the rate counts finished frames.
      if (b.t0 === null) b.t0 = now;
      const cam = this.cam;
      cam.eye = add(cam.target, rotate(sub(cam.eye, cam.target), this.upWorld, 2 * Math.PI / b.n));
      this.changed();
      this.draw();
      const gl = this.renderer.gl;
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, b.pixel);
      this.dirty = false;
      if (++b.i === b.n) {
        const ms = performance.now() - b.t0;
        this.st.bench = { frames: b.n, ms, fps: b.n * 1000 / ms };
        b.resolve(this.st.bench);
        this.benchRun = null;
      }
    } else if (this.dirty) {
      this.draw();
      this.dirty = false;
    }
    if (now - this.fpsT0 >= 1000) {
      this.fpsNow = Math.round(this.fpsCount * 1000 / (now - this.fpsT0));
      this.fpsCount = 0; this.fpsT0 = now;
    }
    const c = this.cam;
    this.status.textContent = `${c.width}x${c.height} · ${this.fpsNow} fps` + (this.statusExtra ? ' · ' + this.statusExtra : '');
    requestAnimationFrame((t) => this.frame(t));
  }

  // The test hook (see the top of this file).
  hook() {
    const img = this.refinedImg;
    return {
      state: () => Object.assign({}, this.st),
      camera: () => JSON.parse(JSON.stringify(this.cam)),
      frameDataURL: () => { this.draw(); return this.canvas.toDataURL('image/png'); },
      refinedDataURL: () => {
        if (this.st.refinedView === null) return null;
        const c = document.createElement('canvas');
        c.width = img.naturalWidth; c.height = img.naturalHeight;
        c.getContext('2d').drawImage(img, 0, 0);
        return c.toDataURL('image/png');
      },
      fps: () => this.fpsNow,
      bench: (n) => this.bench(n),
      reset: () => this.reset(),
    };
  }
}

// The canvas size: the scene camera's, the window's (?size=window) or
// ?width=&height=, within the server's limit.
function canvasSize(params, start, maxSide) {
  let width = start.width, height = start.height;
  if (params.get('size') === 'window') { width = window.innerWidth; height = window.innerHeight; }
  if (params.has('width')) width = parseInt(params.get('width'), 10);
  if (params.has('height')) height = parseInt(params.get('height'), 10);
  const clampSide = (v) => Math.max(1, Math.min(maxSide, v | 0));
  return [clampSide(width), clampSide(height)];
}

async function main() {
  const status = document.getElementById('status');
  const canvas = document.getElementById('view');
  const refinedImg = document.getElementById('refined');
  const params = new URLSearchParams(location.search);
  // Until the scene is up, the hook reports loading or the error.
  const early = { ready: false, error: null };
  window.twopassViewer = { state: () => Object.assign({}, early) };
  try {
    const [start, config, glbBuf] = await Promise.all([
      fetch('/camera').then((r) => r.json()),
      fetch('/config').then((r) => r.json()),
      fetch('/scene.glb').then((r) => { if (!r.ok) throw new Error('/scene.glb: ' + r.status); return r.arrayBuffer(); }),
    ]);
    const [width, height] = canvasSize(params, start, config.max_side);
    canvas.width = width; canvas.height = height;
    for (const el of [canvas, refinedImg]) { el.style.width = width + 'px'; el.style.height = height + 'px'; }
    // No antialiasing: one sample at each pixel centre, as the diffuse-only
    // render. The drawing buffer is not preserved (that costs a copy a
    // frame): frameDataURL() draws and reads in the same task.
    const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: false, alpha: false, depth: true });
    if (!gl) throw new Error('WebGL 2 is not available');
    const renderer = new Renderer(gl, await upload(gl, parseGlb(glbBuf)), config.exposure, config.sky);
    const viewer = new Viewer(canvas, refinedImg, status, renderer, Object.assign({}, start, { width, height }));
    window.twopassViewer = viewer.hook();
    viewer.attachInput();
    viewer.changed();
    viewer.st.ready = true;
    requestAnimationFrame((t) => viewer.frame(t));
    if (params.has('bench')) viewer.bench(Math.max(1, parseInt(params.get('bench'), 10) || 120));
  } catch (e) {
    early.error = String(e && e.message || e);
    status.textContent = 'error: ' + early.error;
  }
}

main();
