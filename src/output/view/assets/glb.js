// The GLB reader of the walkthrough viewer (`twopass view`; loaded before
// viewer.js, which uses these as globals): the container, accessors, node
// transforms and embedded textures of glTF 2.0, as much as the baked scene
// uses, and the textured primitives' triangles with their UV maps.
'use strict';

const COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 };
const TYPED = { 5120: Int8Array, 5121: Uint8Array, 5122: Int16Array, 5123: Uint16Array, 5125: Uint32Array, 5126: Float32Array };
const NORMALIZE = { 5120: 127, 5121: 255, 5122: 32767, 5123: 65535 };

// Splits a GLB into its JSON and BIN chunks (glTF 2.0, section 4.4).
function parseGlb(buf) {
  const dv = new DataView(buf);
  if (buf.byteLength < 20 || dv.getUint32(0, true) !== 0x46546c67) throw new Error('scene.glb: not a GLB file');
  if (dv.getUint32(4, true) !== 2) throw new Error('scene.glb: not glTF 2.0');
  let json = null, bin = null;
  for (let off = 12; off + 8 <= buf.byteLength;) {
    const length = dv.getUint32(off, true), type = dv.getUint32(off + 4, true);
    if (off + 8 + length > buf.byteLength) throw new Error('scene.glb: a chunk runs past the end');
    const body = new Uint8Array(buf, off + 8, length);
    if (type === 0x4e4f534a) json = JSON.parse(new TextDecoder().decode(body));
    else if (type === 0x004e4942) bin = body;
    off += 8 + length;
  }
  if (!json) throw new Error('scene.glb: no JSON chunk');
  return { json, bin };
}

// An accessor's elements as a tightly packed typed array (floats for
// attributes, normalised integers scaled to [0, 1]); byteStride honoured.
function readAccessor(g, index, asFloat) {
  const acc = g.json.accessors[index];
  const n = COMPONENTS[acc.type], T = TYPED[acc.componentType];
  const out = asFloat ? new Float32Array(acc.count * n) : new T(acc.count * n);
  if (acc.bufferView === undefined) return out; // all zeros, per the spec
  const bv = g.json.bufferViews[acc.bufferView];
  if ((bv.buffer || 0) !== 0 || !g.bin) throw new Error('scene.glb: only the BIN chunk buffer is supported');
  const base = g.bin.byteOffset + (bv.byteOffset || 0) + (acc.byteOffset || 0);
  const stride = bv.byteStride || n * T.BYTES_PER_ELEMENT;
  const k = asFloat && acc.normalized ? 1 / NORMALIZE[acc.componentType] : 1;
  if (stride === n * T.BYTES_PER_ELEMENT && (T === Float32Array || !asFloat) && k === 1) {
    // Tightly packed (what twopass writes): one copy.
    out.set(new T(g.bin.buffer, base, acc.count * n));
    return out;
  }
  for (let i = 0; i < acc.count; i++) {
    const src = new T(g.bin.buffer, base + i * stride, n);
    for (let c = 0; c < n; c++) out[i * n + c] = asFloat ? src[c] * k : src[c];
  }
  return out;
}

// Unaligned data (a stride not a multiple of the type) would make the typed
// view above throw; copy the chunk so every view starts aligned.
function alignedGlb(g) {
  const copy = new Uint8Array(g.bin.byteLength);
  copy.set(g.bin);
  return { json: g.json, bin: copy };
}

// A node's local matrix (column-major), from `matrix` or T * R * S.
function localMatrix(node) {
  if (node.matrix) return node.matrix.slice();
  const [x, y, z, w] = node.rotation || [0, 0, 0, 1];
  const [sx, sy, sz] = node.scale || [1, 1, 1];
  const [tx, ty, tz] = node.translation || [0, 0, 0];
  return [
    (1 - 2 * (y * y + z * z)) * sx, 2 * (x * y + z * w) * sx, 2 * (x * z - y * w) * sx, 0,
    2 * (x * y - z * w) * sy, (1 - 2 * (x * x + z * z)) * sy, 2 * (y * z + x * w) * sy, 0,
    2 * (x * z + y * w) * sz, 2 * (y * z - x * w) * sz, (1 - 2 * (x * x + y * y)) * sz, 0,
    tx, ty, tz, 1,
  ];
}

function mul4(a, b) { // column-major a * b
  const o = new Array(16).fill(0);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) for (let k = 0; k < 4; k++) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return o;
}
const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];


// A textured primitive as separate triangles, each carrying (the same at
// its three corners) its world plane and the affine map from a world
// point on it to UV: (n, -n.p0), (a_u, c_u), (a_v, c_v) with
// uv = (a_u.p + c_u, a_v.p + c_v). The page intersects the ray through
// each pixel centre with the plane and looks the texel up at that exact
// point, as the diffuse-only render does (Primary::diffuse_sample), rather
// than at the rasteriser's interpolated UV: that follows vertex positions
// snapped to the sub-pixel grid, which at a minified texture (the
// daylight room's parquet, about four texels a pixel) moves the look-up by
// a good part of a texel and speckles the plank edges. In doubles; `pos`
// object space, `model` its column-major matrix.
function planarTriangles(pos, rad, uv, idx, model) {
  const n = idx ? idx.length : pos.length / 3;
  const out = { pos: new Float32Array(n * 3), rad: new Float32Array(n * 3), plane: new Float32Array(n * 4),
    uMap: new Float32Array(n * 4), vMap: new Float32Array(n * 4), count: n };
  const world = (i) => [0, 1, 2].map((r) => model[r] * pos[3 * i] + model[4 + r] * pos[3 * i + 1] + model[8 + r] * pos[3 * i + 2] + model[12 + r]);
  const sub3 = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const dot3 = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross3 = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  for (let t = 0; t + 2 < n; t += 3) {
    const v = [0, 1, 2].map((k) => (idx ? idx[t + k] : t + k));
    const p = v.map(world);
    const e1 = sub3(p[1], p[0]), e2 = sub3(p[2], p[0]);
    const nrm = cross3(e1, e2), nn = dot3(nrm, nrm) || 1;
    // Barycentric duals: s = (p - p0).g1, t = (p - p0).g2.
    const g1 = cross3(e2, nrm).map((x) => x / nn), g2 = cross3(nrm, e1).map((x) => x / nn);
    const maps = [0, 1].map((c) => {
      const d1 = uv[2 * v[1] + c] - uv[2 * v[0] + c], d2 = uv[2 * v[2] + c] - uv[2 * v[0] + c];
      const a = [0, 1, 2].map((k) => g1[k] * d1 + g2[k] * d2);
      return [a[0], a[1], a[2], uv[2 * v[0] + c] - dot3(a, p[0])];
    });
    const len = Math.sqrt(nn), un = nrm.map((x) => x / len);
    for (let k = 0; k < 3; k++) {
      const o = t + k;
      out.pos.set(p[k], 3 * o);
      out.rad.set([rad[3 * v[k]], rad[3 * v[k] + 1], rad[3 * v[k] + 2]], 3 * o);
      out.plane.set([un[0], un[1], un[2], -dot3(un, p[0])], 4 * o);
      out.uMap.set(maps[0], 4 * o);
      out.vMap.set(maps[1], 4 * o);
    }
  }
  return out;
}

// The texture of a material's baseColorTexture (an embedded PNG/JPEG),
// sampled as sRGB so the shader multiplies linear reflectances.
async function loadTexture(gl, g, texIndex) {
  const tex = g.json.textures[texIndex];
  const img = g.json.images[tex.source];
  const bv = g.json.bufferViews[img.bufferView];
  const bytes = g.bin.subarray(bv.byteOffset || 0, (bv.byteOffset || 0) + bv.byteLength);
  const bitmap = await createImageBitmap(new Blob([bytes], { type: img.mimeType }),
    { colorSpaceConversion: 'none', premultiplyAlpha: 'none', imageOrientation: 'none' });
  const t = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, t);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.SRGB8_ALPHA8, gl.RGBA, gl.UNSIGNED_BYTE, bitmap);
  const s = tex.sampler !== undefined ? g.json.samplers[tex.sampler] : {};
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, s.magFilter || gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, s.wrapS || gl.REPEAT);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, s.wrapT || gl.REPEAT);
  return t;
}
